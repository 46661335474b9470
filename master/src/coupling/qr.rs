//! The thin QR factorization V = Q R of IQN-ILS's least-squares columns, newest first, with
//! the QR filter, kept up to date as columns come and go (Golub and Van Loan, section 6.5;
//! preCICE's QRFactorization works the same way). A new column in front costs two
//! orthogonalization sweeps and one Givens rotation per column, O(k n), where building the
//! factorization afresh costs O(k² n): at 110k fluid nodes that was about 34 ms per
//! coupling iteration with 50 columns.
//!
//! The columns are the weighted Δr; each kept column carries its age, its position among the
//! candidate columns (newest 0), so that the caller finds its ΔH.
//!
//! A column the filter drops stays dropped, as in preCICE. A fresh build can differ: it
//! tests each column against the newer columns kept at that moment, and one of those may
//! since have been dropped, so it can readmit an older column. The update is therefore the
//! fresh build only while no drop would be undone; round-off aside, that is the only
//! difference.

use serde::{Deserialize, Serialize};

use super::{dot, norm};

/// Which test keeps the least-squares columns independent (preCICE's filters: Haelterman et
/// al. 2016 for QR1 and QR2, Davis, Schulte and Uekermann 2022 for QR3). ε is the limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FilterKind {
    /// The factorization is updated; then columns with |R_jj| < ε ‖R‖_F are deleted, the
    /// newest first, until none is left. A relative test on the whole R: ε near 1e-6.
    Qr1,
    /// The factorization is built afresh at every iteration by modified Gram–Schmidt, newest
    /// first; a column whose direction orthogonal to the newer kept ones is shorter than ε
    /// times its norm is dropped.
    Qr2,
    /// The factorization is updated, and each kept column is tested with QR2's criterion,
    /// |R_jj| < ε times its norm. An offending column is deleted by Givens rotations (where
    /// preCICE rebuilds with QR2); within a step a dropped column stays dropped.
    #[default]
    Qr3,
}

/// A filter and its limit ε.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Filter {
    pub kind: FilterKind,
    pub limit: f64,
}

impl Filter {
    /// QR3 (the default) with limit ε.
    pub fn qr3(limit: f64) -> Filter {
        Filter { kind: FilterKind::Qr3, limit }
    }

    /// QR2 and QR3 measure a column against its own norm when it is orthogonalized; QR1 does
    /// not (it keeps every column that round-off leaves a direction, then tests R).
    fn build_limit(self) -> f64 {
        match self.kind {
            FilterKind::Qr1 => LOST,
            FilterKind::Qr2 | FilterKind::Qr3 => self.limit,
        }
    }
}

#[derive(Debug, Clone, Default)]
pub struct Qr {
    /// Orthonormal columns, one per kept column.
    q: Vec<Vec<f64>>,
    /// R by rows: r[i][j] for j ≥ i (entries below the diagonal are zero).
    r: Vec<Vec<f64>>,
    /// Per kept column: its age and its norm, against which the filter measures its new direction.
    ages: Vec<usize>,
    lengths: Vec<f64>,
}

/// Below this share of its norm, a new column's direction is lost to round-off, and the
/// factorization is built afresh rather than updated.
const LOST: f64 = 1e-8;

impl Qr {
    /// The factorization of `columns` (newest first, already weighted), by modified
    /// Gram–Schmidt: a column whose direction orthogonal to the kept newer ones is below
    /// the limit times its norm is dropped (QR2, QR3); QR1 then tests R.
    pub fn build(columns: impl Iterator<Item = Vec<f64>>, filter: Filter) -> Qr {
        let mut qr = Qr::default();
        qr.orthogonalize(columns, filter.build_limit());
        if filter.kind == FilterKind::Qr1 {
            qr.apply_qr1(filter.limit);
        }
        qr
    }

    fn orthogonalize(&mut self, columns: impl Iterator<Item = Vec<f64>>, filter: f64) {
        let qr = self;
        for (age, mut w) in columns.enumerate() {
            let length = norm(&w);
            if length == 0.0 {
                continue;
            }
            let mut coeffs = Vec::with_capacity(qr.q.len() + 1);
            for qi in &qr.q {
                let c = dot(qi, &w);
                axpy(-c, qi, &mut w);
                coeffs.push(c);
            }
            let rest = norm(&w);
            if rest < filter * length {
                continue;
            }
            w.iter_mut().for_each(|x| *x /= rest);
            coeffs.push(rest);
            for (row, c) in qr.r.iter_mut().zip(&coeffs) {
                row.push(*c);
            }
            let mut row = vec![0.0; coeffs.len()];
            row[coeffs.len() - 1] = rest;
            qr.r.push(row);
            qr.q.push(w);
            qr.ages.push(age);
            qr.lengths.push(length);
        }
    }

    /// QR1: delete the first kept column with |R_jj| < `limit` ‖R‖_F, then test again.
    fn apply_qr1(&mut self, limit: f64) {
        loop {
            let frobenius = self.r.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
            match (0..self.len()).find(|&j| self.r[j][j].abs() < limit * frobenius) {
                Some(j) => self.delete(j),
                None => return,
            }
        }
    }

    pub fn len(&self) -> usize {
        self.q.len()
    }

    /// Column i of Q (orthonormal).
    pub fn column(&self, i: usize) -> &[f64] {
        &self.q[i]
    }

