//! The time loop. Each step: step the components that only feed the coupled group; save the
//! group's states; subiterate (restore, step the group with the interface iterate, read its
//! image) until the coupling scheme (`coupling::scheme`) ends the step; step the components
//! fed by the group; accept.
//!
//! Every input is set by one rule: its value at the start of the step, and, when the producing
//! output already has a value at the end of the step (its producer stepped before, or the
//! current interface iterate), the derivative that makes the input reach it at the end of the
//! step (DESIGN.md time convention). Otherwise the input is held.

use fmi::import::{CallError, FmuState, Slave};
use fmi::model_description::BaseType;

use crate::bind::{Bound, Link, Parameter};
use crate::coupling::convergence::FieldResidual;
use crate::coupling::scheme::{interface_fields, Coupling, InterfaceLink, Pass};
use crate::failure::{call_failed, At, Failure};
use crate::scene::{LoadedScene, Mode};
use crate::values;
use crate::workers::{Job, Workers};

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
    /// The source's values as last read, before the factor.
    pub(crate) buf: Vec<f64>,
    /// The input derivatives `set_inputs` hands over.
    slopes: Vec<f64>,
    /// The source's own value for the end of the next step (`Link::ahead`), read with the
    /// link's value; empty for a link without one.
    ahead: Vec<f64>,
    /// An earlier link that reads the same output (component, variables and type): its
    /// values are copied rather than read again.
    same_output_as: Option<usize>,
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
    /// Per output, a link that reads the same variables: its values are copied into the row
    /// rather than read again (the link read them at the end of the step).
    pub(crate) output_link: Vec<Option<usize>>,
    /// The numbers of one series.csv row, kept allocated between steps.
    pub(crate) row: Vec<f64>,
    pre: Vec<usize>,
    group: Vec<usize>,
    post: Vec<usize>,
    /// Links that carry the interface unknown.
    interface: Vec<usize>,
    /// The group's scheme: its fields, acceleration, predictor and limits.
    pub coupling: Coupling,
    mode: Mode,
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
        let interface_links: Vec<InterfaceLink> = interface
            .iter()
            .map(|&i| {
                let l = &bound.links[i];
                InterfaceLink { from: &l.from.name, to: &l.to.name, len: l.from.vrs.len(), robin: l.robin_of.is_some() }
            })
            .collect();
        let consumers: Vec<(&str, &str)> = bound.links.iter().map(|l| (l.from.name.as_str(), l.to.name.as_str())).collect();
        let coupling = Coupling::new(&scene.coupling, interface_fields(loaded, &interface_links, &consumers)?);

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
        let links: Vec<LinkState> = bound
            .links
            .into_iter()
            .zip(same_output_as)
            .map(|(link, same_output_as)| {
                let len = link.from.vrs.len();
                let ahead = vec![0.0; link.ahead.as_ref().map_or(0, |p| p.vrs.len())];
                LinkState { at_tc: vec![0.0; len], at_end: vec![0.0; len], has_end: false, buf: vec![0.0; len], slopes: vec![0.0; len], ahead, same_output_as, link }
            })
            .collect();
        let output_link = bound.outputs.iter().map(|p| links.iter().position(|l| l.link.from.component == p.component && l.link.from.vrs == p.vrs && l.link.from.kind == p.kind)).collect();
        let mut runner = Runner {
            components,
            links,
            output_link,
            outputs: bound.outputs,
            row: Vec::new(),
            pre,
            group,
            post,
            interface,
            coupling,
            mode: scene.coupling.mode,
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
            let c = self.links[l].link.from.component;
            self.visit(c, |r| r.read_link(l, at, false))?;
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
        read_ahead(ls, &self.components, at)?;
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

    /// After a restart: the links' values ahead as the restored components give them (they are
    /// part of the components' states, not of the master's).
    pub fn read_ahead(&mut self, at: At) -> Result<(), Failure> {
        for ls in &mut self.links {
            read_ahead(ls, &self.components, at)?;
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
                    for ((d, e), a) in ls.slopes.iter_mut().zip(&ls.at_end).zip(&ls.at_tc) {
                        *d = (e - a) / h;
                    }
                } else {
                    ls.slopes.iter_mut().for_each(|d| *d = 0.0);
                }
                comp.slave.set_input_derivatives(vrs, &ls.slopes).map_err(|e| call_failed(&comp.name, at, e))?;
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
            if self.coupling.implicit() {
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
            self.coupling.start_step(|x| interface_values(&self.links, &self.interface, x, false));
            self.coupling.take_ahead(|x| ahead_values(&self.links, &self.interface, x));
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
                set_interface(&mut self.links, &self.interface, self.coupling.iterate());
                self.step_group(at)?;
                interface_values(&self.links, &self.interface, self.coupling.image_mut(), true);
                if let Pass::Done { converged } = self.coupling.judge(at)? {
                    converged_all = converged;
                    break;
                }
            }
            residuals = self.coupling.take_residuals();
            self.coupling.end_step();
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
    pub fn time_of_step(&self, k: u64) -> f64 {
        self.start + k as f64 * self.h
    }

    pub fn scheme_name(&self) -> String {
        match (self.coupling.implicit(), self.group.is_empty()) {
            (_, true) => "explicit (no coupled group)".into(),
            (false, false) => "explicit staggered".into(),
            (true, false) => format!("implicit {:?}, {}", self.mode, self.coupling.acceleration_name()).to_lowercase(),
        }
    }
}

/// A link's value ahead (`Link::ahead`), if it has one, factor applied.
fn read_ahead(ls: &mut LinkState, components: &[Component], at: At) -> Result<(), Failure> {
    let Some(p) = &ls.link.ahead else { return Ok(()) };
    let comp = &components[p.component];
    values::get(&comp.slave, p.kind, &p.vrs, &mut ls.ahead).map_err(|e| call_failed(&comp.name, at, e))?;
    if let Some(k) = ls.ahead.iter().position(|v| !v.is_finite()) {
        return Err(Failure::diverged(format!("output '{}' element {} of component '{}' is {} at {at}", p.name, k + 1, comp.name, ls.ahead[k])));
    }
    let factor = ls.link.factor;
    ls.ahead.iter_mut().for_each(|v| *v *= factor);
    Ok(())
}

/// The interface links' values, in order: at the start of the step, or at its end.
fn interface_values(links: &[LinkState], interface: &[usize], out: &mut Vec<f64>, end: bool) {
    out.clear();
    for &l in interface {
        let ls = &links[l];
        out.extend_from_slice(if end { &ls.at_end } else { &ls.at_tc });
    }
}

/// The sources' own end-of-step values (`Link::ahead`) over their links' part of `x`, and
/// their Robin data as they are (what the values ahead answer: not extrapolated); the rest
/// is left.
fn ahead_values(links: &[LinkState], interface: &[usize], x: &mut [f64]) {
    let mut offset = 0;
    for &l in interface {
        let ls = &links[l];
        let n = ls.at_tc.len();
        if !ls.ahead.is_empty() {
            x[offset..offset + n].copy_from_slice(&ls.ahead);
        } else if ls.link.robin_of.is_some_and(|p| !links[p].ahead.is_empty()) {
            x[offset..offset + n].copy_from_slice(&ls.at_tc);
        }
        offset += n;
    }
}

/// The interface iterate `x` as the links' end-of-step values.
fn set_interface(links: &mut [LinkState], interface: &[usize], x: &[f64]) {
    let mut offset = 0;
    for &l in interface {
        let ls = &mut links[l];
        let n = ls.at_tc.len();
        ls.at_end.copy_from_slice(&x[offset..offset + n]);
        ls.has_end = true;
        offset += n;
    }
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
