//! Interface quasi-Newton with an inverse Jacobian from a least-squares model (IQN-ILS,
//! Degroote et al. 2009), with reuse of past time steps and a QR filter.
//!
//! With residuals r = H(x) − x, the columns V = [Δr] and W = [ΔH(x)] collected over the
//! iterations (newest first), the next iterate is x ← H(x) + W α, α = argmin ‖V α + r‖. The
//! first iteration of a step without any column is a constant relaxation. For an affine H
//! of dimension n the method is equivalent to GMRES and converges in at most n + 1 iterations.
//!
//! Fields of different magnitude (an area near 1 cm², a pressure near 10⁴ dyn/cm²) and
//! tolerance are weighed by what their convergence measures accept: the least-squares rows of
//! each field are scaled by 1 / max(absolute, relative · ‖x‖) of that field at the first
//! iteration of the step (`compute_weights`).
//!
//! QR filter: the columns are orthogonalized newest first; a column whose new direction is
//! shorter than `filter` times its length is nearly dependent on newer ones and is dropped.
//! The factorization is built at a step's first iteration (the weights change with the step)
//! and then updated column by column (`qr.rs`); within a step, a dropped column stays dropped.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::convergence::Field;
use super::norm;
use super::qr::Qr;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct IqnIls {
    pub initial_omega: f64,
    /// Past time steps whose columns are reused.
    pub reuse: usize,
    /// At most this many columns enter the least-squares problem, newest first (preCICE's
    /// max-used-iterations); it bounds the O(k² n) cost of a step's first iteration and the
    /// O(k n) cost of the others.
    pub max_columns: usize,
    pub filter: f64,
    /// This step's columns (Δr, ΔH), newest first.
    columns: Vec<(Vec<f64>, Vec<f64>)>,
    /// Columns of past steps, newest step first.
    past: VecDeque<Vec<(Vec<f64>, Vec<f64>)>>,
    previous: Option<(Vec<f64>, Vec<f64>)>,
    /// Interface fields (ranges of the vector and their tolerances) and this step's row weights.
    fields: Vec<Field>,
    weights: Vec<f64>,
    /// This step's factorization of the weighted Δr columns; rebuilt at a step's first
    /// iteration, so a checkpoint (taken between steps) need not hold it.
    #[serde(skip)]
    qr: Option<Qr>,
}

impl IqnIls {
    pub fn new(initial_omega: f64, reuse: usize, filter: f64) -> Self {
        IqnIls { initial_omega, reuse, max_columns: 50, filter, columns: Vec::new(), past: VecDeque::new(), previous: None, fields: Vec::new(), weights: Vec::new(), qr: None }
    }

    pub fn with_max_columns(mut self, max_columns: usize) -> Self {
        self.max_columns = max_columns.max(1);
        self
    }

    /// The interface fields, each weighed by its own tolerance in the least-squares problem.
    pub fn with_fields(mut self, fields: Vec<Field>) -> Self {
        self.fields = fields;
        self
    }

    /// Each field's rows are weighed by the inverse of the residual its convergence measure
    /// accepts, so that the least-squares problem minimizes what the convergence test measures:
    /// every field is converged when its weighted residual is at most 1. The scale of a field is
    /// the larger norm of the iterate (the prediction) and its image: the image of a step's first
    /// iterate is far from converged and can pass near zero (an outlet pressure whose flow has
    /// the wrong sign at the first pass), and a weight from it alone swamped the other fields.
    fn compute_weights(&mut self, x: &[f64], x_tilde: &[f64]) {
        self.weights = vec![1.0; x_tilde.len()];
        for f in &self.fields {
            let r = f.range.clone();
            let allowed = f.tolerance(norm(&x[r.clone()]).max(norm(&x_tilde[r.clone()])));
            let w = if allowed > 0.0 { 1.0 / allowed } else { 1.0 };
            self.weights[r].iter_mut().for_each(|x| *x = w);
        }
    }

    pub fn start_step(&mut self) {
        self.columns.clear();
        self.previous = None;
        self.weights.clear();
        self.qr = None;
    }

    pub fn end_step(&mut self) {
        if self.reuse > 0 && !self.columns.is_empty() {
            self.past.push_front(std::mem::take(&mut self.columns));
            self.past.truncate(self.reuse);
        }
        self.columns.clear();
        self.previous = None;
        self.qr = None;
    }