    /// The entry (i, j) of R, j ≥ i.
    pub fn r(&self, i: usize, j: usize) -> f64 {
        self.r[i][j]
    }

    /// The ages of the kept columns, in the order of `solve`'s coefficients.
    pub fn ages(&self) -> &[usize] {
        &self.ages
    }

    /// Puts `v` (weighted) in front as the newest column, ages the others by one, drops those
    /// that the filter or `max_columns` exclude. Returns false, changing nothing, when v lies
    /// in the span of the kept columns to round-off: the caller then builds afresh.
    pub fn insert_newest(&mut self, v: &[f64], filter: Filter, max_columns: usize) -> bool {
        let length = norm(v);
        if length == 0.0 {
            return false;
        }
        // Classical Gram–Schmidt twice (enough for orthogonality to round-off).
        let mut w = v.to_vec();
        let mut c = vec![0.0; self.len()];
        for _ in 0..2 {
            for (ci, qi) in c.iter_mut().zip(&self.q) {
                let d = dot(qi, &w);
                *ci += d;
                axpy(-d, qi, &mut w);
            }
        }
        let rho = norm(&w);
        if rho < LOST * length {
            return false;
        }
        w.iter_mut().for_each(|x| *x /= rho);
        // [v, V] = [Q, w] M with M = [[c, R], [ρ, 0]]: rows 0..k carry c then R, row k is
        // (ρ, 0, …). Rotating rows (i, i+1) from the bottom up zeroes column 0 below row 0
        // and leaves M upper triangular; the same rotations on [Q, w] keep it orthonormal.
        let k = self.len();
        let mut m: Vec<Vec<f64>> = self.r.drain(..).zip(&c).map(|(row, &ci)| std::iter::once(ci).chain(row).collect()).collect();
        let mut last = vec![0.0; k + 1];
        last[0] = rho;
        m.push(last);
        self.q.push(w);
        for i in (0..k).rev() {
            let (a, b) = (m[i][0], m[i + 1][0]);
            if b == 0.0 {
                continue;
            }
            let (cs, sn) = givens(a, b);
            let (top, bottom) = m.split_at_mut(i + 1);
            rotate(cs, sn, &mut top[i], &mut bottom[0]);
            bottom[0][0] = 0.0;
            let (qa, qb) = self.q.split_at_mut(i + 1);
            rotate(cs, sn, &mut qa[i], &mut qb[0]);
        }
        // The rotated basis is in order 0..=k already (row i of M pairs with column i of Q).
        self.r = m;
        self.ages.iter_mut().for_each(|a| *a += 1);
        self.ages.insert(0, 0);
        self.lengths.insert(0, length);
        while self.ages.last().is_some_and(|&a| a >= max_columns) {
            self.delete(self.len() - 1);
        }
        if filter.kind == FilterKind::Qr1 {
            self.apply_qr1(filter.limit);
            return true;
        }
        let mut j = 0;
        while j < self.len() {
            if self.r[j][j].abs() < filter.limit * self.lengths[j] {
                self.delete(j);
            } else {
                j += 1;
            }
        }
        true
    }

    /// Removes kept column j: R loses its column j, Givens rotations of rows (i, i+1), i ≥ j,
    /// restore its triangle, and Q loses its last column.
    fn delete(&mut self, j: usize) {
        for row in &mut self.r {
            row.remove(j);
        }
        let k = self.len();
        for i in j..k - 1 {
            let (a, b) = (self.r[i][i], self.r[i + 1][i]);
            if b != 0.0 {
                let (cs, sn) = givens(a, b);
                let (top, bottom) = self.r.split_at_mut(i + 1);
                rotate(cs, sn, &mut top[i], &mut bottom[0]);
                bottom[0][i] = 0.0;
                let (qa, qb) = self.q.split_at_mut(i + 1);
                rotate(cs, sn, &mut qa[i], &mut qb[0]);
            }
        }
        self.r.pop();
        self.q.pop();
        self.ages.remove(j);
        self.lengths.remove(j);
    }

    /// α = argmin ‖V α + r‖ (r weighted like the columns): R α = −Qᵀ r.
    pub fn solve(&self, r: &[f64]) -> Vec<f64> {
        let n = self.len();
        let b: Vec<f64> = self.q.iter().map(|qi| -dot(qi, r)).collect();
        let mut alpha = vec![0.0; n];
        for i in (0..n).rev() {
            let s = b[i] - (i + 1..n).map(|j| self.r[i][j] * alpha[j]).sum::<f64>();
            alpha[i] = s / self.r[i][i];
        }
        alpha
    }
}

fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// (c, s) with [c s; −s c] (a, b)ᵀ = (√(a² + b²), 0).
fn givens(a: f64, b: f64) -> (f64, f64) {
    let h = a.hypot(b);
    (a / h, b / h)
}

/// (x, y) ← (c x + s y, −s x + c y), entrywise.
fn rotate(c: f64, s: f64, x: &mut [f64], y: &mut [f64]) {
    for (xi, yi) in x.iter_mut().zip(y.iter_mut()) {
        let (a, b) = (*xi, *yi);
        *xi = c * a + s * b;
        *yi = -s * a + c * b;
    }
}

#[cfg(test)]
#[path = "qr_tests.rs"]
mod tests;
