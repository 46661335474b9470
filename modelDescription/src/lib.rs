//! The FMI 2.0 `modelDescription.xml`, as Rust types.
//!
//! Two directions share one set of types:
//! - **writing**: a component declares its variables once in a [`table::VariableTable`]; [`build`]
//!   turns the table into a [`ModelDescription`] (unit definitions, structured names, model
//!   structure, a GUID derived from the table) and [`ModelDescription::to_xml`] writes it;
//! - **reading**: [`ModelDescription::from_xml`] parses any FMI 2.0 modelDescription (the master
//!   uses it for FMUs this project did not build); elements it does not model are ignored.

pub mod build;
pub mod schema;
pub mod table;
pub mod units;

pub use build::{build, BuildError, ModelInfo, LOG_CATEGORIES};
pub use schema::*;
pub use table::{Feedthrough, Range, VariableTable};
