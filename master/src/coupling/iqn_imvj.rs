//! Interface quasi-Newton with a multi-vector inverse Jacobian (IQN-IMVJ, Lindner, Mehl,
//! Scheufele and Uekermann 2015), compressed every few steps by a truncated SVD as in
//! preCICE's RS-SVD restart (Scheufele and Mehl 2017).
//!
//! IQN-ILS models the inverse Jacobian of the step as W V⁺ from this step's columns (and
//! reused ones) and nothing outside their span. IQN-IMVJ keeps the last steps' model J and
//! updates it with this step's columns: J ← J + (W − J V) V⁺, so that J V = W and J is
//! unchanged on the complement of V. The next iterate is
//!
//!   x ← H(x) − J r = H(x) + W α − J_old (r + V α),   α = argmin ‖V α + r‖,
//!
//! and a step's first iteration, without a column yet, is already a quasi-Newton step with
//! the last steps' J. J is held in low-rank form, J = Σ W̃_s Z_s with one term per step
//! (W̃_s = W − J V, Z_s = V⁺ at that step), so that nothing of size n² is formed. Every
//! `restart` steps the terms are merged into one by a truncated SVD of J = A Bᵀ: thin QR of A
//! and B, the SVD of the small R_A R_Bᵀ, and the singular values below `TRUNCATION` times the
//! largest dropped. J keeps what it learnt, and its memory stays at most (restart + 1) terms
//! of at most n columns.
//!
//! The step's columns, their row weights and their QR are IQN-ILS's (`columns::StepColumns`,
//! weights from `columns::field_weights`), and the same QR filter drops nearly dependent
//! columns.

use serde::{Deserialize, Serialize};

use faer::Mat;

use super::convergence::Field;
use super::columns::{Column, StepColumns};
use super::qr::{Filter, FilterKind, Qr};
use super::dot;

/// Singular values of the merged Jacobian below this share of the largest are dropped.
const TRUNCATION: f64 = 1e-3;

/// One step's term of the inverse Jacobian: W̃ Z with W̃ = [w̃_j] (n each) and Z = [z_j] the
/// rows of V⁺ (n each).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Term {
    w: Vec<Vec<f64>>,
    z: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct IqnImvj {
    pub initial_omega: f64,
    /// Steps after which the Jacobian's terms are merged (RS-SVD).
    pub restart: usize,
    pub max_columns: usize,
    pub filter: Filter,
    /// This step's columns, weights and QR.
    step: StepColumns,
    /// The inverse Jacobian of the past steps, Σ W̃ Z.
    terms: Vec<Term>,
}

impl IqnImvj {
    pub fn new(initial_omega: f64, restart: usize, filter: f64) -> Self {
        IqnImvj { initial_omega, restart: restart.max(1), max_columns: 50, filter: Filter::qr3(filter), step: StepColumns::default(), terms: Vec::new() }
    }

    pub fn with_filter_kind(mut self, kind: FilterKind) -> Self {
        self.filter.kind = kind;
        self
    }

    pub fn with_max_columns(mut self, max_columns: usize) -> Self {
        self.max_columns = max_columns.max(1);
        self
    }

    /// The interface fields, each weighed by its own tolerance in the least-squares problem.
    pub fn with_fields(mut self, fields: Vec<Field>) -> Self {
        self.step = StepColumns::new(fields);
        self
    }

    pub fn start_step(&mut self) {
        self.step.start_step();
    }

    /// J y for the past steps' Jacobian (zero without one).
    fn apply_past(&self, y: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for term in &self.terms {
            for (w, z) in term.w.iter().zip(&term.z) {
                let c = dot(z, y);
                out.iter_mut().zip(w).for_each(|(o, wi)| *o += c * wi);
            }
        }
    }

    pub fn next(&mut self, x: &[f64], x_tilde: &[f64], out: &mut [f64]) {
        let r = self.step.record(x, x_tilde, &[], self.filter, self.max_columns);
        let qr = self.step.qr.as_ref().expect("recorded");
        if qr.len() == 0 && self.terms.is_empty() {
            for ((o, xi), ri) in out.iter_mut().zip(x).zip(&r) {
                *o = xi + self.initial_omega * ri;
            }
            return;
        }
        // x ← H(x) + W α − J_old (r + V α).
        let alpha = qr.solve(&self.step.weigh(&r));
        let mut unexplained = r.clone();
        out.copy_from_slice(x_tilde);
        for (a, &age) in alpha.iter().zip(qr.ages()) {
            let (dr, dxt) = &self.step.columns[age];
            out.iter_mut().zip(dxt).for_each(|(o, w)| *o += a * w);
            unexplained.iter_mut().zip(dr).for_each(|(u, v)| *u += a * v);
        }
        let mut correction = vec![0.0; x.len()];
        self.apply_past(&unexplained, &mut correction);
        out.iter_mut().zip(&correction).for_each(|(o, c)| *o -= c);
    }

