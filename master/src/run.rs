//! The time loop. Each step: step the components that only feed the coupled group; save the
//! group's states; predict the interface; subiterate (restore, step the group, residual,
//! acceleration) until converged; step the components fed by the group; accept.
//!
//! Every input is set by one rule: its value at the start of the step, and, when the producing
//! output already has a value at the end of the step (its producer stepped before, or the
//! current interface iterate), the derivative that makes the input reach it at the end of the
//! step (DESIGN.md time convention). Otherwise the input is held.

use fmi::import::{CallError, FmuState, Slave};
use fmi::model_description::BaseType;
use serde::{Deserialize, Serialize};

use crate::bind::{Bound, Link, Parameter};
use crate::coupling::convergence::{measure, Field, FieldResidual};
use crate::coupling::{aitken::Aitken, constant::Constant, explicit::ExplicitLimit, iqn_ils::IqnIls, iqn_imvj::IqnImvj, predictor::Predictor, Acceleration};
use crate::output::{FieldMax, Status};
use crate::values;
use crate::workers::{Job, Workers};
use crate::scene::{AccelerationKind, Interface, LoadedScene, Mode, OnMaxIterations, Scheme};

/// Why a run stopped early.
#[derive(Debug)]
pub struct Failure {
    pub status: Status,
    pub message: String,
}

impl Failure {
    pub(crate) fn error(message: String) -> Self {
        Failure { status: Status::Error, message }
    }
    pub(crate) fn diverged(message: String) -> Self {
        Failure { status: Status::Diverged, message }
    }
}

pub(crate) struct Component {
    pub name: String,
    pub slave: Slave,
    can_interpolate: bool,
    /// Time in its FMI calls, in `clock` ticks. In the time loop a visit (its inputs set, its
    /// step, its outputs read) is timed as a whole, the master's copying between those calls
    /// included: two clock reads per visit rather than two per call (a read costs about 17 ns
    /// on the 2-core machine, a 0D call about 80).
    pub time: u64,
    saved: Option<FmuState>,
    pub checkpoint: Option<FmuState>,
}

/// A connection with its values, consumer side (factor applied).
pub(crate) struct LinkState {
    pub link: Link,
    pub at_tc: Vec<f64>,
    /// The value at the end of the step, when `has_end` (kept allocated between steps).
    pub at_end: Vec<f64>,
    pub has_end: bool,
    buf: Vec<f64>,
    /// An earlier link that reads the same output (component, variables and type): its
    /// values are copied rather than read again.
    same_output_as: Option<usize>,
}

/// What a checkpoint holds of the master, next to each component's serialized FMU state.
#[derive(Serialize, Deserialize)]
pub(crate) struct MasterState {
    pub step: u64,
    pub links_at_tc: Vec<Vec<f64>>,
    pub predictor: Predictor,
    pub acceleration: Acceleration,
    pub iterations_total: u64,
    pub unconverged_steps: u64,
    pub series_len: u64,
    pub coupling_len: u64,
    pub residual_max: Vec<FieldMax>,
    /// The scene and FMUs the checkpoint belongs to.
    pub identity: crate::rundir::Identity,
}

/// Where in the run a call failed, for messages.
#[derive(Clone, Copy)]
pub(crate) struct At {
    pub step: u64,
    pub t: f64,
    pub iteration: usize,
    /// Before the first step: instantiation, parameters, initialization mode.
    pub init: bool,
}

impl std::fmt::Display for At {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.init {
            return write!(f, "initialization (t = {})", self.t);
        }
        write!(f, "step {} (t = {}), iteration {}", self.step, self.t, self.iteration)
    }
}

pub(crate) fn call_failed(c: &str, at: At, e: CallError) -> Failure {
    Failure::error(format!("component '{c}' failed at {at}: {e}"))
}

impl Component {
    pub(crate) fn timed<T>(&mut self, f: impl FnOnce(&mut Slave) -> Result<T, CallError>) -> Result<T, CallError> {
        let start = crate::clock::ticks();
        let r = f(&mut self.slave);
        self.time += crate::clock::ticks().saturating_sub(start);
        r
    }

