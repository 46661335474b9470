//! The 1D fluid as an FMU. Its config (resources/config.toml) fixes the axial grid, which must
//! be the wall's, and the probes.
//!
//! Inputs: `wall.area[N]`, `inlet.flow` or `inlet.pressure` (parameter `inlet_mode`),
//! `outlet.pressure` and `outlet.dP_dQ`; for Robin–Neumann coupling `wall.robin.pressure[N]`
//! and `wall.robin.compliance[N]` (`one_d_robin`; with no compliance the area is Dirichlet). Outputs: `wall.pressure[N]`, `outlet.flow`, `inflow`,
//! `volume`, `probe[k].pressure`, `probe[k].flow`.

use fmi::model_description::table::{Feedthrough, IntegerVar, Range, RealVar, RealVec, VariableTable};
use fmi::model_description::ModelInfo;
use fmi::{check_state_vector, Context, Io, Model, ModelError, Step};

use crate::one_d::{Fluid1d, FluidParams, FluidState, Inlet, Outlet};
use crate::one_d_robin::RobinWall;

/// The packaging of the 1D fluid: the axial grid (the wall's nodes) and the probes.
pub type Fluid1dConfig = mesh::axial::AxialGrid;

#[derive(Clone)]
pub struct Vars {
    config: Fluid1dConfig,
    area: RealVec,
    robin_pressure: RealVec,
    robin_compliance: RealVec,
    inlet_flow: RealVar,
    inlet_pressure: RealVar,
    outlet_pressure: RealVar,
    outlet_dp_dq: RealVar,
    pressure: RealVec,
    outlet_flow: RealVar,
    inflow: RealVar,
    volume: RealVar,
    probe_pressure: Vec<RealVar>,
    probe_flow: Vec<RealVar>,
    rho: RealVar,
    alpha: RealVar,
    k_r: RealVar,
    theta: RealVar,
    inlet_mode: IntegerVar,
    outlet_robin: IntegerVar,
    initial_pressure: RealVar,
}

pub struct Fluid1dFmu {
    fluid: Fluid1d,
    a0: Vec<f64>,
    a1: Vec<f64>,
    /// The wall's Robin data at the end of the step: its area, the pressure it answers and
    /// ∂A/∂p.
    robin: [Vec<f64>; 3],
    pressure_inlet: bool,
    outlet_robin: bool,
}

