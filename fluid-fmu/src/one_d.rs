//! 1D blood flow in a tube whose lumen area is given by the wall (the partitioned 1D model):
//!
//!   ∂A/∂t + ∂Q/∂z = 0,   ∂Q/∂t + ∂(αQ²/A)/∂z + (A/ρ) ∂p/∂z = −K_R Q/A.
//!
//! Space: a staggered grid. Pressures live on the wall's nodes z_i (control volumes of Δz,
//! half cells at the ends); flows on the faces: the inlet (z = 0), the midpoints between nodes,
//! the outlet (z = L). Time: the θ-scheme, every equation at t + θΔt with
//! Q̄ = θQⁿ⁺¹ + (1−θ)Qⁿ, Ā = θAⁿ⁺¹ + (1−θ)Aⁿ; θ = 1/2 (default) is the mid-point rule,
//! second order in space and time; θ = 1 implicit Euler.
//!
//! Given the wall's area at both ends of the step, continuity fixes every face flow up to the
//! inlet flow: Q̄_f = Q̄_0 − Σ_{i<f} w_i (Aᵢⁿ⁺¹ − Aᵢⁿ)/Δt, so the volume balance holds to
//! round-off. Momentum on each interior face gives the pressure difference across it. With a
//! flow inlet the pressures follow from the outlet pressure; with a pressure inlet the inlet
//! flow is the root of one scalar equation (the pressure drops must add up to p_in − p_out),
//! found by Newton's method.

use mesh::axial::{interpolate, AxialGrid};
use serde::{Deserialize, Serialize};

/// Blood and the friction law (cgs). Defaults: ρ = 1, μ = 0.03, α = 1, K_R = 8πμ/ρ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FluidParams {
    pub rho: f64,
    /// Momentum-flux correction α (1 for a flat profile, 4/3 for Poiseuille).
    pub alpha: f64,
    /// Friction K_R (cm²/s); 8πμ/ρ for a Poiseuille profile.
    pub k_r: f64,
    /// Time weighting: 0.5 the mid-point rule (second order), 1 implicit Euler (first order,
    /// damped; for a wall without inertia such as the tube law).
    pub theta: f64,
}

impl Default for FluidParams {
    fn default() -> Self {
        FluidParams { rho: 1.0, alpha: 1.0, k_r: 8.0 * std::f64::consts::PI * 0.03, theta: 0.5 }
    }
}

/// What drives the inlet over a step: its flow, or its pressure (values at both ends).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inlet {
    Flow { start: f64, end: f64 },
    Pressure { start: f64, end: f64 },
}

/// The outlet pressure over a step: P(tc), the given end value, and dP/dQ for the Robin
/// correction P(tc+h) = end + dp_dq (Q_out(tc+h) − Q_out(tc)) (0: the given value as it is).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outlet {
    pub start: f64,
    pub end: f64,
    pub dp_dq: f64,
}

/// Flows on the faces and pressures on the nodes, at the end of the last step, and the
/// mid-step pressures of that step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FluidState {
    pub q: Vec<f64>,
    pub p: Vec<f64>,
    pub p_mid: Vec<f64>,
}

pub struct Fluid1d {
    pub params: FluidParams,
    pub(crate) dz: f64,
    pub(crate) weight: Vec<f64>,
    pub state: FluidState,
    // Scratch, kept between steps so that a step does not allocate.
    pub(crate) q_mid: Vec<f64>,
    pub(crate) a_mid: Vec<f64>,
    pub(crate) drop: Vec<f64>,
    /// The Robin step's work space (`one_d_robin`), made at its first step.
    pub(crate) robin_work: Option<Box<crate::one_d_robin::RobinWork>>,
}

impl Fluid1d {
    pub fn new(params: FluidParams, grid: &AxialGrid) -> Fluid1d {
        let nodes = grid.nodes;
        Fluid1d {
            params,
            dz: grid.spacing(),
            weight: grid.weights(),
            state: FluidState { q: vec![0.0; nodes + 1], p: vec![0.0; nodes], p_mid: vec![0.0; nodes] },
            q_mid: vec![0.0; nodes + 1],
            a_mid: vec![0.0; nodes],
            drop: vec![0.0; nodes],
            robin_work: None,
        }
    }

