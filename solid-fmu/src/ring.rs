//! The ring wall for 1D flow: a generalized string per axial node (DESIGN.md),
//!
//!   ρs h η̈ + c_s η̇ + (E h/((1−ν²) R0²) + k_s) η − G h η'' = p − p0,
//!
//! η the radial displacement, with the tissue support k_s, c_s, p0 given per node (from the
//! regions), and Robin ends G h ∂η/∂n + k_end η = 0 (k_end = 0: free ends, no clamping).
//!
//! Space: linear finite elements on the axial nodes with lumped mass (so the end nodes carry
//! half a cell). Time: the mid-point rule (Newmark, β = 1/4, γ = 1/2): the equation holds at
//! t + Δt/2 with η, η̇ and the load averaged over the step; it conserves the energy of the
//! undamped string and is second order. The matrix is constant for a given Δt and is
//! factorized once.

use mesh::axial::{interpolate, AxialGrid};
use serde::{Deserialize, Serialize};

use crate::tridiagonal::Tridiagonal;

/// Material and geometry (cgs). Defaults: the pressure-wave tube of DESIGN.md.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RingParams {
    /// Reference radius R0 (cm) at z = 0.
    pub r0: f64,
    /// Reference radius at z = L (cm), linear between; 0 (the default) is R0: no taper.
    pub r_end: f64,
    /// Wall thickness h (cm).
    pub h: f64,
    /// Young's modulus E (dyn/cm²).
    pub e: f64,
    /// Poisson's ratio ν.
    pub nu: f64,
    /// Wall density ρs (g/cm³).
    pub rho_s: f64,
    /// Shear modulus G of the string term (dyn/cm²). 0 (the default) makes independent rings,
    /// whose coupled wave speed is the tube law √(E h/(2 ρ R0 (1 − ν²))); G > 0 adds tension,
    /// which stiffens short waves (with G = E/(2(1+ν)) the 3 ms pulse of the pressure-wave tube
    /// travels at 633 cm/s instead of 568; fluid-fmu/tests/pressure_wave_kernels.rs).
    pub g: f64,
    /// Robin stiffness at both ends (dyn/cm²); 0 leaves the ends free.
    pub k_end: f64,
}

impl Default for RingParams {
    fn default() -> Self {
        RingParams { r0: 0.5, r_end: 0.0, h: 0.1, e: 3e6, nu: 0.3, rho_s: 1.2, g: 0.0, k_end: 0.0 }
    }
}

impl RingParams {
    /// Hoop stiffness E h/((1−ν²) R0²) (dyn/cm³) at z = 0.
    pub fn hoop_stiffness(&self) -> f64 {
        self.hoop_stiffness_at(self.r0)
    }

    /// Hoop stiffness at reference radius r.
    pub fn hoop_stiffness_at(&self, r: f64) -> f64 {
        self.e * self.h / ((1.0 - self.nu * self.nu) * r * r)
    }
}

/// External tissue support at each node.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Support {
    /// Spring k_s (dyn/cm³).
    pub k_s: Vec<f64>,
    /// Dashpot c_s (dyn·s/cm³).
    pub c_s: Vec<f64>,
    /// External pressure p0 (dyn/cm²).
    pub p0: Vec<f64>,
}

/// What changes in time: displacement and velocity per node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RingState {
    pub eta: Vec<f64>,
    pub velocity: Vec<f64>,
}

/// Why a step was refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepError {
    /// Δt (s) is below the smallest step `min` (s) of [`RingWall::min_step`].
    TooSmall { dt: f64, min: f64 },
    /// The step matrix for Δt has entries that overflow.
    NotFinite { dt: f64 },
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepError::TooSmall { dt, min } => write!(
                f,
                "step size {dt:e} s is outside the range [{min:e}, inf) s that the ring wall takes (below it the end velocity loses more than 1e-6 to round-off)"
            ),
            StepError::NotFinite { dt } => write!(f, "the ring wall's step matrix for step size {dt:e} s is not finite (parameters too large)"),
        }
    }
}
impl std::error::Error for StepError {}

