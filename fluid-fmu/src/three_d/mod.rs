//! What the 3D fluid's parts share: the fluid's constants, where its boundaries are, the
//! time-stepped state the FMU saves, the element geometry and terms (`element`), and
//! Womersley's closed form (`womersley`). The kernel itself is `crate::projection`.

pub mod element;
pub mod womersley;

use serde::{Deserialize, Serialize};

pub use element::Point;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NsParams {
    pub rho: f64,
    pub mu: f64,
    /// Backflow stabilization coefficient β (0 to 1; svMultiPhysics uses 0.2).
    pub backflow: f64,
}

/// Where each boundary is: the Dirichlet nodes and the traction boundaries' triangles
/// (outward by their orientation). `inflow` lists the traction boundaries where flow is meant
/// to enter (a pressure inlet): they get no backflow stabilization.
#[derive(Debug, Clone, Default)]
pub struct Boundaries {
    pub dirichlet: Vec<usize>,
    pub traction: Vec<Vec<[usize; 3]>>,
    pub inflow: Vec<usize>,
}

/// The time-stepped state: velocity at the last two steps, pressure, the last step length,
/// and the reactions of the last step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NsState {
    pub u: Vec<Point>,
    pub u_old: Vec<Point>,
    pub p: Vec<f64>,
    /// The flow out through each traction boundary at the last step: the residual of the
    /// pressure equation, more than the fields give. A state saved before flows were kept has
    /// none.
    #[serde(default)]
    pub flows: Vec<f64>,
    pub dt_old: Option<f64>,
    pub reaction: Vec<Point>,
}

#[cfg(test)]
pub(crate) mod test_support;
