//! The pressure pulse of the tube benchmark as an FMU.

use fmi::model_description::table::{IntegerVar, Range, RealVar, VariableTable};
use fmi::model_description::{Feedthrough, ModelInfo};
use fmi::{Context, Io, Model, ModelError, Step};

use crate::sources::{PressurePulse, PulseShape};

#[derive(Clone)]
pub struct Vars {
    pressure: RealVar,
    amplitude: RealVar,
    duration: RealVar,
    onset: RealVar,
    shape: IntegerVar,
}

pub struct PressurePulseFmu {
    pulse: PressurePulse,
    t: f64,
}

impl Model for PressurePulseFmu {
    type Vars = Vars;
    type State = f64;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "pressure-pulse".into(),
            model_identifier: "pressure_pulse".into(),
            description: "A pressure held for a given time then released (default 1.3332e4 dyn/cm2 for 3 ms)".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            provides_directional_derivative: false,
            default_experiment: Some((0.0, 0.02, 1e-4)),
        }
    }

    fn documentation() -> &'static str {
        "<p>The inlet pressure of the pressure-wave tube benchmark: <code>P = amplitude</code> for \
         onset &le; t &lt; onset + duration and 0 otherwise (shape 0, default 1.3332e4 dyn/cm<sup>2</sup> = 10 mmHg for 3 ms). \
         Shape 1 is the smooth raised cosine of the same duration, \
         <code>P = amplitude (1 &minus; cos(2&pi; s/duration))/2</code>, s = t &minus; onset, which has no jumps.</p>\
         <p>The output is evaluated exactly at each communication point.</p>"
    }

    fn declare(t: &mut VariableTable) -> Vars {
        Vars {
            pressure: t.output("pressure", "dyn/cm2", Feedthrough::None, "Pressure at the communication point"),
            amplitude: t.parameter("amplitude", "dyn/cm2", 1.3332e4, Range::ANY, "Pressure while the pulse is on"),
            duration: t.parameter("duration", "s", 3e-3, Range::POSITIVE, "How long the pulse lasts"),
            onset: t.parameter("onset", "s", 0.0, Range::ANY, "Time the pulse starts"),
            shape: t.integer_parameter("shape", 0, 0, 1, "0 = rectangular (held, then released), 1 = raised cosine"),
        }
    }

    fn initialize(v: &Vars, io: &Io, t0: f64, _ctx: &Context) -> Result<Self, ModelError> {
        let shape = if io.integer(v.shape) == 1 { PulseShape::Cosine } else { PulseShape::Rectangular };
        let pulse = PressurePulse { amplitude: io.get(v.amplitude), duration: io.get(v.duration), onset: io.get(v.onset), shape };
        Ok(PressurePulseFmu { pulse, t: t0 })
    }

    fn write_outputs(&self, v: &Vars, io: &mut Io) {
        io.set(v.pressure, self.pulse.pressure(self.t));
    }

    fn do_step(&mut self, v: &Vars, io: &mut Io, step: Step) -> Result<(), ModelError> {
        self.t = step.tc + step.h;
        self.write_outputs(v, io);
        Ok(())
    }

    fn save(&self) -> f64 {
        self.t
    }

    fn restore(&mut self, t: &f64) {
        self.t = *t;
    }
}
