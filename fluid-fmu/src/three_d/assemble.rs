//! Assembly into the fixed pattern: the element loop, the traction boundaries and the
//! Dirichlet rows. Rows of Dirichlet nodes go to the reaction store instead of the matrix,
//! which gets identity rows there.

use super::element::{dot, ElementState, StepCoefficients};
use super::pattern::dof;
use super::{NavierStokes, Point};

impl NavierStokes {
    /// Assemble the right-hand side, and the matrix and reaction store when `matrix`.
    pub(super) fn assemble(&mut self, c: &StepCoefficients, given: &[Point], pressures: &[f64], matrix: bool) {
        self.rhs.fill(0.0);
        for r in &mut self.reaction_rhs {
            *r = [0.0; 3];
        }
        if matrix {
            self.values.fill(0.0);
            self.reaction_values.fill(0.0);
        }
        let rho = c.rho;
        for (e, t) in self.tets.iter().enumerate() {
            let tet = &self.geometry[e];
            let conv = t.map(|i| self.convection[i]);
            let es = ElementState::new(tet, conv, c);
            let hist = t.map(|i| self.history[i]);
            let sum_hist: Point = [0, 1, 2].map(|k| hist.iter().map(|h| h[k]).sum());
            let v4 = tet.volume / 4.0;
            for a in 0..4 {
                let ia = t[a];
                let d = self.dirichlet_index[ia];
                // Right-hand side of node a: ρ(h, φ_a) + τρ(h, ū·∇φ_a) for momentum,
                // τρ(h, ∇φ_a) for continuity.
                let momentum = es.history_load(tet, rho, &hist, a);
                if d == u32::MAX {
                    for k in 0..3 {
                        self.rhs[dof(ia, k)] += momentum[k];
                    }
                } else {
                    let r = &mut self.reaction_rhs[d as usize];
                    for k in 0..3 {
                        r[k] += momentum[k];
                    }
                }
                self.rhs[dof(ia, 3)] += es.tau * rho * v4 * dot(sum_hist, tet.grad[a]);
                if !matrix {
                    continue;
                }
                for b in 0..4 {
                    let ib = t[b];
                    let pair = es.pair(tet, c, a, b);
                    let kc = self.rank_col[e][4 * a + b] as usize;
                    if d == u32::MAX {
                        for k in 0..3 {
                            self.values[self.pattern.slot(ib, k, kc, k)] += pair.k;
                        }
                        let pressure_col = self.pattern.slot(ib, 3, kc, 0);
                        for k in 0..3 {
                            self.values[pressure_col + k] += pair.g[k];
                        }
                    } else {
                        let at = self.reaction_start[d as usize] + 4 * self.rank_row[e][4 * a + b] as usize;
                        self.reaction_values[at] += pair.k;
                        for k in 0..3 {
                            self.reaction_values[at + 1 + k] += pair.g[k];
                        }
                    }
                    for k in 0..3 {
                        self.values[self.pattern.slot(ib, k, kc, 3)] += pair.d[k];
                    }
                    self.values[self.pattern.slot(ib, 3, kc, 3)] += pair.s;
                }
            }
        }
        self.assemble_tractions(c, pressures, matrix);
        // Dirichlet rows: identity, the given velocity on the right.
        for (d, &i) in self.dirichlet.iter().enumerate() {
            for k in 0..3 {
                self.rhs[dof(i, k)] = given[d][k];
            }
            if matrix {
                let own = self.pattern.rank(i, i);
                for k in 0..3 {
                    self.values[self.pattern.slot(i, k, own, k)] = 1.0;
                }
            }
        }
    }

    /// Traction boundaries: the load −P ∫ φ_a n, and backflow stabilization
    /// −βρ ∫ (u*·n)₋ φ_b φ_a on the velocity block where the convecting flow enters.
    fn assemble_tractions(&mut self, c: &StepCoefficients, pressures: &[f64], matrix: bool) {
        let beta = self.params.backflow;
        for (b, boundary) in self.traction.iter().enumerate() {
            for (t, av) in boundary.triangles.iter().zip(&boundary.area_vectors) {
                for &i in t {
                    let load: Point = av.map(|x| -pressures[b] * x / 3.0);
                    match self.dirichlet_index[i] {
                        u32::MAX => (0..3).for_each(|k| self.rhs[dof(i, k)] += load[k]),
                        d => (0..3).for_each(|k| self.reaction_rhs[d as usize][k] += load[k]),
                    }
                }
                if !matrix || beta == 0.0 || !boundary.backflow {
                    continue;
                }
                let mean: Point = [0, 1, 2].map(|k| t.iter().map(|&i| self.convection[i][k]).sum::<f64>() / 3.0);
                let inflow = dot(mean, *av).min(0.0); // (u*·n)₋ times the area
                if inflow == 0.0 {
                    continue;
                }
                for (a, &ia) in t.iter().enumerate() {
                    for (bb, &ib) in t.iter().enumerate() {
                        let term = -beta * c.rho * inflow / 12.0 * if a == bb { 2.0 } else { 1.0 };
                        match self.dirichlet_index[ia] {
                            u32::MAX => {
                                let kc = self.pattern.rank(ib, ia);
                                for k in 0..3 {
                                    self.values[self.pattern.slot(ib, k, kc, k)] += term;
                                }
                            }
                            d => {
                                let at = self.reaction_start[d as usize] + 4 * self.pattern.rank(ia, ib);
                                self.reaction_values[at] += term;
                            }
                        }
                    }
                }
            }
        }
    }
}