    /// `fmi2DoStep(at.t, h)`, untimed (the caller times the visit); a discarded step may be
    /// the component's request to stop.
    fn do_step(&mut self, at: At, h: f64) -> Result<(), Failure> {
        match self.slave.do_step(at.t, h) {
            Ok(_) => Ok(()),
            Err(e) => Err(crate::stop::step_failed(&self.slave, &self.name, at, h, e)),
        }
    }
}

pub(crate) struct Runner {
    pub components: Vec<Component>,
    pub links: Vec<LinkState>,
    pub(crate) outputs: Vec<crate::bind::Port>,
    /// The numbers of one series.csv row, kept allocated between steps.
    pub(crate) row: Vec<f64>,
    pre: Vec<usize>,
    group: Vec<usize>,
    post: Vec<usize>,
    /// Links that carry the interface unknown, and their fields.
    interface: Vec<usize>,
    fields: Vec<Field>,
    pub scheme: Scheme,
    mode: Mode,
    max_iterations: usize,
    on_max: OnMaxIterations,
    divergence: f64,
    /// Explicit coupling: the largest residual a pass may leave.
    explicit: Option<ExplicitLimit>,
    pub predictor: Predictor,
    pub acceleration: Acceleration,
    start: f64,
    h: f64,
    pub steps: u64,
    /// Parallel mode: threads for the group's members, started for the whole run.
    workers: Option<Workers<Result<(), Failure>>>,
}