impl Model for Fluid1dFmu {
    type Config = Fluid1dConfig;
    type Vars = Vars;
    type State = FluidState;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "fluid-1d".into(),
            model_identifier: "fluid_1d".into(),
            description: "1D blood flow in a tube whose lumen area the wall gives".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            provides_directional_derivative: false,
            default_experiment: Some((0.0, 0.02, 1e-4)),
        }
    }

    fn documentation() -> &'static str {
        "<p>The area&ndash;flow equations with the wall area given by the wall component (the partitioned 1D model):</p>\
         <p><code>&part;A/&part;t + &part;Q/&part;z = 0</code>, &nbsp; <code>&part;Q/&part;t + &part;(&alpha;Q<sup>2</sup>/A)/&part;z + (A/&rho;) &part;p/&part;z = &minus;K<sub>R</sub> Q/A</code>.</p>\
         <p>Staggered grid (pressures on the wall's nodes, flows on the faces between them and at both ends), the mid-point rule in time: \
         second order in space and time. Given the wall's area at both ends of a step, continuity fixes every face flow up to the inlet's, \
         so the volume balance holds to round-off; momentum gives the pressure drops. With <code>inlet_mode</code> = 0 the inlet flow is \
         prescribed (<code>inlet.flow</code>); with 1 the inlet pressure (<code>inlet.pressure</code>) and the inlet flow is solved for. \
         The outlet pressure comes from a lumped outlet; with <code>outlet_robin</code> = 1 the fluid corrects a held outlet pressure with \
         <code>outlet.dP_dQ</code>, P(tc+h) = P + dP/dQ (Q<sub>out</sub>(tc+h) &minus; Q<sub>out</sub>(tc)), which is exact for a resistance.</p>\
         <p>Robin&ndash;Neumann coupling: with a positive <code>wall.robin.compliance</code> C (the wall's dA/dp) the area is taken as \
         A = <code>wall.area</code> + C (p &minus; <code>wall.robin.pressure</code>) at the end of the step, and the step is Newton's method on \
         the flows and pressures; a converged coupling iterate is the Dirichlet solution.</p>\
         <p>Time: the &theta;-scheme (<code>theta</code> = 0.5, the default, is the mid-point rule; 1 is implicit Euler, for a wall without inertia). \
         <code>wall.pressure</code> at the end of a step is the value whose &theta;-average with p(tc) is the step's pressure p&#772; \
         (2p&#772; &minus; p(tc) for the mid-point rule), so that a mid-point wall sees p&#772;. \
         The probes report p&#772; and the end-of-step flow.</p>"
    }

    fn declare(t: &mut VariableTable, config: &Fluid1dConfig) -> Vars {
        let n = config.nodes;
        let d = FluidParams::default();
        let area0 = std::f64::consts::PI * 0.25;
        let area = t.input_vec("wall.area", n, "cm2", area0, "Lumen area at each node, from the wall");
        let robin_pressure = t.input_vec("wall.robin.pressure", n, "dyn/cm2", 0.0, "The pressure the wall's area answers (Robin-Neumann coupling)");
        let robin_compliance = t.input_vec("wall.robin.compliance", n, "cm4/dyn", 0.0, "The wall's dA/dp there (Robin-Neumann coupling); 0 makes wall.area a Dirichlet condition");
        let inlet_flow = t.input("inlet.flow", "cm3/s", 0.0, "Inlet flow (inlet_mode = 0)");
        let inlet_pressure = t.input("inlet.pressure", "dyn/cm2", 0.0, "Inlet pressure (inlet_mode = 1)");
        let outlet_pressure = t.input("outlet.pressure", "dyn/cm2", 0.0, "Outlet pressure, from the lumped outlet");
        let outlet_dp_dq = t.input("outlet.dP_dQ", "dyn.s/cm5", 0.0, "The outlet's dP/dQ (used when outlet_robin = 1)");
        let pressure = t.output_vec("wall.pressure", n, "dyn/cm2", Feedthrough::None, "Pressure on the wall at each node (end of step)");
        let outlet_flow = t.output("outlet.flow", "cm3/s", Feedthrough::None, "Flow leaving through the outlet");
        let inflow = t.output("inflow", "cm3/s", Feedthrough::None, "Flow entering through the inlet");
        let volume = t.output("volume", "cm3", Feedthrough::None, "Volume of blood in the tube");
        let probe_pressure = (1..=config.probes.len()).map(|k| t.output(&format!("probe[{k}].pressure"), "dyn/cm2", Feedthrough::None, "Mid-step pressure at the probe")).collect();
        let probe_flow = (1..=config.probes.len()).map(|k| t.output(&format!("probe[{k}].flow"), "cm3/s", Feedthrough::None, "Flow at the probe")).collect();
        Vars {
            config: config.clone(),
            area,
            robin_pressure,
            robin_compliance,
            inlet_flow,
            inlet_pressure,
            outlet_pressure,
            outlet_dp_dq,
            pressure,
            outlet_flow,
            inflow,
            volume,
            probe_pressure,
            probe_flow,
            rho: t.parameter("rho", "g/cm3", d.rho, Range::POSITIVE, "Blood density"),
            alpha: t.parameter("alpha", "", d.alpha, Range::POSITIVE, "Momentum-flux correction (1 flat profile, 4/3 Poiseuille)"),
            k_r: t.parameter("K_R", "cm2/s", d.k_r, Range::NON_NEGATIVE, "Friction coefficient, 8 pi mu/rho for a Poiseuille profile"),
            theta: t.parameter("theta", "", d.theta, Range::closed(0.5, 1.0), "Time weighting: 0.5 mid-point rule (second order), 1 implicit Euler"),
            inlet_mode: t.integer_parameter("inlet_mode", 1, 0, 1, "0 = prescribed inlet flow, 1 = prescribed inlet pressure"),
            outlet_robin: t.integer_parameter("outlet_robin", 1, 0, 1, "1 = correct the outlet pressure with outlet.dP_dQ"),
            initial_pressure: t.parameter("initial_pressure", "dyn/cm2", 0.0, Range::ANY, "Uniform pressure of the blood at rest at the start (balance it with the wall's p0)"),
        }
    }

    fn initialize(v: &Vars, io: &Io, _t0: f64, _ctx: &Context) -> Result<Self, ModelError> {
        let c = &v.config;
        let params = FluidParams { rho: io.get(v.rho), alpha: io.get(v.alpha), k_r: io.get(v.k_r), theta: io.get(v.theta) };
        let mut fluid = Fluid1d::new(params, c);
        let pressure_inlet = io.integer(v.inlet_mode) == 1;
        // At rest: the flow the inlet gives, at the initial pressure. The outlet's pressure is not
        // known here (inputs keep their start values until the master has exchanged them), and a
        // wrong p(t0) would stay as an odd-even oscillation of the end-of-step wall pressure.
        if !pressure_inlet {
            fluid.state.q.iter_mut().for_each(|q| *q = io.get(v.inlet_flow));
        }
        let p = io.get(v.initial_pressure);
        fluid.state.p.iter_mut().for_each(|x| *x = p);
        fluid.state.p_mid.iter_mut().for_each(|x| *x = p);
        Ok(Fluid1dFmu { fluid, a0: vec![0.0; c.nodes], a1: vec![0.0; c.nodes], robin: std::array::from_fn(|_| vec![0.0; c.nodes]), pressure_inlet, outlet_robin: io.integer(v.outlet_robin) == 1 })
    }

    fn write_outputs(&self, v: &Vars, io: &mut Io) {
        let n = self.fluid.nodes();
        io.slice_mut(v.pressure).copy_from_slice(&self.fluid.state.p);
        io.set(v.outlet_flow, self.fluid.state.q[n]);
        io.set(v.inflow, self.fluid.state.q[0]);
        let area: Vec<f64> = io.slice(v.area).to_vec();
        io.set(v.volume, self.fluid.volume(&area));
        for (k, &z) in v.config.probes.iter().enumerate() {
            io.set(v.probe_pressure[k], self.fluid.pressure_at(z));
            io.set(v.probe_flow[k], self.fluid.flow_at(z));
        }
    }

    fn do_step(&mut self, v: &Vars, io: &mut Io, step: Step) -> Result<(), ModelError> {
        let h = step.h;
        for i in 0..self.fluid.nodes() {
            self.a0[i] = io.input_at(v.area.at(i), 0.0);
            self.a1[i] = io.input_at(v.area.at(i), h);
        }
        let inlet = if self.pressure_inlet {
            Inlet::Pressure { start: io.input_at(v.inlet_pressure, 0.0), end: io.input_at(v.inlet_pressure, h) }
        } else {
            Inlet::Flow { start: io.input_at(v.inlet_flow, 0.0), end: io.input_at(v.inlet_flow, h) }
        };
        let outlet = Outlet {
            start: io.input_at(v.outlet_pressure, 0.0),
            end: io.input_at(v.outlet_pressure, h),
            dp_dq: if self.outlet_robin { io.get(v.outlet_dp_dq) } else { 0.0 },
        };
        let n = self.fluid.nodes();
        let [area, pressure, compliance] = &mut self.robin;
        for i in 0..n {
            compliance[i] = io.input_at(v.robin_compliance.at(i), h);
            pressure[i] = io.input_at(v.robin_pressure.at(i), h);
        }
        if compliance.iter().any(|&c| c > 0.0) {
            area.clone_from(&self.a1);
            let wall = RobinWall { area, pressure, compliance };
            self.fluid.step_robin(&self.a0, wall, inlet, outlet, h, &mut self.a1).map_err(ModelError::Numerical)?;
        } else {
            self.fluid.step(&self.a0, &self.a1, inlet, outlet, h).map_err(ModelError::Numerical)?;
        }
        io.slice_mut(v.pressure).copy_from_slice(&self.fluid.state.p);
        io.set(v.outlet_flow, self.fluid.state.q[n]);
        io.set(v.inflow, self.fluid.state.q[0]);
        io.set(v.volume, self.fluid.volume(&self.a1));
        for (k, &z) in v.config.probes.iter().enumerate() {
            io.set(v.probe_pressure[k], self.fluid.pressure_at(z));
            io.set(v.probe_flow[k], self.fluid.flow_at(z));
        }
        Ok(())
    }

    fn save(&self) -> FluidState {
        self.fluid.state.clone()
    }

    fn check_state(&self, s: &FluidState) -> Result<(), ModelError> {
        let now = &self.fluid.state;
        check_state_vector("q", &s.q, now.q.len())?;
        check_state_vector("p", &s.p, now.p.len())?;
        check_state_vector("p_mid", &s.p_mid, now.p_mid.len())
    }

    fn restore(&mut self, s: &FluidState) {
        self.fluid.state.clone_from(s);
    }
}
