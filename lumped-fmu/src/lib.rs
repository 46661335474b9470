//! 0D components, each its own `.fmu`: Windkessel outlets (`rcr`, `resistance`, `rc`, `wk4`),
//! the `inflow` waveform, the `pressure-pulse` of the tube benchmark, the `heart-motion` of
//! the aortic root and the `junction` of a network of 1D vessels.
//!
//! The physics (`windkessel`, `sources`, `periodic`, `relax`) knows nothing of FMI; `fmu`
//! holds the thin adapters. Each `.so` is a tiny crate under `fmus/` that exports one adapter.

pub mod closed_form;
pub mod fmu;
pub mod periodic;
pub mod relax;
pub mod sources;
pub mod windkessel;

pub type InflowFmu = fmu::source::SourceFmu<fmu::inflow::Inflow>;
pub type PressurePulseFmu = fmu::source::SourceFmu<fmu::pressure_pulse::Pulse>;
pub type HeartMotionFmu = fmu::source::SourceFmu<fmu::heart_motion::HeartMotion>;
pub type RcrFmu = fmu::outlet::OutletFmu<windkessel::Rcr>;
pub type ResistanceFmu = fmu::outlet::OutletFmu<windkessel::Resistance>;
pub type RcFmu = fmu::outlet::OutletFmu<windkessel::Rc>;
pub type Wk4Fmu = fmu::outlet::OutletFmu<windkessel::Wk4>;
pub use fmu::junction::JunctionFmu;

use fmi::component;
use fmi::describe::Component;

const RESOURCES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources");

/// Every lumped component, for packaging.
pub fn components() -> Vec<Component> {
    vec![
        component!("rcr", "lumped-rcr", RcrFmu, RESOURCES, &[]),
        component!("resistance", "lumped-resistance", ResistanceFmu, RESOURCES, &[]),
        component!("rc", "lumped-rc", RcFmu, RESOURCES, &[]),
        component!("wk4", "lumped-wk4", Wk4Fmu, RESOURCES, &[]),
        component!("inflow", "lumped-inflow", InflowFmu, RESOURCES, &["inflow.csv"]),
        component!("pressure-pulse", "lumped-pressure-pulse", PressurePulseFmu, RESOURCES, &[]),
        component!("junction", "lumped-junction", JunctionFmu, RESOURCES, &[]),
        component!("heart-motion", "lumped-heart-motion", HeartMotionFmu, RESOURCES, &["heart-motion.csv"]),
    ]
}
