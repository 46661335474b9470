//! What IQN-ILS and IQN-IMVJ share within a step: the columns Δr and ΔH(x) between successive
//! iterations, newest first, the row weights of the fields (`field_weights`), and the QR
//! factorization of the weighted Δr, brought up to date column by column (`qr.rs`).

use serde::{Deserialize, Serialize};

use super::convergence::Field;
use super::norm;
use super::qr::{Filter, FilterKind, Qr};

/// One column pair: Δr and ΔH(x).
pub type Column = (Vec<f64>, Vec<f64>);

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct StepColumns {
    /// Interface fields (ranges of the vector and their tolerances).
    fields: Vec<Field>,
    /// This step's row weights, set at its first iteration.
    pub weights: Vec<f64>,
    /// This step's columns, newest first.
    pub columns: Vec<Column>,
    previous: Option<(Vec<f64>, Vec<f64>)>,
    /// This step's factorization of the weighted Δr columns; rebuilt at a step's first
    /// iteration, so a checkpoint (taken between steps) need not hold it.
    #[serde(skip)]
    pub qr: Option<Qr>,
}

impl StepColumns {
    pub fn new(fields: Vec<Field>) -> Self {
        StepColumns { fields, ..Default::default() }
    }

    pub fn start_step(&mut self) {
        self.columns.clear();
        self.previous = None;
        self.weights.clear();
        self.qr = None;
    }

    /// The step is over: its columns go (the caller has taken what it keeps); the weights stay
    /// until the next step, as the scale of what the step learnt.
    pub fn end_step(&mut self) {
        self.columns.clear();
        self.previous = None;
        self.qr = None;
    }

    /// The rows of `v` weighed.
    pub fn weigh(&self, v: &[f64]) -> Vec<f64> {
        v.iter().zip(&self.weights).map(|(a, d)| a * d).collect()
    }

    /// Records the iteration (x, H(x)) and returns r = H(x) − x: the weights at the step's
    /// first iteration, a new column in front from the iteration before, and the QR of the
    /// weighted Δr of `columns` followed by `older` (newest first, at most `max_columns`).
    pub fn record(&mut self, x: &[f64], x_tilde: &[f64], older: &[&Column], filter: Filter, max_columns: usize) -> Vec<f64> {
        let r: Vec<f64> = x_tilde.iter().zip(x).map(|(a, b)| a - b).collect();
        if self.weights.len() != x.len() {
            self.weights = field_weights(&self.fields, x, x_tilde);
        }
        let mut newest = None;
        if let Some((r_prev, xt_prev)) = &self.previous {
            let dr: Vec<f64> = r.iter().zip(r_prev).map(|(a, b)| a - b).collect();
            let dxt: Vec<f64> = x_tilde.iter().zip(xt_prev).map(|(a, b)| a - b).collect();
            newest = Some(self.weigh(&dr));
            self.columns.insert(0, (dr, dxt));
            self.columns.truncate(max_columns);
        }
        self.previous = Some((r.clone(), x_tilde.to_vec()));
        // QR2 builds afresh at every iteration; the others update.
        let updated = match (&mut self.qr, &newest) {
            (Some(qr), Some(v)) if filter.kind != FilterKind::Qr2 => qr.insert_newest(v, filter, max_columns),
            _ => false,
        };
        if !updated {
            let all: Vec<Vec<f64>> = self.columns.iter().chain(older.iter().copied()).take(max_columns).map(|(v, _)| self.weigh(v)).collect();
            self.qr = Some(Qr::build(all.into_iter(), filter));
        }
        r
    }

    /// The column of age `age` among this step's columns followed by `older`.
    pub fn column<'a>(&'a self, age: usize, older: &[&'a Column]) -> &'a Column {
        if age < self.columns.len() { &self.columns[age] } else { older[age - self.columns.len()] }
    }
}

/// Each field's rows are weighed by the inverse of the residual its convergence measure
/// accepts, so that the least-squares problem minimizes what the convergence test measures:
/// every field is converged when its weighted residual is at most 1. The scale of a field is
/// the larger norm of the iterate (the prediction) and its image: the image of a step's first
/// iterate is far from converged and can pass near zero (an outlet pressure whose flow has
/// the wrong sign at the first pass), and a weight from it alone swamped the other fields.
/// Rows outside every field weigh 1.
pub fn field_weights(fields: &[Field], x: &[f64], x_tilde: &[f64]) -> Vec<f64> {
    let mut weights = vec![1.0; x_tilde.len()];
    for f in fields {
        let r = f.range.clone();
        let allowed = f.tolerance(norm(&x[r.clone()]).max(norm(&x_tilde[r.clone()])));
        let w = if allowed > 0.0 { 1.0 / allowed } else { 1.0 };
        weights[r].iter_mut().for_each(|x| *x = w);
    }
    weights
}
