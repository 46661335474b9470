//! 3D incompressible Navier–Stokes, P1–P1 on tetrahedra, on a fixed mesh.
//!
//! A stabilized monolithic scheme: BDF2 in time (BDF1 for the first step, variable-step
//! coefficients when Δt changes), the convecting velocity extrapolated from the last two
//! steps, u* = (1 + ω) uⁿ − ω uⁿ⁻¹ with ω = Δtₙ/Δtₙ₋₁, so that each step is one linear
//! Oseen problem and the scheme is second order. PSPG makes equal-order velocity and
//! pressure stable and SUPG the convection (Tezduyar 1992), with
//! τ = ((2ρ|ū|/h)² + (12μ/h²)²)^(−1/2). By default τ holds no 2ρ/Δt term: PSPG is not
//! consistent for P1 (the strong viscous term vanishes), and with τ ∝ Δt that inconsistency
//! would be O(Δt), making the scheme first order in time. Pressure waves at small steps need
//! the term (`NsParams::transient_tau`).
//!
//! Boundaries: velocity is given on the Dirichlet nodes (the wall, and the inlet when it takes
//! a flow); each traction boundary (outlets, and the inlet when it takes a pressure) carries a
//! given mean pressure P, μ ∂u/∂n − p n = −P n, plus backflow stabilization
//! β ρ (u*·n)₋ u (Esmaily Moghadam et al. 2011).
//!
//! The matrix depends only on Δt and u*, which the accepted history fixes: a step repeated
//! from the same state (coupling subiterations) reuses its factorization and only solves.
//! The sparsity pattern and the symbolic LU are computed once and every work array is
//! allocated here, in `new`: a step allocates nothing of its own (faer's numeric
//! refactorization still makes small allocations inside).
//!
//! The reaction at a Dirichlet node is the residual of its momentum equations with the
//! solved fields: the consistent nodal force of the boundary on the fluid.

mod assemble;
pub mod element;
mod pattern;
pub mod womersley;

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, NumericLu, SymbolicLu};
use faer::sparse::SparseColMatRef;
use faer::{Conj, MatMut, Par};
use serde::{Deserialize, Serialize};

pub use element::Point;
use element::{area_vector, StepCoefficients, Tet};
use pattern::{dof, Pattern};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NsParams {
    pub rho: f64,
    pub mu: f64,
    /// Backflow stabilization coefficient β (0 to 1; svMultiPhysics uses 0.2).
    pub backflow: f64,
    /// Put the 2ρ/Δt term into τ (Tezduyar's τ). Off (the default), the scheme is second order
    /// in time, right for slow flows at large steps. On, for pressure waves at small steps:
    /// without it the pressure-wave tube's pulse loses half its amplitude over 2.5 cm and its
    /// front runs at 940 instead of 555 cm/s (docs/fsi-3d.md).
    pub transient_tau: bool,
}

/// Where each boundary is: the Dirichlet nodes and the traction boundaries' triangles
/// (outward by their orientation). `inflow` lists the traction boundaries where flow is meant
/// to enter (a pressure inlet): they get no backflow stabilization.
#[derive(Debug, Clone, Default)]
pub struct Boundaries {
    pub dirichlet: Vec<usize>,
    pub traction: Vec<Vec<[usize; 3]>>,
    pub inflow: Vec<usize>,
}

/// The time-stepped state: velocity at the last two steps, pressure, the last step length,
/// and the reactions of the last step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NsState {
    pub u: Vec<Point>,
    pub u_old: Vec<Point>,
    pub p: Vec<f64>,
    /// The flow out through each traction boundary at the last step, where the scheme computes
    /// it from more than the fields (the projection scheme; the monolithic one keeps it
    /// empty).
    #[serde(default)]
    pub flows: Vec<f64>,
    pub dt_old: Option<f64>,
    pub reaction: Vec<Point>,
}

/// Timings of the last step, for the benchmark (seconds).
#[derive(Debug, Clone, Copy, Default)]
pub struct StepTimes {
    pub assembly: f64,
    pub factorization: f64,
    pub solve: f64,
    /// Whether the step reused the factorization of a step from the same state.
    pub reused: bool,
}

struct Traction {
    triangles: Vec<[usize; 3]>,
    area_vectors: Vec<Point>,
    backflow: bool,
}

