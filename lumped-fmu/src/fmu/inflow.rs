//! The inflow waveform as an FMU: the seed's Fig. 3 half-sine, or a periodic table.

use fmi::model_description::table::{IntegerVar, Range, RealVar, StringVar, VariableTable};
use fmi::model_description::{Feedthrough, ModelInfo};
use fmi::{Context, Io, ModelError};

use super::source::Source;
use serde::{Deserialize, Serialize};

use crate::periodic::{parse_table, Interpolation, PeriodicSignal};
use crate::sources::HalfSineInflow;

#[derive(Clone)]
pub struct Vars {
    flow: RealVar,
    flow_rate: RealVar,
    cardiac_output: RealVar,
    heart_rate: RealVar,
    systolic_fraction: RealVar,
    mode: IntegerVar,
    mean: RealVar,
    amplitude: RealVar,
    frequency: RealVar,
    table: StringVar,
    interpolation: IntegerVar,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
enum Waveform {
    HalfSine(HalfSineInflow),
    /// mean + amplitude sin(2π f t).
    Sine { mean: f64, amplitude: f64, frequency: f64 },
    Table(PeriodicSignal),
}

pub struct Inflow {
    waveform: Waveform,
}

impl Inflow {
    fn flow(&self, t: f64) -> f64 {
        match &self.waveform {
            Waveform::HalfSine(w) => w.flow(t),
            Waveform::Sine { mean, amplitude, frequency } => mean + amplitude * (2.0 * std::f64::consts::PI * frequency * t).sin(),
            Waveform::Table(s) => s.eval(t).0,
        }
    }

    fn flow_rate(&self, t: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI;
        match &self.waveform {
            Waveform::HalfSine(h) => h.flow_rate(t),
            Waveform::Sine { amplitude, frequency, .. } => amplitude * w * frequency * (w * frequency * t).cos(),
            Waveform::Table(s) => s.eval(t).1,
        }
    }
}

impl Source for Inflow {
    type Vars = Vars;

    fn info() -> ModelInfo {
        super::model_info("inflow", "inflow", "Periodic inflow waveform: the seed's half-sine (5 L/min, 67 bpm, systole a third of the cycle) or a table", false, (0.0, 60.0 / 67.0 * 3.0, 1e-3))
    }

    fn documentation() -> &'static str {
        "<p>The flow entering the arterial tree at the aortic root, periodic.</p>\
         <p><b>mode = 0</b> (default): the seed's Fig. 3 waveform, a half-sine in systole and no flow in diastole, \
         <code>Q(t) = Q<sub>max</sub> sin(&pi; s/T<sub>s</sub>)</code> for s = t mod T &lt; T<sub>s</sub>, 0 otherwise, with \
         T = 60/heart_rate, T<sub>s</sub> = systolic_fraction &middot; T and Q<sub>max</sub> = cardiac_output &middot; &pi;/(2 &middot; systolic_fraction), \
         so that the mean flow is the cardiac output (5 L/min = 83.33 cm<sup>3</sup>/s, 67 beats per minute by default).</p>\
         <p><b>mode = 1</b>: a table from the CSV file <code>resources/&lt;table&gt;</code> with header <code>phase,flow</code>, \
         phase the fraction of the cycle in [0, 1), flow in cm<sup>3</sup>/s; interpolation 0 = linear, 1 = Fourier \
         (trigonometric interpolation, which needs equally spaced phases). The shipped <code>inflow.csv</code> is the \
         default half-sine sampled at 64 phases.</p>\
         <p><b>mode = 2</b>: a sinusoid, <code>Q = mean + amplitude sin(2&pi; frequency t)</code> (the inlet of the preCICE 1D elastic tube).</p>\
         <p>The outputs, the flow and its time derivative <code>flow_rate</code>, are evaluated exactly at each communication point; there is no integration error.</p>"
    }

    fn declare(t: &mut VariableTable) -> Vars {
        Vars {
            flow: t.output("flow", "cm3/s", Feedthrough::None, "Inflow at the communication point"),
            flow_rate: t.output("flow_rate", "cm3/s2", Feedthrough::None, "dQ/dt at the communication point (for a Womersley inlet profile)"),
            cardiac_output: t.parameter("cardiac_output", "cm3/s", 5000.0 / 60.0, Range::POSITIVE, "Mean flow over a cycle (mode 0)"),
            heart_rate: t.parameter("heart_rate", "", 67.0, Range::POSITIVE, "Heart rate in beats per minute; the period is 60/heart_rate s"),
            systolic_fraction: t.parameter(
                "systolic_fraction",
                "",
                1.0 / 3.0,
                Range { min: 0.0, max: 1.0, min_exclusive: true },
                "Fraction of the cycle in systole (mode 0)",
            ),
            mode: t.integer_parameter("mode", 0, 0, 2, "0 = half-sine waveform, 1 = periodic table from resources, 2 = sinusoid"),
            mean: t.parameter("mean", "cm3/s", 10.0, Range::ANY, "Mean flow of the sinusoid (mode 2)"),
            amplitude: t.parameter("amplitude", "cm3/s", 3.0, Range::ANY, "Amplitude of the sinusoid (mode 2)"),
            frequency: t.parameter("frequency", "1/s", 5.0, Range::POSITIVE, "Frequency of the sinusoid (mode 2)"),
            table: t.string_parameter("table", "inflow.csv", "Table file in the FMU's resources folder (mode 1), header phase,flow"),
            interpolation: t.integer_parameter("interpolation", 0, 0, 1, "Table interpolation: 0 = linear, 1 = Fourier"),
        }
    }

    fn build(v: &Vars, io: &Io, ctx: &Context) -> Result<Self, ModelError> {
        let rate = io.get(v.heart_rate);
        let waveform = if io.integer(v.mode) == 0 {
            Waveform::HalfSine(HalfSineInflow::new(io.get(v.cardiac_output), rate, io.get(v.systolic_fraction)))
        } else if io.integer(v.mode) == 2 {
            Waveform::Sine { mean: io.get(v.mean), amplitude: io.get(v.amplitude), frequency: io.get(v.frequency) }
        } else {
            let (path, text) = ctx.read_resource(io.string(v.table))?;
            let table = parse_table(&path, &text, &["phase", "flow"])?;
            let kind = Interpolation::from_code(io.integer(v.interpolation));
            Waveform::Table(PeriodicSignal::new(60.0 / rate, kind, &table.phase, &table.values[0], &path)?)
        };
        Ok(Inflow { waveform })
    }

    fn write(&self, v: &Vars, t: f64, io: &mut Io) {
        io.set(v.flow, self.flow(t));
        io.set(v.flow_rate, self.flow_rate(t));
    }
}