pub struct RingWall {
    pub params: RingParams,
    pub support: Support,
    /// Node spacing (cm) and lumped weights (cell length per node).
    dz: f64,
    weight: Vec<f64>,
    /// Reference radius at each node (the taper from R0 to R_end).
    radius: Vec<f64>,
    pub state: RingState,
    /// The factorized step matrix and the Δt it was made for.
    factor: Option<(f64, Tridiagonal)>,
    rhs: Vec<f64>,
}

impl RingWall {
    /// `nodes` equally spaced nodes over `length`.
    pub fn new(params: RingParams, grid: &AxialGrid, support: Support) -> RingWall {
        let nodes = grid.nodes;
        assert!(support.k_s.len() == nodes && support.c_s.len() == nodes && support.p0.len() == nodes);
        RingWall {
            params,
            support,
            dz: grid.spacing(),
            weight: grid.weights(),
            radius: (0..nodes).map(|i| {
                let end = if params.r_end > 0.0 { params.r_end } else { params.r0 };
                params.r0 + (end - params.r0) * grid.z(i) / grid.length
            }).collect(),
            state: RingState { eta: vec![0.0; nodes], velocity: vec![0.0; nodes] },
            factor: None,
            rhs: vec![0.0; nodes],
        }
    }

    pub fn nodes(&self) -> usize {
        self.weight.len()
    }

    /// Diagonal of K (without the string coupling) and the string coupling G h/Δz.
    fn stiffness(&self, i: usize) -> (f64, f64) {
        let n = self.nodes();
        let coupling = self.params.g * self.params.h / self.dz;
        let neighbours = if i == 0 || i == n - 1 { 1.0 } else { 2.0 };
        let end = if i == 0 || i == n - 1 { self.params.k_end } else { 0.0 };
        ((self.params.hoop_stiffness_at(self.radius[i]) + self.support.k_s[i]) * self.weight[i] + neighbours * coupling + end, coupling)
    }

    /// K η at node i.
    fn k_times(&self, i: usize, eta: &[f64]) -> f64 {
        let (diag, coupling) = self.stiffness(i);
        let mut y = diag * eta[i];
        if i > 0 {
            y -= coupling * eta[i - 1];
        }
        if i + 1 < eta.len() {
            y -= coupling * eta[i + 1];
        }
        y
    }

    /// The smallest step the wall takes (s). The step solves for η1 and derives the velocity,
    /// v1 = 2 (η1 − η0)/Δt − v0, which carries a round-off of about ε |η|/Δt: with |η| ≈ |v|/ω
    /// that is ε/(ω Δt) of the velocity, kept below 1e-6 for the fastest natural frequency ω
    /// (Gershgorin on M⁻¹K). Below this, and long before 2 m/Δt² overflows, the velocity is
    /// noise (at 1e-160 s the factorization found an infinite pivot).
    pub fn min_step(&self) -> f64 {
        let n = self.nodes();
        let mass = |i: usize| self.params.rho_s * self.params.h * self.weight[i];
        let omega2 = (0..n).map(|i| (self.stiffness(i).0 + 2.0 * self.stiffness(i).1) / mass(i)).fold(0.0, f64::max);
        let precision = f64::EPSILON / (1e-6 * omega2.sqrt());
        let overflow = 1e3 * (2.0 * (0..n).map(mass).fold(0.0, f64::max) / f64::MAX).sqrt();
        precision.max(overflow)
    }

    /// The step matrix's diagonal at node i: 2m/Δt² + c/Δt + K_ii/2.
    fn pivot(&self, i: usize, dt: f64) -> f64 {
        let m = self.params.rho_s * self.params.h * self.weight[i];
        2.0 * m / (dt * dt) + self.support.c_s[i] * self.weight[i] / dt + self.stiffness(i).0 / 2.0
    }