    /// The step's term W̃ = W − J_old V, Z = V⁺ (weighted: Z = R⁻¹ Qᵀ D) from the kept columns.
    fn term(&self, qr: &Qr, columns: &[Column], weights: &[f64]) -> Term {
        let n = weights.len();
        let k = qr.len();
        // Rows of Qᵀ D, then back substitution through R: z_i = (q_i D − Σ_{j>i} R_ij z_j)/R_ii.
        let mut z: Vec<Vec<f64>> = (0..k).map(|i| qr.column(i).iter().zip(weights).map(|(q, d)| q * d).collect()).collect();
        for i in (0..k).rev() {
            for j in i + 1..k {
                let (head, tail) = z.split_at_mut(j);
                let rij = qr.r(i, j);
                head[i].iter_mut().zip(&tail[0]).for_each(|(a, b)| *a -= rij * b);
            }
            let rii = qr.r(i, i);
            z[i].iter_mut().for_each(|a| *a /= rii);
        }
        let mut w = Vec::with_capacity(k);
        let mut jv = vec![0.0; n];
        for &age in qr.ages() {
            let (dr, dxt) = &columns[age];
            self.apply_past(dr, &mut jv);
            w.push(dxt.iter().zip(&jv).map(|(a, b)| a - b).collect());
        }
        Term { w, z }
    }

    pub fn end_step(&mut self) {
        if let Some(qr) = self.step.qr.take().filter(|qr| qr.len() > 0) {
            let term = self.term(&qr, &self.step.columns, &self.step.weights);
            self.terms.push(term);
        }
        if self.terms.len() > self.restart {
            self.compress();
        }
        self.step.end_step();
    }

    /// RS-SVD: J = A Bᵀ (A the w̃, B the z of every term) as one term of its leading singular
    /// triplets. The SVD is of D J D⁻¹, with D the last step's row weights: in the units of
    /// the convergence measures, so that a field of small numbers is not truncated away as
    /// small. D A = Q_A R_A, D⁻¹ B = Q_B R_B, R_A R_Bᵀ = U Σ Vᵀ, J ≈ (D⁻¹ Q_A U Σ)(D Q_B V)ᵀ.
    fn compress(&mut self) {
        let a: Vec<&Vec<f64>> = self.terms.iter().flat_map(|t| &t.w).collect();
        let b: Vec<&Vec<f64>> = self.terms.iter().flat_map(|t| &t.z).collect();
        let (n, k) = (a[0].len(), a.len());
        let d = &self.step.weights;
        let qr_a = Mat::from_fn(n, k, |i, j| d[i] * a[j][i]).qr();
        let qr_b = Mat::from_fn(n, k, |i, j| b[j][i] / d[i]).qr();
        let (q_a, q_b) = (qr_a.compute_thin_Q(), qr_b.compute_thin_Q());
        let small = qr_a.thin_R() * qr_b.thin_R().transpose();
        let Ok(svd) = small.thin_svd() else {
            // Not expected for a finite matrix; dropping J only costs iterations.
            self.terms.clear();
            return;
        };
        let sigma = svd.S().column_vector();
        let largest = (0..sigma.nrows()).map(|i| sigma[i]).fold(0.0, f64::max);
        let (left, right) = (&q_a * svd.U(), &q_b * svd.V());
        let kept: Vec<usize> = (0..sigma.nrows()).filter(|&i| sigma[i] > TRUNCATION * largest).collect();
        let w = kept.iter().map(|&j| (0..n).map(|i| sigma[j] * left[(i, j)] / d[i]).collect()).collect();
        let z = kept.iter().map(|&j| (0..n).map(|i| d[i] * right[(i, j)]).collect()).collect();
        self.terms = vec![Term { w, z }];
    }

