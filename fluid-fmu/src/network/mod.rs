//! A whole 1D arterial network in one model: vessels (`vessel`), the conditions at their ends
//! (`ends`), read from openBF's YAML (`openbf`) into a checked description (`spec`).
//!
//! Time: Heun's method (the second-order strong-stability-preserving Runge–Kutta scheme) on
//! the cells' averages and the Windkessels' capacitor pressures; at each stage the end states
//! are solved from the stage's outgoing invariants. The step is the Courant number times the
//! smallest Δx/(|u| + c) over the faces at the first stage. Volume is conserved to round-off:
//! the flux of A through a junction face is the junction's flow, and the flows add up to zero.

pub mod ends;
mod heun;
pub mod openbf;
pub mod spec;
pub mod vessel;

#[cfg(test)]
mod tests;

use serde::{Deserialize, Serialize};

use ends::{JunctionEnd, JunctionScratch};
use spec::{End, NetworkSpec, Terminal, Topology};
use vessel::Vessel;

/// How [`Network::step`]'s error for a step it refuses begins.
pub const REFUSED_STEP: &str = "the time step is";

/// What changes in time: every vessel's cell averages, the capacitor pressures (one per
/// vessel; unused, at p_ext, where it has no Windkessel) and the time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NetworkState {
    pub a: Vec<Vec<f64>>,
    pub q: Vec<Vec<f64>>,
    pub pc: Vec<f64>,
    pub time: f64,
}

/// A port's pressure over a step: p(t) = start + (t − t0) slope, plus dP/dQ times the change
/// of the end's flow from `q_ref` (its flow at the start of the communication step).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PortPressure {
    pub start: f64,
    pub slope: f64,
    pub t0: f64,
    pub dp_dq: f64,
    pub q_ref: f64,
}

/// What drives the network over a step: the inlet flow (or pressure), and the pressures of
/// its ports.
pub struct Drive<'a> {
    pub inlet: &'a dyn Fn(f64) -> f64,
    /// `inlet` gives the pressure at node 1 rather than the flow.
    pub inlet_pressure: bool,
    /// One per vessel (only the ports' entries are read).
    pub ports: &'a [PortPressure],
}

pub struct Network {
    pub spec: NetworkSpec,
    pub topology: Topology,
    /// The vessel that starts at node 1.
    pub inlet: usize,
    pub vessels: Vec<Vessel>,
    pub state: NetworkState,
    /// The end states (A, Q) at the source and target of every vessel, for the state in
    /// `state` (after [`Network::refresh_ends`]) or the last stage.
    pub ends: Vec<[(f64, f64); 2]>,
    // Stage scratch.
    stage: NetworkState,
    rate_a: Vec<Vec<f64>>,
    rate_q: Vec<Vec<f64>>,
    rate_pc: Vec<f64>,
    junction_out: Vec<(f64, f64)>,
    junction_in: Vec<JunctionEnd>,
    junction_scratch: JunctionScratch,
    extrapolated: Vec<[(f64, f64); 2]>,
    outgoing: Vec<[f64; 2]>,
}

impl Network {
    /// The network at rest (A = A0, each vessel's initial flow), its grid refined `refine` times.
    pub fn new(spec: NetworkSpec, refine: usize) -> Result<Network, String> {
        let topology = spec.check()?;
        let total = spec.vessels.iter().map(|v| v.cells as f64).sum::<f64>() * refine.max(1) as f64;
        if total > 1e7 {
            return Err(format!("{total} cells (refine = {refine}): at most 1e7; lower refine or the vessels' M"));
        }
        let vessels: Vec<Vessel> = spec.vessels.iter().map(|v| Vessel::new(v, spec.blood.rho, spec.blood.mu, refine)).collect();
        let a: Vec<Vec<f64>> = vessels.iter().map(|v| v.rest_area()).collect();
        let q: Vec<Vec<f64>> = spec.vessels.iter().zip(&vessels).map(|(s, v)| vec![s.initial_flow; v.cells]).collect();
        let pc = spec.vessels.iter().map(|v| v.p_ext).collect();
        let state = NetworkState { a, q, pc, time: 0.0 };
        let ends = spec.vessels.iter().zip(&vessels).map(|(s, v)| [(v.end_law[0].sqrt_a0.powi(2), s.initial_flow), (v.end_law[1].sqrt_a0.powi(2), s.initial_flow)]).collect();
        Ok(Network {
            rate_a: state.a.clone(),
            rate_q: state.q.clone(),
            rate_pc: state.pc.clone(),
            stage: state.clone(),
            state,
            ends,
            spec,
            vessels,
            junction_out: Vec::new(),
            junction_in: Vec::new(),
            junction_scratch: JunctionScratch::default(),
            extrapolated: Vec::new(),
            outgoing: Vec::new(),
            inlet: topology.ends.iter().position(|e| matches!(e.0, End::Inlet)).expect("a checked network has an inlet"),
            topology,
        })
    }

