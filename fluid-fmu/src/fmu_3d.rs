//! The 3D fluid as an FMU, on the mesh its config names: the scene geometry's mesh file,
//! shipped in resources/geometry/ to the wall as well (`mesh::shared`).
//!
//! Inputs: `wall.velocity[3N]` (x, y, z per wall node, in the wall mesh's order), for
//! Robin–Neumann coupling `wall.robin.pressure[N]` and `wall.robin.compliance[N]`
//! (`Projection::set_robin`),
//! `outlet.pressure`, and at the inlet (config `inlet = "flow"`, the default) `inlet.flow` and
//! `inlet.flow_rate` (dQ/dt, read by the Womersley profile only), or (`inlet = "pressure"`)
//! `inlet.pressure`. Outputs: `wall.force[3N]`, `wall.pressure[N]`, `outlet.flow`, at the inlet the other of
//! `inlet.pressure` (mean over the inlet) and `inlet.flow`, and per probe the section's mean
//! pressure, flow and centreline velocity.

use std::path::Path;
use std::sync::Arc;

use fmi::model_description::table::{Feedthrough, IntegerVar, Range, RealVar, RealVec, StringVar, VariableTable};
use fmi::model_description::ModelInfo;
use fmi::{check_state_vector, Context, Io, Model, ModelError, Step};
use mesh::section::Section;
use mesh::shared::{MeshConfig, SharedMesh};
use mesh::vessel::VesselMesh;
use mesh::vtu::{Cells, Field, Snapshots};

use crate::inlet_profile::{InletProfile, Profile};
use crate::projection::Projection;
use crate::three_d::{Boundaries, NsParams, NsState, Point};
use linalg::solve::SpdBackend;

/// What the inlet takes: a flow (Dirichlet, with a profile) or a mean pressure (traction).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InletKind {
    #[default]
    Flow,
    Pressure,
}

/// The fluid's own config key: `inlet = "flow" | "pressure"`.
#[derive(Debug, Clone, PartialEq, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidKeys {
    #[serde(default)]
    pub inlet: InletKind,
}

/// The mesh (resources/geometry/<name>.mesh, the file the wall reads too), probes and the
/// inlet's kind.
pub type Fluid3dConfig = MeshConfig<FluidKeys>;

/// The inlet's variables: given a flow (and its rate) it reports the mean pressure; given a
/// pressure it reports the flow entering.
#[derive(Clone, Copy)]
enum InletVars {
    Flow { flow: RealVar, flow_rate: RealVar, pressure: RealVar },
    Pressure { pressure: RealVar, flow: RealVar },
}

#[derive(Clone)]
pub struct Vars {
    config: Fluid3dConfig,
    wall_velocity: RealVec,
    robin_pressure: RealVec,
    robin_compliance: RealVec,
    wall_pressure: RealVec,
    robin_force: RealVec,
    robin_inertia: RealVec,
    inlet: InletVars,
    outlet_pressure: RealVar,
    wall_force: RealVec,
    outlet_flow: RealVar,
    /// Per outlet port: its pressure (input) and flow (output).
    ports: Vec<(RealVar, RealVar)>,
    probe_pressure: Vec<RealVar>,
    probe_flow: Vec<RealVar>,
    probe_velocity: Vec<RealVar>,
    rho: RealVar,
    mu: RealVar,
    backflow: RealVar,
    pressure_solver: IntegerVar,
    wall_extrapolation: IntegerVar,
    profile: IntegerVar,
    womersley_frequency: RealVar,
    womersley_mean: RealVar,
    initial: IntegerVar,
    snapshot_interval: RealVar,
    initial_pressure: RealVar,
    output_dir: StringVar,
}

/// What an FMU state holds: the solver's fields and the number of the last snapshot.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Fluid3dState {
    ns: NsState,
    snapshots: u64,
}

/// A probe: the section through the vessel normal to its centreline, and the P1 weights of
/// the centreline point with the direction along which its velocity is reported.
struct Probe {
    section: Section,
    centre: ([usize; 4], [f64; 4]),
    tangent: Point,
}

