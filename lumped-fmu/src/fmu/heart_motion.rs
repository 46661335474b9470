//! Heart motion as an FMU: the rigid motion of the aortic-root ring from a table of phases
//! over one cardiac cycle (seed, equation (10) and section 3.2.2).

use fmi::model_description::table::{IntegerVar, Range, RealVec, StringVar, VariableTable};
use fmi::model_description::{Feedthrough, ModelInfo};
use fmi::{Context, Io, ModelError};

use super::source::Source;

use crate::periodic::{parse_table, Interpolation, PeriodicSignal};

const COLUMNS: [&str; 7] = ["phase", "tx", "ty", "tz", "rx", "ry", "rz"];

#[derive(Clone)]
pub struct Vars {
    translation: RealVec,
    rotation: RealVec,
    translation_rate: RealVec,
    rotation_rate: RealVec,
    center_now: RealVec,
    period: fmi::model_description::table::RealVar,
    center: RealVec,
    interpolation: IntegerVar,
    table: StringVar,
}

pub struct HeartMotion {
    /// tx, ty, tz, rx, ry, rz.
    signals: Vec<PeriodicSignal>,
    center: [f64; 3],
}

impl Source for HeartMotion {
    type Vars = Vars;

    fn info() -> ModelInfo {
        super::model_info("heart-motion", "heart_motion", "Rigid motion of the aortic-root ring from a periodic table of phases (translation, rotation vector, rates)", false, (0.0, 60.0 / 67.0, 1e-3))
    }

    fn documentation() -> &'static str {
        "<p>The heart pulls the aortic root along an approximately rigid motion (seed, section 3.2.2). This component \
         gives that motion from a table of phases over one cycle, periodic in time: the translation T(t) of the rotation \
         centre and the rotation vector &theta;(t) (axis times angle, rad), with their time derivatives. A wall point at \
         reference position X is pulled towards</p>\
         <p><code>y<sub>b</sub>(X, t) = T(t) + (R(&theta;(t)) &minus; I)(X &minus; c)</code>,</p>\
         <p>with c the rotation centre (parameter <code>center</code>), through the Robin condition \
         <code>&sigma; n = &minus;k<sub>s</sub>(y &minus; y<sub>b</sub>)</code> (seed, equation (10)). The output \
         <code>root.center</code> is the current centre c + T(t), so that a consumer can recover c without sharing the parameter. \
         <code>root.rotation_rate</code> is d&theta;/dt, the derivative of the rotation vector.</p>\
         <p>The table is the CSV file <code>resources/&lt;table&gt;</code> with header <code>phase,tx,ty,tz,rx,ry,rz</code>, \
         phase the fraction of the cycle in [0, 1). Interpolation 1 (default) is Fourier (trigonometric interpolation through \
         equally spaced phases: smooth rates), 0 is linear (rates are the slopes of the segments). The shipped \
         <code>heart-motion.csv</code> has ten phases, as cardiac-gated CT gives; its numbers are <b>illustrative</b>, \
         a smooth loop of about 1 cm and a few degrees, the size the seed reports, not measured data.</p>"
    }

    fn declare(t: &mut VariableTable) -> Vars {
        Vars {
            translation: t.output_vec("root.translation", 3, "cm", Feedthrough::None, "Translation of the rotation centre"),
            rotation: t.output_vec("root.rotation", 3, "rad", Feedthrough::None, "Rotation vector (axis times angle)"),
            translation_rate: t.output_vec("root.translation_rate", 3, "cm/s", Feedthrough::None, "Time derivative of root.translation"),
            rotation_rate: t.output_vec("root.rotation_rate", 3, "rad/s", Feedthrough::None, "Time derivative of root.rotation"),
            center_now: t.output_vec("root.center", 3, "cm", Feedthrough::None, "Current position of the rotation centre, center + translation"),
            period: t.parameter("period", "s", 60.0 / 67.0, Range::POSITIVE, "Cardiac period"),
            center: t.parameter_vec("center", &[0.0; 3], "cm", Range::ANY, "Rotation centre in the reference configuration"),
            interpolation: t.integer_parameter("interpolation", 1, 0, 1, "0 = linear, 1 = Fourier"),
            table: t.string_parameter("table", "heart-motion.csv", "Table file in the FMU's resources folder, header phase,tx,ty,tz,rx,ry,rz"),
        }
    }

    fn build(v: &Vars, io: &Io, ctx: &Context) -> Result<Self, ModelError> {
        let (path, text) = ctx.read_resource(io.string(v.table))?;
        let table = parse_table(&path, &text, &COLUMNS)?;
        let kind = Interpolation::from_code(io.integer(v.interpolation));
        let period = io.get(v.period);
        let signals = table
            .values
            .iter()
            .map(|column| PeriodicSignal::new(period, kind, &table.phase, column, &path))
            .collect::<Result<Vec<_>, _>>()?;
        let c = io.slice(v.center);
        Ok(HeartMotion { signals, center: [c[0], c[1], c[2]] })
    }

    fn write(&self, v: &Vars, t: f64, io: &mut Io) {
        for (k, s) in self.signals.iter().enumerate() {
            let (value, rate) = s.eval(t);
            let (out, out_rate) = if k < 3 { (v.translation, v.translation_rate) } else { (v.rotation, v.rotation_rate) };
            io.set(out.at(k % 3), value);
            io.set(out_rate.at(k % 3), rate);
            if k < 3 {
                io.set(v.center_now.at(k), self.center[k] + value);
            }
        }
    }
}
