//! The ring wall as an FMU. Its config (resources/config.toml, from the scene) fixes the
//! axial grid, the support regions and the probes; everything else is a parameter.
//!
//! Inputs: `wall.pressure[N]`. Outputs: `wall.area[N]`, `wall.area_rate[N]`,
//! `probe[k].displacement`, and the Robin data of the last step for Robin–Neumann coupling:
//! `wall.robin.pressure[N]` (the pressure the area answers), `wall.robin.compliance[N]`
//! (∂A/∂p there) and `wall.robin.ahead.area[N]` (the area one more step under that pressure
//! would reach: the step's first iterate under Robin–Neumann, docs/tube-1d.md).

use fmi::model_description::table::{Feedthrough, Range, RealVar, RealVec, VariableTable};
use fmi::model_description::ModelInfo;
use fmi::{check_state_vector, Context, Io, Model, ModelError, Step};
use mesh::axial::AxialGrid;
use serde::{Deserialize, Serialize};

use crate::ring::{RingParams, RingState, RingWall, Support};

/// An axial interval with its own tissue support, over the whole circumference or a sector of
/// it. The ring has one radial displacement, so the sectors of a stretch (regions with the same
/// interval) act through their circumferential mean: k_s and c_s weighted by `share`, p0 their
/// share-weighted average. Where stretches meet, a node takes the stretch listed last.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    pub name: String,
    /// Interval [from, to] along the tube (cm).
    pub from: f64,
    pub to: f64,
    /// The part of the circumference the region covers (its angle / 360°), in (0, 1].
    #[serde(default = "whole")]
    pub share: f64,
}

fn whole() -> f64 {
    1.0
}

