//! 3D incompressible Navier–Stokes, P1–P1 on tetrahedra, on a fixed mesh, by incremental
//! pressure correction (a Chorin–Temam projection, the seed's fluid scheme, section 3.3.1).
//! Each step is two linear problems whose solves cost O(n):
//!
//! 1. **Velocity** (advection–diffusion, "explicit" in the wall): BDF2 (BDF1 first, variable
//!    steps) with the convecting velocity extrapolated, u* = (1 + ω) uⁿ − ω uⁿ⁻¹, SUPG, the
//!    pressure pⁿ of the last step, backflow stabilization on traction boundaries. The three
//!    components share one scalar matrix, solved by BiCGSTAB with a Jacobi preconditioner
//!    (mass-dominated at the small steps of blood flow). The wall's Dirichlet velocity here is
//!    its value at the start of the step (`explicit`).
//! 2. **Pressure** (projection): γ (∇(pⁿ⁺¹ − pⁿ), ∇q) + Σ_K τ_K (∇pⁿ⁺¹ − ξ, ∇q)_K
//!    = (ũ, ∇q) − ∫_∂D g·n q, with γ = Δt/(a0 ρ), g the Dirichlet velocity at the end of the
//!    step (`given`), and p given on the traction boundaries. The τ term is a pressure
//!    stabilization for the equal-order pair (P1–P1 is not inf–sup stable, and the
//!    incremental scheme alone loses its stabilization as Δt → 0; τ holds the 2ρ/Δt term, so
//!    at blood-flow steps it is of the size of γ). It is consistent: ξ, the τ-weighted lumped
//!    projection of ∇pⁿ⁺¹, cancels the smooth part of ∇p (a linear pressure exactly). It is
//!    implicit (`pressure.rs` says why), so the operator is applied matrix-free; it depends
//!    only on Δt and the mesh, and CG solves it, preconditioned by the seam's solver
//!    (`linalg::solve`: a multigrid V-cycle by default, or a sparse Cholesky) set up once per
//!    step length.
//!    The end-of-step velocity is ũ − γ ∇(pⁿ⁺¹ − pⁿ) (lumped), g on the Dirichlet nodes.
//!
//! This is the semi-implicit coupling of Fernández, Gerbeau and Grandmont (2007): only step 2
//! depends on the wall's end-of-step velocity. A step repeated from the same state with the
//! same explicit inputs (a coupling subiteration) reuses step 1 and costs one pressure solve,
//! warm-started from the last iterate.
//!
//! The reaction at a Dirichlet node is the residual of its momentum equation with ũ in the
//! viscous and convective terms (the fluid stress σ(ũ, pⁿ⁺¹) of the scheme), pⁿ⁺¹ and uⁿ⁺¹
//! in the inertia: the consistent nodal force. A repeated step starts its pressure solve from
//! the last iterate and resolves the change from it to 1e-3 (`SUBITERATION_REDUCTION`), or to
//! the fresh step's accuracy if that is looser: a converging subiteration ends as accurate as
//! a fresh step. The flow
//! through a traction boundary is the residual of the pressure equation at its nodes, so that
//! the outflow equals the Dirichlet inflow (wall motion included) to the solver's tolerance.

mod pressure;
mod robin;
#[cfg(test)]
mod tests;
mod velocity;

use std::sync::Arc;

use linalg::pattern::Pattern;
use linalg::solve::{spd_solver, JacobiBicgstab, SpdBackend, SpdSolver, Tolerance};

use crate::three_d::element::{area_vector, checked_geometry, dirichlet_positions, dot, flux_through, mean_over, Tet};
use crate::three_d::{Boundaries, NsParams, NsState, Point};

/// Entries per neighbour in the reaction store.
const STRIDE: usize = 5;

/// How far a subiteration's pressure solve reduces its initial residual at least. On the
/// coupled tube at 54k nodes, 1e-3 against 0 (the fresh step's absolute residual only) took
/// 7.4 instead of 11.2 CG iterations per subiteration at the same coupling iterations.
const SUBITERATION_REDUCTION: f64 = 1e-3;

