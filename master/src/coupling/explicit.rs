//! What explicit coupling leaves behind. One pass per step does not satisfy the interface: the
//! residual of that pass, ‖H(x) − x‖ with x the predicted interface, is the splitting error the
//! step makes, and where the coupling is unstable it grows from step to step until the values
//! are not physical. A step whose relative residual on a field is above the scene's limit
//! (`coupling.explicit_max_residual`) is therefore not accepted, and the message shows that
//! field's residuals over the steps before, so that the growth is visible.
//!
//! Two residuals say nothing of the coupling and pass: one at most the field's `absolute`
//! tolerance (`[[coupling.convergence]]`), and one of a field predicted to be zero (at rest at
//! the start), whose relative residual is 1 whatever happens.

use std::collections::VecDeque;

use super::convergence::{Field, FieldResidual};
use super::norm;

/// Residuals of accepted steps kept per field for the message.
const SHOWN: usize = 5;

#[derive(Debug, Clone)]
pub struct ExplicitLimit {
    /// Largest relative residual a step may leave on any field (infinite: no limit).
    pub limit: f64,
    history: Vec<VecDeque<FieldResidual>>,
}

impl ExplicitLimit {
    pub fn new(limit: f64, fields: usize) -> Self {
        ExplicitLimit { limit, history: vec![VecDeque::with_capacity(SHOWN + 1); fields] }
    }

    /// Accept the step's residuals (of the pass from the predicted interface `x`), or say which
    /// field is above the limit and how its residual grew over the last accepted steps (the
    /// caller adds where: step and time).
    pub fn check(&mut self, fields: &[Field], x: &[f64], residuals: &[FieldResidual]) -> Result<(), String> {
        let over = |(i, r): &(usize, &FieldResidual)| {
            let f = &fields[*i];
            !(r.relative <= self.limit) && !f.absolute.is_some_and(|a| r.absolute <= a) && norm(&x[f.range.clone()]) > 0.0
        };
        let worst = residuals.iter().enumerate().filter(over).max_by(|a, b| a.1.relative.total_cmp(&b.1.relative));
        if let Some((i, r)) = worst {
            let past = &self.history[i];
            let rel: Vec<String> = past.iter().chain([r]).map(|p| format!("{:.3e}", p.relative)).collect();
            let abs: Vec<String> = past.iter().chain([r]).map(|p| format!("{:.3e}", p.absolute)).collect();
            let growth = match past.front() {
                Some(first) if first.absolute > 0.0 => format!(", {:.3e} times in {} step{}", r.absolute / first.absolute, past.len(), if past.len() == 1 { "" } else { "s" }),
                _ => String::new(),
            };
            return Err(format!(
                "explicit coupling left a relative residual of {:.3e} on field '{}', above coupling.explicit_max_residual = {:e}; the residual of the last steps, relative: {}; absolute: {}{growth}. \
                 The explicit pass does not satisfy the interface here: use coupling.scheme = \"implicit\" (or a smaller time.step), or raise coupling.explicit_max_residual to accept this error",
                r.relative,
                fields[i].name,
                self.limit,
                rel.join(" -> "),
                abs.join(" -> "),
            ));
        }
        for (h, r) in self.history.iter_mut().zip(residuals) {
            if h.len() == SHOWN {
                h.pop_front();
            }
            h.push_back(*r);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(name: &str) -> Field {
        Field { name: name.into(), range: 0..1, relative: Some(1e-6), absolute: None }
    }

    const X: [f64; 2] = [1.0, 1.0];

    fn r(relative: f64, absolute: f64) -> FieldResidual {
        FieldResidual { relative, absolute }
    }

    #[test]
    fn a_residual_above_the_limit_names_its_field_and_the_growth_before_it() {
        let fields = [field("a.x"), field("b.y")];
        let mut limit = ExplicitLimit::new(1e-3, 2);
        limit.check(&fields, &X, &[r(1e-5, 1.0), r(3e-4, 2e-3)]).unwrap();
        limit.check(&fields, &X, &[r(1e-5, 1.0), r(9e-4, 7e-3)]).unwrap();
        let e = limit.check(&fields, &X, &[r(1e-5, 1.0), r(6e-2, 0.5)]).unwrap_err();
        assert!(e.contains("6.000e-2 on field 'b.y'"), "{e}");
        assert!(e.contains("3.000e-4 -> 9.000e-4 -> 6.000e-2"), "{e}");
        assert!(e.contains("2.500e2 times in 2 steps"), "{e}");
    }

    #[test]
    fn nan_is_above_any_limit_and_infinity_is_no_limit() {
        let fields = [field("a.x")];
        assert!(ExplicitLimit::new(1e-3, 1).check(&fields, &X, &[r(f64::NAN, f64::NAN)]).is_err());
        assert!(ExplicitLimit::new(f64::INFINITY, 1).check(&fields, &X, &[r(0.99, 1e9)]).is_ok());
    }

    #[test]
    fn a_field_at_rest_or_within_its_absolute_tolerance_passes() {
        let mut limit = ExplicitLimit::new(1e-3, 1);
        assert!(limit.check(&[field("a.x")], &[0.0], &[r(1.0, 78.0)]).is_ok(), "predicted zero: relative 1 by construction");
        let tolerant = Field { absolute: Some(1e-8), ..field("a.x") };
        assert!(limit.check(&[tolerant.clone()], &X, &[r(0.5, 1e-9)]).is_ok());
        assert!(limit.check(&[tolerant], &X, &[r(0.5, 1e-7)]).is_err());
    }

    #[test]
    fn only_the_last_steps_are_kept() {
        let fields = [field("a.x")];
        let mut limit = ExplicitLimit::new(1.0, 1);
        for k in 0..20 {
            limit.check(&fields, &X, &[r(k as f64 * 1e-3, 1.0)]).unwrap();
        }
        let e = limit.check(&fields, &X, &[r(2.0, 1.0)]).unwrap_err();
        assert_eq!(e.matches(" -> ").count(), 2 * SHOWN, "{e}");
    }
}