    pub fn nodes(&self) -> usize {
        self.weight.len()
    }

    /// Volume of blood for areas `a` (cm³).
    pub fn volume(&self, a: &[f64]) -> f64 {
        a.iter().zip(&self.weight).map(|(a, w)| a * w).sum()
    }

    /// Mid-step face flows for a mid-step inlet flow `q0`; returns the outlet face flow.
    fn flows(&mut self, q0: f64, a0: &[f64], a1: &[f64], dt: f64) {
        let n = self.nodes();
        self.q_mid[0] = q0;
        for i in 0..n {
            self.q_mid[i + 1] = self.q_mid[i] - self.weight[i] * (a1[i] - a0[i]) / dt;
        }
    }

    /// The end-of-step value of a quantity whose θ-average over the step is `mean`.
    pub(crate) fn end_value(&self, mean: f64, start: f64) -> f64 {
        (mean - (1.0 - self.params.theta) * start) / self.params.theta
    }

    /// Pressure drops across the interior faces, drop[f] = p̄_{f} − p̄_{f−1} (f = 1..n−1),
    /// for the current mid-step flows; returns their sum.
    pub(crate) fn drops(&mut self, dt: f64) -> f64 {
        let n = self.nodes();
        let FluidParams { rho, alpha, k_r, .. } = self.params;
        let node_flux = |s: &Self, i: usize| {
            let q = 0.5 * (s.q_mid[i] + s.q_mid[i + 1]);
            alpha * q * q / s.a_mid[i]
        };
        let mut total = 0.0;
        for f in 1..n {
            let a_face = 0.5 * (self.a_mid[f - 1] + self.a_mid[f]);
            let q_new = self.end_value(self.q_mid[f], self.state.q[f]);
            let inertia = rho * (q_new - self.state.q[f]) / dt;
            let convection = rho * (node_flux(self, f) - node_flux(self, f - 1)) / self.dz;
            let friction = rho * k_r * self.q_mid[f] / a_face;
            self.drop[f] = -self.dz / a_face * (inertia + convection + friction);
            total += self.drop[f];
        }
        total
    }

    /// The outlet pressure averaged over the step, for the current mid-step outlet flow.
    pub(crate) fn outlet_mid(&self, outlet: &Outlet) -> f64 {
        let n = self.nodes();
        let q_end = self.end_value(self.q_mid[n], self.state.q[n]);
        let end = outlet.end + outlet.dp_dq * (q_end - self.state.q[n]);
        let theta = self.params.theta;
        theta * end + (1.0 - theta) * outlet.start
    }