    pub fn next(&mut self, x: &[f64], x_tilde: &[f64], out: &mut [f64]) {
        let r: Vec<f64> = x_tilde.iter().zip(x).map(|(a, b)| a - b).collect();
        if self.weights.len() != x.len() {
            self.compute_weights(x, x_tilde);
        }
        let weigh = |v: &[f64], weights: &[f64]| -> Vec<f64> { v.iter().zip(weights).map(|(a, d)| a * d).collect() };
        let mut newest = None;
        if let Some((r_prev, xt_prev)) = &self.previous {
            let dr: Vec<f64> = r.iter().zip(r_prev).map(|(a, b)| a - b).collect();
            let dxt: Vec<f64> = x_tilde.iter().zip(xt_prev).map(|(a, b)| a - b).collect();
            newest = Some(weigh(&dr, &self.weights));
            self.columns.insert(0, (dr, dxt));
        }
        self.previous = Some((r.clone(), x_tilde.to_vec()));

        let all: Vec<&(Vec<f64>, Vec<f64>)> = self.columns.iter().chain(self.past.iter().flatten()).take(self.max_columns).collect();
        let updated = match (&mut self.qr, &newest) {
            (Some(qr), Some(v)) => qr.insert_newest(v, self.filter, self.max_columns),
            _ => false,
        };
        if !updated {
            self.qr = Some(Qr::build(all.iter().map(|(v, _)| weigh(v, &self.weights)), self.filter));
        }
        let qr = self.qr.as_ref().expect("built above");
        if qr.len() == 0 {
            for ((o, xi), ri) in out.iter_mut().zip(x).zip(&r) {
                *o = xi + self.initial_omega * ri;
            }
            return;
        }
        let alpha = qr.solve(&weigh(&r, &self.weights));
        out.copy_from_slice(x_tilde);
        for (a, &age) in alpha.iter().zip(qr.ages()) {
            for (o, w) in out.iter_mut().zip(&all[age].1) {
                *o += a * w;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::test_problems::{affine, iterations};
    use crate::coupling::Acceleration;

    #[test]
    fn converges_in_at_most_n_plus_one_iterations_on_an_affine_map() {
        let mut counts = Vec::new();
        for eig in [vec![-3.0, -1.0, 0.2, 0.5], vec![-10.0, -2.0, 0.9, 0.0, 0.3, -0.5]] {
            let n = eig.len();
            let (h, _) = affine(&eig);
            let mut acc = Acceleration::IqnIls(IqnIls::new(0.1, 0, 1e-12));
            let x0 = vec![0.0; n];
            // Iteration k evaluates H at the k-th iterate; n + 1 updates reach the fixed point,
            // so convergence is seen at evaluation n + 2 at the latest.
            let k = iterations(&mut acc, &h, &x0, 1e-9, 100).unwrap();
            assert!(k <= n + 2, "n = {n}: converged at evaluation {k}");
            counts.push(k);
        }
        assert_eq!(counts, vec![6, 8], "pinned evaluation counts");
    }

    #[test]
    fn reusing_past_steps_saves_iterations_on_a_slowly_changing_problem() {
        let (h, _) = affine(&[-3.0, -1.0, 0.2, 0.5]);
        let count = |reuse: usize| {
            let mut acc = Acceleration::IqnIls(IqnIls::new(0.1, reuse, 1e-12));
            let mut total = 0;
            for step in 0..5 {
                // Each "time step" starts from a different guess; the map is the same.
                let x0 = vec![step as f64; 4];
                total += iterations(&mut acc, &h, &x0, 1e-9, 100).unwrap();
            }
            total
        };
        let (without, with) = (count(0), count(3));
        assert!(with < without, "reuse: {with} vs none: {without}");
    }

    #[test]
    fn field_scaling_makes_the_iterations_independent_of_units() {
        // The same problem with the last two unknowns in units 10⁴ times smaller.
        let (h, _) = affine(&[-3.0, -1.0, 0.2, 0.5]);
        let scale = [1.0, 1.0, 1e4, 1e4];
        let scaled = |x: &[f64]| {
            let unscaled: Vec<f64> = x.iter().zip(&scale).map(|(a, s)| a / s).collect();
            h(&unscaled).iter().zip(&scale).map(|(a, s)| a * s).collect::<Vec<f64>>()
        };
        let x0 = vec![0.0; 4];
        let field = |name: &str, range| Field { name: name.into(), range, relative: Some(1e-9), absolute: None };
        let fields = vec![field("a", 0..2), field("b", 2..4)];
        let plain = iterations(&mut Acceleration::IqnIls(IqnIls::new(0.1, 0, 1e-12).with_fields(fields.clone())), &h, &x0, 1e-9, 100).unwrap();
        let in_units = iterations(&mut Acceleration::IqnIls(IqnIls::new(0.1, 0, 1e-12).with_fields(fields)), &scaled, &x0, 1e-9, 100).unwrap();
        assert!(in_units <= plain + 1, "{in_units} iterations with mixed units vs {plain}");
    }

    #[test]
    fn each_field_is_weighed_by_the_residual_its_tolerance_accepts() {
        let fields = vec![
            Field { name: "area".into(), range: 0..2, relative: Some(1e-9), absolute: None },
            Field { name: "pressure".into(), range: 2..3, relative: Some(1e-6), absolute: Some(1e-3) },
        ];
        let mut acc = IqnIls::new(0.1, 0, 1e-3).with_fields(fields);
        acc.start_step();
        // The first image of the pressure passed near zero; its prediction (1e4) sets the scale.
        let (x, x_tilde) = ([3.0, 4.0, 1e4], [3.0, 4.0, 1e-6]);
        acc.next(&x, &x_tilde, &mut [0.0; 3]);
        assert_eq!(acc.weights, vec![1.0 / 5e-9, 1.0 / 5e-9, 1.0 / 1e-2]);
        // A pressure near zero throughout is weighed by its absolute tolerance.
        acc.start_step();
        acc.next(&[3.0, 4.0, 0.0], &[3.0, 4.0, 1e-6], &mut [0.0; 3]);
        assert_eq!(acc.weights[2], 1e3);
    }
}