    /// The number of low-rank terms and columns held (for tests and memory bounds).
    #[cfg(test)]
    pub fn held(&self) -> (usize, usize) {
        (self.terms.len(), self.terms.iter().map(|t| t.w.len()).sum())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::test_problems::{affine, iterations};
    use crate::coupling::Acceleration;

    #[test]
    fn the_first_step_converges_as_iqn_ils_does_and_the_next_start_from_its_jacobian() {
        let eig = [-3.0, -1.0, 0.2, 0.5];
        let (h, _) = affine(&eig);
        let mut acc = Acceleration::IqnImvj(IqnImvj::new(0.1, 100, 1e-12));
        let mut counts = Vec::new();
        for step in 0..4 {
            let x0 = vec![step as f64; 4];
            counts.push(iterations(&mut acc, &h, &x0, 1e-9, 100).unwrap());
        }
        eprintln!("evaluations per step: {counts:?}");
        // Step 1: at most n + 2 evaluations (GMRES-like). Then J is the exact inverse Jacobian
        // on the span of the columns, which is the whole space: one quasi-Newton step lands on
        // the fixed point, and the second evaluation sees it.
        assert!(counts[0] <= eig.len() + 2, "{counts:?}");
        assert!(counts[1..].iter().all(|&k| k <= 2), "{counts:?}");
    }

    #[test]
    fn merging_the_terms_keeps_the_jacobian_and_bounds_its_memory() {
        // restart = 1: after every step the terms are merged by the truncated SVD. On the
        // affine map J is exact and well conditioned (singular values 0.25 to 2), so nothing is
        // truncated and every later step still converges at its second evaluation.
        let (h, _) = affine(&[-3.0, -1.0, 0.2, 0.5]);
        let mut acc = Acceleration::IqnImvj(IqnImvj::new(0.1, 1, 1e-12));
        let mut counts = Vec::new();
        for step in 0..6 {
            counts.push(iterations(&mut acc, &h, &vec![step as f64; 4], 1e-9, 100).unwrap());
            let Acceleration::IqnImvj(a) = &acc else { unreachable!() };
            let (terms, columns) = a.held();
            assert!(terms <= 2 && columns <= 2 * 4, "step {step}: {terms} terms, {columns} columns");
        }
        assert!(counts[1..].iter().all(|&k| k <= 2), "{counts:?}");
    }

    #[test]
    fn the_merge_weighs_fields_so_that_units_do_not_truncate_them() {
        // The same map with the last two unknowns in units 10⁶ times smaller. After two steps
        // without a merge, J is merged by hand; in the units of the convergence measures it
        // must act as before on every unit vector. Without the weights in the SVD, the small
        // field's singular values fall below the truncation and are lost.
        let (h, _) = affine(&[-3.0, -1.0, 0.2, 0.5]);
        let scale = [1.0, 1.0, 1e-6, 1e-6];
        let scaled = move |x: &[f64]| {
            let unscaled: Vec<f64> = x.iter().zip(&scale).map(|(a, s)| a / s).collect();
            h(&unscaled).iter().zip(&scale).map(|(a, s)| a * s).collect::<Vec<f64>>()
        };
        let field = |name: &str, range| Field { name: name.into(), range, relative: Some(1e-9), absolute: None };
        let mut acc = Acceleration::IqnImvj(IqnImvj::new(0.1, 100, 1e-12).with_fields(vec![field("a", 0..2), field("b", 2..4)]));
        for step in 0..2 {
            let x0: Vec<f64> = (0..4).map(|i| (step + 1) as f64 * scale[i]).collect();
            iterations(&mut acc, &scaled, &x0, 1e-12, 100).unwrap();
        }
        let Acceleration::IqnImvj(before) = acc else { unreachable!() };
        let mut merged = before.clone();
        merged.compress();
        assert_eq!(merged.held().0, 1);
        let d = before.step.weights.clone();
        for k in 0..4 {
            // y = D⁻¹ e_k; compare D J y.
            let y: Vec<f64> = (0..4).map(|i| if i == k { 1.0 / d[i] } else { 0.0 }).collect();
            let (mut a, mut b) = (vec![0.0; 4], vec![0.0; 4]);
            before.apply_past(&y, &mut a);
            merged.apply_past(&y, &mut b);
            let diff: f64 = a.iter().zip(&b).zip(&d).map(|((p, q), w)| ((p - q) * w).powi(2)).sum::<f64>().sqrt();
            let size: f64 = a.iter().zip(&d).map(|(p, w)| (p * w).powi(2)).sum::<f64>().sqrt();
            assert!(diff <= 1e-9 * size, "unit vector {k}: merged J differs by {diff:e} of {size:e}");
        }
    }
}
