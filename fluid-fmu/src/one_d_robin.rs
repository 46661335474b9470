//! The 1D fluid with a Robin wall: instead of the wall's end-of-step area, the wall's area as
//! a linear function of the pressure on it (Robin–Neumann coupling, Badia, Nobile and Vergara
//! 2008), at each node
//!
//!   Aᵢⁿ⁺¹ = A_w,i + C_i (pᵢⁿ⁺¹ − p_w,i),
//!
//! A_w the wall's area for the pressure p_w it was last loaded with, and C = ∂A/∂p its
//! compliance there. A coupling iterate that converges has pⁿ⁺¹ = p_w, so Aⁿ⁺¹ = A_w: the
//! Dirichlet solution. On the way the fluid already feels the wall's stiffness, which is what
//! the fixed-point iteration on the area alone must find column by column.
//!
//! The area now depends on the pressure, so the step is no longer explicit in the flows. It is
//! Newton's method on the mid-step face flows and node pressures, interleaved
//! (Q̄₀, p̄₀, Q̄₁, …, p̄ₙ₋₁, Q̄ₙ), whose Jacobian is banded (two diagonals either side): the
//! inlet, continuity at each node, momentum on each interior face (`Fluid1d::drops`), the
//! outlet. The Jacobian is by finite differences, five colours of columns. The converged
//! areas then go through the Dirichlet step, so the volume balance still holds to round-off.

use linalg::banded::Banded;

use crate::one_d::{Fluid1d, FluidState, Inlet, Outlet};

/// The wall's answer at the last coupling iterate, node by node.
#[derive(Debug, Clone, Copy)]
pub struct RobinWall<'a> {
    /// A_w: the area the wall gave (cm²).
    pub area: &'a [f64],
    /// p_w: the pressure that area is the answer to (dyn/cm²).
    pub pressure: &'a [f64],
    /// C = ∂A/∂p (cm⁴/dyn); negative values are taken as 0 (an accelerated iterate can
    /// overshoot, and a negative compliance would make the tube's volume fall as it fills).
    pub compliance: &'a [f64],
}

const BAND: usize = 2;
const MAX_NEWTON: usize = 30;
/// Newton stops when no unknown changes by more than this relative to 1 + the largest of its
/// kind (flow or pressure), far below any coupling tolerance; or, when round-off does not
/// let it get there, at up to 1e3 times this once the changes stop halving.
const NEWTON_TOLERANCE: f64 = 1e-12;

/// The Robin step's Newton unknowns, residuals and Jacobian, and the state it starts from.
pub(crate) struct RobinWork {
    start: FluidState,
    x: Vec<f64>,
    r: Vec<f64>,
    shifted: Vec<f64>,
    delta: Vec<f64>,
    jacobian: Banded,
}

impl RobinWork {
    fn new(nodes: usize, state: &FluidState) -> RobinWork {
        let size = 2 * nodes + 1;
        RobinWork { start: state.clone(), x: vec![0.0; size], r: vec![0.0; size], shifted: vec![0.0; size], delta: vec![0.0; size], jacobian: Banded::new(size, BAND, BAND) }
    }
}

impl Fluid1d {
    /// One step with the wall's area at the start (`a0`) and its Robin answer for the end.
    /// Returns the end-of-step areas the step used.
    pub fn step_robin(&mut self, a0: &[f64], wall: RobinWall, inlet: Inlet, outlet: Outlet, dt: f64, a1: &mut [f64]) -> Result<(), String> {
        let n = self.nodes();
        // Kept between steps, so that a step does not allocate.
        let mut work = self.robin_work.take().unwrap_or_else(|| Box::new(RobinWork::new(n, &self.state)));
        let result = self.robin_newton(&mut work, a0, wall, inlet, outlet, dt, a1);
        self.robin_work = Some(work);
        result
    }

