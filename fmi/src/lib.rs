//! The FMI 2.0 Co-Simulation export layer shared by every component of the project.
//!
//! A component implements [`Model`] (a thin adapter over a physics type that knows nothing of
//! FMI) and calls [`export_fmu!`] once; this crate provides every exported function, the
//! state machine, argument checks, panic containment, logging, FMU states and serialization.

pub mod describe;
pub mod entry;
mod export;
pub mod ffi;
mod instance;
pub mod model;
mod snapshot;
pub mod state;
pub mod uri;
#[cfg(feature = "import")]
pub mod import;

pub use instance::Instance;
pub use model::{check_state_vector, Context, Io, Model, ModelError, NoConfig, ResourceFiles, Step};
pub use model_description;