/// Timings and counters of the last step, for benchmarks and tests.
#[derive(Debug, Clone, Copy, Default)]
pub struct ProjectionTimes {
    pub velocity_assembly: f64,
    pub velocity_solve: f64,
    pub pressure_setup: f64,
    pub pressure_solve: f64,
    pub velocity_iterations: usize,
    pub pressure_iterations: usize,
    /// Whether the step reused step 1 of a step from the same state (a subiteration).
    pub reused: bool,
}

struct Traction {
    triangles: Vec<[usize; 3]>,
    area_vectors: Vec<Point>,
    backflow: bool,
    /// The boundary's nodes (where p is given), sorted.
    nodes: Vec<usize>,
}

/// What step 1 depended on: a step with the same key can reuse it. The traction pressures
/// are not in it: step 1 does not read them (they enter the pressure step and the reactions).
#[derive(PartialEq)]
struct StepKey {
    dt: f64,
    explicit: Vec<Point>,
    state: NsState,
}

pub struct Projection {
    pub params: NsParams,
    nodes: Vec<Point>,
    tets: Vec<[usize; 4]>,
    geometry: Vec<Tet>,
    pattern: Arc<Pattern>,
    /// Per tet and local pair (a, b), index 4a + b: the slot of (t[a], t[b]).
    slots: Vec<[u32; 16]>,
    dirichlet: Vec<usize>,
    /// Node → position in `dirichlet`, or u32::MAX.
    dirichlet_index: Vec<u32>,
    traction: Vec<Traction>,
    /// Node → the traction boundary whose pressure it takes, or u32::MAX.
    pressure_boundary: Vec<u32>,
    /// Boundary triangles that are not traction boundaries, with outward area vectors: where
    /// the Dirichlet velocity's flux enters the pressure equation.
    dirichlet_faces: Vec<([usize; 3], Point)>,
    lumped_mass: Vec<f64>,
    pub state: NsState,
    // Step 1.
    convection: Vec<Point>,
    history: Vec<Point>,
    velocity_values: Vec<f64>,
    /// Right-hand sides and solution of step 1, column-major n × 3.
    velocity_rhs: Vec<f64>,
    tilde: Vec<f64>,
    velocity_solver: JacobiBicgstab,
    assembly_blocks: velocity::AssemblyBlocks,
    /// Per Dirichlet node d and neighbour rank k, at reaction_start[d] + STRIDE·k: the
    /// velocity term, the three pressure terms and the mass of its momentum rows.
    reaction_values: Vec<f64>,
    reaction_start: Vec<usize>,
    reaction_rhs: Vec<Point>,
    // Step 2.
    backend: SpdBackend,
    pressure_solver: Box<dyn SpdSolver>,
    /// (γ + τ)L over all nodes (the operator's matrix part), and the same with the given
    /// pressures' rows and columns as identity (the preconditioner's), for the step length
    /// and BDF weight of `pressure_key`.
    pressure_full: Vec<f64>,
    pressure_reduced: Vec<f64>,
    /// The preconditioner's matrix: `pressure_reduced` with Robin–Neumann's diagonal on its
    /// free rows, and the diagonal it was set up with (`setup_preconditioner`).
    preconditioner: Vec<f64>,
    preconditioned_robin: Option<Vec<(usize, f64)>>,
    pressure_key: Option<(f64, f64)>,
    gamma: f64,
    /// The parts of the pressure equation's right-hand side fixed by step 1.
    pressure_base: Vec<f64>,
    pressure_rhs: Vec<f64>,
    pressure_reduced_rhs: Vec<f64>,
    /// The traction pressures on their nodes, 0 elsewhere.
    pressure_given: Vec<f64>,
    /// Σ_K τ_K V_K/4 per node: the weights of the projected pressure gradient.
    projection_weight: Vec<f64>,
    pressure_scratch: std::cell::RefCell<pressure::OperatorScratch>,
    pressure_work: linalg::krylov::PcgWork,
    pressure_tolerance: Tolerance,
    /// The absolute residual at which the last fresh step's pressure solve stopped.
    pressure_threshold: f64,
    /// The stabilization's projected gradient G (ξ = W⁻¹ G p) on the nodal pattern.
    gradient_matrix: Vec<Point>,
    /// A_FD p_D for the traction pressures `lift_pressures` (empty: to be computed).
    lift: Vec<f64>,
    lift_pressures: Vec<f64>,
    pressure_new: Vec<f64>,
    gradient: Vec<Point>,
    cached: Option<StepKey>,
    /// Robin–Neumann: (node i, |N_i| C_i) per Dirichlet node (N_i its area vector on the
    /// Dirichlet faces, C_i the wall's ∂(u·n̂)/∂p there), in Dirichlet order; empty: Dirichlet.
    robin_diagonal: Vec<(usize, f64)>,
    /// Per Dirichlet node: the pressure the wall's velocity answers, and C.
    robin_pressure: Vec<f64>,
    robin_compliance: Vec<f64>,
    /// Per Dirichlet node: the outward unit normal and |N| (from the Dirichlet faces).
    dirichlet_normal: Vec<(Point, f64)>,
    /// The end-of-step Dirichlet velocities with the Robin correction.
    robin_given: Vec<Point>,
    /// Per Dirichlet node, ρ a0/Δt times its row of the mass matrix summed: how much of the
    /// reaction moves with the node's own end-of-step velocity (the fluid that moves with
    /// the wall over the step), lumped; the fluid's Robin data for the wall (g/s).
    pub boundary_inertia: Vec<f64>,
    pub times: ProjectionTimes,
}

