//! One FMI adapter for every prescribed signal: a source has no inputs and no state but time,
//! so its outputs are exact functions of time evaluated at each communication point.

use fmi::model_description::table::VariableTable;
use fmi::model_description::ModelInfo;
use fmi::{Context, Io, Model, ModelError, Step};

/// What a source provides to the shared adapter.
pub trait Source: Sized + Send + 'static {
    type Vars: Clone + Send + 'static;
    fn info() -> ModelInfo;
    fn documentation() -> &'static str;
    fn declare(t: &mut VariableTable) -> Self::Vars;
    /// Build from checked parameters (and resources, for tables).
    fn build(vars: &Self::Vars, io: &Io, ctx: &Context) -> Result<Self, ModelError>;
    /// Write the outputs at time t.
    fn write(&self, vars: &Self::Vars, t: f64, io: &mut Io);
}

/// The FMU of a source: the signal and the current time.
pub struct SourceFmu<S: Source> {
    signal: S,
    t: f64,
}

impl<S: Source> Model for SourceFmu<S> {
    type Config = fmi::NoConfig;
    type Vars = S::Vars;
    type State = f64;

    fn info() -> ModelInfo {
        S::info()
    }
    fn documentation() -> &'static str {
        S::documentation()
    }
    fn declare(t: &mut VariableTable, _: &fmi::NoConfig) -> S::Vars {
        S::declare(t)
    }
    fn initialize(vars: &S::Vars, io: &Io, t0: f64, ctx: &Context) -> Result<Self, ModelError> {
        Ok(SourceFmu { signal: S::build(vars, io, ctx)?, t: t0 })
    }
    fn write_outputs(&self, vars: &S::Vars, io: &mut Io) {
        self.signal.write(vars, self.t, io);
    }
    fn do_step(&mut self, vars: &S::Vars, io: &mut Io, step: Step) -> Result<(), ModelError> {
        self.t = step.tc + step.h;
        self.signal.write(vars, self.t, io);
        Ok(())
    }
    fn save(&self) -> f64 {
        self.t
    }
    fn restore(&mut self, t: &f64) {
        self.t = *t;
    }
}