impl Runner {
    /// Instantiate and initialize every component.
    pub fn new(loaded: &LoadedScene, bound: Bound) -> Result<Runner, Failure> {
        let scene = &loaded.scene;
        let (start, stop, h, steps) = (bound.grid.start, *scene.time.stop.get_ref(), bound.grid.step, bound.grid.steps);
        let in_group = |i: usize| bound.group.contains(&i);

        // Components fed (transitively) by the group are stepped after it; the others before.
        let n = bound.components.len();
        let mut after = vec![false; n];
        let mut changed = true;
        while changed {
            changed = false;
            for l in &bound.links {
                let (f, t) = (l.from.component, l.to.component);
                if !in_group(t) && !after[t] && (in_group(f) || after[f]) {
                    after[t] = true;
                    changed = true;
                }
            }
        }
        let order = |set: Vec<usize>| topological(&set, &bound.links);
        let pre = order((0..n).filter(|&i| !in_group(i) && !after[i]).collect());
        let post = order((0..n).filter(|&i| after[i]).collect());
        let group = bound.group.clone();

        let position = |c: usize| group.iter().position(|&g| g == c);
        let interface: Vec<usize> = bound
            .links
            .iter()
            .enumerate()
            .filter(|(_, l)| match (position(l.from.component), position(l.to.component)) {
                (Some(pf), Some(pt)) => scene.coupling.mode == Mode::Parallel || pf >= pt,
                _ => false,
            })
            .map(|(i, _)| i)
            .collect();
        // The interface is predicted, relaxed and extrapolated: only Real values can be.
        if let Some(l) = interface.iter().map(|&i| &bound.links[i]).find(|l| l.from.kind != BaseType::Real) {
            return Err(Failure::error(format!(
                "the {:?} connection '{}' -> '{}' feeds back within coupling.group, where the master predicts and relaxes the interface; only Real connections can: feed it forward (group order), or keep one of its components out of the group",
                l.from.kind, l.from.name, l.to.name
            )));
        }
        let mut fields = Vec::new();
        let mut offset = 0;
        for &i in &interface {
            let l = &bound.links[i];
            let len = l.from.vrs.len();
            let spec = scene
                .coupling
                .convergence
                .iter()
                .find(|c| c.field.get_ref() == &l.from.name || c.field.get_ref() == &l.to.name)
                .or_else(|| scene.coupling.convergence.iter().find(|c| c.field.get_ref() == "*"));
            let (relative, absolute) = match (spec, l.robin_of) {
                (Some(s), _) => (s.relative, s.absolute),
                // Robin data follow the field they belong to: accelerated with it, never
                // holding the iteration (an infinite absolute tolerance, weight 0 in IQN's
                // least squares), unless the scene names them.
                (None, Some(_)) => (None, Some(f64::INFINITY)),
                (None, None) => (Some(1e-6), None),
            };
            fields.push(Field { name: l.from.name.clone(), range: offset..offset + len, relative, absolute });
            offset += len;
        }
        for c in &scene.coupling.convergence {
            let name = c.field.get_ref();
            if name != "*" && !fields.iter().any(|f| &f.name == name || bound.links.iter().any(|l| &l.to.name == name && f.name == l.from.name)) {
                let known: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
                return Err(Failure::error(loaded
                    .error(&c.field.span(), format!("coupling.convergence names field '{name}', which is not an interface field of the group (fields: {})", if known.is_empty() { "none".into() } else { known.join(", ") }))
                    .to_string()));
            }
        }

        let c = &scene.coupling;
        let acceleration = match c.acceleration {
            AccelerationKind::Constant => Acceleration::Constant(Constant { omega: c.omega }),
            AccelerationKind::Aitken => Acceleration::Aitken(Aitken::new(c.omega)),
            AccelerationKind::IqnIls => Acceleration::IqnIls(IqnIls::new(c.omega, c.reuse, c.filter).with_filter_kind(c.filter_type).with_max_columns(c.max_columns).with_fields(fields.clone())),
            AccelerationKind::IqnImvj => Acceleration::IqnImvj(IqnImvj::new(c.omega, c.restart, c.filter).with_filter_kind(c.filter_type).with_max_columns(c.max_columns).with_fields(fields.clone())),
        };

        let mut components = Vec::new();
        for bc in &bound.components {
            let slave = bc.fmu.instantiate(&bc.name, false, false).map_err(|e| Failure::error(format!("component '{}': {e}", bc.name)))?;
            let mut comp = Component { name: bc.name.clone(), slave, can_interpolate: bc.can_interpolate_inputs(), time: 0, saved: None, checkpoint: None };
            let at = At { step: 0, t: start, iteration: 0, init: true };
            comp.timed(|s| {
                s.setup_experiment(start, Some(stop))?;
                s.enter_initialization_mode()?;
                for p in &bc.parameters {
                    match p {
                        Parameter::Real(vr, x) => s.set_real(&[*vr], &[*x])?,
                        Parameter::Integer(vr, x) => s.set_integer(&[*vr], &[*x])?,
                        Parameter::Boolean(vr, x) => s.set_boolean(&[*vr], &[*x])?,
                        Parameter::String(vr, x) => s.set_string(&[*vr], &[x.as_str()])?,
                    };
                }
                Ok(())
            })
            .map_err(|e| call_failed(&bc.name, at, e))?;
            components.push(comp);
        }
        let same_output = |a: &Link, b: &Link| a.from.component == b.from.component && a.from.vrs == b.from.vrs && a.from.kind == b.from.kind;
        let same_output_as: Vec<Option<usize>> = (0..bound.links.len()).map(|l| (0..l).find(|&j| same_output(&bound.links[j], &bound.links[l]))).collect();
        let links = bound
            .links
            .into_iter()
            .zip(same_output_as)
            .map(|(link, same_output_as)| {
                let len = link.from.vrs.len();
                LinkState { at_tc: vec![0.0; len], at_end: vec![0.0; len], has_end: false, buf: vec![0.0; len], same_output_as, link }
            })
            .collect();
        // The explicit limit reads a pass's residual as the interface's mismatch. Under
        // Robin–Neumann the receiver took the iterate in Robin form, not as given, so that
        // residual is the step's change instead, no measure of the error: no limit then.
        let explicit = (c.scheme == Scheme::Explicit && c.interface != Interface::RobinNeumann).then(|| ExplicitLimit::new(*c.explicit_max_residual.get_ref(), fields.len()));
        let mut runner = Runner {
            components,
            links,
            outputs: bound.outputs,
            row: Vec::new(),
            pre,
            group,
            post,
            interface,
            fields,
            scheme: c.scheme,
            mode: c.mode,
            max_iterations: if c.scheme == Scheme::Explicit { 1 } else { c.max_iterations.max(1) },
            on_max: c.on_max_iterations,
            divergence: c.divergence,
            explicit,
            predictor: Predictor::new(*c.predictor.get_ref() as usize),
            acceleration,
            start,
            h,
            steps,
            workers: None,
        };
        if runner.mode == Mode::Parallel {
            runner.workers = Some(Workers::new(runner.group.len()).map_err(|e| Failure::error(format!("cannot start the parallel mode's threads: {e}")))?);
        }
        runner.initialize()?;
        Ok(runner)
    }

