//! Inlet velocity profiles on a tube's inlet section: flat, parabolic, or Womersley's for a
//! mean flow plus one harmonic. Each is scaled so that its P1 interpolant carries exactly the
//! flow asked for.

use mesh::tube::TubeMesh;
use num_complex::Complex64 as C;

use crate::three_d::element::{area_vector, dot, Point};
use crate::three_d::womersley::Womersley;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile {
    Flat,
    Parabolic,
    /// Womersley's profile for Q(t) = mean + one harmonic of angular frequency omega; the
    /// harmonic's phasor is found from Q and dQ/dt.
    Womersley { omega: f64, mean: f64, rho: f64, mu: f64 },
}

/// The profile on the inlet nodes that are not wall nodes, along the inlet's inward normal.
pub struct InletProfile {
    /// Inlet nodes off the wall (mesh numbering).
    pub nodes: Vec<usize>,
    direction: Point,
    /// Nodal shapes carrying unit flow: steady (flat or parabolic, or Poiseuille for the
    /// Womersley mean) and oscillating (Womersley).
    steady: Vec<f64>,
    oscillating: Vec<C>,
    profile: Profile,
}

impl InletProfile {
    pub fn new(mesh: &TubeMesh, profile: Profile) -> InletProfile {
        let radius = mesh.spec.radius;
        let centre = mesh.nodes[mesh.centre_node(0)];
        let nodes: Vec<usize> = (0..mesh.per_slice() - mesh.spec.around).collect();
        let r = |i: usize| {
            let p = mesh.nodes[i];
            (((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2) + (p[2] - centre[2]).powi(2)).sqrt() / radius).min(1.0)
        };
        let mut steady_full = vec![0.0; mesh.nodes.len()];
        let mut oscillating_full = vec![C::new(0.0, 0.0); mesh.nodes.len()];
        for &i in &nodes {
            steady_full[i] = match profile {
                Profile::Flat => 1.0,
                _ => 1.0 - r(i) * r(i),
            };
            if let Profile::Womersley { omega, rho, mu, .. } = profile {
                oscillating_full[i] = Womersley::new(radius, omega, rho, mu).unit_profile(r(i) * radius);
            }
        }
        // Flux of a nodal field through the inlet: Σ A/3 Σ values, inward.
        let direction = mesh.slices[0].tangent;
        let area = |t: &[usize; 3]| -dot(area_vector(t.map(|i| mesh.nodes[i])), direction);
        let steady_flux: f64 = mesh.inlet.iter().map(|t| area(t) * t.iter().map(|&i| steady_full[i]).sum::<f64>() / 3.0).sum();
        let oscillating_flux: C = mesh.inlet.iter().map(|t| area(t) * t.iter().map(|&i| oscillating_full[i]).sum::<C>() / 3.0).sum();
        let steady = nodes.iter().map(|&i| steady_full[i] / steady_flux).collect();
        let oscillating = nodes.iter().map(|&i| if oscillating_flux.norm() > 0.0 { oscillating_full[i] / oscillating_flux } else { C::new(0.0, 0.0) }).collect();
        InletProfile { nodes, direction, steady, oscillating, profile }
    }

    /// Speed along the inward normal at node k of `nodes`, for the flow q with time
    /// derivative q_rate.
    fn speed(&self, k: usize, q: f64, q_rate: f64) -> f64 {
        let (steady_flow, phasor) = match self.profile {
            Profile::Womersley { omega, mean, .. } => (mean, C::new(q - mean, -q_rate / omega)),
            _ => (q, C::new(0.0, 0.0)),
        };
        steady_flow * self.steady[k] + (phasor * self.oscillating[k]).re
    }

    /// Speeds along the inward normal on `nodes`.
    pub fn speeds(&self, q: f64, q_rate: f64) -> Vec<f64> {
        (0..self.nodes.len()).map(|k| self.speed(k, q, q_rate)).collect()
    }

    /// Velocities on `nodes` for the flow q with time derivative q_rate, into `out`.
    pub fn velocities(&self, q: f64, q_rate: f64, out: &mut [Point]) {
        for (k, o) in out.iter_mut().enumerate() {
            let speed = self.speed(k, q, q_rate);
            *o = self.direction.map(|d| d * speed);
        }
    }
}