    #[allow(clippy::too_many_arguments)]
    fn robin_newton(&mut self, work: &mut RobinWork, a0: &[f64], wall: RobinWall, inlet: Inlet, outlet: Outlet, dt: f64, a1: &mut [f64]) -> Result<(), String> {
        let n = self.nodes();
        let RobinWork { start, x, r, shifted, delta, jacobian } = work;
        start.clone_from(&self.state);
        let start = &*start;
        // The Dirichlet step on the wall's own area is the first guess (exact when C = 0).
        a1.copy_from_slice(wall.area);
        self.step(a0, a1, inlet, outlet, dt)?;
        for i in 0..n {
            x[2 * i + 1] = self.state.p_mid[i];
        }
        for f in 0..=n {
            x[2 * f] = self.q_mid[f];
        }
        self.state.clone_from(start);

        let (mut converged, mut last_change) = (false, f64::INFINITY);
        for _ in 0..MAX_NEWTON {
            self.robin_residual(x, a0, &wall, start, inlet, &outlet, dt, r)?;
            jacobian.clear();
            for colour in 0..=2 * BAND {
                shifted.copy_from_slice(x);
                for j in (colour..x.len()).step_by(2 * BAND + 1) {
                    shifted[j] += perturbation(x[j]);
                }
                self.robin_residual(shifted, a0, &wall, start, inlet, &outlet, dt, delta)?;
                for j in (colour..x.len()).step_by(2 * BAND + 1) {
                    let h = shifted[j] - x[j];
                    for i in j.saturating_sub(BAND)..=(j + BAND).min(x.len() - 1) {
                        jacobian.set(i, j, (delta[i] - r[i]) / h);
                    }
                }
            }
            if !jacobian.factorize() {
                return Err("the Robin wall's Newton matrix is singular (is a compliance or an area not finite?)".into());
            }
            r.iter_mut().for_each(|v| *v = -*v);
            jacobian.solve(r);
            for (xj, dj) in x.iter_mut().zip(r.iter()) {
                *xj += dj;
            }
            // Each kind of unknown against its largest (flows, pressures): round-off is
            // relative to those, not to each entry.
            let scale = |kind: usize| 1.0 + x.iter().skip(kind).step_by(2).fold(0.0, |m: f64, v| m.max(v.abs()));
            let scales = [scale(0), scale(1)];
            let change = r.iter().enumerate().fold(0.0, |m: f64, (j, d)| m.max(d.abs() / scales[j % 2]));
            if !change.is_finite() {
                return Err("the Robin wall's Newton iteration produced a value that is not finite".into());
            }
            // Converged, or at the round-off floor (no longer halving below a loose bound).
            if change <= NEWTON_TOLERANCE || (change <= 1e3 * NEWTON_TOLERANCE && change > 0.5 * last_change) {
                converged = true;
                break;
            }
            last_change = change;
        }
        if !converged {
            return Err(format!("the Robin wall's Newton iteration did not converge in {MAX_NEWTON} iterations"));
        }
        for i in 0..n {
            a1[i] = robin_area(&wall, i, self.end_value(x[2 * i + 1], start.p[i]));
        }
        self.step(a0, a1, inlet, outlet, dt)
    }

    /// The residuals of the interleaved system at `x`, the step starting from `start`.
    #[allow(clippy::too_many_arguments)]
    fn robin_residual(&mut self, x: &[f64], a0: &[f64], wall: &RobinWall, start: &FluidState, inlet: Inlet, outlet: &Outlet, dt: f64, r: &mut [f64]) -> Result<(), String> {
        let n = self.nodes();
        let theta = self.params.theta;
        for f in 0..=n {
            self.q_mid[f] = x[2 * f];
        }
        // The state is the step's start here: drops() and outlet_mid() read its flows.
        for i in 0..n {
            let a1 = robin_area(wall, i, self.end_value(x[2 * i + 1], start.p[i]));
            self.a_mid[i] = theta * a1 + (1.0 - theta) * a0[i];
            if !(self.a_mid[i] > 0.0) {
                return Err(format!("the lumen area at node {} is {} cm²; it must stay positive", i + 1, self.a_mid[i]));
            }
            r[2 * i + 1] = x[2 * i + 2] - x[2 * i] + self.weight[i] * (a1 - a0[i]) / dt;
        }
        self.drops(dt);
        r[0] = match inlet {
            Inlet::Flow { end, .. } => x[0] - (theta * end + (1.0 - theta) * start.q[0]),
            Inlet::Pressure { start: p0, end } => x[1] - (theta * end + (1.0 - theta) * p0),
        };
        for f in 1..n {
            r[2 * f] = x[2 * f + 1] - x[2 * f - 1] - self.drop[f];
        }
        r[2 * n] = x[2 * n - 1] - self.outlet_mid(outlet);
        Ok(())
    }
}

