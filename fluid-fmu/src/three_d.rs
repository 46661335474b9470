//! 3D incompressible Navier–Stokes, P1–P1 on tetrahedra, on a fixed mesh (work in progress:
//! the kernel only, without its FMU).
//!
//! Implicit Euler in time with the convecting velocity taken from the last step (an Oseen
//! problem per step), pressure-stabilized Petrov–Galerkin (PSPG, Tezduyar) so that equal-order
//! velocity and pressure are stable:
//!
//!   ρ/Δt (u − uⁿ, v) + ρ(uⁿ·∇u, v) + μ(∇u, ∇v) − (p, ∇·v) = 0,
//!   (∇·u, q) + Σ_K τ_K (ρ(u − uⁿ)/Δt + ρ uⁿ·∇u + ∇p, ∇q)_K = 0,
//!
//! with τ_K = ((2ρ/Δt)² + (2ρ|uⁿ|/h)² + (12μ/h²)²)^(−1/2). Velocity is given on the Dirichlet
//! nodes (inlet profile, wall); elsewhere on the boundary the do-nothing condition
//! μ ∂u/∂n − p n = 0 holds (the outlet). The sparsity pattern and the symbolic LU are computed
//! once; each step refactorizes numerically.

use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Mat};

pub type Point = [f64; 3];

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NsParams {
    pub rho: f64,
    pub mu: f64,
}