pub struct NavierStokes {
    pub params: NsParams,
    nodes: Vec<Point>,
    tets: Vec<[usize; 4]>,
    geometry: Vec<Tet>,
    pattern: Pattern,
    /// For each tet and local pair (a, b), index 4a + b: rank of t[a] among t[b]'s neighbours
    /// (matrix columns) and of t[b] among t[a]'s (reaction rows).
    rank_col: Vec<[u32; 16]>,
    rank_row: Vec<[u32; 16]>,
    dirichlet: Vec<usize>,
    /// Node → position in `dirichlet`, or u32::MAX.
    dirichlet_index: Vec<u32>,
    traction: Vec<Traction>,
    pub state: NsState,
    // Work arrays, allocated once.
    values: Vec<f64>,
    rhs: Vec<f64>,
    /// Per Dirichlet node d and neighbour rank k, at reaction_start[d] + 4k: the velocity
    /// term k and the pressure terms g[0..3] of its momentum rows.
    reaction_values: Vec<f64>,
    reaction_start: Vec<usize>,
    reaction_rhs: Vec<Point>,
    convection: Vec<Point>,
    history: Vec<Point>,
    symbolic_lu: SymbolicLu<usize>,
    numeric_lu: NumericLu<usize, f64>,
    workspace: MemBuffer,
    factored: Option<(StepCoefficients, Vec<Point>)>,
    pub times: StepTimes,
}

