//! The coupling scheme of a scene's group: the one place where the `[coupling]` table becomes
//! interface fields with their convergence measures, an acceleration, a predictor and the
//! limits of a step, and the subiteration of each step. The runner evaluates the group for an
//! interface iterate (restore, step, read); the scheme decides the rest: the first iterate,
//! whether a pass converged, diverged or ran out of iterations, and the next iterate. It knows
//! nothing of components or FMI.

use serde::{Deserialize, Serialize};

use super::convergence::{measure, Field, FieldResidual};
use super::explicit::ExplicitLimit;
use super::predictor::Predictor;
use super::{aitken::Aitken, constant::Constant, iqn_ils::IqnIls, iqn_imvj::IqnImvj, Acceleration};
use crate::failure::{At, Failure};
use crate::output::FieldMax;
use crate::scene::{AccelerationKind, CouplingSpec, Interface, LoadedScene, OnMaxIterations, Scheme};

/// What a checkpoint keeps of the scheme between steps.
#[derive(Clone, Serialize, Deserialize)]
pub struct CouplingState {
    pub predictor: Predictor,
    pub acceleration: Acceleration,
}

/// The outcome of one pass over the group.
pub enum Pass {
    /// Not converged: pass again with the next iterate.
    Again,
    /// The step ends; `converged` is false for a step accepted at the iteration limit and for
    /// an explicit pass that left a residual above the tolerance.
    Done { converged: bool },
}

pub struct Coupling {
    pub fields: Vec<Field>,
    implicit: bool,
    max_iterations: usize,
    on_max: OnMaxIterations,
    divergence: f64,
    /// Explicit coupling: the largest residual a pass may leave.
    explicit: Option<ExplicitLimit>,
    predictor: Predictor,
    acceleration: Acceleration,
    /// This step's iterate, its image, the acceleration's next iterate, the residual norm of
    /// each pass and the last pass's residuals (kept allocated between steps).
    x: Vec<f64>,
    x_tilde: Vec<f64>,
    next: Vec<f64>,
    history: Vec<f64>,
    residuals: Vec<FieldResidual>,
}

/// A link that carries the interface, as the scheme sees it.
pub struct InterfaceLink<'a> {
    /// The output it reads (the field's name) and the input it feeds.
    pub from: &'a str,
    pub to: &'a str,
    pub len: usize,
    /// Robin data added by `coupling.interface = "robin-neumann"`.
    pub robin: bool,
}

/// The interface fields, in the order of `links`, each with the convergence measure the
/// scene gives it (by the output's or the input's name, or `*`): 1e-6 relative by default,
/// none for Robin data. A `[[coupling.convergence]]` that names no interface field is refused
/// with its line; `consumers` are every link's (output, input) names, so that a field can be
/// named by an input it feeds.
pub fn interface_fields(loaded: &LoadedScene, links: &[InterfaceLink], consumers: &[(&str, &str)]) -> Result<Vec<Field>, Failure> {
    let specs = &loaded.scene.coupling.convergence;
    let mut fields = Vec::new();
    let mut offset = 0;
    for l in links {
        let spec = specs.iter().find(|c| c.field.get_ref() == l.from || c.field.get_ref() == l.to).or_else(|| specs.iter().find(|c| c.field.get_ref() == "*"));
        let (relative, absolute) = match (spec, l.robin) {
            (Some(s), _) => (s.relative, s.absolute),
            // Robin data follow the field they belong to: accelerated with it, never
            // holding the iteration (an infinite absolute tolerance, weight 0 in IQN's
            // least squares), unless the scene names them.
            (None, true) => (None, Some(f64::INFINITY)),
            (None, false) => (Some(1e-6), None),
        };
        fields.push(Field { name: l.from.to_string(), range: offset..offset + l.len, relative, absolute });
        offset += l.len;
    }
    for c in specs {
        let name = c.field.get_ref();
        if name != "*" && !fields.iter().any(|f| &f.name == name || consumers.iter().any(|(from, to)| to == name && f.name == *from)) {
            let known: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
            let known = if known.is_empty() { "none".into() } else { known.join(", ") };
            return Err(Failure::error(loaded.error(&c.field.span(), format!("coupling.convergence names field '{name}', which is not an interface field of the group (fields: {known})")).to_string()));
        }
    }
    Ok(fields)
}