    /// Exit initialization in schedule order, each component with the outputs of those before.
    fn initialize(&mut self) -> Result<(), Failure> {
        let order: Vec<usize> = self.pre.iter().chain(&self.group).chain(&self.post).copied().collect();
        let mut ready = vec![false; self.components.len()];
        let at = At { step: 0, t: self.start, iteration: 0, init: true };
        for &c in &order {
            for l in self.links.iter().filter(|l| l.link.to.component == c && ready[l.link.from.component]) {
                let comp = &mut self.components[c];
                comp.timed(|s| values::set(s, l.link.to.kind, &l.link.to.vrs, &l.at_tc)).map_err(|e| call_failed(&comp.name, at, e))?;
            }
            let comp = &mut self.components[c];
            comp.timed(|s| s.exit_initialization_mode().map(|_| ())).map_err(|e| call_failed(&comp.name, at, e))?;
            ready[c] = true;
            self.visit(c, |r| r.read_outputs(c, at, false))?;
        }
        for l in 0..self.links.len() {
            self.read_link(l, at, false)?;
        }
        Ok(())
    }

    /// Read link `l`'s output (untimed: within a visit, or at initialization). A link whose
    /// output an earlier link reads too copies that link's values, read just before.
    fn read_link(&mut self, l: usize, at: At, end: bool) -> Result<(), Failure> {
        let (earlier, rest) = self.links.split_at_mut(l);
        let ls = &mut rest[0];
        if let Some(j) = ls.same_output_as {
            ls.buf.copy_from_slice(&earlier[j].buf);
        } else {
            let comp = &self.components[ls.link.from.component];
            values::get(&comp.slave, ls.link.from.kind, &ls.link.from.vrs, &mut ls.buf).map_err(|e| call_failed(&comp.name, at, e))?;
            if let Some(k) = ls.buf.iter().position(|v| !v.is_finite()) {
                return Err(Failure::diverged(format!("output '{}' element {} of component '{}' is {} at {at}", ls.link.from.name, k + 1, comp.name, ls.buf[k])));
            }
        }
        let factor = ls.link.factor;
        let target = if end {
            ls.has_end = true;
            &mut ls.at_end
        } else {
            &mut ls.at_tc
        };
        for (t, b) in target.iter_mut().zip(&ls.buf) {
            *t = factor * b;
        }
        Ok(())
    }

    /// Read every link fed by component `c` (at the end of the step if `end`).
    fn read_outputs(&mut self, c: usize, at: At, end: bool) -> Result<(), Failure> {
        for l in 0..self.links.len() {
            if self.links[l].link.from.component == c {
                self.read_link(l, at, end)?;
            }
        }
        Ok(())
    }

    fn set_inputs(&mut self, c: usize, at: At) -> Result<(), Failure> {
        let h = self.h;
        for ls in self.links.iter_mut().filter(|l| l.link.to.component == c) {
            let comp = &mut self.components[c];
            let vrs = &ls.link.to.vrs;
            let kind = ls.link.to.kind;
            values::set(&comp.slave, kind, vrs, &ls.at_tc).map_err(|e| call_failed(&comp.name, at, e))?;
            // Integer and Boolean inputs take no derivatives (they are piecewise constant).
            if comp.can_interpolate && kind == BaseType::Real {
                if ls.has_end {
                    for ((d, e), a) in ls.buf.iter_mut().zip(&ls.at_end).zip(&ls.at_tc) {
                        *d = (e - a) / h;
                    }
                } else {
                    ls.buf.iter_mut().for_each(|d| *d = 0.0);
                }
                comp.slave.set_input_derivatives(vrs, &ls.buf).map_err(|e| call_failed(&comp.name, at, e))?;
            }
        }
        Ok(())
    }

    /// One visit of component `c`, timed as a whole (`Component::time`).
    fn step_component(&mut self, c: usize, at: At) -> Result<(), Failure> {
        self.visit(c, |r| {
            r.set_inputs(c, at)?;
            let h = r.h;
            r.components[c].do_step(at, h)?;
            r.read_outputs(c, at, true)
        })
    }

    /// `f`, its time booked to component `c`.
    fn visit<T>(&mut self, c: usize, f: impl FnOnce(&mut Self) -> Result<T, Failure>) -> Result<T, Failure> {
        let start = crate::clock::ticks();
        let result = f(self);
        self.components[c].time += crate::clock::ticks().saturating_sub(start);
        result
    }