impl Region {
    fn whole(name: &str, length: f64) -> Region {
        Region { name: name.into(), from: 0.0, to: length, share: 1.0 }
    }
    fn covers(&self, z: f64) -> bool {
        self.from - 1e-9 <= z && z <= self.to + 1e-9
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConfig {
    #[serde(default = "default_nodes")]
    nodes: usize,
    #[serde(default = "default_length")]
    length: f64,
    #[serde(default)]
    probes: Vec<f64>,
    #[serde(default)]
    regions: Vec<Region>,
}

fn default_nodes() -> usize {
    AxialGrid::default().nodes
}
fn default_length() -> f64 {
    AxialGrid::default().length
}

/// The packaging of a ring wall: the axial grid with its probes, and the support regions (by
/// default one region, "tube", over the whole length).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "RawConfig")]
pub struct RingConfig {
    pub grid: AxialGrid,
    pub regions: Vec<Region>,
}

impl TryFrom<RawConfig> for RingConfig {
    type Error = String;
    fn try_from(r: RawConfig) -> Result<Self, String> {
        let grid = AxialGrid::new(r.nodes, r.length, r.probes)?;
        for g in &r.regions {
            if !(g.from <= g.to) || g.from < 0.0 || g.to > grid.length {
                return Err(format!("region '{}' = [{}, {}] is not an interval within [0, {}]", g.name, g.from, g.to, grid.length));
            }
            if !(g.share > 0.0 && g.share <= 1.0) {
                return Err(format!("region '{}': share = {} is not in (0, 1]; give the part of the circumference it covers (angle / 360)", g.name, g.share));
            }
            let sectors: Vec<&Region> = r.regions.iter().filter(|o| o.from == g.from && o.to == g.to).collect();
            let total: f64 = sectors.iter().map(|o| o.share).sum();
            if total > 1.0 + 1e-9 {
                let names: Vec<&str> = sectors.iter().map(|o| o.name.as_str()).collect();
                return Err(format!("regions {names:?} on [{}, {}]: their shares add up to {total}, more than the whole circumference", g.from, g.to));
            }
        }
        let regions = if r.regions.is_empty() { vec![Region::whole("tube", grid.length)] } else { r.regions };
        Ok(RingConfig { grid, regions })
    }
}

impl Default for RingConfig {
    fn default() -> Self {
        let grid = AxialGrid::default();
        RingConfig { regions: vec![Region::whole("tube", grid.length)], grid }
    }
}

/// The support at each node from the regions' (k_s, c_s, p0): the stretch a node takes is the
/// last listed that covers it, and its sectors add their shares of k_s and c_s and average p0.
fn node_support(c: &RingConfig, values: &[(f64, f64, f64)]) -> Support {
    let n = c.grid.nodes;
    let mut support = Support { k_s: vec![0.0; n], c_s: vec![0.0; n], p0: vec![0.0; n] };
    for i in 0..n {
        let z = c.grid.z(i);
        let Some(last) = c.regions.iter().rev().find(|r| r.covers(z)) else { continue };
        let mut share = 0.0;
        for (region, &(k_s, c_s, p0)) in c.regions.iter().zip(values) {
            if region.from == last.from && region.to == last.to {
                support.k_s[i] += region.share * k_s;
                support.c_s[i] += region.share * c_s;
                support.p0[i] += region.share * p0;
                share += region.share;
            }
        }
        support.p0[i] /= share;
    }
    support
}

/// The wall's state and the Robin data its outputs report (what the last step answered).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RingFmuState {
    wall: RingState,
    p_end: Vec<f64>,
    compliance: Vec<f64>,
    ahead: Vec<f64>,
}

#[derive(Clone)]
pub struct Vars {
    config: RingConfig,
    pressure: RealVec,
    area: RealVec,
    area_rate: RealVec,
    robin_pressure: RealVec,
    robin_compliance: RealVec,
    robin_ahead: RealVec,
    probes: Vec<RealVar>,
    r0: RealVar,
    r_end: RealVar,
    h: RealVar,
    e: RealVar,
    nu: RealVar,
    rho_s: RealVar,
    g: RealVar,
    k_end: RealVar,
    law: fmi::model_description::table::IntegerVar,
    /// (k_s, c_s, p0) per region.
    support: Vec<(RealVar, RealVar, RealVar)>,
}

pub struct RingFmu {
    wall: RingWall,
    /// The `law` parameter: 0 the ring with inertia, 1 the preCICE tube law, 2 without inertia.
    law: i32,
    p_start: Vec<f64>,
    p_end: Vec<f64>,
    /// ∂A/∂p of the last step; before the first, at rest (0 for the ring with inertia, whose
    /// compliance depends on the step's Δt).
    compliance: Vec<f64>,
    /// The area one more step as long as the last would reach under `p_end` held (`ahead`).
    ahead: Vec<f64>,
    /// The state `step_ahead` puts back, kept allocated between steps.
    held: RingState,
}

impl RingFmu {
    /// The area at the end of one more step of length dt under the end pressure held. The
    /// laws without inertia answer the pressure at once: their area now. The ring with
    /// inertia takes the step from its state, which is then put back.
    fn step_ahead(&mut self, dt: f64) -> Result<(), ModelError> {
        let inertia = self.law == 0;
        let mut stepped = Ok(());
        if inertia {
            self.held.clone_from(&self.wall.state);
            stepped = self.wall.step(&self.p_end, &self.p_end, dt);
        }
        for (i, a) in self.ahead.iter_mut().enumerate() {
            *a = self.wall.area(i);
        }
        if inertia {
            std::mem::swap(&mut self.wall.state, &mut self.held);
        }
        stepped.map_err(|e| ModelError::Input { name: "communicationStepSize".into(), message: e.to_string() })
    }
}

impl Model for RingFmu {
    type Config = RingConfig;
    type Vars = Vars;
    type State = RingFmuState;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "solid-ring".into(),
            model_identifier: "solid_ring".into(),
            description: "Vessel wall for 1D flow: a generalized string per axial node with regional tissue support".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            provides_directional_derivative: false,
            default_experiment: Some((0.0, 0.02, 1e-4)),
        }
    }

    fn documentation() -> &'static str {
        "<p>The ring model of the vessel wall (DESIGN.md), one generalized string per axial node:</p>\
         <p><code>&rho;<sub>s</sub> h &eta;&#776; + c<sub>s</sub> &eta;&#775; + (E h/((1&minus;&nu;<sup>2</sup>) R<sub>0</sub><sup>2</sup>) + k<sub>s</sub>) &eta; &minus; G h &eta;'' = p &minus; p<sub>0</sub></code>, \
         with R<sub>0</sub> linear from <code>R0</code> at z = 0 to <code>R0_end</code> at z = L when that is given (a tapered vessel),</p>\
         <p>&eta; the radial displacement, k<sub>s</sub>, c<sub>s</sub>, p<sub>0</sub> the external tissue support of the region the node is in \
         (seed, equation (9)), and Robin ends <code>G h &part;&eta;/&part;n + k<sub>end</sub> &eta; = 0</code> (k<sub>end</sub> = 0: free ends; no clamping). \
         Linear finite elements with lumped mass along the axis; the mid-point rule in time (second order, energy-conserving without damping), \
         with the pressure averaged over the step; the step matrix is factorized once per step size.</p>\
         <p>Without support and tension the wave speed of the coupled tube is <code>c = &radic;(E h/(2 &rho; R<sub>0</sub> (1&minus;&nu;<sup>2</sup>)))</code>. \
         The lumen area is <code>A = &pi;(R<sub>0</sub> + &eta;)<sup>2</sup></code>, its rate <code>2&pi;(R<sub>0</sub> + &eta;) &eta;&#775;</code>. \
         The config (<code>resources/config.toml</code>) sets <code>nodes</code>, <code>length</code>, <code>probes</code> (axial positions) and \
         <code>regions</code> (name, from, to, and share: the part of the circumference a sector covers; the sectors of a stretch act through their share-weighted mean); each region has parameters <code>region[k].k_s</code>, <code>.c_s</code>, <code>.p0</code>.</p>\
         <p>With <code>law</code> = 1 the wall is instead the quasi-static tube law of the partitioned 1D elastic tube of the preCICE tutorials, \
         <code>A = A<sub>0</sub> ((p<sub>0</sub> &minus; &beta;)/(p &minus; &beta;))<sup>2</sup></code>, &beta; = E h/R<sub>0</sub>, with the end-of-step pressure. \
         With <code>law</code> = 2 it is the ring without inertia or damping, &eta; = (p &minus; p<sub>0</sub>)/(E h/((1&minus;&nu;<sup>2</sup>) R<sub>0</sub><sup>2</sup>) + k<sub>s</sub>): \
         without support the &beta; tube law p = p<sub>0</sub> + &beta;/A<sub>0</sub> (&radic;A &minus; &radic;A<sub>0</sub>), &beta; = &radic;&pi; E h/(1 &minus; &nu;<sup>2</sup>), of the 1D benchmarks of Boileau et al. (2015). \
         &nu; = 0.5, the incompressible wall of those benchmarks, is accepted.</p>\
         <p>For Robin&ndash;Neumann coupling the wall reports its Robin data after each step: <code>wall.robin.pressure</code>, the end-of-step \
         pressure its area answers, <code>wall.robin.compliance</code>, dA/dp there (the node's own response over the step for <code>law</code> = 0), \
         and <code>wall.robin.ahead.area</code>, the area one more step as long as the last would reach under that pressure held (for <code>law</code> 1 and 2 \
         the present area), which the master takes as a step's first iterate.</p>"
    }

    fn declare(t: &mut VariableTable, config: &RingConfig) -> Vars {
        let n = config.grid.nodes;
        let pressure = t.input_vec("wall.pressure", n, "dyn/cm2", 0.0, "Blood pressure on the wall at each node");
        let area = t.output_vec("wall.area", n, "cm2", Feedthrough::None, "Lumen area at each node");
        let area_rate = t.output_vec("wall.area_rate", n, "cm2/s", Feedthrough::None, "Rate of the lumen area at each node");
        let robin_pressure = t.output_vec("wall.robin.pressure", n, "dyn/cm2", Feedthrough::None, "The end-of-step pressure the area answers (Robin-Neumann coupling)");
        let robin_compliance = t.output_vec("wall.robin.compliance", n, "cm4/dyn", Feedthrough::None, "dA/dp of the last step at its end (Robin-Neumann coupling); before the first step at rest, 0 for law = 0");
        let robin_ahead = t.output_vec("wall.robin.ahead.area", n, "cm2", Feedthrough::None, "The area one more step as long as the last would reach under wall.robin.pressure (Robin-Neumann coupling; before the first step: wall.area)");
        let probes = (0..config.grid.probes.len())
            .map(|k| t.output(&format!("probe[{}].displacement", k + 1), "cm", Feedthrough::None, "Radial displacement at the probe's axial position"))
            .collect();
        let d = RingParams::default();
        let r0 = t.parameter("R0", "cm", d.r0, Range::POSITIVE, "Reference radius (at z = 0)");
        let r_end = t.parameter("R0_end", "cm", 0.0, Range::NON_NEGATIVE, "Reference radius at z = L, linear between (a taper); 0 = R0");
        let h = t.parameter("h", "cm", d.h, Range::POSITIVE, "Wall thickness");
        let e = t.parameter("E", "dyn/cm2", d.e, Range::POSITIVE, "Young's modulus");
        let nu = t.parameter("nu", "", d.nu, Range::closed(0.0, 0.5), "Poisson's ratio (0.5: incompressible, the usual 1D wall)");
        let rho_s = t.parameter("rho_s", "g/cm3", d.rho_s, Range::POSITIVE, "Wall density");
        let g = t.parameter("G", "dyn/cm2", d.g, Range::NON_NEGATIVE, "Shear modulus of the string term G h d2(eta)/dz2; 0 gives independent rings");
        let k_end = t.parameter("k_end", "dyn/cm2", d.k_end, Range::NON_NEGATIVE, "Robin stiffness at both ends (0: free ends)");
        let law = t.integer_parameter("law", 0, 0, 2, "0 = generalized string with support; 1 = the quasi-static tube law A = A0 ((p0 - E h/R0)/(p - E h/R0))^2 of the preCICE elastic tube; 2 = the wall without inertia, the beta law p = p0 + beta/A0 (sqrt(A) - sqrt(A0)), beta = sqrt(pi) E h/(1 - nu^2)");
        let support = config
            .regions
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let name = |q: &str| format!("region[{}].{q}", k + 1);
                (
                    t.parameter(&name("k_s"), "dyn/cm3", 0.0, Range::NON_NEGATIVE, &format!("Tissue spring of region '{}'", r.name)),
                    t.parameter(&name("c_s"), "dyn.s/cm3", 0.0, Range::NON_NEGATIVE, &format!("Tissue dashpot of region '{}'", r.name)),
                    t.parameter(&name("p0"), "dyn/cm2", 0.0, Range::ANY, &format!("External pressure of region '{}'", r.name)),
                )
            })
            .collect();
        Vars { config: config.clone(), pressure, area, area_rate, robin_pressure, robin_compliance, robin_ahead, probes, r0, r_end, h, e, nu, rho_s, g, k_end, law, support }
    }

    fn initialize(v: &Vars, io: &Io, _t0: f64, _ctx: &Context) -> Result<Self, ModelError> {
        let c = &v.config;
        let params = RingParams {
            r0: io.get(v.r0),
            r_end: io.get(v.r_end),
            h: io.get(v.h),
            e: io.get(v.e),
            nu: io.get(v.nu),
            rho_s: io.get(v.rho_s),
            g: io.get(v.g),
            k_end: io.get(v.k_end),
        };
        let n = c.grid.nodes;
        let values: Vec<(f64, f64, f64)> = v.support.iter().map(|&(k_s, c_s, p0)| (io.get(k_s), io.get(c_s), io.get(p0))).collect();
        let support = node_support(c, &values);
        // At rest the area answers the external pressure p0. The laws without inertia know
        // their compliance there; the ring with inertia needs the step's Δt, so its first
        // coupling iterate is Dirichlet.
        let (law, p_rest) = (io.integer(v.law), support.p0.clone());
        let wall = RingWall::new(params, &c.grid, support);
        let compliance = (0..n).map(|i| if law == 0 { 0.0 } else { wall.compliance(i, law, p_rest[i], f64::NAN) }).collect();
        let ahead = (0..n).map(|i| wall.area(i)).collect();
        let held = wall.state.clone();
        Ok(RingFmu { wall, law, p_start: vec![0.0; n], p_end: p_rest, compliance, ahead, held })
    }

    fn write_outputs(&self, v: &Vars, io: &mut Io) {
        for i in 0..self.wall.nodes() {
            io.set(v.area.at(i), self.wall.area(i));
            io.set(v.area_rate.at(i), self.wall.area_rate(i));
            io.set(v.robin_pressure.at(i), self.p_end[i]);
            io.set(v.robin_compliance.at(i), self.compliance[i]);
            io.set(v.robin_ahead.at(i), self.ahead[i]);
        }
        for (k, &z) in v.config.grid.probes.iter().enumerate() {
            io.set(v.probes[k], self.wall.displacement_at(z));
        }
    }

    fn do_step(&mut self, v: &Vars, io: &mut Io, step: Step) -> Result<(), ModelError> {
        for i in 0..self.wall.nodes() {
            self.p_start[i] = io.input_at(v.pressure.at(i), 0.0);
            self.p_end[i] = io.input_at(v.pressure.at(i), step.h);
        }
        if self.law == 1 {
            self.wall.step_tube_law(&self.p_end, step.h);
        } else if self.law == 2 {
            self.wall.step_quasi_static(&self.p_end, step.h);
        } else {
            self.wall
                .step(&self.p_start, &self.p_end, step.h)
                .map_err(|e| ModelError::Input { name: "communicationStepSize".into(), message: e.to_string() })?;
        }
        for i in 0..self.wall.nodes() {
            self.compliance[i] = self.wall.compliance(i, self.law, self.p_end[i], step.h);
        }
        self.step_ahead(step.h)?;
        self.write_outputs(v, io);
        Ok(())
    }

    fn save(&self) -> RingFmuState {
        RingFmuState { wall: self.wall.state.clone(), p_end: self.p_end.clone(), compliance: self.compliance.clone(), ahead: self.ahead.clone() }
    }

    fn check_state(&self, s: &RingFmuState) -> Result<(), ModelError> {
        let n = self.wall.nodes();
        check_state_vector("eta", &s.wall.eta, n)?;
        check_state_vector("velocity", &s.wall.velocity, n)?;
        check_state_vector("p_end", &s.p_end, n)?;
        check_state_vector("compliance", &s.compliance, n)?;
        check_state_vector("ahead", &s.ahead, n)
    }

    fn restore(&mut self, s: &RingFmuState) {
        self.wall.state.clone_from(&s.wall);
        self.p_end.clone_from(&s.p_end);
        self.compliance.clone_from(&s.compliance);
        self.ahead.clone_from(&s.ahead);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_area_ahead_is_one_more_step_under_the_held_pressure_and_leaves_the_state() {
        let n = 21;
        let grid = AxialGrid::new(n, 5.0, vec![]).unwrap();
        let support = || Support { k_s: vec![1e5; n], c_s: vec![2e4; n], p0: vec![0.0; n] };
        let p_end: Vec<f64> = (0..n).map(|i| 1e3 + 50.0 * (i as f64).sin()).collect();
        let dt = 1e-4;
        let wall = RingWall::new(RingParams::default(), &grid, support());
        let held = wall.state.clone();
        let mut ring = RingFmu { wall, law: 0, p_start: vec![0.0; n], p_end: p_end.clone(), compliance: vec![0.0; n], ahead: vec![0.0; n], held };
        ring.wall.step(&vec![0.0; n], &p_end, dt).unwrap();
        let before = ring.wall.state.clone();
        ring.step_ahead(dt).unwrap();
        assert_eq!(ring.wall.state, before, "the state is put back");
        let mut twin = RingWall::new(RingParams::default(), &grid, support());
        twin.state = before.clone();
        twin.step(&p_end, &p_end, dt).unwrap();
        let areas: Vec<f64> = (0..n).map(|i| twin.area(i)).collect();
        assert_eq!(ring.ahead, areas, "the step under the held pressure");
        assert!((0..n).any(|i| ring.ahead[i] != ring.wall.area(i)), "the ring keeps moving under the held pressure");
        // Without inertia the area answers the pressure at once: the area ahead is the present one.
        ring.law = 2;
        ring.step_ahead(dt).unwrap();
        assert_eq!(ring.ahead, (0..n).map(|i| ring.wall.area(i)).collect::<Vec<_>>());
    }

    fn config(regions: &str) -> Result<RingConfig, String> {
        toml::from_str::<RingConfig>(&format!("nodes = 11\nlength = 10.0\nregions = [{regions}]")).map_err(|e| e.message().to_string())
    }

    #[test]
    fn sectors_act_through_their_circumferential_mean_and_stretches_meet_at_the_last_listed() {
        let c = config("{ name = \"arch\", from = 0.0, to = 4.0 }, { name = \"spine\", from = 4.0, to = 10.0, share = 0.25 }, { name = \"free\", from = 4.0, to = 10.0, share = 0.75 }").unwrap();
        let s = node_support(&c, &[(1e3, 1e4, 100.0), (1e7, 2e4, 50.0), (1e3, 4e4, 10.0)]);
        assert_eq!((s.k_s[0], s.c_s[0], s.p0[0]), (1e3, 1e4, 100.0));
        // z = 4 lies on both stretches: the one listed last.
        for i in [4, 7, 10] {
            assert!((s.k_s[i] - (0.25 * 1e7 + 0.75 * 1e3)).abs() < 1e-6, "{}", s.k_s[i]);
            assert!((s.c_s[i] - (0.25 * 2e4 + 0.75 * 4e4)).abs() < 1e-9);
            assert!((s.p0[i] - 20.0).abs() < 1e-12);
        }
        // A lone sector: the rest of the circumference is free, and p0 is the sector's.
        let c = config("{ name = \"spine\", from = 0.0, to = 10.0, share = 0.5 }").unwrap();
        let s = node_support(&c, &[(2e6, 0.0, 7.0)]);
        assert_eq!((s.k_s[3], s.p0[3]), (1e6, 7.0));
    }

    #[test]
    fn shares_outside_the_circumference_are_refused() {
        let e = config("{ name = \"a\", from = 0.0, to = 5.0, share = 0.0 }").unwrap_err();
        assert!(e.contains("share = 0 is not in (0, 1]"), "{e}");
        let e = config("{ name = \"a\", from = 0.0, to = 5.0, share = 0.6 }, { name = \"b\", from = 0.0, to = 5.0, share = 0.6 }").unwrap_err();
        assert!(e.contains("their shares add up to 1.2"), "{e}");
    }
}
