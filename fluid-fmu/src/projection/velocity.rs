//! Step 1: the velocity's advection–diffusion matrix (one scalar matrix for the three
//! components) and right-hand sides, with pⁿ explicit. Rows of Dirichlet nodes go to the
//! reaction store; the matrix gets identity rows there.

use super::{Projection, STRIDE};
use crate::three_d::element::{dot, mass, ElementState, StepCoefficients};
use crate::three_d::Point;

impl Projection {
    pub(super) fn assemble_velocity(&mut self, dt: f64, a0: f64, explicit: &[Point]) {
        let n = self.nodes.len();
        self.velocity_values.fill(0.0);
        self.velocity_rhs.fill(0.0);
        self.reaction_values.fill(0.0);
        for r in &mut self.reaction_rhs {
            *r = [0.0; 3];
        }
        let rho = self.params.rho;
        let c = StepCoefficients { rho, mu: self.params.mu, dt, a0 };
        // Local borrows, so that the scatters below need not reload each vector's address
        // after every store.
        let (values, rhs, reactions, reaction_rhs) = (&mut self.velocity_values[..], &mut self.velocity_rhs[..], &mut self.reaction_values[..], &mut self.reaction_rhs[..]);
        let (convection, history, p) = (&self.convection[..], &self.history[..], &self.state.p[..]);
        for (e, t) in self.tets.iter().enumerate() {
            let tet = &self.geometry[e];
            let slots = &self.slots[e];
            let es = ElementState::new(tet, t.map(|i| convection[i]), &c);
            let hist = t.map(|i| history[i]);
            let grad_p: Point = [0, 1, 2].map(|k| (0..4).map(|b| p[t[b]] * tet.grad[b][k]).sum());
            let v4 = tet.volume / 4.0;
            // ρ(h, φ_a) + τ(ρh, ū·∇φ_a): the history; the pressure pⁿ goes with the pair
            // terms below.
            let loads = es.history_loads(tet, rho, &hist);
            for a in 0..4 {
                let ia = t[a];
                let d = self.dirichlet_index[ia];
                let momentum = loads[a];
                if d == u32::MAX {
                    for k in 0..3 {
                        // (∂_k pⁿ, φ_a) + τ(∂_k pⁿ, ū·∇φ_a), moved to the right. The gradient
                        // form leaves μ∂ũ/∂n = 0 on traction boundaries, whose pressure the
                        // projection imposes: a jump of the boundary pressure then enters
                        // through the pressure step as a potential flow, not as an impulse on
                        // the boundary's layer of cells (which, at the wall, made the inlet
                        // corner ring with 10× the flow's speed).
                        let pressure = -(v4 + es.tau * tet.volume * es.streamline[a]) * grad_p[k];
                        rhs[k * n + ia] += momentum[k] + pressure;
                    }
                    for b in 0..4 {
                        values[slots[4 * a + b] as usize] += es.pair_k(tet, &c, a, b);
                    }
                } else {
                    let d = d as usize;
                    for k in 0..3 {
                        reaction_rhs[d][k] += momentum[k];
                    }
                    let row = self.pattern.row_start(ia);
                    for b in 0..4 {
                        let pair = es.pair(tet, &c, a, b);
                        let at = self.reaction_start[d] + STRIDE * (slots[4 * a + b] as usize - row);
                        reactions[at] += pair.k;
                        for k in 0..3 {
                            reactions[at + 1 + k] += pair.g[k];
                        }
                        reactions[at + 4] += mass(tet, a, b);
                    }
                }
            }
        }
        self.assemble_backflow(rho);
        // Dirichlet rows: identity, the start-of-step velocity on the right.
        for (d, &i) in self.dirichlet.iter().enumerate() {
            let own = self.pattern.diagonal_slot(i);
            let start = self.pattern.row_start(i);
            self.velocity_values[start..start + self.pattern.row(i).len()].fill(0.0);
            self.velocity_values[own] = 1.0;
            for k in 0..3 {
                self.velocity_rhs[k * n + i] = explicit[d][k];
            }
        }
    }

    /// Backflow stabilization on the traction boundaries, −βρ ∫ (u*·n)₋ φ_b φ_a where the
    /// convecting flow enters. (Their load −P ∫ φ_a n goes to the reactions in `finish_step`:
    /// step 1 itself does not read the traction pressures.)
    fn assemble_backflow(&mut self, rho: f64) {
        let beta = self.params.backflow;
        if beta == 0.0 {
            return;
        }
        for boundary in self.traction.iter().filter(|b| b.backflow) {
            for (t, av) in boundary.triangles.iter().zip(&boundary.area_vectors) {
                let mean: Point = [0, 1, 2].map(|k| t.iter().map(|&i| self.convection[i][k]).sum::<f64>() / 3.0);
                let inflow = dot(mean, *av).min(0.0); // (u*·n)₋ times the area
                if inflow == 0.0 {
                    continue;
                }
                for &ia in t {
                    for &ib in t {
                        let term = -beta * rho * inflow / 12.0 * if ia == ib { 2.0 } else { 1.0 };
                        let slot = self.pattern.slot(ia, ib);
                        match self.dirichlet_index[ia] {
                            u32::MAX => self.velocity_values[slot] += term,
                            d => self.reaction_values[self.reaction_start[d as usize] + STRIDE * (slot - self.pattern.row_start(ia))] += term,
                        }
                    }
                }
            }
        }
    }
}