impl Coupling {
    /// The scheme of `spec` over the interface `fields` (`interface_fields`).
    pub fn new(spec: &CouplingSpec, fields: Vec<Field>) -> Coupling {
        let acceleration = match spec.acceleration {
            AccelerationKind::Constant => Acceleration::Constant(Constant { omega: spec.omega }),
            AccelerationKind::Aitken => Acceleration::Aitken(Aitken::new(spec.omega)),
            AccelerationKind::IqnIls => Acceleration::IqnIls(IqnIls::new(spec.omega, spec.reuse, spec.filter_limit()).with_filter_kind(spec.filter_type).with_max_columns(spec.max_columns).with_fields(fields.clone())),
            AccelerationKind::IqnImvj => Acceleration::IqnImvj(IqnImvj::new(spec.omega, spec.restart, spec.filter_limit()).with_filter_kind(spec.filter_type).with_max_columns(spec.max_columns).with_fields(fields.clone())),
        };
        // The explicit limit reads a pass's residual as the interface's mismatch. Under
        // Robin–Neumann the receiver took the iterate in Robin form, not as given, so that
        // residual is the step's change instead, no measure of the error: no limit then.
        let explicit = (spec.scheme == Scheme::Explicit && spec.interface != Interface::RobinNeumann).then(|| ExplicitLimit::new(*spec.explicit_max_residual.get_ref(), fields.len()));
        Coupling {
            implicit: spec.scheme == Scheme::Implicit,
            max_iterations: if spec.scheme == Scheme::Explicit { 1 } else { spec.max_iterations.max(1) },
            on_max: spec.on_max_iterations,
            divergence: spec.divergence,
            explicit,
            predictor: Predictor::new(*spec.predictor.get_ref() as usize),
            acceleration,
            fields,
            x: Vec::new(),
            x_tilde: Vec::new(),
            next: Vec::new(),
            history: Vec::new(),
            residuals: Vec::new(),
        }
    }

    /// Implicit coupling subiterates from saved states; explicit coupling passes once.
    pub fn implicit(&self) -> bool {
        self.implicit
    }

    /// A step begins from the interface's values at its start, which `fill` writes (into the
    /// iterate's own buffer); the first iterate is their prediction (`iterate`).
    pub fn start_step(&mut self, fill: impl FnOnce(&mut Vec<f64>)) {
        self.acceleration.start_step();
        fill(&mut self.x);
        self.predictor.predict(&mut self.x);
        self.next.resize(self.x.len(), 0.0);
        self.history.clear();
    }

    /// The interface iterate the group is to be stepped with.
    pub fn iterate(&self) -> &[f64] {
        &self.x
    }

    /// After `start_step`: values that sources give for the step's end themselves
    /// (Robin–Neumann's step-ahead outputs, `bind::Link::ahead`) replace the predicted ones.
    pub fn take_ahead(&mut self, write: impl FnOnce(&mut [f64])) {
        write(&mut self.x);
    }

    /// Where the group's pass writes its image of the iterate.
    pub fn image_mut(&mut self) -> &mut Vec<f64> {
        &mut self.x_tilde
    }