/// The boundary triangles of a tetrahedral mesh (faces of one tetrahedron only), outward.
fn boundary_faces(nodes: &[Point], tets: &[[usize; 4]]) -> Vec<[usize; 3]> {
    let mut faces: Vec<([usize; 3], [usize; 3])> = Vec::with_capacity(4 * tets.len());
    for t in tets {
        for skip in 0..4 {
            let f: Vec<usize> = (0..4).filter(|&k| k != skip).map(|k| t[k]).collect();
            let mut key = [f[0], f[1], f[2]];
            key.sort_unstable();
            // Orient outward: away from the tet's fourth node.
            let mut face = [f[0], f[1], f[2]];
            let av = area_vector(face.map(|i| nodes[i]));
            let c: Point = [0, 1, 2].map(|d| (nodes[f[0]][d] + nodes[f[1]][d] + nodes[f[2]][d]) / 3.0 - nodes[t[skip]][d]);
            if dot(av, c) < 0.0 {
                face.swap(1, 2);
            }
            faces.push((key, face));
        }
    }
    faces.sort_unstable_by(|a, b| a.0.cmp(&b.0));
    let mut out = Vec::new();
    let mut k = 0;
    while k < faces.len() {
        let mut j = k + 1;
        while j < faces.len() && faces[j].0 == faces[k].0 {
            j += 1;
        }
        if j == k + 1 {
            out.push(faces[k].1);
        }
        k = j;
    }
    out
}

