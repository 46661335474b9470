//! Prediction of the interface at the end of a step from the accepted values of past steps,
//! by polynomial extrapolation of order 0 (hold), 1 (linear) or 2 (quadratic).

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Predictor {
    order: usize,
    /// Newest first.
    history: VecDeque<Vec<f64>>,
}

impl Predictor {
    pub fn new(order: usize) -> Self {
        Predictor { order: order.min(2), history: VecDeque::new() }
    }

    /// Record the accepted interface of a step.
    pub fn accept(&mut self, x: &[f64]) {
        self.history.push_front(x.to_vec());
        self.history.truncate(self.order + 1);
    }

    /// The predicted interface; lower orders until enough steps are known.
    pub fn predict(&self, out: &mut [f64]) {
        let h = &self.history;
        match self.order.min(h.len().saturating_sub(1)) {
            _ if h.is_empty() => {}
            0 => out.copy_from_slice(&h[0]),
            1 => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = 2.0 * h[0][i] - h[1][i];
                }
            }
            _ => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = 3.0 * h[0][i] - 3.0 * h[1][i] + h[2][i];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_order_is_exact_for_polynomials_of_its_degree() {
        let f = |t: f64| [2.0 + 3.0 * t - 0.5 * t * t];
        for order in 0..=2 {
            let mut p = Predictor::new(order);
            for k in 0..3 {
                p.accept(&f(k as f64));
            }
            let mut out = [0.0];
            p.predict(&mut out);
            let expected = match order {
                0 => f(2.0)[0],
                1 => 2.0 * f(2.0)[0] - f(1.0)[0],
                _ => f(3.0)[0],
            };
            assert!((out[0] - expected).abs() < 1e-12, "order {order}");
        }
        // Linear extrapolation of a line is exact.
        let mut p = Predictor::new(1);
        p.accept(&[1.0]);
        p.accept(&[3.0]);
        let mut out = [0.0];
        p.predict(&mut out);
        assert_eq!(out, [5.0]);
    }
}