    /// The end states for stage state `s` at time t (reconstructs every vessel).
    fn solve_ends(&mut self, use_stage: bool, t: f64, drive: &Drive) -> Result<(), String> {
        let s = if use_stage { &self.stage } else { &self.state };
        let (extrapolated, outgoing) = (&mut self.extrapolated, &mut self.outgoing);
        extrapolated.clear();
        outgoing.clear();
        for (k, v) in self.vessels.iter_mut().enumerate() {
            v.reconstruct(&s.a[k], &s.q[k]);
            let e = v.end_states(&s.a[k], &s.q[k]);
            outgoing.push(v.outgoing(&e));
            extrapolated.push(e);
        }
        for (k, (source, target)) in self.topology.ends.iter().enumerate() {
            let v = &self.vessels[k];
            let label = &self.spec.vessels[k].label;
            if let End::Inlet = source {
                let (law, w, value) = (&v.end_law[0], outgoing[k][0], (drive.inlet)(t));
                self.ends[k][0] = if drive.inlet_pressure { ends::pressure_inlet(law, w, value) } else { ends::inlet(law, w, value, extrapolated[k][0].0) }.map_err(|e| format!("vessel '{label}': {e}"))?;
            }
            if let End::Terminal(terminal) = target {
                let law = &v.end_law[1];
                let (w, guess) = (outgoing[k][1], extrapolated[k][1].0);
                self.ends[k][1] = match *terminal {
                    Terminal::Reflection { rt } => Ok(ends::reflecting_outlet(law, w, rt)),
                    Terminal::Windkessel { r1, .. } => ends::pressure_outlet(law, w, r1, s.pc[k], guess),
                    Terminal::Port => {
                        let p = &drive.ports[k];
                        ends::pressure_outlet(law, w, p.dp_dq, p.start + (t - p.t0) * p.slope - p.dp_dq * p.q_ref, guess)
                    }
                }
                .map_err(|e| format!("vessel '{label}': {e}"))?;
            }
        }
        for (j, members) in self.topology.junctions.iter().enumerate() {
            self.junction_in.clear();
            for &(k, is_target) in members {
                let v = &self.vessels[k];
                // The end's area of the stage before is closer than the extrapolated one.
                let side = usize::from(is_target);
                self.junction_in.push(JunctionEnd { law: v.end_law[side], w: outgoing[k][side], is_target, guess: self.ends[k][side].0 });
            }
            ends::junction(&self.junction_in, &mut self.junction_out, &mut self.junction_scratch).map_err(|e| format!("node {}: {e}", self.topology.junction_nodes[j]))?;
            for (&(k, is_target), &state) in members.iter().zip(&self.junction_out) {
                self.ends[k][usize::from(is_target)] = state;
            }
        }
        Ok(())
    }

    /// Rates of every cell and capacitor for the stage (or the state) at time t.
    fn rates(&mut self, use_stage: bool, t: f64, drive: &Drive) -> Result<(), String> {
        self.solve_ends(use_stage, t, drive)?;
        let s = if use_stage { &self.stage } else { &self.state };
        for (k, v) in self.vessels.iter_mut().enumerate() {
            v.rates(&s.a[k], &s.q[k], self.ends[k][0], self.ends[k][1], &mut self.rate_a[k], &mut self.rate_q[k]);
            self.rate_pc[k] = match self.topology.ends[k].1 {
                End::Terminal(Terminal::Windkessel { r2, c, p_out, .. }) => (self.ends[k][1].1 - (s.pc[k] - p_out) / r2) / c,
                _ => 0.0,
            };
        }
        Ok(())
    }

