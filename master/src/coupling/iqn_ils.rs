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
//! iteration of the step (`columns::field_weights`).
//!
//! QR filter: the columns are orthogonalized newest first; a column whose new direction is
//! shorter than `filter` times its length is nearly dependent on newer ones and is dropped.
//! The factorization is built at a step's first iteration (the weights change with the step)
//! and then updated column by column (`qr.rs`); within a step, a dropped column stays dropped.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::columns::{Column, StepColumns};
use super::convergence::Field;
use super::qr::{Filter, FilterKind};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct IqnIls {
    pub initial_omega: f64,
    /// Past time steps whose columns are reused.
    pub reuse: usize,
    /// At most this many columns enter the least-squares problem, newest first (preCICE's
    /// max-used-iterations); it bounds the O(k² n) cost of a step's first iteration and the
    /// O(k n) cost of the others.
    pub max_columns: usize,
    pub filter: Filter,
    /// This step's columns, weights and QR.
    step: StepColumns,
    /// Columns of past steps, newest step first.
    past: VecDeque<Vec<Column>>,
}

impl IqnIls {
    pub fn new(initial_omega: f64, reuse: usize, filter: f64) -> Self {
        IqnIls { initial_omega, reuse, max_columns: 50, filter: Filter::qr3(filter), step: StepColumns::default(), past: VecDeque::new() }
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

    pub fn end_step(&mut self) {
        if self.reuse > 0 && !self.step.columns.is_empty() {
            self.past.push_front(std::mem::take(&mut self.step.columns));
            self.past.truncate(self.reuse);
        }
        self.step.end_step();
    }

    pub fn next(&mut self, x: &[f64], x_tilde: &[f64], out: &mut [f64]) {
        let older: Vec<&Column> = self.past.iter().flatten().collect();
        let r = self.step.record(x, x_tilde, &older, self.filter, self.max_columns);
        let qr = self.step.qr.as_ref().expect("recorded");
        if qr.len() == 0 {
            for ((o, xi), ri) in out.iter_mut().zip(x).zip(&r) {
                *o = xi + self.initial_omega * ri;
            }
            return;
        }
        let alpha = qr.solve(&self.step.weigh(&r));
        out.copy_from_slice(x_tilde);
        for (a, &age) in alpha.iter().zip(qr.ages()) {
            for (o, w) in out.iter_mut().zip(&self.step.column(age, &older).1) {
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
        assert_eq!(acc.step.weights, vec![1.0 / 5e-9, 1.0 / 5e-9, 1.0 / 1e-2]);
        // A pressure near zero throughout is weighed by its absolute tolerance.
        acc.start_step();
        acc.next(&[3.0, 4.0, 0.0], &[3.0, 4.0, 1e-6], &mut [0.0; 3]);
        assert_eq!(acc.step.weights[2], 1e3);
    }
}
