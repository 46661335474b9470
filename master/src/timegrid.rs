//! The scene's time grid: `stop − start` in equal steps of `step`. Refused here, so that
//! `check` says it as `run` does: a grid that never ends (an infinite stop, a step so small
//! that the count is beyond any run), one that takes no step (an infinite step, or one longer
//! than the span), and a step that does not divide the span. The master does not shorten the
//! last step to land on stop: every component would then need a variable step, and the
//! accelerations and predictors assume one step length; the message gives the nearest steps
//! that divide the span instead.

use std::ops::Range;

use crate::scene::TimeGrid;

/// At most this many steps: beyond it a run is a mistake (10⁹ rows of series.csv), not a plan.
pub const MAX_STEPS: u64 = 1_000_000_000;

/// How far (in steps) the last step may end from stop: rounding of `(stop − start)/step`
/// only, far below any step a user means to take.
const LANDING: f64 = 1e-6;

/// A checked time grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub start: f64,
    pub step: f64,
    pub steps: u64,
}

/// What is wrong with a grid, and where in the scene (the `stop` or `step` value).
#[derive(Debug, Clone, PartialEq)]
pub struct GridError {
    pub span: Range<usize>,
    pub message: String,
}

pub fn grid(time: &TimeGrid) -> Result<Grid, GridError> {
    let (start, stop, step) = (time.start, *time.stop.get_ref(), *time.step.get_ref());
    let at_stop = |message: String| GridError { span: time.stop.span(), message };
    let at_step = |message: String| GridError { span: time.step.span(), message };
    if !start.is_finite() {
        return Err(at_stop(format!("time.start = {start} must be a finite time")));
    }
    if !stop.is_finite() {
        return Err(at_stop(format!("time.stop = {stop} must be finite: a run must end (give the time it should end at)")));
    }
    if stop <= start {
        return Err(at_stop(format!("time.stop = {stop} must be after time.start = {start}")));
    }
    if !(step > 0.0 && step.is_finite()) {
        return Err(at_step(format!("time.step = {step:?} must be positive and finite")));
    }
    let span = stop - start;
    let count = span / step;
    if count < 1.0 - LANDING {
        return Err(at_step(format!("time.step = {step:?} is longer than the span time.stop − time.start = {span}: the run would take no step")));
    }
    if count > MAX_STEPS as f64 {
        return Err(at_step(format!(
            "time.step = {step:?} gives {count:.3e} steps over time.stop − time.start = {span}, more than the {MAX_STEPS} a run may take; choose a longer step or a shorter span"
        )));
    }
    let steps = count.round();
    if (count - steps).abs() > LANDING {
        let (below, above) = (count.floor(), count.ceil());
        return Err(at_step(format!(
            "time.step = {step:?} does not divide time.stop − time.start = {span} ({count:.6} steps): the last step would not end at time.stop = {stop}; use time.step = {:e} ({above} steps) or {:e} ({below} steps)",
            span / above,
            span / below
        )));
    }
    Ok(Grid { start, step, steps: steps as u64 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use toml::Spanned;

    fn time(start: f64, stop: f64, step: f64) -> TimeGrid {
        TimeGrid { start, stop: Spanned::new(0..1, stop), step: Spanned::new(2..3, step) }
    }

    #[test]
    fn a_step_that_divides_the_span_gives_the_rounded_count() {
        assert_eq!(grid(&time(0.0, 0.02, 5e-5)).unwrap().steps, 400);
        assert_eq!(grid(&time(0.0, 8.0, 1e-3)).unwrap().steps, 8000);
        assert_eq!(grid(&time(1.0, 1.3, 0.1)).unwrap().steps, 3);
    }

    #[test]
    fn endless_and_empty_grids_are_refused_by_name() {
        let e = grid(&time(0.0, f64::INFINITY, 1e-3)).unwrap_err();
        assert!(e.message.contains("time.stop = inf must be finite"), "{}", e.message);
        assert_eq!(e.span, 0..1);
        let e = grid(&time(0.0, 0.02, 1e-300)).unwrap_err();
        assert!(e.message.contains("2.000e298 steps") && e.message.contains("1000000000"), "{}", e.message);
        assert_eq!(e.span, 2..3);
        let e = grid(&time(0.0, 0.02, f64::INFINITY)).unwrap_err();
        assert!(e.message.contains("must be positive and finite"), "{}", e.message);
        assert!(grid(&time(0.0, 0.02, f64::NAN)).is_err());
        assert!(grid(&time(0.0, f64::NAN, 1e-3)).is_err());
        let e = grid(&time(0.0, 0.02, 0.5)).unwrap_err();
        assert!(e.message.contains("no step"), "{}", e.message);
    }

    #[test]
    fn a_step_that_does_not_divide_the_span_is_refused_with_the_nearest_that_do() {
        let e = grid(&time(0.0, 0.02, 3e-5)).unwrap_err();
        assert!(e.message.contains("666.666667 steps"), "{}", e.message);
        assert!(e.message.contains("(667 steps)") && e.message.contains("(666 steps)"), "{}", e.message);
    }
}