    /// The pass `at.iteration` left its image in `image_mut`: measure it, stop the run if it
    /// diverged, end the step, or move to the next iterate.
    pub fn judge(&mut self, at: At) -> Result<Pass, Failure> {
        let (converged, r) = measure(&self.fields, &self.x, &self.x_tilde);
        let total: f64 = r.iter().map(|f| f.absolute * f.absolute).sum::<f64>().sqrt();
        self.history.push(total);
        self.residuals = r;
        let (fields, residuals, history) = (&self.fields, &self.residuals, &self.history);
        if !total.is_finite() {
            return Err(Failure::diverged(format!("the interface residual became {total} at {at}{}{}", largest(fields, residuals), describe(history))));
        }
        if let Some(limit) = &mut self.explicit {
            limit.check(fields, &self.x, residuals).map_err(|m| Failure::diverged(format!("at step {} (t = {}): {m}", at.step, at.t)))?;
        }
        if !self.implicit || converged {
            return Ok(Pass::Done { converged });
        }
        let iterations = history.len();
        if iterations >= 3 && total > self.divergence * history[0] {
            return Err(Failure::diverged(format!(
                "the coupling diverges at {at}: the residual grew by more than {:e} times{}{}",
                self.divergence,
                largest(fields, residuals),
                describe(history)
            )));
        }
        if iterations >= self.max_iterations {
            if self.on_max == OnMaxIterations::Accept {
                return Ok(Pass::Done { converged: false });
            }
            let (first, last) = (history[0], history[history.len() - 1]);
            let trend = if last > first {
                let advice = match self.acceleration {
                    Acceleration::IqnIls(_) | Acceleration::IqnImvj(_) => "lower coupling.omega or the time step",
                    Acceleration::Aitken(_) => "use iqn-ils, or lower coupling.omega",
                    Acceleration::Constant(_) => "lower coupling.omega or use aitken or iqn-ils",
                };
                format!("the residual grew from {first:.3e} to {last:.3e}: the iteration diverges ({advice})")
            } else {
                format!("the residual fell from {first:.3e} to {last:.3e}, not below the tolerance (raise coupling.max_iterations or relax the tolerances{})", near_zero_hint(fields, residuals))
            };
            return Err(Failure::diverged(format!(
                "not converged in {} iterations at step {} (t = {}); {trend}{}{}; coupling.on_max_iterations = \"accept\" would go on",
                self.max_iterations,
                at.step,
                at.t,
                largest(fields, residuals),
                describe(history)
            )));
        }
        self.acceleration.next(&self.x, &self.x_tilde, &mut self.next);
        self.x.copy_from_slice(&self.next);
        Ok(Pass::Again)
    }

    /// The last pass's residuals, one per field (each pass measures them afresh).
    pub fn take_residuals(&mut self) -> Vec<FieldResidual> {
        std::mem::take(&mut self.residuals)
    }

    /// The step is accepted: the acceleration keeps what it learnt, the predictor the image.
    pub fn end_step(&mut self) {
        self.acceleration.end_step();
        self.predictor.accept(&self.x_tilde);
    }

    pub fn state(&self) -> CouplingState {
        CouplingState { predictor: self.predictor.clone(), acceleration: self.acceleration.clone() }
    }

    pub fn restore(&mut self, state: &CouplingState) {
        self.predictor = state.predictor.clone();
        self.acceleration = state.acceleration.clone();
    }

    /// The interface fields, each with no residual yet.
    pub fn residual_max(&self) -> Vec<FieldMax> {
        self.fields.iter().map(|f| FieldMax::new(&f.name)).collect()
    }

    /// coupling.csv's columns: time, iterations, each field's absolute and relative residual.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["time".to_string(), "iterations".to_string()];
        for f in &self.fields {
            h.push(format!("{}.residual_abs", f.name));
            h.push(format!("{}.residual_rel", f.name));
        }
        h
    }

    /// The acceleration's name for the summary.
    pub fn acceleration_name(&self) -> String {
        match self.acceleration {
            Acceleration::Constant(ref c) => format!("constant (omega = {})", c.omega),
            Acceleration::Aitken(_) => "aitken".into(),
            Acceleration::IqnIls(_) => "iqn-ils".into(),
            Acceleration::IqnImvj(_) => "iqn-imvj".into(),
        }
    }
}

