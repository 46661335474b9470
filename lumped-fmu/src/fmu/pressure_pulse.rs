//! The pressure pulse of the tube benchmark as an FMU.

use fmi::model_description::table::{IntegerVar, Range, RealVar, VariableTable};
use fmi::model_description::{Feedthrough, ModelInfo};
use fmi::{Context, Io, ModelError};

use super::source::Source;

use crate::sources::{PressurePulse, PulseShape};

#[derive(Clone)]
pub struct Vars {
    pressure: RealVar,
    amplitude: RealVar,
    duration: RealVar,
    onset: RealVar,
    shape: IntegerVar,
}

pub struct Pulse {
    pulse: PressurePulse,
}

impl Source for Pulse {
    type Vars = Vars;

    fn info() -> ModelInfo {
        super::model_info("pressure-pulse", "pressure_pulse", "A pressure held for a given time then released (default 1.3332e4 dyn/cm2 for 3 ms)", false, (0.0, 0.02, 1e-4))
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

    fn build(v: &Vars, io: &Io, _ctx: &Context) -> Result<Self, ModelError> {
        let shape = if io.integer(v.shape) == 1 { PulseShape::Cosine } else { PulseShape::Rectangular };
        let pulse = PressurePulse { amplitude: io.get(v.amplitude), duration: io.get(v.duration), onset: io.get(v.onset), shape };
        Ok(Pulse { pulse })
    }

    fn write(&self, v: &Vars, t: f64, io: &mut Io) {
        io.set(v.pressure, self.pulse.pressure(t));
    }
}