fn robin_area(wall: &RobinWall, i: usize, p_end: f64) -> f64 {
    wall.area[i] + wall.compliance[i].max(0.0) * (p_end - wall.pressure[i])
}

fn perturbation(x: f64) -> f64 {
    1e-7 * x.abs().max(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::one_d::FluidParams;
    use mesh::axial::AxialGrid;

    #[test]
    fn with_no_compliance_the_robin_step_is_the_dirichlet_step() {
        let grid = AxialGrid::new(21, 5.0, vec![]).unwrap();
        let (mut a, mut b) = (Fluid1d::new(FluidParams::default(), &grid), Fluid1d::new(FluidParams::default(), &grid));
        let a0 = vec![0.785; 21];
        let a_end: Vec<f64> = (0..21).map(|i| 0.785 * (1.0 + 0.01 * (i as f64 * 0.3).sin())).collect();
        let zero = vec![0.0; 21];
        let outlet = Outlet { start: 0.0, end: 0.0, dp_dq: 100.0 };
        let inlet = Inlet::Pressure { start: 100.0, end: 200.0 };
        a.step(&a0, &a_end, inlet, outlet, 1e-3).unwrap();
        let mut a1 = vec![0.0; 21];
        b.step_robin(&a0, RobinWall { area: &a_end, pressure: &zero, compliance: &zero }, inlet, outlet, 1e-3, &mut a1).unwrap();
        assert_eq!(a.state, b.state);
    }

    /// A wall that is a linear spring, A = A₀ + C p, is answered exactly by its Robin data at
    /// any linearization point, so the Robin step is the coupled step itself: the wall's law
    /// holds at every step, and a pressure front travels at c = √(A/(ρ C)) (Moens–Korteweg
    /// for this compliance).
    #[test]
    fn a_linear_wall_given_as_robin_data_is_the_compliant_tube() {
        let grid = AxialGrid::new(81, 10.0, vec![]).unwrap();
        let (a_ref, c, rho) = (0.785, 2e-5, 1.0);
        let params = FluidParams { theta: 0.5, rho, k_r: 0.0, ..FluidParams::default() };
        let mut fluid = Fluid1d::new(params, &grid);
        let n = grid.nodes;
        let speed = (a_ref / (rho * c)).sqrt();
        // The outlet's characteristic impedance ρc/A, so that the front leaves.
        let outlet = |p: f64| Outlet { start: p, end: p, dp_dq: rho * speed / a_ref };
        let dt = 2e-4;
        let mut a0 = vec![a_ref; n];
        // Linearized about p = 0 wherever the wall stands: A_w = A₀, p_w = 0.
        let (area, p_w, comp) = (vec![a_ref; n], vec![0.0; n], vec![c; n]);
        let (mut a1, mut arrival) = (vec![0.0; n], None);
        let (amplitude, ramp, mid) = (1e3, 2e-3, n / 2);
        for k in 0..300 {
            let t = (k + 1) as f64 * dt;
            let inlet = Inlet::Pressure { start: amplitude * ((t - dt) / ramp).min(1.0), end: amplitude * (t / ramp).min(1.0) };
            let last = fluid.state.p_mid[mid];
            fluid.step_robin(&a0, RobinWall { area: &area, pressure: &p_w, compliance: &comp }, inlet, outlet(0.0), dt, &mut a1).unwrap();
            for i in 0..n {
                let law = a_ref + c * fluid.state.p[i];
                assert!((a1[i] - law).abs() < 1e-10 * a_ref, "step {k}, node {i}: area {} against the law's {law}", a1[i]);
            }
            let now = fluid.state.p_mid[mid];
            if arrival.is_none() && now >= 0.5 * amplitude {
                // The mid-step pressure crosses half the amplitude between t − dt/2 − dt and t − dt/2.
                arrival = Some(t - 1.5 * dt + dt * (0.5 * amplitude - last) / (now - last));
            }
            a0.copy_from_slice(&a1);
        }
        // Half the ramp's amplitude leaves the inlet at ramp/2 and reaches the middle L/(2c) later.
        let expected = 0.5 * ramp + 5.0 / speed;
        let arrival = arrival.expect("the front reached the middle");
        eprintln!("front at the middle: {arrival:.5} s, expected {expected:.5} s (c = {speed:.1} cm/s)");
        assert!((arrival - expected).abs() < 0.01 * expected, "arrival {arrival} against {expected}");
    }
}
