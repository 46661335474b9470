//! For the 3D fluid's tests: the blood of the closed-form cases and the radius of a tube
//! mesh's node.

use super::NsParams;
use mesh::tube::TubeMesh;

pub const MU: f64 = 0.04;
pub const RHO: f64 = 1.06;

pub fn params() -> NsParams {
    NsParams { rho: RHO, mu: MU, backflow: 0.2 }
}

/// Radial distance of a node from its slice's centre.
pub fn radius_of(m: &TubeMesh, i: usize) -> f64 {
    let c = m.nodes[m.centre_node(i / m.per_slice())];
    let p = m.nodes[i];
    ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt()
}
