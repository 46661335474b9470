//! Coupling numerics, each a small type of its own with its own tests: convergence measures,
//! accelerations of the fixed-point iteration, and the predictor of the interface. They see
//! interface vectors only; nothing here knows what the numbers mean.

pub mod aitken;
pub mod columns;
pub mod constant;
pub mod convergence;
pub mod explicit;
pub mod iqn_imvj;
pub mod iqn_ils;
pub mod predictor;
pub mod qr;
pub mod scheme;

use serde::{Deserialize, Serialize};

/// An acceleration of the fixed-point iteration x ↦ H(x) on the interface vector.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Acceleration {
    Constant(constant::Constant),
    Aitken(aitken::Aitken),
    IqnIls(iqn_ils::IqnIls),
    IqnImvj(iqn_imvj::IqnImvj),
}

impl Acceleration {
    /// A new time step begins.
    pub fn start_step(&mut self) {
        match self {
            Acceleration::Constant(_) => {}
            Acceleration::Aitken(a) => a.start_step(),
            Acceleration::IqnIls(a) => a.start_step(),
            Acceleration::IqnImvj(a) => a.start_step(),
        }
    }
    /// The next iterate from the current one `x` and its image `x_tilde` = H(x).
    pub fn next(&mut self, x: &[f64], x_tilde: &[f64], out: &mut [f64]) {
        match self {
            Acceleration::Constant(a) => a.next(x, x_tilde, out),
            Acceleration::Aitken(a) => a.next(x, x_tilde, out),
            Acceleration::IqnIls(a) => a.next(x, x_tilde, out),
            Acceleration::IqnImvj(a) => a.next(x, x_tilde, out),
        }
    }
    /// The step converged (or was accepted).
    pub fn end_step(&mut self) {
        match self {
            Acceleration::IqnIls(a) => a.end_step(),
            Acceleration::IqnImvj(a) => a.end_step(),
            _ => {}
        }
    }
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

pub(crate) fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Fixed-point test problems shared by the accelerations' tests.
#[cfg(test)]
pub(crate) mod test_problems {
    /// H(x) = J x + c with J symmetric, eigenvalues `eig`, in a rotated basis so that the
    /// components are coupled; the fixed point is `x*`. Returns (H, x*).
    pub fn affine(eig: &[f64]) -> (impl Fn(&[f64]) -> Vec<f64>, Vec<f64>) {
        let n = eig.len();
        // Householder reflection P = I − 2 v vᵀ/(vᵀv): orthogonal and symmetric.
        let v: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let vv: f64 = v.iter().map(|x| x * x).sum();
        let p = |i: usize, j: usize| (if i == j { 1.0 } else { 0.0 }) - 2.0 * v[i] * v[j] / vv;
        let mut jm = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in 0..n {
                jm[i][j] = (0..n).map(|k| p(i, k) * eig[k] * p(j, k)).sum();
            }
        }
        let x_star: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() + 2.0).collect();
        // c = x* − J x*.
        let c: Vec<f64> = (0..n).map(|i| x_star[i] - (0..n).map(|j| jm[i][j] * x_star[j]).sum::<f64>()).collect();
        let h = move |x: &[f64]| (0..n).map(|i| c[i] + (0..n).map(|j| jm[i][j] * x[j]).sum::<f64>()).collect();
        (h, x_star)
    }

    /// Iterations until ‖H(x) − x‖ < tol ‖H(x)‖, or None within `max`.
    pub fn iterations(acc: &mut super::Acceleration, h: &dyn Fn(&[f64]) -> Vec<f64>, x0: &[f64], tol: f64, max: usize) -> Option<usize> {
        acc.start_step();
        let mut x = x0.to_vec();
        let mut out = vec![0.0; x.len()];
        for k in 1..=max {
            let xt = h(&x);
            let r: Vec<f64> = xt.iter().zip(&x).map(|(a, b)| a - b).collect();
            if super::norm(&r) < tol * super::norm(&xt) {
                acc.end_step();
                return Some(k);
            }
            if !r.iter().all(|v| v.is_finite()) || super::norm(&r) > 1e12 {
                return None;
            }
            acc.next(&x, &xt, &mut out);
            x.copy_from_slice(&out);
        }
        None
    }
}