impl Probe {
    /// At the centreline's station nearest to s (a probe at an end reports on the end's
    /// faces).
    fn new(mesh: &VesselMesh, s: f64) -> Result<Probe, String> {
        let k = mesh.nearest_station(s).ok_or("probes need a centreline")?;
        let st = mesh.stations[k];
        let section = Section::at_station(mesh, k)?;
        let (t, w) = mesh.locate(st.centre).ok_or_else(|| format!("the probe's centre at s = {} ({:?}) is outside the mesh", st.s, st.centre))?;
        Ok(Probe { section, centre: (mesh.tets[t], w), tangent: st.tangent })
    }
}

pub struct Fluid3dFmu {
    shared: Arc<SharedMesh>,
    ns: Projection,
    /// The inlet's profile when it takes a flow.
    inlet: Option<InletProfile>,
    /// Velocities given on the Dirichlet nodes at the end of the step: the wall nodes, then
    /// the inlet's others.
    given: Vec<Point>,
    /// The same at the start of the step for the wall nodes (the velocity step is explicit in
    /// the wall), at the end for the inlet's.
    explicit: Vec<Point>,
    /// Mean pressures on the traction boundaries: the outlet, a pressure inlet, the ports.
    pressures: Vec<f64>,
    /// Robin–Neumann data per Dirichlet node: the wall's compliance and the pressure its
    /// velocity answers (0 on the inlet's nodes).
    robin_compliance: Vec<f64>,
    robin_pressure: Vec<f64>,
    /// Traction boundary of the first port.
    first_port: usize,
    /// Per wall node, its place among the Dirichlet nodes (None inside a port).
    wall_dirichlet: Vec<Option<usize>>,
    /// How many Dirichlet nodes are wall nodes (they come first).
    walls: usize,
    probes: Vec<Probe>,
    snapshots: Snapshots,
}

impl Fluid3dFmu {
    fn write_all_outputs(&self, v: &Vars, io: &mut Io) {
        let force = io.slice_mut(v.wall_force);
        for (k, d) in self.wall_dirichlet.iter().enumerate() {
            let r = d.map_or([0.0; 3], |d| self.ns.state.reaction[d]);
            for c in 0..3 {
                force[3 * k + c] = -r[c];
            }
        }
        let pressure = io.slice_mut(v.wall_pressure);
        for (k, &i) in self.shared.mesh.wall_nodes.iter().enumerate() {
            pressure[k] = self.ns.state.p[i];
        }
        // The fluid's Robin data for the wall: the force without the part that moves with
        // the node's own velocity (β u added back), and β.
        for (k, d) in self.wall_dirichlet.iter().enumerate() {
            let (beta, force) = match d {
                Some(d) => {
                    let (beta, r, i) = (self.ns.boundary_inertia[*d], self.ns.state.reaction[*d], self.ns.dirichlet_nodes()[*d]);
                    (beta, [0, 1, 2].map(|c| -r[c] + beta * self.ns.state.u[i][c]))
                }
                None => (0.0, [0.0; 3]),
            };
            io.set(v.robin_inertia.at(k), beta);
            for c in 0..3 {
                io.set(v.robin_force.at(3 * k + c), force[c]);
            }
        }
        io.set(v.outlet_flow, self.ns.traction_flux(0));
        for (k, &(_, flow)) in v.ports.iter().enumerate() {
            io.set(flow, self.ns.traction_flux(self.first_port + k));
        }
        match v.inlet {
            InletVars::Flow { pressure, .. } => io.set(pressure, self.ns.mean_pressure(&self.shared.mesh.inlet)),
            // The inlet is traction boundary 1, oriented outward.
            InletVars::Pressure { flow, .. } => io.set(flow, -self.ns.traction_flux(1)),
        }
        let state = &self.ns.state;
        for (k, probe) in self.probes.iter().enumerate() {
            io.set(v.probe_pressure[k], probe.section.mean(&state.p));
            io.set(v.probe_flow[k], probe.section.flux(&state.u));
            let (nodes, w) = probe.centre;
            let u: Point = [0, 1, 2].map(|c| (0..4).map(|j| w[j] * state.u[nodes[j]][c]).sum());
            io.set(v.probe_velocity[k], u[0] * probe.tangent[0] + u[1] * probe.tangent[1] + u[2] * probe.tangent[2]);
        }
    }