impl Projection {
    pub fn new(params: NsParams, backend: SpdBackend, nodes: Vec<Point>, tets: Vec<[usize; 4]>, boundaries: Boundaries) -> Result<Projection, String> {
        let n = nodes.len();
        if boundaries.traction.iter().all(|t| t.is_empty()) {
            return Err("the 3D fluid needs at least one traction (pressure) boundary, or its pressure is undetermined".into());
        }
        let geometry = checked_geometry(&nodes, &tets)?;
        let pattern = Arc::new(Pattern::from_elements(n, &tets));
        let slots = tets.iter().map(|t| std::array::from_fn(|ab| pattern.slot(t[ab / 4], t[ab % 4]) as u32)).collect();
        let dirichlet_index = dirichlet_positions(n, &boundaries.dirichlet)?;
        let mut reaction_start = Vec::with_capacity(boundaries.dirichlet.len() + 1);
        reaction_start.push(0);
        for &i in &boundaries.dirichlet {
            reaction_start.push(reaction_start.last().unwrap() + STRIDE * pattern.row(i).len());
        }
        let mut pressure_boundary = vec![u32::MAX; n];
        let mut traction = Vec::new();
        for (k, triangles) in boundaries.traction.into_iter().enumerate() {
            let area_vectors = triangles.iter().map(|t| area_vector(t.map(|i| nodes[i]))).collect();
            let mut own: Vec<usize> = triangles.iter().flatten().copied().collect();
            own.sort_unstable();
            own.dedup();
            for &i in &own {
                if pressure_boundary[i] != u32::MAX {
                    return Err(format!("node {i} lies on traction boundaries {} and {k}: their pressures would conflict", pressure_boundary[i]));
                }
                pressure_boundary[i] = k as u32;
            }
            traction.push(Traction { triangles, area_vectors, backflow: !boundaries.inflow.contains(&k), nodes: own });
        }
        let mut traction_keys: Vec<[usize; 3]> = traction.iter().flat_map(|t| t.triangles.iter().map(|f| { let mut k = *f; k.sort_unstable(); k })).collect();
        traction_keys.sort_unstable();
        let dirichlet_faces: Vec<([usize; 3], Point)> = boundary_faces(&nodes, &tets)
            .into_iter()
            .filter(|f| {
                let mut k = *f;
                k.sort_unstable();
                traction_keys.binary_search(&k).is_err()
            })
            .map(|f| (f, area_vector(f.map(|i| nodes[i]))))
            .collect();
        let mut area: Vec<Point> = vec![[0.0; 3]; boundaries.dirichlet.len()];
        for (f, av) in &dirichlet_faces {
            for &i in f {
                if dirichlet_index[i] != u32::MAX {
                    (0..3).for_each(|c: usize| area[dirichlet_index[i] as usize][c] += av[c] / 3.0);
                }
            }
        }
        let dirichlet_normal = area
            .iter()
            .map(|a| {
                let size = dot(*a, *a).sqrt();
                (if size > 0.0 { a.map(|c| c / size) } else { [0.0; 3] }, size)
            })
            .collect();
        let mut lumped_mass = vec![0.0; n];
        for (t, g) in tets.iter().zip(&geometry) {
            for &i in t {
                lumped_mass[i] += g.volume / 4.0;
            }
        }
        let nd = boundaries.dirichlet.len();
        // Far below the coupling's tolerance (1e-6), far above round-off.
        let tolerance = Tolerance { relative: 1e-10, absolute: 0.0, max_iterations: 1000 };
        let velocity_solver = JacobiBicgstab::new(pattern.clone(), tolerance);
        let pressure_solver = spd_solver(backend, pattern.clone())?;
        let nnz = pattern.nnz();
        Ok(Projection {
            params,
            convection: vec![[0.0; 3]; n],
            history: vec![[0.0; 3]; n],
            velocity_values: vec![0.0; nnz],
            velocity_rhs: vec![0.0; 3 * n],
            tilde: vec![0.0; 3 * n],
            velocity_solver,
            assembly_blocks: velocity::AssemblyBlocks::new(pattern.blocks(), &tets, &dirichlet_index),
            reaction_values: vec![0.0; *reaction_start.last().unwrap()],
            reaction_start,
            reaction_rhs: vec![[0.0; 3]; nd],
            backend,
            pressure_solver,
            pressure_full: vec![0.0; nnz],
            pressure_reduced: vec![0.0; nnz],
            preconditioner: vec![0.0; nnz],
            preconditioned_robin: None,
            pressure_key: None,
            gamma: 0.0,
            pressure_base: vec![0.0; n],
            pressure_rhs: vec![0.0; n],
            pressure_reduced_rhs: vec![0.0; n],
            pressure_given: vec![0.0; n],
            projection_weight: vec![0.0; n],
            pressure_scratch: std::cell::RefCell::new(pressure::OperatorScratch::new(&pattern)),
            pressure_work: linalg::krylov::PcgWork::new(n),
            pressure_tolerance: tolerance,
            pressure_threshold: 0.0,
            gradient_matrix: vec![[0.0; 3]; nnz],
            lift: vec![0.0; n],
            lift_pressures: Vec::new(),
            pressure_new: vec![0.0; n],
            gradient: vec![[0.0; 3]; n],
            state: NsState { u: vec![[0.0; 3]; n], u_old: vec![[0.0; 3]; n], p: vec![0.0; n], flows: vec![0.0; traction.len()], dt_old: None, reaction: vec![[0.0; 3]; nd] },
            nodes,
            tets,
            geometry,
            pattern,
            slots,
            dirichlet: boundaries.dirichlet,
            dirichlet_index,
            traction,
            pressure_boundary,
            dirichlet_faces,
            lumped_mass,
            cached: None,
            robin_diagonal: Vec::new(),
            robin_pressure: Vec::new(),
            robin_compliance: Vec::new(),
            dirichlet_normal,
            robin_given: Vec::new(),
            boundary_inertia: vec![0.0; nd],
            times: ProjectionTimes::default(),
        })
    }

