//! Preconditioned conjugate gradients on an operator given as a function, for symmetric
//! positive definite operators that are not stored as a matrix (a stabilized pressure
//! operator with a wider stencil than the pattern), preconditioned by an [`SpdSolver`] set
//! up on a nearby matrix.

use crate::solve::{SolveInfo, SpdSolver, Tolerance, FLOOR};

/// y = A x for a symmetric positive definite A.
pub trait Operator {
    fn apply(&self, x: &[f64], y: &mut [f64]);
}

/// The work vectors of [`pcg`], allocated once.
pub struct PcgWork {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

impl PcgWork {
    pub fn new(n: usize) -> PcgWork {
        PcgWork { r: vec![0.0; n], z: vec![0.0; n], p: vec![0.0; n], q: vec![0.0; n] }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Solve A x = b from the guess in x, preconditioned by `preconditioner` (its
/// [`SpdSolver::precondition`]). Stops when ‖r‖ ≤ max(relative ‖r₀‖, 1e-14 ‖b‖, absolute).
pub fn pcg(a: &dyn Operator, preconditioner: &mut dyn SpdSolver, b: &[f64], x: &mut [f64], tolerance: &Tolerance, w: &mut PcgWork) -> Result<SolveInfo, String> {
    a.apply(x, &mut w.q);
    for i in 0..b.len() {
        w.r[i] = b[i] - w.q[i];
    }
    let r0 = dot(&w.r, &w.r).sqrt();
    let norm = dot(b, b).sqrt();
    let stop = (tolerance.relative * r0).max(FLOOR * norm).max(tolerance.absolute);
    let mut residual = r0;
    if residual <= stop {
        return Ok(SolveInfo { iterations: 0, residual: if norm > 0.0 { residual / norm } else { 0.0 }, threshold: stop });
    }
    preconditioner.precondition(&w.r, &mut w.z);
    w.p.copy_from_slice(&w.z);
    let mut rz = dot(&w.r, &w.z);
    for k in 1..=tolerance.max_iterations {
        a.apply(&w.p, &mut w.q);
        let pq = dot(&w.p, &w.q);
        if !(pq > 0.0) {
            return Err(format!("CG: the operator is not positive definite (pᵀAp = {pq:e} at iteration {k})"));
        }
        let alpha = rz / pq;
        for i in 0..b.len() {
            x[i] += alpha * w.p[i];
            w.r[i] -= alpha * w.q[i];
        }
        residual = dot(&w.r, &w.r).sqrt();
        if residual <= stop {
            return Ok(SolveInfo { iterations: k, residual: residual / norm.max(f64::MIN_POSITIVE), threshold: stop });
        }
        preconditioner.precondition(&w.r, &mut w.z);
        let rz_new = dot(&w.r, &w.z);
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..b.len() {
            w.p[i] = w.z[i] + beta * w.p[i];
        }
    }
    Err(format!("CG did not converge in {} iterations: residual {residual:e}, wanted {stop:e}", tolerance.max_iterations))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pattern::Pattern;
    use crate::solve::{spd_solver, SpdBackend};
    use std::sync::Arc;

    /// A 1D Laplacian plus a rank-one term that is not in its pattern.
    struct Shifted<'a> {
        pattern: &'a Pattern,
        values: &'a [f64],
    }

    impl Operator for Shifted<'_> {
        fn apply(&self, x: &[f64], y: &mut [f64]) {
            self.pattern.multiply(self.values, x, y);
            let s: f64 = x.iter().sum::<f64>() * 0.01;
            y.iter_mut().for_each(|v| *v += s);
        }
    }

    #[test]
    fn pcg_solves_an_operator_beyond_its_preconditioners_pattern() {
        let n = 200;
        let elements: Vec<[usize; 2]> = (0..n - 1).map(|i| [i, i + 1]).collect();
        let pattern = Arc::new(Pattern::from_elements(n, &elements));
        let mut values = vec![0.0; pattern.nnz()];
        for i in 0..n {
            for &j in pattern.row(i) {
                values[pattern.slot(i, j)] = if i == j { 2.0 } else { -1.0 };
            }
        }
        let op = Shifted { pattern: &pattern, values: &values };
        let exact: Vec<f64> = (0..n).map(|i| (i as f64 * 0.1).sin()).collect();
        let mut b = vec![0.0; n];
        op.apply(&exact, &mut b);
        for backend in [SpdBackend::Cholesky, SpdBackend::AmgCg] {
            let mut pre = spd_solver(backend, pattern.clone()).unwrap();
            pre.setup(&values).unwrap();
            let mut x = vec![0.0; n];
            let info = pcg(&op, pre.as_mut(), &b, &mut x, &Tolerance { relative: 1e-12, absolute: 0.0, max_iterations: 400 }, &mut PcgWork::new(n)).unwrap();
            let error = x.iter().zip(&exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            eprintln!("{}: {} iterations, max error {error:.2e}", backend.name(), info.iterations);
            assert!(error < 1e-8, "{error}");
            // The rank-one term is the only difference: a handful of iterations.
            if backend == SpdBackend::Cholesky {
                assert!(info.iterations <= 3, "{}", info.iterations);
            }
        }
    }
}