    fn factorize(&mut self, dt: f64) -> Result<(), StepError> {
        if matches!(&self.factor, Some((d, _)) if *d == dt) {
            return Ok(());
        }
        let min = self.min_step();
        if dt < min {
            return Err(StepError::TooSmall { dt, min });
        }
        let n = self.nodes();
        let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let coupling = self.stiffness(i).1;
            b[i] = self.pivot(i, dt);
            if i > 0 {
                a[i] = -coupling / 2.0;
            }
            if i + 1 < n {
                c[i] = -coupling / 2.0;
            }
        }
        // Diagonally dominant, so only entries that overflow (parameters near f64::MAX) fail.
        let f = Tridiagonal::factorize(&a, &b, &c).ok_or(StepError::NotFinite { dt })?;
        self.factor = Some((dt, f));
        Ok(())
    }

    /// One step of length dt with the pressure at the start and at the end of the step.
    pub fn step(&mut self, p_start: &[f64], p_end: &[f64], dt: f64) -> Result<(), StepError> {
        self.factorize(dt)?;
        let n = self.nodes();
        let mut rhs = std::mem::take(&mut self.rhs);
        for i in 0..n {
            let m = self.params.rho_s * self.params.h * self.weight[i];
            let damping = self.support.c_s[i] * self.weight[i];
            let (eta, v) = (self.state.eta[i], self.state.velocity[i]);
            let load = (0.5 * (p_start[i] + p_end[i]) - self.support.p0[i]) * self.weight[i];
            rhs[i] = load + (2.0 * m / (dt * dt) + damping / dt) * eta + 2.0 * m / dt * v - 0.5 * self.k_times(i, &self.state.eta);
        }
        self.factor.as_ref().expect("factorized above").1.solve(&mut rhs);
        for i in 0..n {
            let new = rhs[i];
            self.state.velocity[i] = 2.0 * (new - self.state.eta[i]) / dt - self.state.velocity[i];
            self.state.eta[i] = new;
        }
        self.rhs = rhs;
        Ok(())
    }

    /// ∂A/∂p at node i for the end-of-step pressure of the step just taken with `law` (0 the
    /// ring with inertia, 1 the tube law, 2 without inertia), at its end state: the wall's
    /// Robin data (`fluid-fmu`'s `one_d_robin`). For the ring with inertia it is node i's own
    /// response, the load's half weight over its step-matrix pivot; the string's coupling to
    /// the neighbours (G > 0) is left out, so it is then the local part of the compliance.
    pub fn compliance(&self, i: usize, law: i32, p_end: f64, dt: f64) -> f64 {
        let r = self.radius[i] + self.state.eta[i];
        let area = std::f64::consts::PI * r * r;
        let d_area_d_eta = 2.0 * std::f64::consts::PI * r;
        match law {
            1 => 2.0 * area / (self.params.e * self.params.h / self.radius[i] - p_end),
            2 => d_area_d_eta / (self.params.hoop_stiffness_at(self.radius[i]) + self.support.k_s[i]),
            _ => d_area_d_eta * 0.5 * self.weight[i] / self.pivot(i, dt),
        }
    }

    /// Lumen area π (R0 + η)² at node i (cm²).
    pub fn area(&self, i: usize) -> f64 {
        let r = self.radius[i] + self.state.eta[i];
        std::f64::consts::PI * r * r
    }

    /// dA/dt = 2π (R0 + η) η̇ at node i (cm²/s).
    pub fn area_rate(&self, i: usize) -> f64 {
        2.0 * std::f64::consts::PI * (self.radius[i] + self.state.eta[i]) * self.state.velocity[i]
    }

    /// The quasi-static tube law of the partitioned 1D elastic tube (preCICE tutorials):
    /// A = A0 ((p_ref − β)/(p − β))², β = E h/R0, applied at the end of the step; the
    /// velocity is the displacement's change over the step. No inertia, no support.
    pub fn step_tube_law(&mut self, p_end: &[f64], dt: f64) {
        for i in 0..self.nodes() {
            let r0 = self.radius[i];
            let (beta, a0) = (self.params.e * self.params.h / r0, std::f64::consts::PI * r0 * r0);
            let area = a0 * ((self.support.p0[i] - beta) / (p_end[i] - beta)).powi(2);
            let eta = (area / std::f64::consts::PI).sqrt() - r0;
            self.state.velocity[i] = (eta - self.state.eta[i]) / dt;
            self.state.eta[i] = eta;
        }
    }

    /// The wall without inertia or damping: η = (p − p0)/(E h/((1−ν²) R0²) + k_s) at the end
    /// of the step, which is the β tube law p = p0 + β/A0 (√A − √A0), β = √π E h/(1 − ν²), of
    /// the 1D benchmarks of Boileau et al. (2015) when k_s = 0. The velocity is the
    /// displacement's change over the step.
    pub fn step_quasi_static(&mut self, p_end: &[f64], dt: f64) {
        for i in 0..self.nodes() {
            let hoop = self.params.hoop_stiffness_at(self.radius[i]);
            let eta = (p_end[i] - self.support.p0[i]) / (hoop + self.support.k_s[i]);
            self.state.velocity[i] = (eta - self.state.eta[i]) / dt;
            self.state.eta[i] = eta;
        }
    }

    /// The displacement at axial position z, linear between nodes.
    pub fn displacement_at(&self, z: f64) -> f64 {
        interpolate(&self.state.eta, self.dz, z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(nodes: usize, k_s: f64, c_s: f64) -> Support {
        Support { k_s: vec![k_s; nodes], c_s: vec![c_s; nodes], p0: vec![0.0; nodes] }
    }

    #[test]
    fn static_inflation_with_and_without_support_follows_laplace() {
        for k_s in [0.0, 1e6] {
            let p = RingParams::default();
            let n = 21;
            // Heavy damping so the wall settles quickly.
            let mut w = RingWall::new(p, &AxialGrid::new(n, 5.0, vec![]).unwrap(), uniform(n, k_s, 2e4));
            let load = vec![1.3332e4; n];
            for _ in 0..4000 {
                w.step(&load, &load, 1e-4).unwrap();
            }
            let expected = 1.3332e4 / (p.hoop_stiffness() + k_s);
            eprintln!("static inflation, k_s = {k_s:e}: eta = {:.6e}, Laplace {expected:.6e}", w.state.eta[n / 2]);
            for i in 0..n {
                let err = (w.state.eta[i] - expected).abs() / expected;
                assert!(err < 1e-3, "k_s = {k_s}: node {i}: {} vs {expected}", w.state.eta[i]);
            }
        }
    }

    #[test]
    fn free_oscillation_of_a_supported_ring_is_the_damped_oscillator() {
        let p = RingParams::default();
        let (k_s, c_s) = (1e6, 40.0);
        let n = 3;
        let mut w = RingWall::new(p, &AxialGrid::new(n, 5.0, vec![]).unwrap(), uniform(n, k_s, c_s));
        let (m, k) = (p.rho_s * p.h, p.hoop_stiffness() + k_s);
        let omega0 = (k / m).sqrt();
        let zeta = c_s / (2.0 * (k * m).sqrt());
        let omega_d = omega0 * (1.0 - zeta * zeta).sqrt();
        // Start displaced, at rest, uniformly (the string term plays no part).
        w.state.eta = vec![1e-3; n];
        let dt = 0.005 / omega0;
        let zero = vec![0.0; n];
        let (mut t, mut crossings, mut peaks) = (0.0, Vec::new(), Vec::new());
        let mut prev = w.state.eta[0];
        let mut prev_v = w.state.velocity[0];
        while crossings.len() < 11 {
            w.step(&zero, &zero, dt).unwrap();
            t += dt;
            let (eta, v) = (w.state.eta[0], w.state.velocity[0]);
            if prev > 0.0 && eta <= 0.0 || prev < 0.0 && eta >= 0.0 {
                crossings.push(t - dt * eta / (eta - prev));
            }
            if prev_v > 0.0 && v <= 0.0 {
                peaks.push(eta.max(prev));
            }
            prev = eta;
            prev_v = v;
        }
        let period = 2.0 * (crossings[10] - crossings[0]) / 10.0;
        let freq_err = (2.0 * std::f64::consts::PI / period - omega_d).abs() / omega_d;
        eprintln!("free oscillation: frequency error {freq_err:.2e}");
        assert!(freq_err < 0.01, "frequency error {freq_err}");
        // Decay over one period between successive maxima: e^{−ζ ω0 T}.
        let decay = peaks[2] / peaks[1];
        let expected = (-zeta * omega0 * 2.0 * std::f64::consts::PI / omega_d).exp();
        eprintln!("free oscillation: decay per period {decay:.6} vs {expected:.6}");
        assert!((decay - expected).abs() / expected < 0.01, "decay {decay} vs {expected}");
    }

    #[test]
    fn a_step_below_the_smallest_is_refused_with_the_range_and_one_above_it_is_taken() {
        let n = 5;
        let mut w = RingWall::new(RingParams::default(), &AxialGrid::new(n, 5.0, vec![]).unwrap(), uniform(n, 1e6, 40.0));
        w.state.eta = vec![1e-3; n];
        w.state.velocity = vec![2.0; n];
        let zero = vec![0.0; n];
        let min = w.min_step();
        // ε/(1e-6 ω), ω = √((E h/((1−ν²) R0²) + k_s)/(ρs h)) for uniform rings: about 6e-14 s.
        let omega = ((RingParams::default().hoop_stiffness() + 1e6) / (1.2 * 0.1)).sqrt();
        assert!((min - f64::EPSILON / (1e-6 * omega)).abs() < 1e-3 * min, "{min:e}");
        // Δt = 1e-160 once overflowed 2 m/Δt² (a panic in the factorization).
        let before = w.state.clone();
        for dt in [1e-160, 0.5 * min] {
            let e = w.step(&zero, &zero, dt).unwrap_err();
            assert_eq!(e, StepError::TooSmall { dt, min });
            assert!(e.to_string().contains(&format!("step size {dt:e} s is outside the range [{min:e}, inf) s")), "{e}");
        }
        assert_eq!(w.state, before, "a refused step changes nothing");
        w.step(&zero, &zero, 2.0 * min).unwrap();
        assert!((w.state.velocity[2] - 2.0).abs() < 1e-5 * 2.0, "{}", w.state.velocity[2]);
    }

    #[test]
    fn the_quasi_static_wall_is_the_beta_tube_law() {
        let params = RingParams { r0: 0.3, h: 0.03, e: 7e6, nu: 0.5, ..RingParams::default() };
        let mut w = RingWall::new(params, &AxialGrid::new(2, 1.0, vec![]).unwrap(), Support { k_s: vec![0.0; 2], c_s: vec![0.0; 2], p0: vec![0.0; 2] });
        w.step_quasi_static(&[1.3e5, 0.0], 1e-3);
        let (a0, beta) = (std::f64::consts::PI * 0.09, std::f64::consts::PI.sqrt() * 7e6 * 0.03 / 0.75);
        let p = beta / a0 * (w.area(0).sqrt() - a0.sqrt());
        assert!((p - 1.3e5).abs() < 1e-9 * 1.3e5, "{p}");
        assert_eq!(w.area(1), a0);
        // Tapered: at the far end the law of the end's radius.
        let tapered = RingParams { r_end: 0.2, ..params };
        let mut w = RingWall::new(tapered, &AxialGrid::new(2, 1.0, vec![]).unwrap(), Support { k_s: vec![0.0; 2], c_s: vec![0.0; 2], p0: vec![0.0; 2] });
        w.step_quasi_static(&[0.0, 1.3e5], 1e-3);
        let a0 = std::f64::consts::PI * 0.04;
        let p = std::f64::consts::PI.sqrt() * 7e6 * 0.03 / 0.75 / a0 * (w.area(1).sqrt() - a0.sqrt());
        assert!((p - 1.3e5).abs() < 1e-9 * 1.3e5, "{p}");
    }

    #[test]
    fn the_tube_law_gives_the_area_of_its_formula() {
        let p = RingParams { r0: 1.0 / std::f64::consts::PI.sqrt(), h: 1.0, e: 1e4, ..RingParams::default() };
        let mut w = RingWall::new(p, &AxialGrid::new(2, 10.0, vec![]).unwrap(), uniform(2, 0.0, 0.0));
        w.step_tube_law(&[1000.0, 0.0], 0.01);
        let beta = 1e4 * std::f64::consts::PI.sqrt();
        assert!((w.area(0) - (beta / (beta - 1000.0)).powi(2)).abs() < 1e-12);
        assert!((w.area(1) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_local_load_spreads_along_the_string() {
        let p = RingParams { g: 3e6 / 2.6, ..RingParams::default() };
        let n = 41;
        let mut w = RingWall::new(p, &AxialGrid::new(n, 5.0, vec![]).unwrap(), uniform(n, 0.0, 2e4));
        let mut load = vec![0.0; n];
        load[20] = 1e4;
        for _ in 0..3000 {
            w.step(&load, &load, 1e-4).unwrap();
        }
        assert!(w.state.eta[19] > 0.0 && w.state.eta[19] < w.state.eta[20]);
        assert!((w.state.eta[19] - w.state.eta[21]).abs() < 1e-12, "symmetric");
    }
}
