//! Step 2: the pressure equation, its constant matrix, the right-hand side's parts, the solve
//! and the flow through each traction boundary.

use super::Projection;
use crate::three_d::element::dot;
use crate::three_d::Point;

impl Projection {
    /// The pressure matrix for step length dt and BDF weight a0, and the solver's set-up.
    pub(super) fn setup_pressure(&mut self, dt: f64, a0: f64) -> Result<(), String> {
        let (rho, mu) = (self.params.rho, self.params.mu);
        self.gamma = dt / (a0 * rho);
        self.pressure_full.fill(0.0);
        for (e, tet) in self.geometry.iter().enumerate() {
            let h = tet.size;
            // Tezduyar's τ without the convective part, which would make the matrix change
            // with the flow.
            self.tau[e] = ((2.0 * rho / dt).powi(2) + (12.0 * mu / (h * h)).powi(2)).powf(-0.5);
            let weight = (self.gamma + self.tau[e]) * tet.volume;
            for a in 0..4 {
                for b in 0..4 {
                    self.pressure_full[self.slots[e][4 * a + b] as usize] += weight * dot(tet.grad[a], tet.grad[b]);
                }
            }
        }
        // The solved matrix: p is given on traction boundaries, so their rows and columns
        // become identity (symmetric elimination; `solve_pressure` lifts the columns).
        self.pressure_reduced.copy_from_slice(&self.pressure_full);
        for j in 0..self.nodes.len() {
            if self.pressure_boundary[j] == u32::MAX {
                continue;
            }
            let start = self.pattern.row_start(j);
            for (k, &i) in self.pattern.row(j).iter().enumerate() {
                if i != j {
                    self.pressure_reduced[start + k] = 0.0;
                    let s = self.pattern.slot(i, j);
                    self.pressure_reduced[s] = 0.0;
                }
            }
            self.pressure_reduced[self.pattern.diagonal_slot(j)] = 1.0;
        }
        self.pressure_solver.setup(&self.pressure_reduced).map_err(|e| format!("pressure matrix ({}): {e}", self.backend.name()))
    }

    /// The right-hand side's parts that step 1 fixes:
    /// Σ_K V_K (γ ∇pⁿ + τ_K ξ̄ + ū)·∇φ_a, with ξ the τ-weighted lumped projection of ∇p*,
    /// p* = (1 + ω) pⁿ − ω pⁿ⁻¹ extrapolated: lagging ξ by a whole step would add τ∇(pⁿ⁺¹ − pⁿ)
    /// to the projection's γ∇(pⁿ⁺¹ − pⁿ) and make the pressure trail the flow (by 40% of
    /// each step's change at small steps, where τ ≈ Δt/(2ρ)).
    pub(super) fn pressure_step_base(&mut self, w: f64) {
        let n = self.nodes.len();
        let mut weight = std::mem::take(&mut self.pressure_rhs);
        weight.fill(0.0);
        for g in &mut self.gradient {
            *g = [0.0; 3];
        }
        for (e, (t, tet)) in self.tets.iter().zip(&self.geometry).enumerate() {
            let s = &self.state;
            let grad_p: Point = [0, 1, 2].map(|c| (0..4).map(|b| ((1.0 + w) * s.p[t[b]] - w * s.p_old[t[b]]) * tet.grad[b][c]).sum());
            let v = self.tau[e] * tet.volume / 4.0;
            for &i in t {
                weight[i] += v;
                for c in 0..3 {
                    self.gradient[i][c] += v * grad_p[c];
                }
            }
        }
        for i in 0..n {
            for c in 0..3 {
                self.gradient[i][c] /= weight[i];
            }
        }
        self.pressure_rhs = weight;
        self.pressure_base.fill(0.0);
        for (e, (t, tet)) in self.tets.iter().zip(&self.geometry).enumerate() {
            let mut field = [0.0; 3];
            for &i in t {
                for c in 0..3 {
                    field[c] += self.tau[e] * self.gradient[i][c] / 4.0 + self.tilde[c * n + i] / 4.0;
                }
            }
            for b in 0..4 {
                for c in 0..3 {
                    field[c] += self.gamma * self.state.p[t[b]] * tet.grad[b][c];
                }
            }
            for a in 0..4 {
                self.pressure_base[t[a]] += tet.volume * dot(field, tet.grad[a]);
            }
        }
    }

    /// Solve for pⁿ⁺¹ with the end-of-step Dirichlet velocities `given` and traction
    /// pressures; then each traction boundary's flow. Returns the solver's iterations.
    pub(super) fn solve_pressure(&mut self, given: &[Point], pressures: &[f64]) -> Result<usize, String> {
        let n = self.nodes.len();
        self.pressure_rhs.copy_from_slice(&self.pressure_base);
        for (f, av) in &self.dirichlet_faces {
            let g = f.map(|i| match self.dirichlet_index[i] {
                u32::MAX => [0, 1, 2].map(|c| self.tilde[c * n + i]),
                d => given[d as usize],
            });
            let sum: Point = [0, 1, 2].map(|c| g[0][c] + g[1][c] + g[2][c]);
            for (a, &i) in f.iter().enumerate() {
                // ∫ g·n φ_a for P1 g: (A/12)(Σ_b g_b + g_a)·n.
                self.pressure_rhs[i] -= dot([0, 1, 2].map(|c| sum[c] + g[a][c]), *av) / 12.0;
            }
        }
        // Lift the given pressures out of the free rows.
        self.pressure_reduced_rhs.copy_from_slice(&self.pressure_rhs);
        for j in 0..n {
            let k = self.pressure_boundary[j];
            if k == u32::MAX {
                continue;
            }
            let pj = pressures[k as usize];
            let start = self.pattern.row_start(j);
            for (s, &i) in self.pattern.row(j).iter().enumerate() {
                if self.pressure_boundary[i] == u32::MAX {
                    self.pressure_reduced_rhs[i] -= self.pressure_full[start + s] * pj;
                }
            }
        }
        for j in 0..n {
            let k = self.pressure_boundary[j];
            if k != u32::MAX {
                self.pressure_reduced_rhs[j] = pressures[k as usize];
                self.pressure_new[j] = pressures[k as usize];
            }
        }
        let info = self.pressure_solver.solve(&self.pressure_reduced_rhs, &mut self.pressure_new).map_err(|e| format!("pressure step: {e}"))?;
        if let Some(i) = self.pressure_new.iter().position(|v| !v.is_finite()) {
            return Err(format!("the pressure is not finite at node {i}"));
        }
        // Flow out through each traction boundary: the residual of its nodes' equations.
        for (k, b) in self.traction.iter().enumerate() {
            let mut flow = 0.0;
            for &i in &b.nodes {
                let start = self.pattern.row_start(i);
                let ap: f64 = self.pattern.row(i).iter().enumerate().map(|(s, &j)| self.pressure_full[start + s] * self.pressure_new[j]).sum();
                flow += self.pressure_rhs[i] - ap;
            }
            self.state.flows[k] = flow;
        }
        Ok(info.iterations)
    }
}