/// Gradients of the four P1 basis functions of a tetrahedron, and its volume.
fn gradients(p: [Point; 4]) -> ([[f64; 3]; 4], f64) {
    let e = |i: usize| [p[i][0] - p[0][0], p[i][1] - p[0][1], p[i][2] - p[0][2]];
    let (a, b, c) = (e(1), e(2), e(3));
    // Rows of the inverse Jacobian are the gradients of basis functions 1..3.
    let det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
    let cross = |u: [f64; 3], v: [f64; 3]| [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    let g1 = cross(b, c).map(|x| x / det);
    let g2 = cross(c, a).map(|x| x / det);
    let g3 = cross(a, b).map(|x| x / det);
    let g0 = [-(g1[0] + g2[0] + g3[0]), -(g1[1] + g2[1] + g3[1]), -(g1[2] + g2[2] + g3[2])];
    ([g0, g1, g2, g3], det / 6.0)
}

pub struct NavierStokes {
    pub params: NsParams,
    nodes: Vec<Point>,
    tets: Vec<[usize; 4]>,
    /// Velocity at each node (cm/s) and pressure (dyn/cm²), after the last step.
    pub u: Vec<Point>,
    pub p: Vec<f64>,
    /// Prescribed velocity per node (None: free).
    pub dirichlet: Vec<Option<Point>>,
    symbolic: Option<SymbolicLu<usize>>,
}

fn dof(node: usize, component: usize) -> usize {
    4 * node + component
}

impl NavierStokes {
    pub fn new(params: NsParams, nodes: Vec<Point>, tets: Vec<[usize; 4]>) -> NavierStokes {
        let n = nodes.len();
        NavierStokes { params, nodes, tets, u: vec![[0.0; 3]; n], p: vec![0.0; n], dirichlet: vec![None; n], symbolic: None }
    }

    /// One implicit Euler step of length dt.
    pub fn step(&mut self, dt: f64) -> Result<(), String> {
        let NsParams { rho, mu } = self.params;
        let n = self.nodes.len();
        let mut triplets: Vec<Triplet<usize, usize, f64>> = Vec::with_capacity(self.tets.len() * 256);
        let mut rhs = vec![0.0; 4 * n];
        let fixed = |i: usize| self.dirichlet[i].is_some();
        for t in &self.tets {
            let p = t.map(|i| self.nodes[i]);
            let (g, vol) = gradients(p);
            let h = (6.0 * std::f64::consts::SQRT_2 * vol).cbrt();
            let mean_u: Point = [0, 1, 2].map(|c| t.iter().map(|&i| self.u[i][c]).sum::<f64>() / 4.0);
            let speed = (mean_u[0].powi(2) + mean_u[1].powi(2) + mean_u[2].powi(2)).sqrt();
            let tau = ((2.0 * rho / dt).powi(2) + (2.0 * rho * speed / h).powi(2) + (12.0 * mu / (h * h)).powi(2)).powf(-0.5);
            let sum_u: Point = [0, 1, 2].map(|c| t.iter().map(|&i| self.u[i][c]).sum::<f64>());
            for a in 0..4 {
                let ia = t[a];
                // ∫ uⁿ φ_a, for the convecting velocity of the convection term: (V/20)(Σ uⁿ + uⁿ_a).
                let weighted: Point = [0, 1, 2].map(|c| vol / 20.0 * (sum_u[c] + self.u[ia][c]));
                for b in 0..4 {
                    let ib = t[b];
                    let mass = vol / 20.0 * if a == b { 2.0 } else { 1.0 };
                    let grad_dot = g[a][0] * g[b][0] + g[a][1] * g[b][1] + g[a][2] * g[b][2];
                    let convect = weighted[0] * g[b][0] + weighted[1] * g[b][1] + weighted[2] * g[b][2];
                    let mean_convect = mean_u[0] * g[b][0] + mean_u[1] * g[b][1] + mean_u[2] * g[b][2];
                    // Momentum rows of node a.
                    if !fixed(ia) {
                        let diag = rho / dt * mass + mu * vol * grad_dot + rho * convect;
                        for c in 0..3 {
                            triplets.push(Triplet::new(dof(ia, c), dof(ib, c), diag));
                            // −(p, ∂v/∂x_c): −(V/4) ∂φ_a/∂x_c p_b.
                            triplets.push(Triplet::new(dof(ia, c), dof(ib, 3), -vol / 4.0 * g[a][c]));
                            rhs[dof(ia, c)] += rho / dt * mass * self.u[ib][c];
                        }
                    }
                    // Continuity row of node a: (∇·u, φ_a) + PSPG.
                    for c in 0..3 {
                        let value = vol / 4.0 * g[b][c] + tau * (rho / dt * vol / 4.0 * g[a][c] + rho * vol * mean_convect * g[a][c]);
                        triplets.push(Triplet::new(dof(ia, 3), dof(ib, c), value));
                    }
                    triplets.push(Triplet::new(dof(ia, 3), dof(ib, 3), tau * vol * grad_dot));
                    for c in 0..3 {
                        rhs[dof(ia, 3)] += tau * rho / dt * vol / 4.0 * g[a][c] * self.u[ib][c];
                    }
                }
            }
        }
        for i in 0..n {
            if let Some(v) = self.dirichlet[i] {
                for c in 0..3 {
                    triplets.push(Triplet::new(dof(i, c), dof(i, c), 1.0));
                    rhs[dof(i, c)] = v[c];
                }
            }
        }
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(4 * n, 4 * n, &triplets).map_err(|e| format!("assembly: {e:?}"))?;
        if self.symbolic.is_none() {
            self.symbolic = Some(SymbolicLu::try_new(a.symbolic()).map_err(|e| format!("symbolic LU: {e:?}"))?);
        }
        let lu = Lu::try_new_with_symbolic(self.symbolic.clone().expect("made above"), a.as_ref()).map_err(|e| format!("LU: {e:?}"))?;
        let mut x = Mat::<f64>::from_fn(4 * n, 1, |i, _| rhs[i]);
        lu.solve_in_place_with_conj(Conj::No, x.as_mut());
        for i in 0..n {
            self.u[i] = [x[(dof(i, 0), 0)], x[(dof(i, 1), 0)], x[(dof(i, 2), 0)]];
            self.p[i] = x[(dof(i, 3), 0)];
        }
        if self.u.iter().flatten().chain(&self.p).any(|v| !v.is_finite()) {
            return Err("the solution is not finite".into());
        }
        Ok(())
    }

    /// Flux ∫ u·n over triangles (outward by their orientation).
    pub fn flux(&self, triangles: &[[usize; 3]]) -> f64 {
        triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.nodes[i]);
                let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
                let n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
                let mean: Point = [0, 1, 2].map(|k| t.iter().map(|&i| self.u[i][k]).sum::<f64>() / 3.0);
                0.5 * (mean[0] * n[0] + mean[1] * n[1] + mean[2] * n[2])
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh::tube::{Centreline, TubeMesh, TubeSpec};

    /// Steady Poiseuille flow with the exact parabolic profile at the inlet: the pressure
    /// gradient and the centreline velocity against 8μQ/(πR⁴) and 2Q/(πR²).
    fn poiseuille(around: usize, rings: usize, along: usize) -> (f64, f64) {
        let (r, l, mu, u_mean) = (0.5, 2.0, 0.03, 1.0);
        let m = TubeMesh::sweep(&Centreline::straight(l), &TubeSpec { radius: r, around, rings, along }).unwrap();
        let mut ns = NavierStokes::new(NsParams { rho: 1.0, mu }, m.nodes.clone(), m.tets.clone());
        for &i in &m.wall_nodes {
            ns.dirichlet[i] = Some([0.0; 3]);
        }
        for t in &m.inlet {
            for &i in t {
                let p = m.nodes[i];
                let rr = (p[0] * p[0] + p[1] * p[1]) / (r * r);
                ns.dirichlet[i] = Some([0.0, 0.0, 2.0 * u_mean * (1.0 - rr).max(0.0)]);
            }
        }
        for _ in 0..3 {
            ns.step(10.0).unwrap();
        }
        let q = -ns.flux(&m.inlet);
        // Pressure along the centreline nodes (the first node of each slice), away from the ends.
        let per_slice = 1 + rings * around;
        let centre: Vec<(f64, f64, f64)> = (0..=along).map(|k| (m.nodes[k * per_slice][2], ns.p[k * per_slice], ns.u[k * per_slice][2])).collect();
        // Cross-section mean pressure: the outlet's triangles, moved to slice k.
        let mean_p = |k: usize| {
            let shift = (along - k) * per_slice;
            let (mut sum, mut area) = (0.0, 0.0);
            for t in &m.outlet {
                let tri = t.map(|i| i - shift);
                let [a, b, c] = tri.map(|i| m.nodes[i]);
                let w = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs();
                sum += w * tri.iter().map(|&i| ns.p[i]).sum::<f64>() / 3.0;
                area += w;
            }
            sum / area
        };
        let (za, zb) = (centre[along / 4].0, centre[3 * along / 4].0);
        let gradient = (mean_p(along / 4) - mean_p(3 * along / 4)) / (zb - za);
        let expected_gradient = 8.0 * mu * q / (std::f64::consts::PI * r.powi(4));
        let u_centre = centre[along / 2].2;
        let expected_centre = 2.0 * q / (std::f64::consts::PI * r * r);
        ((gradient - expected_gradient) / expected_gradient, (u_centre - expected_centre) / expected_centre)
    }

    #[test]
    fn poiseuille_pressure_gradient_and_centreline_velocity() {
        // Measured (release): 16x4x16: gradient +1.608e-2, centreline +2.883e-2; 32x6x32:
        // gradient +1.208e-3, centreline +1.473e-2; 48x8x48 (about 100 s, run with
        // FSI_POISEUILLE_FINE=1): gradient +9.9e-5, centreline +9.2e-3. The centreline error
        // includes the polygon section's.
        let coarse = poiseuille(16, 4, 16);
        let fine = poiseuille(32, 6, 32);
        eprintln!("Poiseuille: 16x4x16 {:+.3e} {:+.3e}, 32x6x32 {:+.3e} {:+.3e} (pressure gradient, centreline velocity)", coarse.0, coarse.1, fine.0, fine.1);
        assert!(fine.0.abs() < 0.01, "pressure gradient error {}", fine.0);
        assert!(fine.1.abs() < 0.02, "centreline velocity error {}", fine.1);
        assert!(fine.0.abs() < coarse.0.abs() / 4.0, "the gradient error falls at least as h²");
        if std::env::var_os("FSI_POISEUILLE_FINE").is_some() {
            let finest = poiseuille(48, 8, 48);
            eprintln!("Poiseuille: 48x8x48 {:+.3e} {:+.3e}", finest.0, finest.1);
        }
    }
}