    /// One step with the wall's areas at its start (`a0`) and end (`a1`).
    pub fn step(&mut self, a0: &[f64], a1: &[f64], inlet: Inlet, outlet: Outlet, dt: f64) -> Result<(), String> {
        let n = self.nodes();
        let theta = self.params.theta;
        for i in 0..n {
            self.a_mid[i] = theta * a1[i] + (1.0 - theta) * a0[i];
            if !(self.a_mid[i] > 0.0) {
                return Err(format!("the lumen area at node {} is {} cm²; it must stay positive", i + 1, self.a_mid[i]));
            }
        }
        let p_in_mid = match inlet {
            Inlet::Flow { start: _, end } => {
                // Average with this model's own inlet flow at the start, so that the inlet
                // face ends the step exactly at the given value.
                self.flows(theta * end + (1.0 - theta) * self.state.q[0], a0, a1, dt);
                self.drops(dt);
                None
            }
            Inlet::Pressure { start, end } => {
                // G(q0) = Σ drops − (p̄_out − p̄_in): nearly linear in q0 (the convective term
                // is quadratic); Newton with a difference quotient converges in a few steps.
                let p_in = theta * end + (1.0 - theta) * start;
                let g = |s: &mut Self, q0: f64| {
                    s.flows(q0, a0, a1, dt);
                    s.drops(dt) - s.outlet_mid(&outlet) + p_in
                };
                let mut q0 = self.state.q[0];
                let mut converged = false;
                for _ in 0..30 {
                    let g0 = g(self, q0);
                    let dq = 1e-6 * (1.0 + q0.abs());
                    let slope = (g(self, q0 + dq) - g0) / dq;
                    let step = -g0 / slope;
                    q0 += step;
                    if step.abs() <= 1e-13 * (1.0 + q0.abs()) {
                        converged = true;
                        break;
                    }
                }
                if !converged || !q0.is_finite() {
                    return Err(format!("the inlet flow did not converge (last value {q0} cm³/s)"));
                }
                g(self, q0);
                Some(p_in)
            }
        };
        // Pressures: from the inlet pressure when it is given, else from the outlet's.
        let mut p = match p_in_mid {
            Some(p_in) => p_in,
            None => self.outlet_mid(&outlet) - self.drop[1..n].iter().sum::<f64>(),
        };
        for i in 0..n {
            if i > 0 {
                p += self.drop[i];
            }
            self.state.p_mid[i] = p;
            // The end-of-step value whose θ-average with the start is the step's pressure.
            self.state.p[i] = self.end_value(p, self.state.p[i]);
        }
        for f in 0..=n {
            self.state.q[f] = self.end_value(self.q_mid[f], self.state.q[f]);
        }
        Ok(())
    }

    /// Flow at axial position z (cm³/s, end of step), linear between faces.
    pub fn flow_at(&self, z: f64) -> f64 {
        let n = self.nodes();
        // Face positions: 0, dz/2, 3dz/2, ..., L − dz/2, L.
        let face_z = |f: usize| match f {
            0 => 0.0,
            f if f == n => (n - 1) as f64 * self.dz,
            f => (f as f64 - 0.5) * self.dz,
        };
        let mut f = 0;
        while f + 1 < n && face_z(f + 1) < z {
            f += 1;
        }
        let (z0, z1) = (face_z(f), face_z(f + 1));
        let s = if z1 > z0 { ((z - z0) / (z1 - z0)).clamp(0.0, 1.0) } else { 0.0 };
        (1.0 - s) * self.state.q[f] + s * self.state.q[f + 1]
    }