    fn interface_values(&self, out: &mut Vec<f64>, end: bool) {
        out.clear();
        for &l in &self.interface {
            let ls = &self.links[l];
            out.extend_from_slice(if end { &ls.at_end } else { &ls.at_tc });
        }
    }

    fn set_interface(&mut self, x: &[f64]) {
        let mut offset = 0;
        for &l in &self.interface {
            let ls = &mut self.links[l];
            let n = ls.at_tc.len();
            ls.at_end.copy_from_slice(&x[offset..offset + n]);
            ls.has_end = true;
            offset += n;
        }
    }

    /// One pass over the group with the interface iterate `x` already in place.
    fn step_group(&mut self, at: At) -> Result<(), Failure> {
        match self.mode {
            Mode::Serial => {
                for i in 0..self.group.len() {
                    self.step_component(self.group[i], at)?;
                }
            }
            Mode::Parallel => {
                for i in 0..self.group.len() {
                    let c = self.group[i];
                    self.visit(c, |r| r.set_inputs(c, at))?;
                }
                let h = self.h;
                let group = &self.group;
                let jobs: Vec<Job<Result<(), Failure>>> = self
                    .components
                    .iter_mut()
                    .enumerate()
                    .filter(|(i, _)| group.contains(i))
                    .map(|(_, comp)| {
                        Box::new(move || {
                            let start = crate::clock::ticks();
                            let result = comp.do_step(at, h);
                            comp.time += crate::clock::ticks().saturating_sub(start);
                            result
                        }) as Job<Result<(), Failure>>
                    })
                    .collect();
                let workers = self.workers.as_ref().expect("started with the parallel mode");
                let results = workers.run(jobs);
                results.into_iter().map(|r| r.unwrap_or_else(|_| Err(Failure::error("a component's thread panicked".into())))).collect::<Result<Vec<()>, Failure>>()?;
                for i in 0..self.group.len() {
                    let c = self.group[i];
                    self.visit(c, |r| r.read_outputs(c, at, true))?;
                }
            }
        }
        Ok(())
    }

