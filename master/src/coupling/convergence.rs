//! Convergence measures on interface fields: a field has converged when its residual
//! ‖r‖₂ is below `absolute`, or below `relative` times ‖H(x)‖₂ (either that is set).

use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::norm;

/// One interface field: a named slice of the interface vector and its measure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Field {
    pub name: String,
    pub range: Range<usize>,
    pub relative: Option<f64>,
    pub absolute: Option<f64>,
}

/// The residual of one field in one iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldResidual {
    pub absolute: f64,
    pub relative: f64,
}

impl Field {
    pub fn residual(&self, x: &[f64], x_tilde: &[f64]) -> FieldResidual {
        let absolute = x_tilde[self.range.clone()].iter().zip(&x[self.range.clone()]).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
        let scale = norm(&x_tilde[self.range.clone()]);
        FieldResidual { absolute, relative: if scale > 0.0 { absolute / scale } else { absolute } }
    }

    /// The residual norm the measure accepts for a field of norm `scale`: the larger of the
    /// absolute tolerance and the relative one times the scale (0 if neither is set).
    pub fn tolerance(&self, scale: f64) -> f64 {
        self.absolute.unwrap_or(0.0).max(self.relative.unwrap_or(0.0) * scale)
    }

    pub fn converged(&self, r: &FieldResidual) -> bool {
        self.absolute.is_some_and(|a| r.absolute <= a) || self.relative.is_some_and(|t| r.relative <= t)
    }
}

/// Residuals of every field, and whether all have converged.
pub fn measure(fields: &[Field], x: &[f64], x_tilde: &[f64]) -> (bool, Vec<FieldResidual>) {
    let residuals: Vec<FieldResidual> = fields.iter().map(|f| f.residual(x, x_tilde)).collect();
    let converged = fields.iter().zip(&residuals).all(|(f, r)| f.converged(r));
    (converged, residuals)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_must_meet_its_own_measure() {
        let fields = vec![
            Field { name: "a".into(), range: 0..2, relative: Some(1e-3), absolute: None },
            Field { name: "b".into(), range: 2..3, relative: None, absolute: Some(1e-6) },
        ];
        let x_tilde = [1000.0, 0.0, 1e-3];
        let (ok, r) = measure(&fields, &[999.5, 0.0, 1e-3 + 5e-7], &x_tilde);
        assert!(ok, "{r:?}");
        assert!((r[0].relative - 5e-4).abs() < 1e-12);
        let (ok, _) = measure(&fields, &[999.5, 0.0, 1e-3 + 2e-6], &x_tilde);
        assert!(!ok, "field b misses its absolute tolerance");
    }
}
