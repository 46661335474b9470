//! Symmetric-or-not tridiagonal systems: factorize once (Thomas), solve many times in place.

/// The LU factors of a tridiagonal matrix with sub-diagonal `a`, diagonal `b`, super-diagonal `c`.
#[derive(Debug, Clone, PartialEq)]
pub struct Tridiagonal {
    lower: Vec<f64>,
    pivot_inv: Vec<f64>,
    upper: Vec<f64>,
}

impl Tridiagonal {
    /// `a[i]` couples row i to i−1 (a[0] unused), `c[i]` row i to i+1 (c[n−1] unused).
    /// Returns None when a pivot vanishes (the matrix needs pivoting or is singular).
    pub fn factorize(a: &[f64], b: &[f64], c: &[f64]) -> Option<Tridiagonal> {
        let n = b.len();
        let mut lower = vec![0.0; n];
        let mut pivot_inv = vec![0.0; n];
        let mut pivot = b[0];
        for i in 0..n {
            if i > 0 {
                lower[i] = a[i] / pivot;
                pivot = b[i] - lower[i] * c[i - 1];
            }
            if pivot == 0.0 || !pivot.is_finite() {
                return None;
            }
            pivot_inv[i] = 1.0 / pivot;
        }
        Some(Tridiagonal { lower, pivot_inv, upper: c.to_vec() })
    }

    /// Overwrite `x` (the right-hand side) with the solution.
    pub fn solve(&self, x: &mut [f64]) {
        let n = x.len();
        for i in 1..n {
            x[i] -= self.lower[i] * x[i - 1];
        }
        x[n - 1] *= self.pivot_inv[n - 1];
        for i in (0..n - 1).rev() {
            x[i] = (x[i] - self.upper[i] * x[i + 1]) * self.pivot_inv[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_known_system() {
        // [2 -1 0; -1 2 -1; 0 -1 2] x = [1 0 1] has x = [1 1 1].
        let f = Tridiagonal::factorize(&[0.0, -1.0, -1.0], &[2.0, 2.0, 2.0], &[-1.0, -1.0, 0.0]).unwrap();
        let mut x = [1.0, 0.0, 1.0];
        f.solve(&mut x);
        for v in x {
            assert!((v - 1.0).abs() < 1e-15);
        }
    }
}
