//! 0D components, each its own `.fmu`: Windkessel outlets (`rcr`, `resistance`, `rc`, `wk4`),
//! the `inflow` waveform, the `pressure-pulse` of the tube benchmark and the `heart-motion` of
//! the aortic root.
//!
//! The physics (`windkessel`, `sources`, `periodic`, `relax`) knows nothing of FMI; `fmu`
//! holds the thin adapters. Each `.so` is a tiny crate under `fmus/` that exports one adapter.

pub mod closed_form;
pub mod fmu;
pub mod periodic;
pub mod relax;
pub mod sources;
pub mod windkessel;

use fmi::describe;
use fmi::model_description::{BuildError, ModelDescription};

pub type RcrFmu = fmu::outlet::OutletFmu<windkessel::Rcr>;
pub type ResistanceFmu = fmu::outlet::OutletFmu<windkessel::Resistance>;
pub type RcFmu = fmu::outlet::OutletFmu<windkessel::Rc>;
pub type Wk4Fmu = fmu::outlet::OutletFmu<windkessel::Wk4>;
pub type InflowFmu = fmu::source::SourceFmu<fmu::inflow::Inflow>;
pub type PressurePulseFmu = fmu::source::SourceFmu<fmu::pressure_pulse::Pulse>;
pub type HeartMotionFmu = fmu::source::SourceFmu<fmu::heart_motion::HeartMotion>;

/// What packaging needs to know of one component.
pub struct Component {
    /// `.fmu` file name (without extension).
    pub name: &'static str,
    /// Cargo package that builds its cdylib.
    pub package: &'static str,
    /// Files of `lumped-fmu/resources/` the `.fmu` carries.
    pub resources: &'static [&'static str],
    pub model_description: fn() -> Result<ModelDescription, BuildError>,
    pub documentation: fn() -> String,
}

macro_rules! component {
    ($name:literal, $package:literal, $model:ty, $resources:expr) => {
        Component {
            name: $name,
            package: $package,
            resources: $resources,
            model_description: describe::model_description::<$model>,
            documentation: describe::documentation_html::<$model>,
        }
    };
}

/// Every lumped component.
pub fn components() -> Vec<Component> {
    vec![
        component!("rcr", "lumped-rcr", RcrFmu, &[]),
        component!("resistance", "lumped-resistance", ResistanceFmu, &[]),
        component!("rc", "lumped-rc", RcFmu, &[]),
        component!("wk4", "lumped-wk4", Wk4Fmu, &[]),
        component!("inflow", "lumped-inflow", InflowFmu, &["inflow.csv"]),
        component!("pressure-pulse", "lumped-pressure-pulse", PressurePulseFmu, &[]),
        component!("heart-motion", "lumped-heart-motion", HeartMotionFmu, &["heart-motion.csv"]),
    ]
}