    /// Mid-step pressure at axial position z, linear between nodes.
    pub fn pressure_at(&self, z: f64) -> f64 {
        interpolate(&self.state.p_mid, self.dz, z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_flow_in_a_rigid_tube_has_the_poiseuille_pressure_drop() {
        // With K_R = 8πμ/ρ and a rigid tube, dp/dz = −8πμ Q/A² (Poiseuille: 8μLQ/(πR⁴)).
        let (r, l, mu, q) = (0.5f64, 5.0, 0.03, 10.0);
        let params = FluidParams { rho: 1.0, alpha: 1.0, k_r: 8.0 * std::f64::consts::PI * mu, theta: 0.5 };
        let mut f = Fluid1d::new(params, &AxialGrid::new(11, l, vec![]).unwrap());
        // Start from the steady flow, as a flow-driven FMU does from its inlet value at t0.
        f.state.q = vec![q; 12];
        let a = vec![std::f64::consts::PI * r * r; 11];
        let outlet = Outlet { start: 0.0, end: 0.0, dp_dq: 0.0 };
        for _ in 0..50 {
            f.step(&a, &a, Inlet::Flow { start: q, end: q }, outlet, 1e-3).unwrap();
        }
        let expected = 8.0 * mu * l * q / (std::f64::consts::PI * r.powi(4));
        let drop = f.state.p_mid[0] - f.state.p_mid[10];
        assert!((drop - expected).abs() < 1e-9 * expected, "{drop} vs {expected}");
    }

    #[test]
    fn a_pressure_inlet_finds_the_flow_that_balances_the_drop() {
        let params = FluidParams::default();
        let mut f = Fluid1d::new(params, &AxialGrid::new(11, 5.0, vec![]).unwrap());
        let a = vec![std::f64::consts::PI * 0.25; 11];
        let outlet = Outlet { start: 0.0, end: 0.0, dp_dq: 0.0 };
        for _ in 0..20000 {
            f.step(&a, &a, Inlet::Pressure { start: 100.0, end: 100.0 }, outlet, 1e-3).unwrap();
        }
        // Steady: Q = Δp A² / (ρ K_R L).
        let expected = 100.0 * a[0] * a[0] / (params.rho * params.k_r * 5.0);
        assert!((f.state.q[0] - expected).abs() < 1e-6 * expected, "{} vs {expected}", f.state.q[0]);
    }

    #[test]
    fn the_mid_point_rule_is_second_order_in_time_and_implicit_euler_first() {
        // Rigid tube, no friction, inlet pressure P sin(ωt), outlet 0: ρ (L/A) dQ/dt = P sin(ωt),
        // so Q(t) = A P (1 − cos ωt)/(ρ L ω).
        let (l, a, p, omega) = (5.0, 0.785, 100.0, 2.0 * std::f64::consts::PI * 10.0);
        let error = |theta: f64, dt: f64| {
            let mut f = Fluid1d::new(FluidParams { k_r: 0.0, theta, ..FluidParams::default() }, &AxialGrid::new(11, l, vec![]).unwrap());
            let area = vec![a; 11];
            let outlet = Outlet { start: 0.0, end: 0.0, dp_dq: 0.0 };
            let steps = (0.075 / dt).round() as usize;
            for k in 0..steps {
                let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
                f.step(&area, &area, Inlet::Pressure { start: p * (omega * t0).sin(), end: p * (omega * t1).sin() }, outlet, dt).unwrap();
            }
            let exact = a * p * (1.0 - (omega * 0.075).cos()) / (l * omega);
            (f.state.q[0] - exact).abs() / (a * p / (l * omega))
        };
        let order = |theta| (error(theta, 1e-3) / error(theta, 5e-4)).log2();
        let (mid, euler) = (order(0.5), order(1.0));
        eprintln!("errors: mid-point {:.3e} {:.3e}, implicit Euler {:.3e} {:.3e}", error(0.5, 1e-3), error(0.5, 5e-4), error(1.0, 1e-3), error(1.0, 5e-4));
        assert!((mid - 2.0).abs() < 0.1, "mid-point rule: order {mid}");
        assert!((euler - 1.0).abs() < 0.1, "implicit Euler: order {euler}");
    }

    #[test]
    fn volume_is_conserved_to_round_off_for_any_wall_motion() {
        let mut f = Fluid1d::new(FluidParams::default(), &AxialGrid::new(21, 5.0, vec![]).unwrap());
        let area = |t: f64, i: usize| 0.785 * (1.0 + 0.05 * (3.0 * t + 0.3 * i as f64).sin());
        let outlet = Outlet { start: 0.0, end: 0.0, dp_dq: 200.0 };
        let (dt, mut inflow, mut outflow) = (1e-3, 0.0, 0.0);
        let a_start: Vec<f64> = (0..21).map(|i| area(0.0, i)).collect();
        let mut a0 = a_start.clone();
        for k in 0..500 {
            let a1: Vec<f64> = (0..21).map(|i| area((k + 1) as f64 * dt, i)).collect();
            let (q_in0, q_out0) = (f.state.q[0], f.state.q[21]);
            f.step(&a0, &a1, Inlet::Pressure { start: 50.0, end: 50.0 }, outlet, dt).unwrap();
            inflow += 0.5 * (q_in0 + f.state.q[0]) * dt;
            outflow += 0.5 * (q_out0 + f.state.q[21]) * dt;
            a0 = a1;
        }
        let change = f.volume(&a0) - f.volume(&a_start);
        assert!((inflow - outflow - change).abs() < 1e-12 * inflow.abs().max(1.0), "{inflow} − {outflow} vs {change}");
    }
}
