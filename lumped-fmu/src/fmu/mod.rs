//! The FMI adapters: each model's variable table and its link to the physics.

pub mod heart_motion;
pub mod inflow;
pub mod junction;
pub mod outlet;
pub mod outlets;
pub mod pressure_pulse;
pub mod source;

use fmi::model_description::ModelInfo;

/// The ModelInfo of a lumped component; `default_experiment` is (start, stop, step) in s.
pub fn model_info(name: &str, identifier: &str, description: &str, directional_derivative: bool, default_experiment: (f64, f64, f64)) -> ModelInfo {
    ModelInfo {
        model_name: name.into(),
        model_identifier: identifier.into(),
        description: description.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        provides_directional_derivative: directional_derivative,
        default_experiment: Some(default_experiment),
    }
}