/// The field whose residual is largest (relative to its values), for messages.
fn largest(fields: &[Field], residuals: &[FieldResidual]) -> String {
    match fields.iter().zip(residuals).max_by(|a, b| a.1.relative.total_cmp(&b.1.relative)) {
        Some((f, r)) if fields.len() > 1 => format!("; largest on field '{}' (relative {:.3e})", f.name, r.relative),
        Some((f, _)) => format!("; field '{}'", f.name),
        None => String::new(),
    }
}

/// A field that misses only a relative tolerance may be one whose values are near zero (an
/// outlet pressure that starts at 0), which no relative measure can meet: name it.
fn near_zero_hint(fields: &[Field], residuals: &[FieldResidual]) -> String {
    let names: Vec<String> = fields.iter().zip(residuals).filter(|(f, r)| f.absolute.is_none() && !f.converged(r)).map(|(f, _)| format!("'{}'", f.name)).collect();
    if names.is_empty() {
        return String::new();
    }
    format!("; {} has only a relative tolerance, which a field near zero cannot meet: give it an absolute one in [[coupling.convergence]]", names.join(", "))
}

fn describe(history: &[f64]) -> String {
    let shown: Vec<String> = history.iter().take(6).map(|r| format!("{r:.3e}")).collect();
    let more = if history.len() > 6 { format!(" ... {:.3e}", history[history.len() - 1]) } else { String::new() };
    format!("; residual per iteration: {}{more}", shown.join(" -> "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::test_problems::affine;

    fn scheme(table: &str) -> Coupling {
        let spec: CouplingSpec = toml::from_str(table).expect("a valid [coupling] table");
        Coupling::new(&spec, vec![Field { name: "x".into(), range: 0..4, relative: Some(1e-10), absolute: None }])
    }

    /// Passes of `c` on H until the step ends: (passes, converged), or the failure.
    fn run_step(c: &mut Coupling, h: &dyn Fn(&[f64]) -> Vec<f64>) -> Result<(usize, bool), Failure> {
        c.start_step(|x| {
            x.clear();
            x.extend_from_slice(&[0.0; 4]);
        });
        for iteration in 1.. {
            let image = h(c.iterate());
            *c.image_mut() = image;
            if let Pass::Done { converged } = c.judge(At { step: 0, t: 0.0, iteration, init: false })? {
                c.end_step();
                return Ok((iteration, converged));
            }
        }
        unreachable!()
    }

    #[test]
    fn the_scheme_iterates_to_the_fixed_point_and_ends_the_step_as_the_table_says() {
        let (h, x_star) = affine(&[-3.0, -1.0, 0.2, 0.5]);
        // IQN-ILS on an affine map of dimension 4: at most n + 2 evaluations (iqn_ils.rs).
        let mut c = scheme("scheme = \"implicit\"\nacceleration = \"iqn-ils\"\nomega = 0.1");
        assert_eq!(run_step(&mut c, &h).unwrap(), (6, true));
        let error = c.iterate().iter().zip(&x_star).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(error < 1e-8, "{error}");
        // The plain fixed point diverges (an eigenvalue −3): refused after three passes.
        let mut c = scheme("scheme = \"implicit\"\nacceleration = \"constant\"\nomega = 1.0\ndivergence = 10.0");
        let message = run_step(&mut c, &h).err().expect("diverges").message;
        assert!(message.contains("the coupling diverges") && message.contains("residual per iteration"), "{message}");
        // Out of iterations: an error that says how the residual went, or an accepted step.
        let table = "scheme = \"implicit\"\nacceleration = \"constant\"\nomega = 0.2\nmax_iterations = 3";
        let message = run_step(&mut scheme(table), &h).err().expect("not converged").message;
        assert!(message.contains("not converged in 3 iterations") && message.contains("the residual fell"), "{message}");
        assert_eq!(run_step(&mut scheme(&format!("{table}\non_max_iterations = \"accept\"")), &h).unwrap(), (3, false));
        // Explicit coupling passes once, converged or not.
        let mut c = scheme("scheme = \"explicit\"\nexplicit_max_residual = inf");
        assert_eq!(run_step(&mut c, &h).unwrap(), (1, false));
    }
}