    /// One step. `choose` turns the stable step (the Courant number times the smallest
    /// Δx/(|u| + c) over the faces, from the first stage) into the step taken; returns it.
    pub fn step(&mut self, choose: impl FnOnce(f64) -> f64, drive: &Drive) -> Result<f64, String> {
        let t = self.state.time;
        self.rates(false, t, drive)?;
        let stable = self.spec.courant * self.vessels.iter().map(|v| v.dx / v.fastest).fold(f64::INFINITY, f64::min);
        let dt = choose(stable);
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(format!("{REFUSED_STEP} {dt} s at t = {t} s (stable step {stable} s)"));
        }
        for k in 0..self.vessels.len() {
            heun::euler(&mut self.stage.a[k], &self.state.a[k], &self.rate_a[k], dt);
            heun::euler(&mut self.stage.q[k], &self.state.q[k], &self.rate_q[k], dt);
            self.stage.pc[k] = self.state.pc[k] + dt * self.rate_pc[k];
        }
        self.rates(true, t + dt, drive)?;
        for k in 0..self.vessels.len() {
            let positive = heun::average(&mut self.state.a[k], &self.stage.a[k], &self.rate_a[k], dt);
            heun::average(&mut self.state.q[k], &self.stage.q[k], &self.rate_q[k], dt);
            self.state.pc[k] = 0.5 * (self.state.pc[k] + self.stage.pc[k] + dt * self.rate_pc[k]);
            if let Some(i) = (!positive).then(|| self.state.a[k].iter().position(|a| !(*a > 0.0))).flatten() {
                return Err(format!("vessel '{}': the lumen area in cell {} became {} cm² at t = {} s; lower the Courant number", self.spec.vessels[k].label, i + 1, self.state.a[k][i], t + dt));
            }
        }
        self.state.time = t + dt;
        Ok(dt)
    }

    /// The end states for the current state (for outputs after a step or a restore).
    pub fn refresh_ends(&mut self, drive: &Drive) -> Result<(), String> {
        self.solve_ends(false, self.state.time, drive)
    }

    /// Blood volume (cm³).
    pub fn volume(&self) -> f64 {
        self.vessels.iter().enumerate().map(|(k, v)| self.state.a[k].iter().sum::<f64>() * v.dx).sum()
    }

    /// Pressure and flow in vessel k at fraction s ∈ [0, 1] of its length: the end states at
    /// the ends, linear between cell centres inside.
    pub fn sample(&self, k: usize, s: f64) -> (f64, f64) {
        let v = &self.vessels[k];
        let (a, q) = (&self.state.a[k], &self.state.q[k]);
        let x = s.clamp(0.0, 1.0) * v.cells as f64 - 0.5;
        let value = |i: isize| -> (f64, f64, vessel::Law) {
            if i < 0 {
                (self.ends[k][0].0, self.ends[k][0].1, v.end_law[0])
            } else if i as usize >= v.cells {
                (self.ends[k][1].0, self.ends[k][1].1, v.end_law[1])
            } else {
                (a[i as usize], q[i as usize], v.law(i as usize))
            }
        };
        // Between the end face (x = −0.5 or cells − 0.5) and the nearest centre the weight
        // runs over half a cell.
        let (i0, i1, w) = if x < 0.0 {
            (-1, 0, (x + 0.5) / 0.5)
        } else if x > v.cells as f64 - 1.0 {
            (v.cells as isize - 1, v.cells as isize, (x - (v.cells as f64 - 1.0)) / 0.5)
        } else {
            let i = (x.floor() as isize).min(v.cells as isize - 2).max(0);
            (i, i + 1, x - i as f64)
        };
        let (a0, q0, l0) = value(i0);
        let (a1, q1, l1) = value(i1);
        ((1.0 - w) * l0.pressure(a0) + w * l1.pressure(a1), (1.0 - w) * q0 + w * q1)
    }
}
