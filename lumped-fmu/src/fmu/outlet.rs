//! One FMI adapter for every outlet model: input `flow`, outputs `pressure` and `dP_dQ`.
//! Each outlet says which parameters it has and how it steps; this file does the rest.

use fmi::model_description::table::{Feedthrough, RealVar, VariableTable};
use fmi::model_description::ModelInfo;
use fmi::{Context, Io, Model, ModelError, Step};
use serde::{de::DeserializeOwned, Serialize};

/// What an outlet model provides to the shared adapter.
pub trait Outlet: Clone + Serialize + DeserializeOwned + Send + 'static {
    /// Handles of the model's own parameters.
    type Params: Clone + Send + 'static;
    fn info() -> ModelInfo;
    fn documentation() -> &'static str;
    fn declare_parameters(t: &mut VariableTable) -> Self::Params;
    /// Build from checked parameters; `q_start` is the flow at the start time.
    fn build(p: &Self::Params, io: &Io, q_start: f64) -> Result<Self, ModelError>;
    /// Pressure for a flow `q` at the current state.
    fn pressure(&self, q: f64) -> f64;
    /// Advance over h with the flow linear from q0 to q1.
    fn step(&mut self, q0: f64, q1: f64, h: f64);
    /// ∂P(tc + h)/∂Q(tc + h) of the step map.
    fn dp_dq(&self, h: f64) -> f64;
    /// ∂P/∂Q at a fixed state: the direct feedthrough (the h → 0 limit of `dp_dq`).
    fn feedthrough(&self) -> f64;
    /// Whether the pressure depends on the flow directly (declared in ModelStructure).
    const DIRECT_FEEDTHROUGH: bool;
}

#[derive(Clone)]
pub struct OutletVars<P> {
    flow: RealVar,
    pressure: RealVar,
    dp_dq: RealVar,
    params: P,
}

/// The FMU of an outlet model.
pub struct OutletFmu<O: Outlet> {
    outlet: O,
    /// Length of the last step; `None` before the first.
    last_h: Option<f64>,
}

impl<O: Outlet> Model for OutletFmu<O> {
    type Config = fmi::NoConfig;
    type Vars = OutletVars<O::Params>;
    type State = (O, Option<f64>);

    fn info() -> ModelInfo {
        O::info()
    }

    fn documentation() -> &'static str {
        O::documentation()
    }

    fn declare(t: &mut VariableTable, _: &fmi::NoConfig) -> Self::Vars {
        let flow = t.input("flow", "cm3/s", 0.0, "Flow entering the outlet (positive leaving the upstream domain)");
        let depends = if O::DIRECT_FEEDTHROUGH { Feedthrough::On(vec!["flow".into()]) } else { Feedthrough::None };
        let pressure = t.output("pressure", "dyn/cm2", depends, "Pressure at the outlet");
        let dp_dq = t.output(
            "dP_dQ",
            "dyn.s/cm5",
            Feedthrough::None,
            "Derivative of the last step's map: d pressure(tc+h) / d flow(tc+h); before the first step its h -> 0 limit",
        );
        let params = O::declare_parameters(t);
        OutletVars { flow, pressure, dp_dq, params }
    }

    fn initialize(vars: &Self::Vars, io: &Io, _t0: f64, _ctx: &Context) -> Result<Self, ModelError> {
        Ok(OutletFmu { outlet: O::build(&vars.params, io, io.get(vars.flow))?, last_h: None })
    }

    fn write_outputs(&self, vars: &Self::Vars, io: &mut Io) {
        let q = io.get(vars.flow);
        io.set(vars.pressure, self.outlet.pressure(q));
        let d = match self.last_h {
            Some(h) => self.outlet.dp_dq(h),
            None => self.outlet.feedthrough(),
        };
        io.set(vars.dp_dq, d);
    }

    fn do_step(&mut self, vars: &Self::Vars, io: &mut Io, step: Step) -> Result<(), ModelError> {
        let (q0, q1) = (io.input_at(vars.flow, 0.0), io.input_at(vars.flow, step.h));
        self.outlet.step(q0, q1, step.h);
        self.last_h = Some(step.h);
        io.set(vars.pressure, self.outlet.pressure(q1));
        io.set(vars.dp_dq, self.outlet.dp_dq(step.h));
        Ok(())
    }

    fn save(&self) -> Self::State {
        (self.outlet.clone(), self.last_h)
    }

    fn restore(&mut self, state: &Self::State) {
        self.outlet = state.0.clone();
        self.last_h = state.1;
    }

    fn directional_derivative(&self, vars: &Self::Vars, _io: &Io, unknown: RealVar, known: RealVar) -> Result<f64, ModelError> {
        if known != vars.flow {
            return Err(ModelError::Unsupported(format!("the only input is 'flow' (Real {})", vars.flow.0)));
        }
        if unknown == vars.pressure {
            Ok(self.outlet.feedthrough())
        } else {
            // dP_dQ is a property of the last step, not a function of the current flow.
            Ok(0.0)
        }
    }
}
