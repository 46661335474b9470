//! A branching point of a network of 1D vessels: what enters from the parent vessel and does
//! not go on into the daughter trunk leaves through the side branch.
//!
//! The junction carries mass conservation only. Pressure continuity is made by the scene's
//! connections: the branch's outlet model gives the junction pressure to both the parent's
//! outlet and the daughter's (pressure) inlet.

use fmi::model_description::table::{RealVar, VariableTable};
use fmi::model_description::{Feedthrough, ModelInfo};
use fmi::{Context, Io, Model, ModelError, Step};

#[derive(Clone)]
pub struct Vars {
    inflow: RealVar,
    outflow: RealVar,
    branch: RealVar,
}

/// Stateless: the branch flow is an algebraic function of the two vessel flows.
pub struct JunctionFmu;

impl JunctionFmu {
    fn write(v: &Vars, io: &mut Io) {
        let branch = io.get(v.inflow) - io.get(v.outflow);
        io.set(v.branch, branch);
    }
}

impl Model for JunctionFmu {
    type Config = fmi::NoConfig;
    type Vars = Vars;
    type State = ();

    fn info() -> ModelInfo {
        super::model_info("junction", "junction", "A branching point of 1D vessels: the side branch takes the flow the trunk does not carry on", true, (0.0, 1.0, 1e-3))
    }

    fn documentation() -> &'static str {
        "<p>Mass conservation at a branching point of 1D vessels: <code>branch.flow = inflow &minus; outflow</code>, \
         with <code>inflow</code> the parent vessel's outlet flow and <code>outflow</code> the daughter trunk's inlet flow. \
         No state and no loss: the pressure is continuous through the point, which the scene makes by connecting the \
         branch outlet model's pressure to the parent's outlet and to the daughter's inlet (pressure mode).</p>"
    }

    fn declare(t: &mut VariableTable, _: &fmi::NoConfig) -> Vars {
        let inflow = t.input(
            "inflow",
            "cm3/s",
            0.0,
            "Flow arriving from the parent vessel (its outlet flow)",
        );
        let outflow = t.input(
            "outflow",
            "cm3/s",
            0.0,
            "Flow going on into the daughter trunk (its inlet flow)",
        );
        let depends = Feedthrough::On(vec!["inflow".into(), "outflow".into()]);
        let branch = t.output(
            "branch.flow",
            "cm3/s",
            depends,
            "Flow leaving through the side branch",
        );
        Vars {
            inflow,
            outflow,
            branch,
        }
    }

    fn initialize(_: &Vars, _: &Io, _: f64, _: &Context) -> Result<Self, ModelError> {
        Ok(JunctionFmu)
    }

    fn write_outputs(&self, v: &Vars, io: &mut Io) {
        Self::write(v, io);
    }

    fn do_step(&mut self, v: &Vars, io: &mut Io, step: Step) -> Result<(), ModelError> {
        // The outputs at tc + h: the inputs' values there.
        let branch = io.input_at(v.inflow, step.h) - io.input_at(v.outflow, step.h);
        io.set(v.branch, branch);
        Ok(())
    }

    fn save(&self) {}

    fn restore(&mut self, _: &()) {}

    fn directional_derivative(
        &self,
        v: &Vars,
        _: &Io,
        unknown: RealVar,
        known: RealVar,
    ) -> Result<f64, ModelError> {
        if unknown != v.branch {
            return Err(ModelError::Unsupported(format!(
                "the only output is 'branch.flow' (Real {})",
                v.branch.0
            )));
        }
        match known {
            k if k == v.inflow => Ok(1.0),
            k if k == v.outflow => Ok(-1.0),
            k => Err(ModelError::Unsupported(format!(
                "Real {} is not an input of the junction",
                k.0
            ))),
        }
    }
}
