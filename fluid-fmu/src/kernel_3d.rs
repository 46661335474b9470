//! The 3D fluid's two kernels behind one face for the FMU adapter: the projection scheme
//! (the default: O(n) solves, semi-implicit in the wall) and the stabilized monolithic
//! scheme (one sparse LU per step, kept for comparison on small meshes).

use crate::projection::Projection;
use crate::three_d::{NavierStokes, NsState, Point};

pub enum Kernel3d {
    Projection(Box<Projection>),
    Monolithic(Box<NavierStokes>),
}

impl Kernel3d {
    pub fn state(&self) -> &NsState {
        match self {
            Kernel3d::Projection(k) => &k.state,
            Kernel3d::Monolithic(k) => &k.state,
        }
    }

    pub fn state_mut(&mut self) -> &mut NsState {
        match self {
            Kernel3d::Projection(k) => &mut k.state,
            Kernel3d::Monolithic(k) => &mut k.state,
        }
    }

    /// One step: `explicit` are the Dirichlet velocities at the start of the step where the
    /// scheme treats them explicitly (the projection's velocity step), `given` those at the
    /// end (the monolithic scheme uses only these).
    pub fn step(&mut self, dt: f64, explicit: &[Point], given: &[Point], pressures: &[f64]) -> Result<(), String> {
        match self {
            Kernel3d::Projection(k) => k.step(dt, explicit, given, pressures),
            Kernel3d::Monolithic(k) => k.step(dt, given, pressures),
        }
    }

    pub fn traction_flux(&self, k: usize) -> f64 {
        match self {
            Kernel3d::Projection(p) => p.traction_flux(k),
            Kernel3d::Monolithic(m) => m.traction_flux(k),
        }
    }

    pub fn flux(&self, triangles: &[[usize; 3]]) -> f64 {
        match self {
            Kernel3d::Projection(k) => k.flux(triangles),
            Kernel3d::Monolithic(k) => k.flux(triangles),
        }
    }

    pub fn mean_pressure(&self, triangles: &[[usize; 3]]) -> f64 {
        match self {
            Kernel3d::Projection(k) => k.mean_pressure(triangles),
            Kernel3d::Monolithic(k) => k.mean_pressure(triangles),
        }
    }

    pub fn dirichlet_nodes(&self) -> &[usize] {
        match self {
            Kernel3d::Projection(k) => k.dirichlet_nodes(),
            Kernel3d::Monolithic(k) => k.dirichlet_nodes(),
        }
    }
}
