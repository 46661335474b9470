//! Aitken's dynamic relaxation (Küttler and Wall 2008):
//! ω_k = −ω_{k−1} r_{k−1}ᵀ(r_k − r_{k−1}) / ‖r_k − r_{k−1}‖², x ← x + ω_k r_k,
//! starting each time step from the initial ω.

use serde::{Deserialize, Serialize};

use super::dot;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Aitken {
    pub initial_omega: f64,
    omega: f64,
    previous_residual: Option<Vec<f64>>,
}

impl Aitken {
    pub fn new(initial_omega: f64) -> Self {
        Aitken { initial_omega, omega: initial_omega, previous_residual: None }
    }

    pub fn start_step(&mut self) {
        self.omega = self.initial_omega;
        self.previous_residual = None;
    }

    pub fn next(&mut self, x: &[f64], x_tilde: &[f64], out: &mut [f64]) {
        let r: Vec<f64> = x_tilde.iter().zip(x).map(|(a, b)| a - b).collect();
        if let Some(prev) = &self.previous_residual {
            let dr: Vec<f64> = r.iter().zip(prev).map(|(a, b)| a - b).collect();
            let denominator = dot(&dr, &dr);
            if denominator > 0.0 {
                self.omega = -self.omega * dot(prev, &dr) / denominator;
            }
        }
        for ((o, a), ri) in out.iter_mut().zip(x).zip(&r) {
            *o = a + self.omega * ri;
        }
        self.previous_residual = Some(r);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::constant::Constant;
    use crate::coupling::test_problems::{affine, iterations};
    use crate::coupling::Acceleration;

    #[test]
    fn needs_fewer_iterations_than_the_best_constant_relaxation() {
        let (h, _) = affine(&[-3.0, -1.0, 0.2, 0.5]);
        let x0 = [0.0; 4];
        let best_constant = [0.1, 0.2, 0.3, 0.35, 0.4, 0.45]
            .iter()
            .filter_map(|&omega| iterations(&mut Acceleration::Constant(Constant { omega }), &h, &x0, 1e-10, 5000))
            .min()
            .unwrap();
        let aitken = iterations(&mut Acceleration::Aitken(Aitken::new(0.1)), &h, &x0, 1e-10, 5000).unwrap();
        assert!(aitken < best_constant, "Aitken {aitken} vs best constant {best_constant}");
        // Pinned, so that a change that slows convergence shows.
        assert_eq!((aitken, best_constant), (29, 95));
    }
}