    /// One step of length dt. `explicit`: the Dirichlet velocities of step 1 (the wall's at
    /// the start of the step, the inlet's at the end); `given`: those at the end of the step,
    /// whose normal flux step 2 imposes (both in the order of the Dirichlet nodes);
    /// `pressures`: the traction boundaries' mean pressures at the end of the step.
    pub fn step(&mut self, dt: f64, explicit: &[Point], given: &[Point], pressures: &[f64]) -> Result<(), String> {
        assert_eq!(given.len(), self.dirichlet.len(), "one velocity per Dirichlet node");
        assert_eq!(explicit.len(), self.dirichlet.len(), "one velocity per Dirichlet node");
        assert_eq!(pressures.len(), self.traction.len(), "one pressure per traction boundary");
        if let Some(d) = given.iter().chain(explicit).position(|g| !g.iter().all(|v| v.is_finite())) {
            return Err(format!("the velocity given at Dirichlet node {} is not finite", d % given.len()));
        }
        if let Some(k) = pressures.iter().position(|p| !p.is_finite()) {
            return Err(format!("the pressure of traction boundary {k} is not finite ({})", pressures[k]));
        }
        // A state from before flows were kept (or set by hand) starts them afresh.
        self.state.flows.resize(self.traction.len(), 0.0);
        let (a0, a1, a2) = match self.state.dt_old {
            Some(old) => {
                let w = dt / old;
                ((1.0 + 2.0 * w) / (1.0 + w), 1.0 + w, w * w / (1.0 + w))
            }
            None => (1.0, 1.0, 0.0),
        };
        let clock = std::time::Instant::now();
        if self.pressure_key != Some((dt, a0)) {
            // Cleared first: a set-up that fails halfway must not be taken for done.
            self.pressure_key = None;
            self.setup_pressure(dt, a0)?;
            self.pressure_key = Some((dt, a0));
        }
        // The Robin diagonal is constant once Δt and the fluid's inertia are (from the second
        // step on), so this sets the preconditioner up again only on the first steps.
        if self.preconditioned_robin.as_ref() != Some(&self.robin_diagonal) {
            self.setup_preconditioner()?;
        }
        let setup = clock.elapsed().as_secs_f64();
        let reuse = matches!(&self.cached, Some(k) if k.dt == dt && k.explicit == explicit && k.state == self.state);
        let (mut assembly, mut velocity_solve, mut velocity_iterations) = (0.0, 0.0, 0);
        if !reuse {
            // Step 1 overwrites what a cached step would reuse: the cache is valid again only
            // once it succeeds.
            self.cached = None;
            for i in 0..self.nodes.len() {
                self.convection[i] = self.extrapolated_velocity(dt, i);
            }
            let s = &self.state;
            for i in 0..self.nodes.len() {
                for c in 0..3 {
                    self.history[i][c] = (a1 * s.u[i][c] - a2 * s.u_old[i][c]) / dt;
                }
            }
            let start = std::time::Instant::now();
            self.assemble_velocity(dt, a0, explicit);
            assembly = start.elapsed().as_secs_f64();
            let start = std::time::Instant::now();
            let n = self.nodes.len();
            for i in 0..n {
                for c in 0..3 {
                    self.tilde[c * n + i] = match self.dirichlet_index[i] {
                        u32::MAX => self.convection[i][c],
                        d => explicit[d as usize][c],
                    };
                }
            }
            let info = self.velocity_solver.solve(&self.velocity_values, &self.velocity_rhs, &mut self.tilde).map_err(|e| format!("velocity step: {e}"))?;
            velocity_solve = start.elapsed().as_secs_f64();
            velocity_iterations = info.iterations;
            if let Some(k) = self.tilde.iter().position(|v| !v.is_finite()) {
                return Err(format!("the velocity step is not finite at node {} (component {})", k % n, k / n));
            }
            self.pressure_step_base();
            self.pressure_new.copy_from_slice(&self.state.p);
            // Kept without allocating after the first step.
            match &mut self.cached {
                Some(k) => {
                    k.dt = dt;
                    k.explicit.clone_from_slice(explicit);
                    k.state.clone_from(&self.state);
                }
                None => self.cached = Some(StepKey { dt, explicit: explicit.to_vec(), state: self.state.clone() }),
            }
        }
        let start = std::time::Instant::now();
        // A repeated step (a subiteration) solves its change to SUBITERATION_REDUCTION, or to
        // the absolute residual its fresh step reached once that is looser: the early
        // subiterations' large changes need no more (the coupling's own residual is then of
        // their size), and the last ones are as accurate as the fresh step.
        let tolerance = match reuse {
            true => Tolerance { relative: SUBITERATION_REDUCTION, absolute: self.pressure_threshold, ..self.pressure_tolerance },
            false => self.pressure_tolerance,
        };
        let pressure_iterations = match self.solve_pressure(given, pressures, &tolerance) {
            Ok(info) => {
                if !reuse {
                    self.pressure_threshold = info.threshold;
                }
                info.iterations
            }
            Err(e) => {
                // A retry must not start from a failed solve's iterate.
                self.pressure_new.copy_from_slice(&self.state.p);
                return Err(e);
            }
        };
        let pressure_solve = start.elapsed().as_secs_f64();
        if self.robin_diagonal.is_empty() {
            self.finish_step(dt, a0, given, pressures);
        } else {
            let robin = self.robin_velocities(given);
            self.finish_step(dt, a0, &robin, pressures);
            self.robin_given = robin;
        }
        self.times = ProjectionTimes { velocity_assembly: assembly, velocity_solve, pressure_setup: setup, pressure_solve, velocity_iterations, pressure_iterations, reused: reuse };
        Ok(())
    }