    fn snapshot(&self, k: u64) -> Result<(), ModelError> {
        let n = self.shared.mesh.nodes.len();
        let state = &self.ns.state;
        let velocity: Vec<f64> = state.u.iter().flatten().copied().collect();
        let mut force = vec![0.0; 3 * n];
        for (&i, d) in self.shared.mesh.wall_nodes.iter().zip(&self.wall_dirichlet) {
            if let Some(d) = d {
                for c in 0..3 {
                    force[3 * i + c] = -state.reaction[*d][c];
                }
            }
        }
        let fields = [
            Field { name: "velocity", components: 3, values: &velocity },
            Field { name: "pressure", components: 1, values: &state.p },
            Field { name: "wall_force", components: 3, values: &force },
        ];
        self.snapshots
            .write("fluid-3d", k, &self.shared.mesh.nodes, Cells::Tetrahedra(&self.shared.mesh.tets), &fields, &[])
            .map_err(|(path, e)| ModelError::Resource { path, message: format!("cannot write the snapshot: {e}") })
    }
}

impl Model for Fluid3dFmu {
    type Config = Fluid3dConfig;
    type Vars = Vars;
    type State = Fluid3dState;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "fluid-3d".into(),
            model_identifier: "fluid_3d".into(),
            description: "3D incompressible Navier-Stokes (P1-P1, BDF2) in a tube, the wall velocity given".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            provides_directional_derivative: false,
            default_experiment: Some((0.0, 0.05, 1e-3)),
        }
    }

    fn documentation() -> &'static str {
        "<p>Incompressible Navier&ndash;Stokes, <code>&rho;(&part;u/&part;t + u&middot;&nabla;u) &minus; &mu;&Delta;u + &nabla;p = 0</code>, \
         <code>&nabla;&middot;u = 0</code>, on a fixed tetrahedral mesh of a tube (the coupled momentum method's fluid: \
         small wall displacements, the wall velocity imposed on the wall nodes).</p>\
         <p>Incremental pressure correction, P1&ndash;P1, BDF2, SUPG and a consistent pressure stabilization, every linear solve O(n) (BiCGSTAB for the velocity, conjugate gradients with algebraic multigrid or a sparse Cholesky \
         for the pressure). The velocity step takes the wall velocity at the start of the step (with <code>wall_extrapolation</code> = 1, extrapolated to its end from the last two), the pressure step the one at its end: a step \
         repeated from the same state, as in coupling subiterations, redoes only the pressure step.</p>\
         <p>Inlet: the flow <code>inlet.flow</code> with a flat (0), parabolic (1) or Womersley (2) profile, scaled so that the discrete \
         flux is exactly the flow. The Womersley profile is that of <code>womersley_mean</code> plus one harmonic of frequency \
         <code>womersley_frequency</code>, whose phase comes from <code>inlet.flow</code> and <code>inlet.flow_rate</code>.</p>\
         <p>With <code>inlet = \"pressure\"</code> in the config the inlet is instead a traction boundary with the mean pressure \
         <code>inlet.pressure</code> (no backflow stabilization there), and <code>inlet.flow</code> is the flow that enters.</p>\
         <p>Outlet: the pressure <code>outlet.pressure</code> from a lumped model, as the traction &mu;&part;u/&part;n &minus; pn = &minus;P n, with \
         backflow stabilization &beta;&rho;(u&middot;n)<sub>&minus;</sub>u where flow enters (&beta; = <code>backflow</code>).</p>\
         <p><code>wall.force</code> is the consistent nodal force of the blood on each wall node: minus the residual of the node's momentum \
         equations with the solved fields. Its sum is the wall integral of the traction. At the two end rings it includes the node's share \
         of the inlet or outlet section.</p>\
         <p>With <code>snapshot_interval</code> &gt; 0 and <code>output_dir</code> set (the master sets it to the run directory), \
         VTU files of velocity, pressure and wall force are written there at that interval.</p>\
         <p>Robin&ndash;Neumann coupling: with a positive <code>wall.robin.compliance</code> C (the wall's d(u&middot;n)/dp) the wall's normal \
         velocity is <code>wall.velocity</code> + C (p &minus; <code>wall.robin.pressure</code>) in the pressure step, a Robin condition for the \
         pressure. For the wall the fluid reports <code>wall.robin.inertia</code>, the part &beta; of its force that moves against each wall node's \
         velocity, and <code>wall.robin.force</code>, the force with &beta; u added back. A converged coupling is the Dirichlet one.</p>"
    }

    fn load_config(text: &str, dir: Option<&Path>) -> Result<Fluid3dConfig, String> {
        Fluid3dConfig::load(text, dir)
    }

    fn declare(t: &mut VariableTable, config: &Fluid3dConfig) -> Vars {
        let mesh = &config.shared.mesh;
        let n = mesh.wall_nodes.len();
        let probes = config.probes.len();
        t.string_constant(mesh::shared::HASH_VARIABLE, &config.shared.hash, mesh::shared::HASH_DESCRIPTION);
        let wall_velocity = t.input_vec("wall.velocity", 3 * n, "cm/s", 0.0, "Wall velocity, x y z per wall node");
        let inlet = match config.keys.inlet {
            InletKind::Flow => InletVars::Flow {
                flow: t.input("inlet.flow", "cm3/s", 0.0, "Flow entering through the inlet"),
                flow_rate: t.input("inlet.flow_rate", "cm3/s2", 0.0, "dQ/dt of the inlet flow (Womersley profile only)"),
                pressure: t.output("inlet.pressure", "dyn/cm2", Feedthrough::None, "Mean pressure over the inlet"),
            },
            InletKind::Pressure => InletVars::Pressure {
                pressure: t.input("inlet.pressure", "dyn/cm2", 0.0, "Mean pressure on the inlet"),
                flow: t.output("inlet.flow", "cm3/s", Feedthrough::None, "Flow entering through the inlet"),
            },
        };
        Vars {
            config: config.clone(),
            wall_velocity,
            robin_pressure: t.input_vec("wall.robin.pressure", n, "dyn/cm2", 0.0, "The pressure the wall's velocity answers (Robin-Neumann coupling)"),
            robin_compliance: t.input_vec("wall.robin.compliance", n, "cm2.s/g", 0.0, "The wall's d(u.n)/dp (Robin-Neumann coupling); 0 keeps wall.velocity a Dirichlet condition"),
            wall_pressure: t.output_vec("wall.pressure", n, "dyn/cm2", Feedthrough::None, "Blood pressure on each wall node (end of step)"),
            robin_force: t.output_vec("wall.robin.force", 3 * n, "dyn", Feedthrough::None, "wall.force plus wall.robin.inertia times the node's velocity: the force without its part that moves with the wall (Robin-Neumann coupling)"),
            robin_inertia: t.output_vec("wall.robin.inertia", n, "g/s", Feedthrough::None, "How much of wall.force moves against each node's own velocity, rho a0/dt times its mass row (Robin-Neumann coupling)"),
            inlet,
            outlet_pressure: t.input("outlet.pressure", "dyn/cm2", 0.0, "Outlet pressure, from the lumped outlet"),
            wall_force: t.output_vec("wall.force", 3 * n, "dyn", Feedthrough::None, "Force of the blood on each wall node, x y z"),
            outlet_flow: t.output("outlet.flow", "cm3/s", Feedthrough::None, "Flow leaving through the outlet"),
            ports: config
                .shared
                .ports
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    let name = |q: &str| format!("port{}.{q}", k + 1);
                    (
                        t.input(&name("pressure"), "dyn/cm2", 0.0, &format!("Pressure at outlet port '{}', from its lumped outlet", p.name)),
                        t.output(&name("flow"), "cm3/s", Feedthrough::None, &format!("Flow leaving through outlet port '{}'", p.name)),
                    )
                })
                .collect(),
            probe_pressure: (1..=probes).map(|k| t.output(&format!("probe[{k}].pressure"), "dyn/cm2", Feedthrough::None, "Mean pressure over the probe's section")).collect(),
            probe_flow: (1..=probes).map(|k| t.output(&format!("probe[{k}].flow"), "cm3/s", Feedthrough::None, "Flow through the probe's section")).collect(),
            probe_velocity: (1..=probes).map(|k| t.output(&format!("probe[{k}].velocity"), "cm/s", Feedthrough::None, "Axial velocity at the section's centre")).collect(),
            rho: t.parameter("rho", "g/cm3", 1.06, Range::POSITIVE, "Blood density"),
            mu: t.parameter("mu", "P", 0.04, Range::POSITIVE, "Blood viscosity"),
            backflow: t.parameter("backflow", "", 0.2, Range::closed(0.0, 1.0), "Backflow stabilization coefficient beta at the outlet"),
            pressure_solver: t.integer_parameter("pressure_solver", 0, 0, 1, "0 = conjugate gradient with algebraic multigrid, 1 = sparse Cholesky factored once"),
            wall_extrapolation: t.integer_parameter(
                "wall_extrapolation",
                0,
                0,
                1,
                "Wall velocity of the velocity step: 0 = at the start of the step (first order); 1 = extrapolated to its end from the last two steps (second order; docs/fluid-3d.md)",
            ),
            profile: t.integer_parameter("inlet_profile", 1, 0, 2, "Inlet profile: 0 flat, 1 parabolic, 2 Womersley"),
            womersley_frequency: t.parameter("womersley_frequency", "1/s", 1.0, Range::POSITIVE, "Frequency of the flow's harmonic (inlet_profile = 2)"),
            womersley_mean: t.parameter("womersley_mean", "cm3/s", 0.0, Range::ANY, "Mean of the inlet flow (inlet_profile = 2)"),
            initial: t.integer_parameter("initial_state", 0, 0, 1, "0 = at rest, 1 = the inlet profile in every section"),
            initial_pressure: t.parameter("initial_pressure", "dyn/cm2", 0.0, Range::ANY, "Uniform pressure of the blood at rest at the start (balance it with the wall's prestress p0)"),
            snapshot_interval: t.parameter("snapshot_interval", "s", 0.0, Range::NON_NEGATIVE, "Time between VTU snapshots (0 = none)"),
            output_dir: t.string_parameter("output_dir", "", "Folder for VTU snapshots (the master sets its run directory)"),
        }
    }

    fn initialize(v: &Vars, io: &Io, _t0: f64, _ctx: &Context) -> Result<Self, ModelError> {
        let shared = v.config.shared.clone();
        let mesh = &shared.mesh;
        let (rho, mu) = (io.get(v.rho), io.get(v.mu));
        let profile = match io.integer(v.profile) {
            0 => Profile::Flat,
            1 => Profile::Parabolic,
            _ => Profile::Womersley { omega: 2.0 * std::f64::consts::PI * io.get(v.womersley_frequency), mean: io.get(v.womersley_mean), rho, mu },
        };
        // The wall nodes are Dirichlet nodes, except inside the outlet ports.
        let ports = shared.port_layout();
        let mut dirichlet = Vec::new();
        let wall_dirichlet: Vec<Option<usize>> = (0..mesh.wall_nodes.len())
            .map(|k| {
                (!ports.interior[k]).then(|| {
                    dirichlet.push(mesh.wall_nodes[k]);
                    dirichlet.len() - 1
                })
            })
            .collect();
        let walls = dirichlet.len();
        let (inlet, mut boundaries) = match v.inlet {
            InletVars::Flow { .. } => {
                let inlet = InletProfile::new(mesh, profile);
                dirichlet.extend(&inlet.nodes);
                (Some(inlet), Boundaries { dirichlet, traction: vec![mesh.outlet.clone()], ..Default::default() })
            }
            // Traction boundary 1, where flow is meant to enter.
            InletVars::Pressure { .. } => (None, Boundaries { dirichlet, traction: vec![mesh.outlet.clone(), mesh.inlet.clone()], inflow: vec![1] }),
        };
        let first_port = boundaries.traction.len();
        for k in 0..shared.ports.len() {
            boundaries.traction.push(shared.port_triangles(k));
        }
        let params = NsParams { rho, mu, backflow: io.get(v.backflow) };
        let backend = if io.integer(v.pressure_solver) == 1 { SpdBackend::Cholesky } else { SpdBackend::AmgCg };
        let mut ns = Projection::new(params, backend, mesh.nodes.clone(), mesh.tets.clone(), boundaries).map_err(ModelError::Numerical)?;
        // At rest under a uniform pressure p the consistent force on a Dirichlet node is
        // p ∫ φ n over its Dirichlet faces (the traction faces' load cancels the rest): the
        // initial reactions, so that the wall's first step starts in equilibrium with it.
        let p = io.get(v.initial_pressure);
        ns.state.p.iter_mut().for_each(|x| *x = p);
        let walls_and_inlet = mesh.wall.iter().zip(&ports.in_port).filter(|(_, &port)| !port).map(|(t, _)| t).chain(if inlet.is_some() { mesh.inlet.iter() } else { [].iter() });
        let mut position = vec![usize::MAX; mesh.nodes.len()];
        ns.dirichlet_nodes().iter().enumerate().for_each(|(d, &i)| position[i] = d);
        for t in walls_and_inlet {
            let av = crate::three_d::element::area_vector(t.map(|i| mesh.nodes[i]));
            for &i in t {
                if position[i] != usize::MAX {
                    (0..3).for_each(|c| ns.state.reaction[position[i]][c] -= p * av[c] / 3.0);
                }
            }
        }
        if let (1, Some(inlet), InletVars::Flow { flow, flow_rate, .. }) = (io.integer(v.initial), &inlet, v.inlet) {
            // The inlet's profile in every section (exact for a straight tube in steady or
            // Womersley flow): at each node off the wall, the speed of its distance from the
            // nearest station's centre, along that station's tangent.
            let (q, q_rate) = (io.get(flow), io.get(flow_rate));
            let on_wall = mesh.wall_position();
            for (i, &x) in mesh.nodes.iter().enumerate().filter(|(i, _)| on_wall[*i] == usize::MAX) {
                let Some(k) = mesh.nearest_station_to(x) else { break };
                let st = mesh.stations[k];
                let r = ((x[0] - st.centre[0]).powi(2) + (x[1] - st.centre[1]).powi(2) + (x[2] - st.centre[2]).powi(2)).sqrt() / inlet.radius();
                ns.state.u[i] = st.tangent.map(|d| d * inlet.speed_at(r, q, q_rate));
            }
        }
        let probes = v.config.probes.iter().map(|&s| Probe::new(mesh, s)).collect::<Result<Vec<_>, _>>().map_err(ModelError::Numerical)?;
        let snapshots = Snapshots::new(io.get(v.snapshot_interval), &io.string(v.output_dir))
            .map_err(|(path, e)| ModelError::Resource { path, message: format!("cannot create the snapshot folder: {e}") })?;
        let given = vec![[0.0; 3]; ns.dirichlet_nodes().len()];
        let explicit = given.clone();
        let (robin_compliance, robin_pressure) = (vec![0.0; given.len()], vec![0.0; given.len()]);
        let pressures = vec![p; first_port + v.ports.len()];
        let fmu = Fluid3dFmu {
            ns,
            inlet,
            given,
            explicit,
            pressures,
            robin_compliance,
            robin_pressure,
            first_port,
            wall_dirichlet,
            walls,
            probes,
            snapshots,
            shared,
        };
        if fmu.snapshots.on() {
            fmu.snapshot(0)?;
        }
        Ok(fmu)
    }

    fn write_outputs(&self, v: &Vars, io: &mut Io) {
        self.write_all_outputs(v, io);
    }

    fn do_step(&mut self, v: &Vars, io: &mut Io, step: Step) -> Result<(), ModelError> {
        let h = step.h;
        // Extrapolated from the state's last two wall velocities (a restored state brings its
        // own), so that a repeated step still reuses the velocity step.
        let extrapolate = io.integer(v.wall_extrapolation) == 1;
        for (k, d) in self.wall_dirichlet.iter().enumerate() {
            if let Some(d) = *d {
                self.given[d] = [0, 1, 2].map(|c| io.input_at(v.wall_velocity.at(3 * k + c), h));
                self.explicit[d] = match extrapolate {
                    true => self.ns.extrapolated_velocity(h, self.ns.dirichlet_nodes()[d]),
                    false => [0, 1, 2].map(|c| io.get(v.wall_velocity.at(3 * k + c))),
                };
            }
        }
        let n = self.walls;
        self.pressures[0] = io.input_at(v.outlet_pressure, h);
        for (k, &(pressure, _)) in v.ports.iter().enumerate() {
            self.pressures[self.first_port + k] = io.input_at(pressure, h);
        }
        match (v.inlet, &self.inlet) {
            (InletVars::Flow { flow, flow_rate, .. }, Some(profile)) => profile.velocities(io.input_at(flow, h), io.input_at(flow_rate, h), &mut self.given[n..]),
            (InletVars::Pressure { pressure, .. }, None) => self.pressures[1] = io.input_at(pressure, h),
            _ => unreachable!("the inlet's variables and profile are made together"),
        }
        self.explicit[n..].copy_from_slice(&self.given[n..]);
        for (k, d) in self.wall_dirichlet.iter().enumerate() {
            if let Some(d) = *d {
                self.robin_compliance[d] = io.input_at(v.robin_compliance.at(k), h);
                self.robin_pressure[d] = io.input_at(v.robin_pressure.at(k), h);
            }
        }
        self.ns.set_robin(&self.robin_compliance, &self.robin_pressure).map_err(|m| ModelError::Input { name: "wall.robin.compliance".into(), message: m })?;
        self.ns.step(h, &self.explicit, &self.given, &self.pressures).map_err(|e| ModelError::Numerical(format!("3D fluid at t = {}: {e}", step.tc + h)))?;
        self.write_all_outputs(v, io);
        if let Some(k) = self.snapshots.due(step.tc + h) {
            self.snapshot(k)?;
        }
        Ok(())
    }

    fn save(&self) -> Fluid3dState {
        Fluid3dState { ns: self.ns.state.clone(), snapshots: self.snapshots.written }
    }

    fn check_state(&self, s: &Fluid3dState) -> Result<(), ModelError> {
        let (now, ns) = (&self.ns.state, &s.ns);
        check_state_vector("u", ns.u.as_flattened(), 3 * now.u.len())?;
        check_state_vector("u_old", ns.u_old.as_flattened(), 3 * now.u_old.len())?;
        check_state_vector("p", &ns.p, now.p.len())?;
        check_state_vector("reaction", ns.reaction.as_flattened(), 3 * now.reaction.len())?;
        // A state saved before flows were kept has none: the step starts them afresh.
        if !ns.flows.is_empty() {
            check_state_vector("flows", &ns.flows, now.flows.len())?;
        }
        match ns.dt_old {
            Some(dt) if !(dt > 0.0 && dt.is_finite()) => Err(ModelError::State(format!("the last step length {dt} is not positive and finite"))),
            _ => Ok(()),
        }
    }

    fn restore(&mut self, s: &Fluid3dState) {
        self.ns.state.clone_from(&s.ns);
        self.snapshots.written = s.snapshots;
    }

    /// The mesh file, under the path the config names, and the wall as VTU for other tools.
    fn generated_resources(config: &Fluid3dConfig) -> Result<fmi::ResourceFiles, String> {
        Ok(config.resources())
    }
}
