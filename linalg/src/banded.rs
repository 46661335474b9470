//! Banded systems with partial pivoting (LAPACK's `gbtrf`/`gbtrs` layout, written out): for
//! the small Newton systems of 1D kernels, whose Jacobians are banded but may have zero
//! diagonals (a rigid wall's continuity row has no pressure term), so Thomas-style elimination
//! without pivoting would fail.

/// An n × n matrix with `lower` sub-diagonals and `upper` super-diagonals, stored by rows in a
/// band wide enough for the fill-in of row interchanges (upper + lower super-diagonals).
#[derive(Debug, Clone)]
pub struct Banded {
    n: usize,
    lower: usize,
    upper: usize,
    /// Row i holds columns i − lower ..= i + lower + upper at offsets 0 ..= 2 lower + upper.
    rows: Vec<f64>,
    pivots: Vec<usize>,
}

impl Banded {
    pub fn new(n: usize, lower: usize, upper: usize) -> Banded {
        Banded { n, lower, upper, rows: vec![0.0; n * (2 * lower + upper + 1)], pivots: vec![0; n] }
    }

    fn width(&self) -> usize {
        2 * self.lower + self.upper + 1
    }

    /// Offset of (i, j) in the storage, None outside the stored band.
    fn offset(&self, i: usize, j: usize) -> Option<usize> {
        let k = j as isize - i as isize + self.lower as isize;
        (0..self.width() as isize).contains(&k).then(|| i * self.width() + k as usize)
    }

    pub fn clear(&mut self) {
        self.rows.iter_mut().for_each(|x| *x = 0.0);
    }

    /// Set entry (i, j), which must lie within the band (|j − i| within lower/upper).
    pub fn set(&mut self, i: usize, j: usize, value: f64) {
        assert!(j + self.lower >= i && j <= i + self.upper, "({i}, {j}) is outside the band ({}, {})", self.lower, self.upper);
        let o = self.offset(i, j).expect("inside the band");
        self.rows[o] = value;
    }

    fn get(&self, i: usize, j: usize) -> f64 {
        self.offset(i, j).map_or(0.0, |o| self.rows[o])
    }

    /// LU with partial pivoting, in place. Returns false when a pivot column is zero (the
    /// matrix is singular) or not finite.
    pub fn factorize(&mut self) -> bool {
        let (n, kl) = (self.n, self.lower);
        let last_col = |i: usize| (i + self.lower + self.upper).min(n - 1);
        for k in 0..n {
            let bottom = (k + kl).min(n - 1);
            let p = (k..=bottom).max_by(|&a, &b| self.get(a, k).abs().total_cmp(&self.get(b, k).abs())).expect("non-empty");
            self.pivots[k] = p;
            let pivot = self.get(p, k);
            if pivot == 0.0 || !pivot.is_finite() {
                return false;
            }
            if p != k {
                // Swap rows k and p over the columns both can hold (k ..= last_col(k)).
                // Both rows store these columns: p ≤ k + lower, and the band holds
                // lower + upper super-diagonals.
                for j in k..=last_col(k) {
                    let (a, b) = (self.offset(k, j).expect("in row k's band"), self.offset(p, j).expect("in row p's band"));
                    self.rows.swap(a, b);
                }
            }
            for i in k + 1..=bottom {
                let o = self.offset(i, k).expect("inside the band");
                let l = self.rows[o] / pivot;
                self.rows[o] = l;
                if l != 0.0 {
                    for j in k + 1..=last_col(k) {
                        let u = self.get(k, j);
                        if let Some(oj) = self.offset(i, j) {
                            self.rows[oj] -= l * u;
                        }
                    }
                }
            }
        }
        true
    }

    /// Solve A x = b in place with the factors of [`Banded::factorize`].
    pub fn solve(&self, b: &mut [f64]) {
        let (n, kl) = (self.n, self.lower);
        for k in 0..n {
            b.swap(k, self.pivots[k]);
            for i in k + 1..=(k + kl).min(n - 1) {
                b[i] -= self.get(i, k) * b[k];
            }
        }
        for k in (0..n).rev() {
            let mut s = b[k];
            for j in k + 1..=(k + self.lower + self.upper).min(n - 1) {
                s -= self.get(k, j) * b[j];
            }
            b[k] = s / self.get(k, k);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A banded matrix with a zero diagonal in places, its dense copy and a right-hand side.
    fn example(n: usize, kl: usize, ku: usize) -> (Banded, Vec<Vec<f64>>) {
        let mut a = Banded::new(n, kl, ku);
        let mut dense = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                // Zero on every third diagonal entry: pivoting is required.
                let v = if i == j && i % 3 == 1 { 0.0 } else { ((i * 7 + j * 3) % 11) as f64 - 4.5 };
                a.set(i, j, v);
                dense[i][j] = v;
            }
        }
        (a, dense)
    }

    #[test]
    fn solves_a_banded_system_that_needs_row_interchanges() {
        for &(n, kl, ku) in &[(1, 0, 0), (7, 1, 1), (23, 2, 2), (30, 2, 3), (12, 3, 1)] {
            let (mut a, dense) = example(n, kl, ku);
            let x: Vec<f64> = (0..n).map(|i| 1.0 + (i as f64 * 0.37).sin()).collect();
            let mut b: Vec<f64> = dense.iter().map(|row| row.iter().zip(&x).map(|(a, x)| a * x).sum()).collect();
            assert!(a.factorize(), "n = {n}");
            a.solve(&mut b);
            let err = b.iter().zip(&x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(err < 1e-10, "n = {n}, kl = {kl}, ku = {ku}: error {err:e}");
        }
    }

    #[test]
    fn a_singular_matrix_is_reported() {
        let mut a = Banded::new(3, 1, 1);
        a.set(0, 0, 1.0);
        a.set(0, 1, 2.0);
        a.set(1, 0, 2.0);
        a.set(1, 1, 4.0);
        a.set(2, 2, 1.0);
        assert!(!a.factorize());
    }
}
