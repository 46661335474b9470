//! Constant under-relaxation: x ← x + ω (H(x) − x).
//!
//! For H(x) = J x + c with real eigenvalues λ < 1 of J, the iteration converges iff
//! |1 − ω (1 − λ)| < 1 for every λ, that is ω < 2/(1 − λ_min). With λ_min = −κ this is the
//! added-mass bound ω < 2/(1 + κ) of DESIGN.md.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Constant {
    pub omega: f64,
}

impl Constant {
    pub fn next(&self, x: &[f64], x_tilde: &[f64], out: &mut [f64]) {
        for ((o, a), b) in out.iter_mut().zip(x).zip(x_tilde) {
            *o = a + self.omega * (b - a);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::test_problems::{affine, iterations};
    use crate::coupling::Acceleration;

    #[test]
    fn converges_below_the_bound_and_diverges_above_it() {
        // λ_min = −3: the bound is ω < 2/(1 + 3) = 0.5.
        let (h, _) = affine(&[-3.0, -1.0, 0.2, 0.5]);
        let x0 = [0.0; 4];
        let run = |omega| iterations(&mut Acceleration::Constant(Constant { omega }), &h, &x0, 1e-10, 2000);
        assert!(run(0.45).is_some());
        assert!(run(0.49).is_some());
        assert!(run(0.51).is_none());
        assert!(run(0.6).is_none());
    }
}