    /// Advance one step; returns the iterations used and the final residuals.
    pub fn step(&mut self, k: u64) -> Result<(usize, Vec<FieldResidual>, bool), Failure> {
        let t = self.start + k as f64 * self.h;
        let mut at = At { step: k, t, iteration: 1, init: false };
        for i in 0..self.pre.len() {
            self.step_component(self.pre[i], at)?;
        }
        let mut residuals = Vec::new();
        let mut iterations = 0;
        let mut converged_all = true;
        if !self.group.is_empty() {
            let implicit = self.scheme == Scheme::Implicit;
            if implicit {
                for i in 0..self.group.len() {
                    let c = self.group[i];
                    let comp = &mut self.components[c];
                    let result = match comp.saved.take() {
                        None => comp.timed(|s| s.get_state()),
                        Some(mut st) => comp.timed(|s| s.update_state(&mut st).map(|_| st)),
                    };
                    comp.saved = Some(result.map_err(|e| call_failed(&comp.name, at, e))?);
                }
            }
            self.acceleration.start_step();
            let mut x = Vec::new();
            self.interface_values(&mut x, false);
            self.predictor.predict(&mut x);
            let (mut x_tilde, mut next) = (Vec::with_capacity(x.len()), vec![0.0; x.len()]);
            let mut history: Vec<f64> = Vec::new();
            loop {
                iterations += 1;
                at.iteration = iterations;
                if iterations > 1 {
                    for i in 0..self.group.len() {
                        let comp = &mut self.components[self.group[i]];
                        let st = comp.saved.as_ref().expect("saved above");
                        comp.slave.set_state(st).map_err(|e| call_failed(&comp.name, at, e))?;
                    }
                }
                self.set_interface(&x);
                self.step_group(at)?;
                self.interface_values(&mut x_tilde, true);
                let (converged, r) = measure(&self.fields, &x, &x_tilde);
                let total: f64 = r.iter().map(|f| f.absolute * f.absolute).sum::<f64>().sqrt();
                history.push(total);
                residuals = r;
                if !total.is_finite() {
                    return Err(Failure::diverged(format!("the interface residual became {total} at {at}{}{}", largest(&self.fields, &residuals), describe(&history))));
                }
                if let Some(limit) = &mut self.explicit {
                    limit.check(&self.fields, &x, &residuals).map_err(|m| Failure::diverged(format!("at step {k} (t = {t}): {m}")))?;
                }
                if !implicit || converged {
                    converged_all = converged;
                    break;
                }
                if iterations >= 3 && total > self.divergence * history[0] {
                    return Err(Failure::diverged(format!(
                        "the coupling diverges at {at}: the residual grew by more than {:e} times{}{}",
                        self.divergence,
                        largest(&self.fields, &residuals),
                        describe(&history)
                    )));
                }
                if iterations >= self.max_iterations {
                    if self.on_max == OnMaxIterations::Error {
                        let (first, last) = (history[0], history[history.len() - 1]);
                        let trend = if last > first {
                            let advice = match self.acceleration {
                                Acceleration::IqnIls(_) | Acceleration::IqnImvj(_) => "lower coupling.omega or the time step",
                                Acceleration::Aitken(_) => "use iqn-ils, or lower coupling.omega",
                                Acceleration::Constant(_) => "lower coupling.omega or use aitken or iqn-ils",
                            };
                            format!("the residual grew from {first:.3e} to {last:.3e}: the iteration diverges ({advice})")
                        } else {
                            format!("the residual fell from {first:.3e} to {last:.3e}, not below the tolerance (raise coupling.max_iterations or relax the tolerances{})", near_zero_hint(&self.fields, &residuals))
                        };
                        return Err(Failure::diverged(format!(
                            "not converged in {} iterations at step {k} (t = {t}); {trend}{}{}; coupling.on_max_iterations = \"accept\" would go on",
                            self.max_iterations,
                            largest(&self.fields, &residuals),
                            describe(&history)
                        )));
                    }
                    converged_all = false;
                    break;
                }
                self.acceleration.next(&x, &x_tilde, &mut next);
                x.copy_from_slice(&next);
            }
            self.acceleration.end_step();
            self.predictor.accept(&x_tilde);
        }
        for i in 0..self.post.len() {
            self.step_component(self.post[i], at)?;
        }
        for ls in &mut self.links {
            if ls.has_end {
                std::mem::swap(&mut ls.at_tc, &mut ls.at_end);
                ls.has_end = false;
            }
        }
        Ok((iterations, residuals, converged_all))
    }

    /// The interface fields, each with no residual yet.
    pub fn residual_max(&self) -> Vec<FieldMax> {
        self.fields.iter().map(|f| FieldMax::new(&f.name)).collect()
    }

    pub fn coupling_header(&self) -> Vec<String> {
        let mut h = vec!["time".to_string(), "iterations".to_string()];
        for f in &self.fields {
            h.push(format!("{}.residual_abs", f.name));
            h.push(format!("{}.residual_rel", f.name));
        }
        h
    }

    pub fn time_of_step(&self, k: u64) -> f64 {
        self.start + k as f64 * self.h
    }

    pub fn scheme_name(&self) -> String {
        let acc = match self.acceleration {
            Acceleration::Constant(ref c) => format!("constant (omega = {})", c.omega),
            Acceleration::Aitken(_) => "aitken".into(),
            Acceleration::IqnIls(_) => "iqn-ils".into(),
            Acceleration::IqnImvj(_) => "iqn-imvj".into(),
        };
        match (self.scheme, self.group.is_empty()) {
            (_, true) => "explicit (no coupled group)".into(),
            (Scheme::Explicit, false) => "explicit staggered".into(),
            (Scheme::Implicit, false) => format!("implicit {:?}, {acc}", self.mode).to_lowercase(),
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

/// Order components so that producers come before consumers where the links allow; cycles
/// keep the scene's order (their backward links are held over the step).
fn topological(set: &[usize], links: &[Link]) -> Vec<usize> {
    let mut order = Vec::new();
    let mut remaining: Vec<usize> = set.to_vec();
    while !remaining.is_empty() {
        let pick = remaining
            .iter()
            .position(|&c| !links.iter().any(|l| l.to.component == c && remaining.contains(&l.from.component) && l.from.component != c))
            .unwrap_or(0);
        order.push(remaining.remove(pick));
    }
    order
}
