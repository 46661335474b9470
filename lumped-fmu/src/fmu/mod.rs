//! The FMI adapters: each model's variable table and its link to the physics.

pub mod heart_motion;
pub mod inflow;
pub mod outlet;
pub mod outlets;
pub mod pressure_pulse;