    /// The end-of-step velocity, the reactions and the new state.
    fn finish_step(&mut self, dt: f64, a0: f64, given: &[Point], pressures: &[f64]) {
        let n = self.nodes.len();
        // Lumped gradient of the increment φ = pⁿ⁺¹ − pⁿ.
        for g in &mut self.gradient {
            *g = [0.0; 3];
        }
        for (t, tet) in self.tets.iter().zip(&self.geometry) {
            let mut grad = [0.0; 3];
            for a in 0..4 {
                let phi = self.pressure_new[t[a]] - self.state.p[t[a]];
                for c in 0..3 {
                    grad[c] += phi * tet.grad[a][c];
                }
            }
            for &i in t {
                for c in 0..3 {
                    self.gradient[i][c] += tet.volume / 4.0 * grad[c];
                }
            }
        }
        let s = &mut self.state;
        std::mem::swap(&mut s.u, &mut s.u_old);
        for i in 0..n {
            s.u[i] = match self.dirichlet_index[i] {
                u32::MAX => [0, 1, 2].map(|c| self.tilde[c * n + i] - self.gamma * self.gradient[i][c] / self.lumped_mass[i]),
                d => given[d as usize],
            };
        }
        s.p.copy_from_slice(&self.pressure_new);
        s.dt_old = Some(dt);
        // The momentum residual with ũ in the viscous and convective terms, pⁿ⁺¹ in the
        // pressure term and uⁿ⁺¹ in the inertia: ρa0/Δt (uⁿ⁺¹ − ũ, φ_a) is the step-2 part,
        // the inertia of the fluid that moves with the wall over the step (without it the
        // wall would not feel its added mass within the step).
        let inertia = self.params.rho * a0 / dt;
        for (d, &i) in self.dirichlet.iter().enumerate() {
            let start = self.reaction_start[d];
            let mut r = [0.0; 3];
            for (k, &j) in self.pattern.row(i).iter().enumerate() {
                let e = &self.reaction_values[start + STRIDE * k..start + STRIDE * (k + 1)];
                for c in 0..3 {
                    let tilde = self.tilde[c * n + j];
                    r[c] += e[0] * tilde + e[1 + c] * s.p[j] + e[4] * inertia * (s.u[j][c] - tilde);
                }
            }
            s.reaction[d] = [0, 1, 2].map(|c| r[c] - self.reaction_rhs[d][c]);
            let row = &self.reaction_values[start..start + STRIDE * self.pattern.row(i).len()];
            self.boundary_inertia[d] = inertia * row.iter().skip(4).step_by(STRIDE).sum::<f64>();
        }
        // The traction load −P ∫ φ_a n on the Dirichlet nodes of traction boundaries (their
        // rings): on the right of their momentum rows.
        for (b, boundary) in self.traction.iter().enumerate() {
            for (t, av) in boundary.triangles.iter().zip(&boundary.area_vectors) {
                for &i in t {
                    let d = self.dirichlet_index[i];
                    if d != u32::MAX {
                        (0..3).for_each(|c| s.reaction[d as usize][c] += pressures[b] * av[c] / 3.0);
                    }
                }
            }
        }
    }

