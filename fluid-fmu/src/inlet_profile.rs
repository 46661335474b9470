//! Inlet velocity profiles on a vessel's inlet: flat, parabolic, or Womersley's for a
//! mean flow plus one harmonic. Each is scaled so that its P1 interpolant carries exactly the
//! flow asked for.

use mesh::vessel::VesselMesh;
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

/// The profile on the inlet nodes that are not wall nodes, along the inlet's inward normal:
/// a function of the distance r from the inlet's centroid over its radius R, the mean
/// distance of its wall nodes from there (the swept tube's centre and radius; an imported
/// round inlet's).
pub struct InletProfile {
    /// Inlet nodes off the wall (mesh numbering, ascending).
    pub nodes: Vec<usize>,
    direction: Point,
    /// Nodal shapes carrying unit flow: steady (flat or parabolic, or Poiseuille for the
    /// Womersley mean) and oscillating (Womersley).
    steady: Vec<f64>,
    oscillating: Vec<C>,
    /// The discrete flux of the unscaled shapes, by which any r's shape is scaled.
    steady_flux: f64,
    oscillating_flux: C,
    radius: f64,
    profile: Profile,
}

impl InletProfile {
    pub fn new(mesh: &VesselMesh, profile: Profile) -> InletProfile {
        let area_vectors: Vec<Point> = mesh.inlet.iter().map(|t| area_vector(t.map(|i| mesh.nodes[i]))).collect();
        let total = area_vectors.iter().fold([0.0; 3], |s, a| [s[0] + a[0], s[1] + a[1], s[2] + a[2]]);
        let area = dot(total, total).sqrt();
        // Inward: the inlet's triangles face out of the blood.
        let direction = total.map(|x| -x / area);
        let centre = mesh.centroid(&mesh.inlet);
        let on_wall = mesh.wall_position();
        let mut nodes: Vec<usize> = mesh.inlet.iter().flatten().copied().collect();
        nodes.sort_unstable();
        nodes.dedup();
        let distance = |i: usize| {
            let p = mesh.nodes[i];
            ((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2) + (p[2] - centre[2]).powi(2)).sqrt()
        };
        let ring: Vec<f64> = nodes.iter().filter(|&&i| on_wall[i] != usize::MAX).map(|&i| distance(i)).collect();
        let radius = ring.iter().sum::<f64>() / ring.len() as f64;
        nodes.retain(|&i| on_wall[i] == usize::MAX);
        let mut shape = InletProfile { nodes, direction, steady: Vec::new(), oscillating: Vec::new(), steady_flux: 1.0, oscillating_flux: C::new(1.0, 0.0), radius, profile };
        let mut steady_full = vec![0.0; mesh.nodes.len()];
        let mut oscillating_full = vec![C::new(0.0, 0.0); mesh.nodes.len()];
        for &i in &shape.nodes {
            (steady_full[i], oscillating_full[i]) = shape.unscaled(distance(i) / radius);
        }
        // Flux of a nodal field through the inlet: Σ A/3 Σ values, inward.
        let inward = |a: &Point| -dot(*a, direction);
        shape.steady_flux = mesh.inlet.iter().zip(&area_vectors).map(|(t, a)| inward(a) * t.iter().map(|&i| steady_full[i]).sum::<f64>() / 3.0).sum();
        shape.oscillating_flux = mesh.inlet.iter().zip(&area_vectors).map(|(t, a)| inward(a) * t.iter().map(|&i| oscillating_full[i]).sum::<C>() / 3.0).sum();
        shape.steady = shape.nodes.iter().map(|&i| steady_full[i] / shape.steady_flux).collect();
        shape.oscillating = shape.nodes.iter().map(|&i| if shape.oscillating_flux.norm() > 0.0 { oscillating_full[i] / shape.oscillating_flux } else { C::new(0.0, 0.0) }).collect();
        shape
    }

    /// The shapes at r/R (clamped to 1) before scaling to unit flux.
    fn unscaled(&self, r: f64) -> (f64, C) {
        let r = r.min(1.0);
        let steady = match self.profile {
            Profile::Flat => 1.0,
            _ => 1.0 - r * r,
        };
        let oscillating = match self.profile {
            Profile::Womersley { omega, rho, mu, .. } => Womersley::new(self.radius, omega, rho, mu).unit_profile(r * self.radius),
            _ => C::new(0.0, 0.0),
        };
        (steady, oscillating)
    }

    /// The inlet's radius R.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The speed the profile has at r/R for the flow q with time derivative q_rate: what it
    /// gives an inlet node there (the initial state of a straight tube uses it in every
    /// section).
    pub fn speed_at(&self, r: f64, q: f64, q_rate: f64) -> f64 {
        let (steady, oscillating) = self.unscaled(r);
        let oscillating = if self.oscillating_flux.norm() > 0.0 { oscillating / self.oscillating_flux } else { C::new(0.0, 0.0) };
        self.combine(steady / self.steady_flux, oscillating, q, q_rate)
    }

    fn combine(&self, steady: f64, oscillating: C, q: f64, q_rate: f64) -> f64 {
        let (steady_flow, phasor) = match self.profile {
            Profile::Womersley { omega, mean, .. } => (mean, C::new(q - mean, -q_rate / omega)),
            _ => (q, C::new(0.0, 0.0)),
        };
        steady_flow * steady + (phasor * oscillating).re
    }

    /// Speed along the inward normal at node k of `nodes`, for the flow q with time
    /// derivative q_rate.
    fn speed(&self, k: usize, q: f64, q_rate: f64) -> f64 {
        self.combine(self.steady[k], self.oscillating[k], q, q_rate)
    }

    /// Velocities on `nodes` for the flow q with time derivative q_rate, into `out`.
    pub fn velocities(&self, q: f64, q_rate: f64, out: &mut [Point]) {
        for (k, o) in out.iter_mut().enumerate() {
            let speed = self.speed(k, q, q_rate);
            *o = self.direction.map(|d| d * speed);
        }
    }
}
