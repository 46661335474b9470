//! A test component for the master's coupling: y = A u + b + g s, with s = ∫ u₁ dt its only
//! state. Two instances, one feeding the other, make a fixed-point problem whose solution the
//! tests know in closed form (g = 0), or one that changes every step (g ≠ 0).

use fmi::model_description::table::{Feedthrough, Range, RealVar, RealVec, VariableTable};
use fmi::model_description::ModelInfo;
use fmi::{Context, Io, Model, ModelError, Step};

/// Interface size.
pub const N: usize = 4;

#[derive(Clone)]
pub struct Vars {
    u: RealVec,
    y: RealVec,
    a: RealVec,
    b: RealVec,
    g: RealVar,
}

pub struct Affine {
    a: Vec<f64>,
    b: Vec<f64>,
    g: f64,
    s: f64,
}

impl Affine {
    fn write(&self, v: &Vars, io: &mut Io, s_input: &dyn Fn(usize) -> f64) {
        for i in 0..N {
            let y = self.b[i] + (0..N).map(|j| self.a[i * N + j] * s_input(j)).sum::<f64>() + self.g * self.s;
            io.set(v.y.at(i), y);
        }
    }
}

impl Model for Affine {
    type Config = fmi::NoConfig;
    type Vars = Vars;
    type State = f64;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "affine".into(),
            model_identifier: "affine".into(),
            description: "Test component: y = A u + b + g integral(u1)".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            provides_directional_derivative: false,
            default_experiment: Some((0.0, 1.0, 0.1)),
        }
    }

    fn documentation() -> &'static str {
        "<p>A test component of the master's coupling tests: <code>y = A u + b + g s</code> with \
         <code>ds/dt = u<sub>1</sub></code>, A a 4&times;4 matrix given row by row.</p>"
    }

    fn declare(t: &mut VariableTable, _: &fmi::NoConfig) -> Vars {
        let u = t.input_vec("u", N, "", 0.0, "input");
        let y = t.output_vec("y", N, "", Feedthrough::On((1..=N).map(|i| format!("u[{i}]")).collect()), "output");
        let mut identity = vec![0.0; N * N];
        (0..N).for_each(|i| identity[i * N + i] = 1.0);
        Vars {
            u,
            y,
            a: t.parameter_vec("A", &identity, "", Range::ANY, "matrix, row by row"),
            b: t.parameter_vec("b", &[0.0; N], "", Range::ANY, "offset"),
            g: t.parameter("g", "", 0.0, Range::ANY, "gain of the state s = integral of u[1]"),
        }
    }

    fn initialize(v: &Vars, io: &Io, _t0: f64, _ctx: &Context) -> Result<Self, ModelError> {
        Ok(Affine { a: io.slice(v.a).to_vec(), b: io.slice(v.b).to_vec(), g: io.get(v.g), s: 0.0 })
    }

    fn write_outputs(&self, v: &Vars, io: &mut Io) {
        let u: Vec<f64> = io.slice(v.u).to_vec();
        self.write(v, io, &|j| u[j]);
    }

    fn do_step(&mut self, v: &Vars, io: &mut Io, step: Step) -> Result<(), ModelError> {
        let (u0, u1): (Vec<f64>, Vec<f64>) = (0..N).map(|j| (io.input_at(v.u.at(j), 0.0), io.input_at(v.u.at(j), step.h))).unzip();
        self.s += 0.5 * (u0[0] + u1[0]) * step.h;
        self.write(v, io, &|j| u1[j]);
        Ok(())
    }

    fn save(&self) -> f64 {
        self.s
    }

    fn restore(&mut self, s: &f64) {
        self.s = *s;
    }
}
