//! The wall of the coupled momentum method: a linear elastic membrane on the interface
//! triangles (Figueroa et al. 2006), with external tissue support.
//!
//! Each flat P1 triangle has its own frame (e1, e2 in the plane, e3 its normal). The strains
//! are the in-plane ones and the transverse shears of the normal displacement,
//! ε = (u1,1, u2,2, u1,2 + u2,1, u3,1, u3,2), with plane stress and the shear factor k:
//! D = E/(1−ν²) diag-block([[1, ν], [ν, 1]], (1−ν)/2, k(1−ν)/2, k(1−ν)/2). A curved wall gets its
//! hoop stiffness from the facets' in-plane stretch: a polygonal ring of N facets under
//! pressure p dilates by p R² (1−ν²)/(E h) × cos(π/N).
//!
//! Forces on the wall (seed, equation (9)): the given nodal forces (the blood's), the tissue
//! support −k_s y − c_s u − p0 n per triangle, and on chosen edges (the inlet ring pulled by the
//! heart, equation (10), or Robin outlet rings) a line support −h k_s (y − y_b) − h c_s u. Mass
//! and springs are lumped to the nodes; p0 is the consistent load. Kelvin–Voigt viscosity adds
//! the damping τ_v K_m (σ = D (ε + τ_v ε̇)).
//!
//! Time: the mid-point rule (Newmark γ = 1/2, β = 1/4), second order and, without damping,
//! energy-conserving. The step matrix M/Δt + C/2 + Δt K/4 is constant: it is factorized once
//! per step length.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::{SparseColMat, Triplet};
use faer::{MatMut, Side};
use serde::{Deserialize, Serialize};

pub type Point = [f64; 3];

/// Material of the membrane (cgs). Every field is used as is; `Default` is the pressure-wave
/// tube's wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MembraneParams {
    /// Young's modulus (dyn/cm²), > 0.
    pub e: f64,
    /// Poisson's ratio, in [0, 0.5).
    pub nu: f64,
    /// Density (g/cm³), > 0.
    pub rho_s: f64,
    /// Transverse shear factor k (Figueroa et al. 2006 use 5/6), ≥ 0.
    pub shear_factor: f64,
    /// Kelvin–Voigt time τ_v (s): viscosity over modulus, ≥ 0 (0: elastic).
    pub viscous_time: f64,
}

impl Default for MembraneParams {
    fn default() -> Self {
        MembraneParams { e: 3e6, nu: 0.3, rho_s: 1.2, shear_factor: 5.0 / 6.0, viscous_time: 0.0 }
    }
}

/// Thickness and tissue support of one triangle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Patch {
    /// Thickness h (cm).
    pub h: f64,
    /// Spring k_s (dyn/cm³), dashpot c_s (dyn·s/cm³), external pressure p0 (dyn/cm²).
    pub k_s: f64,
    pub c_s: f64,
    pub p0: f64,
}

/// A line support on an edge of the wall: its nodes in order around the edge (closed), the
/// thickness, and k_s, c_s per unit area of the edge's section h × length.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeSupport {
    pub nodes: Vec<usize>,
    pub h: f64,
    pub k_s: f64,
    pub c_s: f64,
}

/// Displacement and velocity, x y z per node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MembraneState {
    pub y: Vec<f64>,
    pub u: Vec<f64>,
}

pub struct Membrane {
    nodes: Vec<Point>,
    triangles: Vec<[usize; 3]>,
    /// Elastic membrane stiffness K_m (3N × 3N, both triangles of the matrix).
    k_membrane: SparseColMat<usize, f64>,
    /// Lumped: mass, spring and dashpot per dof (surface and edge supports together).
    mass: Vec<f64>,
    spring: Vec<f64>,
    dashpot: Vec<f64>,
    /// Constant external load: −p0 ∫ φ n.
    load: Vec<f64>,
    /// Edge spring per dof (for the pull towards y_b) and which dofs are clamped.
    edge_spring: Vec<f64>,
    clamped: Vec<bool>,
    viscous_time: f64,
    /// The factorized m M + c C + k K (+ β/2 in a step) and its (m, c, k).
    factor: Option<([f64; 3], Llt<usize, f64>)>,
    /// Robin–Neumann: per dof, the fluid's inertia β that moves with the wall (g/s), taken
    /// into the step implicitly: the end-of-step load is f_end − β u (`set_fluid_inertia`).
    fluid_inertia: Vec<f64>,
    /// |N| per node: the size of its area vector, ∫ φ n over its triangles.
    nodal_area: Vec<f64>,
    rhs: Vec<f64>,
    work: Vec<f64>,
    /// `velocity_ahead`'s start load.
    start_load: Vec<f64>,
    pub state: MembraneState,
}

fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: Point, b: Point) -> Point {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn norm(a: Point) -> f64 {
    dot(a, a).sqrt()
}

/// Area vector (normal × area) of a triangle, by its orientation.
pub fn area_vector(p: [Point; 3]) -> Point {
    cross(sub(p[1], p[0]), sub(p[2], p[0])).map(|x| 0.5 * x)
}

pub fn triangle_area(p: [Point; 3]) -> f64 {
    norm(area_vector(p))
}

/// The 9 × 9 elastic stiffness of one triangle in global x y z per node: h A Bᵀ D B.
fn element_stiffness(p: [Point; 3], h: f64, m: &MembraneParams) -> [[f64; 9]; 9] {
    let av = area_vector(p);
    let area = norm(av);
    let e3 = av.map(|x| x / area);
    let l = norm(sub(p[1], p[0]));
    let e1 = sub(p[1], p[0]).map(|x| x / l);
    let e2 = cross(e3, e1);
    // Local 2D coordinates and the P1 gradients (b, c) = (∂φ/∂x1, ∂φ/∂x2).
    let xy: Vec<(f64, f64)> = p.iter().map(|q| (dot(sub(*q, p[0]), e1), dot(sub(*q, p[0]), e2))).collect();
    let mut b = [0.0; 3];
    let mut c = [0.0; 3];
    for a in 0..3 {
        let (j, k) = ((a + 1) % 3, (a + 2) % 3);
        b[a] = (xy[j].1 - xy[k].1) / (2.0 * area);
        c[a] = (xy[k].0 - xy[j].0) / (2.0 * area);
    }
    // B: 5 strains × 9 global dofs.
    let mut bm = [[0.0; 9]; 5];
    for a in 0..3 {
        for d in 0..3 {
            bm[0][3 * a + d] = b[a] * e1[d];
            bm[1][3 * a + d] = c[a] * e2[d];
            bm[2][3 * a + d] = c[a] * e1[d] + b[a] * e2[d];
            bm[3][3 * a + d] = b[a] * e3[d];
            bm[4][3 * a + d] = c[a] * e3[d];
        }
    }
    let f = m.e / (1.0 - m.nu * m.nu);
    let shear = f * (1.0 - m.nu) / 2.0;
    let d = [[f, f * m.nu, 0.0, 0.0, 0.0], [f * m.nu, f, 0.0, 0.0, 0.0], [0.0, 0.0, shear, 0.0, 0.0], [0.0, 0.0, 0.0, m.shear_factor * shear, 0.0], [0.0, 0.0, 0.0, 0.0, m.shear_factor * shear]];
    let mut k = [[0.0; 9]; 9];
    for i in 0..9 {
        for j in 0..9 {
            let mut s = 0.0;
            for r in 0..5 {
                for q in 0..5 {
                    s += bm[r][i] * d[r][q] * bm[q][j];
                }
            }
            k[i][j] = h * area * s;
        }
    }
    k
}

/// y += A x for a CSC matrix.
fn add_product(a: &SparseColMat<usize, f64>, x: &[f64], scale: f64, y: &mut [f64]) {
    let s = a.symbolic();
    let (ptr, rows, vals) = (s.col_ptr(), s.row_idx(), a.val());
    for j in 0..x.len() {
        let xj = scale * x[j];
        for k in ptr[j]..ptr[j + 1] {
            y[rows[k]] += vals[k] * xj;
        }
    }
}

impl Membrane {
    /// The membrane on `triangles` over `nodes`, one [`Patch`] per triangle, line supports on
    /// `edges`, and the nodes whose every dof is clamped.
    pub fn new(params: MembraneParams, nodes: Vec<Point>, triangles: Vec<[usize; 3]>, patches: &[Patch], edges: &[EdgeSupport], clamped_nodes: &[usize]) -> Result<Membrane, String> {
        let MembraneParams { e, nu, rho_s, shear_factor, viscous_time } = params;
        if !(e > 0.0) || !(0.0..0.5).contains(&nu) || !(rho_s > 0.0) || !(shear_factor >= 0.0) || !(viscous_time >= 0.0) {
            return Err(format!("membrane parameters out of range: {params:?} (need E > 0, 0 ≤ ν < 0.5, ρs > 0, k ≥ 0, τ_v ≥ 0)"));
        }
        if patches.len() != triangles.len() {
            return Err(format!("{} patches for {} triangles", patches.len(), triangles.len()));
        }
        let n = 3 * nodes.len();
        let (mut mass, mut spring, mut dashpot, mut load, mut edge_spring) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut triplets = Vec::with_capacity(81 * triangles.len());
        for (t, (tri, patch)) in triangles.iter().zip(patches).enumerate() {
            if tri.iter().any(|&i| i >= nodes.len()) {
                return Err(format!("triangle {t} refers to a node beyond the {} given", nodes.len()));
            }
            if !(patch.h > 0.0) || !(patch.k_s >= 0.0) || !(patch.c_s >= 0.0) || !patch.p0.is_finite() {
                return Err(format!("triangle {t}: thickness must be positive and k_s, c_s non-negative (got {patch:?})"));
            }
            let p = tri.map(|i| nodes[i]);
            let av = area_vector(p);
            let area = norm(av);
            if !(area > 0.0) {
                return Err(format!("triangle {t} is degenerate"));
            }
            let k = element_stiffness(p, patch.h, &params);
            for a in 0..3 {
                for d in 0..3 {
                    let i = 3 * tri[a] + d;
                    mass[i] += rho_s * patch.h * area / 3.0;
                    spring[i] += patch.k_s * area / 3.0;
                    dashpot[i] += patch.c_s * area / 3.0;
                    load[i] -= patch.p0 * av[d] / 3.0;
                    for b in 0..3 {
                        for f in 0..3 {
                            triplets.push(Triplet::new(i, 3 * tri[b] + f, k[3 * a + d][3 * b + f]));
                        }
                    }
                }
            }
        }
        for edge in edges {
            if !(edge.h > 0.0 && edge.k_s >= 0.0 && edge.c_s >= 0.0) {
                return Err(format!("edge support needs h > 0 and k_s, c_s ≥ 0 (got {edge:?})"));
            }
            let m = edge.nodes.len();
            for (k, &i) in edge.nodes.iter().enumerate() {
                // Half of each neighbouring segment of the closed edge.
                let length = 0.5 * (norm(sub(nodes[i], nodes[edge.nodes[(k + 1) % m]])) + norm(sub(nodes[i], nodes[edge.nodes[(k + m - 1) % m]])));
                for d in 0..3 {
                    edge_spring[3 * i + d] += edge.h * edge.k_s * length;
                    dashpot[3 * i + d] += edge.h * edge.c_s * length;
                }
            }
        }
        for i in 0..n {
            spring[i] += edge_spring[i];
        }
        let mut normal = vec![[0.0; 3]; nodes.len()];
        for t in &triangles {
            let av = area_vector(t.map(|i| nodes[i]));
            for &i in t {
                (0..3).for_each(|c| normal[i][c] += av[c] / 3.0);
            }
        }
        let nodal_area = normal.into_iter().map(norm).collect();
        let k_membrane = SparseColMat::try_new_from_triplets(n, n, &triplets).map_err(|e| format!("membrane stiffness: {e:?}"))?;
        let mut clamped = vec![false; n];
        for &i in clamped_nodes {
            clamped[3 * i..3 * i + 3].iter_mut().for_each(|c| *c = true);
        }
        Ok(Membrane {
            nodes,
            triangles,
            k_membrane,
            mass,
            spring,
            dashpot,
            load,
            edge_spring,
            clamped,
            viscous_time,
            factor: None,
            fluid_inertia: vec![0.0; n],
            nodal_area,
            rhs: vec![0.0; n],
            work: vec![0.0; n],
            start_load: Vec::new(),
            state: MembraneState { y: vec![0.0; n], u: vec![0.0; n] },
        })
    }

    pub fn nodes(&self) -> &[Point] {
        &self.nodes
    }

    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.triangles
    }

    /// Factorize m M + c C + k K (clamped dofs: identity), unless it is the one held.
    fn factorize(&mut self, [m, c, k]: [f64; 3]) -> Result<(), String> {
        if matches!(&self.factor, Some((held, _)) if *held == [m, c, k]) {
            return Ok(());
        }
        let n = self.mass.len();
        let kv = c * self.viscous_time + k;
        let s = self.k_membrane.symbolic();
        let mut triplets = Vec::with_capacity(self.k_membrane.val().len() + n);
        for j in 0..n {
            for k in s.col_ptr()[j]..s.col_ptr()[j + 1] {
                let i = s.row_idx()[k];
                if !self.clamped[i] && !self.clamped[j] {
                    triplets.push(Triplet::new(i, j, kv * self.k_membrane.val()[k]));
                }
            }
            // β enters a step's matrix as half a dashpot (the mid-point load), not a static solve's.
            let inertia = if m > 0.0 { 0.5 * self.fluid_inertia[j] } else { 0.0 };
            let diagonal = if self.clamped[j] { 1.0 } else { m * self.mass[j] + c * self.dashpot[j] + k * self.spring[j] + inertia };
            triplets.push(Triplet::new(j, j, diagonal));
        }
        let a = SparseColMat::try_new_from_triplets(n, n, &triplets).map_err(|e| format!("membrane step matrix: {e:?}"))?;
        let llt = a.sp_cholesky(Side::Lower).map_err(|e| format!("the membrane matrix is not positive definite ({e:?}): a wall without support needs clamped nodes for a static solve"))?;
        self.factor = Some(([m, c, k], llt));
        Ok(())
    }

    /// Robin–Neumann: the fluid's inertia β per node (the part of the blood's force that moves
    /// against the node's own velocity). A step's end-of-step load is then f_end − β uⁿ⁺¹,
    /// f_end the force without that part; β = 0 everywhere is the plain load. A new β
    /// refactorizes the step matrix.
    pub fn set_fluid_inertia(&mut self, beta: &[f64]) {
        let changed = beta.iter().enumerate().any(|(i, b)| (0..3).any(|d| self.fluid_inertia[3 * i + d] != *b));
        if changed {
            for (i, b) in beta.iter().enumerate() {
                self.fluid_inertia[3 * i..3 * i + 3].iter_mut().for_each(|x| *x = *b);
            }
            self.factor = None;
        }
    }

    /// The static equilibrium K y = f + load + edge springs × y_b; the velocity is set to 0.
    pub fn solve_static(&mut self, force: &[f64], target: &[f64]) -> Result<(), String> {
        self.factorize([0.0, 0.0, 1.0])?;
        for i in 0..self.rhs.len() {
            self.rhs[i] = if self.clamped[i] { 0.0 } else { force[i] + self.load[i] + self.edge_spring[i] * target[i] };
        }
        let (_, llt) = self.factor.as_ref().expect("factorized above");
        let n = self.rhs.len();
        llt.solve_in_place(MatMut::from_column_major_slice_mut(&mut self.rhs, n, 1));
        self.state.y.copy_from_slice(&self.rhs);
        self.state.u.iter_mut().for_each(|u| *u = 0.0);
        Ok(())
    }

    /// One mid-point step of length dt: `force_start`, `force_end` are the given nodal forces
    /// (x y z per node) at the start and end of the step, `target_start`, `target_end` the
    /// edge supports' target displacements y_b (x y z per node; ignored elsewhere).
    pub fn step(&mut self, dt: f64, force_start: &[f64], force_end: &[f64], target_start: &[f64], target_end: &[f64]) -> Result<(), String> {
        self.solve_step(dt, force_start, force_end, target_start, target_end)?;
        let n = self.mass.len();
        let MembraneState { y, u } = &mut self.state;
        for i in 0..n {
            y[i] += 0.5 * dt * (u[i] + self.rhs[i]);
            u[i] = self.rhs[i];
        }
        Ok(())
    }

    /// Robin–Neumann's first iterate: the velocity the wall would reach at the end of one more step
    /// of length dt from its state, under the load of the step it has just taken held
    /// (`force_end` and `target_end` as that step took them). The held load is the fluid's
    /// answer to the pressure the wall reports as its Robin pressure, so this velocity is the
    /// one that pressure would give over the step ahead: with the compliance, the fluid's
    /// next step sees the wall's response to its pressure, not the wall's motion a step late.
    /// The step ahead starts from the end load, f_end − β u under the fluid's inertia β. The
    /// state is not changed.
    pub fn velocity_ahead(&mut self, dt: f64, force_end: &[f64], target_end: &[f64], out: &mut [f64]) -> Result<(), String> {
        let mut start = std::mem::take(&mut self.start_load);
        start.clear();
        start.extend(force_end.iter().zip(&self.fluid_inertia).zip(&self.state.u).map(|((f, b), u)| f - b * u));
        let solved = self.solve_step(dt, &start, force_end, target_end, target_end);
        self.start_load = start;
        solved?;
        out.copy_from_slice(&self.rhs);
        Ok(())
    }

    /// The end velocity of one mid-point step from the state, left in `rhs`.
    fn solve_step(&mut self, dt: f64, force_start: &[f64], force_end: &[f64], target_start: &[f64], target_end: &[f64]) -> Result<(), String> {
        self.factorize([1.0 / dt, 0.5, 0.25 * dt])?;
        let n = self.mass.len();
        let MembraneState { y, u } = &self.state;
        // rhs = M/Δt u − C/2 u − K (y + Δt/4 u) + f_mid, with C = diag + τ_v K_m, K = diag + K_m.
        for i in 0..n {
            self.work[i] = y[i] + 0.25 * dt * u[i] + 0.5 * self.viscous_time * u[i];
            let f_mid = 0.5 * (force_start[i] + force_end[i]) + self.load[i] + 0.5 * self.edge_spring[i] * (target_start[i] + target_end[i]);
            self.rhs[i] = (self.mass[i] / dt - 0.5 * self.dashpot[i]) * u[i] - self.spring[i] * (y[i] + 0.25 * dt * u[i]) + f_mid;
        }
        add_product(&self.k_membrane, &self.work, -1.0, &mut self.rhs);
        for i in 0..n {
            if self.clamped[i] {
                self.rhs[i] = 0.0;
            }
        }
        if let Some(i) = self.rhs.iter().position(|v| !v.is_finite()) {
            return Err(format!("the wall load is not finite at node {} (component {})", i / 3, i % 3));
        }
        let (_, llt) = self.factor.as_ref().expect("factorized above");
        llt.solve_in_place(MatMut::from_column_major_slice_mut(&mut self.rhs, n, 1));
        Ok(())
    }

    /// The Robin data of Robin–Neumann coupling for a step of length dt: per node, how fast
    /// its normal velocity at the end of the step answers a pressure on it, ∂(u·n̂)/∂p
    /// (cm²·s/g). The pressure's nodal force is p |N| (N the nodal area vector) and the
    /// mid-point load takes half of its end value; the node's mass, damping, supports and the
    /// fluid's inertia answer it, ½|N| / (M/Δt + (C + β)/2 + Δt K_s/4) from the step matrix's
    /// diagonal. The membrane stiffness is left out: against one node alone its diagonal (mostly transverse
    /// shear) is far stiffer than against the smooth motions that carry the added mass, a
    /// uniform dilation's hoop stiffness adding 2.4% on the pressure-wave tube at Δt = 1e-4
    /// (`membrane_tests.rs`), the diagonal 36% (docs/fsi-3d.md). A converged coupling does not depend on it.
    /// Clamped nodes: 0.
    pub fn normal_compliance(&self, dt: f64, out: &mut [f64]) {
        for (i, &area) in self.nodal_area.iter().enumerate() {
            let j = 3 * i;
            out[i] = if self.clamped[j] || !(area > 0.0) { 0.0 } else { 0.5 * area / (self.mass[j] / dt + 0.5 * (self.dashpot[j] + self.fluid_inertia[j]) + 0.25 * dt * self.spring[j]) };
        }
    }

    /// ∫ y·n over the wall, n by the triangles' orientation: the volume the wall has swept.
    pub fn swept_volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let av = area_vector(t.map(|i| self.nodes[i]));
                (0..3).map(|d| av[d] * t.iter().map(|&i| self.state.y[3 * i + d]).sum::<f64>() / 3.0).sum::<f64>()
            })
            .sum()
    }

    /// Elastic energy ½ yᵀ K y plus kinetic ½ uᵀ M u (springs included).
    pub fn energy(&self) -> f64 {
        let MembraneState { y, u } = &self.state;
        let mut ky = vec![0.0; y.len()];
        add_product(&self.k_membrane, y, 1.0, &mut ky);
        (0..y.len()).map(|i| 0.5 * y[i] * (ky[i] + self.spring[i] * y[i]) + 0.5 * self.mass[i] * u[i] * u[i]).sum()
    }
}

#[cfg(test)]
#[path = "membrane_tests.rs"]
mod tests;