    /// The velocity at node i extrapolated to the end of a step of length dt from the state's
    /// last two, (1 + w) uⁿ − w uⁿ⁻¹ with w = dt/Δtⁿ (uⁿ on a first step): the velocity step's
    /// convecting velocity, and the wall velocity it takes under `wall_extrapolation`.
    pub fn extrapolated_velocity(&self, dt: f64, i: usize) -> Point {
        let s = &self.state;
        let w = s.dt_old.map_or(0.0, |old| dt / old);
        [0, 1, 2].map(|c| (1.0 + w) * s.u[i][c] - w * s.u_old[i][c])
    }

    /// ∫ u·n over triangles (outward by their orientation), from the nodal velocity.
    pub fn flux(&self, triangles: &[[usize; 3]]) -> f64 {
        flux_through(&self.nodes, &self.state.u, triangles)
    }

    /// Flow out through traction boundary k: the pressure equation's residual at its nodes
    /// (kept in the state, so that a restored state reports its own).
    pub fn traction_flux(&self, k: usize) -> f64 {
        self.state.flows.get(k).copied().unwrap_or(0.0)
    }

    /// Area-weighted mean pressure over triangles.
    pub fn mean_pressure(&self, triangles: &[[usize; 3]]) -> f64 {
        mean_over(&self.nodes, &self.state.p, triangles)
    }

    pub fn dirichlet_nodes(&self) -> &[usize] {
        &self.dirichlet
    }

    pub fn backend(&self) -> SpdBackend {
        self.backend
    }

    /// Entries of the nodal pattern (the pressure and velocity matrices').
    pub fn pattern_nnz(&self) -> usize {
        self.pattern.nnz()
    }

    /// Bytes the pressure solver holds (factor or multigrid hierarchy).
    pub fn solver_memory(&self) -> usize {
        self.pressure_solver.memory()
    }
}