impl NavierStokes {
    pub fn new(params: NsParams, nodes: Vec<Point>, tets: Vec<[usize; 4]>, boundaries: Boundaries) -> Result<NavierStokes, String> {
        let n = nodes.len();
        if boundaries.traction.iter().all(|t| t.is_empty()) {
            return Err("the 3D fluid needs at least one traction (pressure) boundary, or its pressure is undetermined".into());
        }
        let geometry = element::checked_geometry(&nodes, &tets)?;
        let pattern = Pattern::new(n, &tets);
        let ranks = |row_major: bool| -> Vec<[u32; 16]> {
            tets.iter()
                .map(|t| {
                    let mut r = [0u32; 16];
                    for a in 0..4 {
                        for b in 0..4 {
                            r[4 * a + b] = if row_major { pattern.rank(t[a], t[b]) } else { pattern.rank(t[b], t[a]) } as u32;
                        }
                    }
                    r
                })
                .collect()
        };
        let (rank_col, rank_row) = (ranks(false), ranks(true));
        let dirichlet_index = element::dirichlet_positions(n, &boundaries.dirichlet)?;
        let mut reaction_start = Vec::with_capacity(boundaries.dirichlet.len() + 1);
        reaction_start.push(0);
        for &i in &boundaries.dirichlet {
            reaction_start.push(reaction_start.last().unwrap() + 4 * pattern.degree(i));
        }
        let traction = boundaries
            .traction
            .into_iter()
            .enumerate()
            .map(|(k, triangles)| {
                let area_vectors = triangles.iter().map(|t| area_vector(t.map(|i| nodes[i]))).collect();
                Traction { triangles, area_vectors, backflow: !boundaries.inflow.contains(&k) }
            })
            .collect();
        let symbolic_lu = factorize_symbolic_lu(pattern.symbolic.as_ref(), Default::default()).map_err(|e| format!("symbolic LU: {e:?}"))?;
        let scratch = StackReq::any_of(&[
            symbolic_lu.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
            symbolic_lu.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let nd = boundaries.dirichlet.len();
        Ok(NavierStokes {
            params,
            values: vec![0.0; pattern.nnz()],
            rhs: vec![0.0; 4 * n],
            reaction_values: vec![0.0; *reaction_start.last().unwrap()],
            reaction_start,
            reaction_rhs: vec![[0.0; 3]; nd],
            convection: vec![[0.0; 3]; n],
            history: vec![[0.0; 3]; n],
            state: NsState { u: vec![[0.0; 3]; n], u_old: vec![[0.0; 3]; n], p: vec![0.0; n], flows: Vec::new(), dt_old: None, reaction: vec![[0.0; 3]; nd] },
            nodes,
            tets,
            geometry,
            pattern,
            rank_col,
            rank_row,
            dirichlet: boundaries.dirichlet,
            dirichlet_index,
            traction,
            symbolic_lu,
            numeric_lu: NumericLu::new(),
            workspace: MemBuffer::new(scratch),
            factored: None,
            times: StepTimes::default(),
        })
    }

    /// One step of length dt with velocities `given` on the Dirichlet nodes (in their order)
    /// and mean pressures `pressures` on the traction boundaries, all at the end of the step.
    pub fn step(&mut self, dt: f64, given: &[Point], pressures: &[f64]) -> Result<(), String> {
        assert_eq!(given.len(), self.dirichlet.len(), "one velocity per Dirichlet node");
        assert_eq!(pressures.len(), self.traction.len(), "one pressure per traction boundary");
        let NsParams { rho, mu, transient_tau, .. } = self.params;
        let s = &self.state;
        let (a0, a1, a2, w) = match s.dt_old {
            Some(old) => {
                let w = dt / old;
                ((1.0 + 2.0 * w) / (1.0 + w), 1.0 + w, w * w / (1.0 + w), w)
            }
            None => (1.0, 1.0, 0.0, 0.0),
        };
        for i in 0..self.nodes.len() {
            for c in 0..3 {
                self.convection[i][c] = (1.0 + w) * s.u[i][c] - w * s.u_old[i][c];
                self.history[i][c] = (a1 * s.u[i][c] - a2 * s.u_old[i][c]) / dt;
            }
        }
        let coefficients = StepCoefficients { rho, mu, dt, a0, transient_tau };
        let reuse = matches!(&self.factored, Some((c, conv)) if *c == coefficients && *conv == self.convection);
        let clock = std::time::Instant::now();
        self.assemble(&coefficients, given, pressures, !reuse);
        let assembled = clock.elapsed().as_secs_f64();
        if !reuse {
            let a = SparseColMatRef::new(self.pattern.symbolic.as_ref(), &self.values);
            self.symbolic_lu
                .factorize_numeric_lu(&mut self.numeric_lu, a, Par::Seq, MemStack::new(&mut self.workspace), Default::default())
                .map_err(|e| format!("the LU factorization failed ({e:?}): the step is singular"))?;
            match &mut self.factored {
                Some((c, conv)) => {
                    *c = coefficients;
                    conv.copy_from_slice(&self.convection);
                }
                None => self.factored = Some((coefficients, self.convection.clone())),
            }
        }
        let factored = clock.elapsed().as_secs_f64();
        let lu = LuRef::new_unchecked(&self.symbolic_lu, &self.numeric_lu);
        let n = self.rhs.len();
        lu.solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(&mut self.rhs, n, 1), Par::Seq, MemStack::new(&mut self.workspace));
        self.times = StepTimes { assembly: assembled, factorization: factored - assembled, solve: clock.elapsed().as_secs_f64() - factored, reused: reuse };
        if let Some(k) = self.rhs.iter().position(|v| !v.is_finite()) {
            return Err(format!("the solution is not finite at node {} (unknown {})", k / 4, k % 4));
        }
        let s = &mut self.state;
        std::mem::swap(&mut s.u, &mut s.u_old);
        for i in 0..self.nodes.len() {
            s.u[i] = [self.rhs[dof(i, 0)], self.rhs[dof(i, 1)], self.rhs[dof(i, 2)]];
            s.p[i] = self.rhs[dof(i, 3)];
        }
        s.dt_old = Some(dt);
        self.compute_reactions();
        Ok(())
    }

    /// Reactions: each Dirichlet node's momentum residual with the solved fields.
    fn compute_reactions(&mut self) {
        for (d, &i) in self.dirichlet.iter().enumerate() {
            let start = self.reaction_start[d];
            let mut r = [0.0; 3];
            for (k, &j) in self.pattern.neighbours(i).iter().enumerate() {
                let e = &self.reaction_values[start + 4 * k..start + 4 * k + 4];
                for c in 0..3 {
                    r[c] += e[0] * self.state.u[j][c] + e[1 + c] * self.state.p[j];
                }
            }
            self.state.reaction[d] = [0, 1, 2].map(|c| r[c] - self.reaction_rhs[d][c]);
        }
    }

    /// ∫ u·n over one triangle with area vector `av`: the P1 velocity's exact flux.
    fn triangle_flux(&self, t: &[usize; 3], av: Point) -> f64 {
        let mean: Point = [0, 1, 2].map(|c| t.iter().map(|&i| self.state.u[i][c]).sum::<f64>() / 3.0);
        element::dot(mean, av)
    }

    /// ∫ u·n over triangles (outward by their orientation).
    pub fn flux(&self, triangles: &[[usize; 3]]) -> f64 {
        triangles.iter().map(|t| self.triangle_flux(t, area_vector(t.map(|i| self.nodes[i])))).sum()
    }

    /// Flux through traction boundary k.
    pub fn traction_flux(&self, k: usize) -> f64 {
        let b = &self.traction[k];
        b.triangles.iter().zip(&b.area_vectors).map(|(t, av)| self.triangle_flux(t, *av)).sum()
    }

    /// Area-weighted mean pressure over triangles.
    pub fn mean_pressure(&self, triangles: &[[usize; 3]]) -> f64 {
        element::mean_over(&self.nodes, &self.state.p, triangles)
    }

    pub fn dirichlet_nodes(&self) -> &[usize] {
        &self.dirichlet
    }
}

#[cfg(test)]
pub(crate) mod test_support;
#[cfg(test)]
mod tests;
