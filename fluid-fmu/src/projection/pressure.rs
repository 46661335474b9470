//! Step 2: the pressure equation. Its operator is
//! A p = (γ + τ) L p − Gᵀ W⁻¹ G p: L the P1 Laplacian (τ_K-weighted in its τ part), G p the
//! τ-weighted nodal sums of ∇p, W the nodal sums of τ_K V_K/4. The τ part is
//! Σ_K τ_K (∇p − ξ, ∇q)_K with ξ = W⁻¹ G p the lumped projection of ∇p: the orthogonal-
//! subscale stabilization, implicit (lagging ξ made the pressure trail the flow; extrapolating
//! it made a flow-driven start oscillate and grow at Δt = 0.01 s). A is symmetric positive
//! definite and wider than the pattern (Gᵀ W⁻¹ G couples neighbours' neighbours): it is
//! never formed. G (a 3-vector per entry) is kept on the nodal pattern, A is applied from L
//! and G in one sweep over the rows, and solved by CG preconditioned with the seam's solver
//! set up on (γ + τ) L, which bounds it within a factor 1 + τ/γ, plus Robin–Neumann's
//! diagonal when there is one (without it, CG took a third more time per coupling iteration
//! on tube-3d: docs/fsi-3d.md).

use std::cell::RefCell;
use std::ops::Range;

use linalg::krylov::{pcg, Operator};
use linalg::parallel;
use linalg::pattern::Pattern;
use linalg::solve::{SolveInfo, Tolerance};

use super::Projection;
use crate::three_d::element::dot;
use crate::three_d::Point;

/// The pressure operator over all nodes or, with `fixed`, with the nodes where p is given
/// as identity rows, left out of the other rows.
struct PressureOperator<'a> {
    matrix: PressureMatrix<'a>,
    fixed: Option<&'a [u32]>,
    /// Robin–Neumann's diagonal, (node, |N| C) on the wall nodes (empty: none).
    robin: &'a [(usize, f64)],
    scratch: &'a RefCell<OperatorScratch>,
}

/// The operator's parts on the nodal pattern.
#[derive(Clone, Copy)]
struct PressureMatrix<'a> {
    pattern: &'a Pattern,
    laplacian: &'a [f64],
    /// G on the nodal pattern: (G p)_i = Σ_K∋i (τ_K V_K/4) ∇p_K, so that ξ = W⁻¹ G p.
    gradient: &'a [Point],
    weight: &'a [f64],
}

/// The operator's work space: the input with the fixed nodes zeroed, and for each row block
/// after the first the sums its rows scatter (block 0 scatters into the output itself), with
/// the rows they reach.
pub(super) struct OperatorScratch {
    masked: Vec<f64>,
    scattered: Vec<Vec<f64>>,
    reach: Vec<Range<usize>>,
}

impl OperatorScratch {
    pub(super) fn new(pattern: &Pattern) -> OperatorScratch {
        let n = pattern.n();
        let reach: Vec<Range<usize>> = pattern
            .blocks()
            .windows(2)
            .map(|w| {
                let columns = (w[0]..w[1]).flat_map(|i| pattern.row(i).first().into_iter().chain(pattern.row(i).last()));
                let (low, high) = columns.fold((n, 0), |(l, h), &j| (l.min(j), h.max(j + 1)));
                low.min(high)..high
            })
            .collect();
        OperatorScratch { masked: vec![0.0; n], scattered: vec![vec![0.0; n]; reach.len() - 1], reach }
    }
}

/// Rows `rows` of the operator's matrix part, added into y: each row i gives (γ + τ)(L x)_i
/// and ξ_i = (W⁻¹ G x)_i, and then, from the same entries still in cache, scatters
/// −(Gᵀ ξ)_j = −Σ_i G_ij·ξ_i into the rows j it touches. (A second sweep for Gᵀ read as many
/// bytes again; element loops with scattered sums, twice as many.)
fn sweep(op: PressureMatrix<'_>, rows: Range<usize>, x: &[f64], y: &mut [f64]) {
    for i in rows {
        let start = op.pattern.row_start(i);
        let row = op.pattern.row(i);
        let (laplacian, gradient) = (&op.laplacian[start..start + row.len()], &op.gradient[start..start + row.len()]);
        let (mut lx, mut gx) = (0.0, [0.0; 3]);
        for ((&j, l), g) in row.iter().zip(laplacian).zip(gradient) {
            lx += l * x[j];
            gx = [gx[0] + g[0] * x[j], gx[1] + g[1] * x[j], gx[2] + g[2] * x[j]];
        }
        y[i] += lx;
        let w = op.weight[i];
        let xi = [gx[0] / w, gx[1] / w, gx[2] / w];
        for (&j, g) in row.iter().zip(gradient) {
            y[j] -= dot(*g, xi);
        }
    }
}

/// `sweep` a thread per row block: block b > 0 scatters into its own sums over the rows it
/// reaches, added to y after, so the sums do not depend on the threads.
fn sweep_by_blocks(matrix: PressureMatrix<'_>, x: &[f64], y: &mut [f64], scattered: &mut [Vec<f64>], reach: &[Range<usize>]) {
    let bounds = matrix.pattern.blocks();
    let mut targets: Vec<&mut [f64]> = vec![&mut *y];
    targets.extend(scattered.iter_mut().map(|s| &mut s[..]));
    parallel::run(targets, |b, target| {
        if b > 0 {
            target[reach[b].clone()].fill(0.0);
        }
        sweep(matrix, bounds[b]..bounds[b + 1], x, target);
    });
    for (s, rows) in scattered.iter().zip(&reach[1..]) {
        for j in rows.clone() {
            y[j] += s[j];
        }
    }
}

impl Operator for PressureOperator<'_> {
    /// One sweep over the rows of the nodal pattern (`sweep`), a thread per row block
    /// (`sweep_by_blocks`) when the pattern is split.
    fn apply(&self, input: &[f64], y: &mut [f64]) {
        let mut scratch = self.scratch.borrow_mut();
        let OperatorScratch { masked, scattered, reach } = &mut *scratch;
        let x = match self.fixed {
            Some(fixed) => {
                for (i, m) in masked.iter_mut().enumerate() {
                    *m = if fixed[i] == u32::MAX { input[i] } else { 0.0 };
                }
                &masked[..]
            }
            None => input,
        };
        y.fill(0.0);
        if scattered.is_empty() {
            // One block: nothing to collect or add (this runs once per CG iteration).
            sweep(self.matrix, 0..y.len(), x, y);
        } else {
            sweep_by_blocks(self.matrix, x, y, scattered, reach);
        }
        for &(i, r) in self.robin {
            y[i] += r * x[i];
        }
        if let Some(fixed) = self.fixed {
            for (i, &k) in fixed.iter().enumerate() {
                if k != u32::MAX {
                    y[i] = input[i];
                }
            }
        }
    }
}

impl Projection {
    fn pressure_operator(&self, fixed: bool) -> PressureOperator<'_> {
        PressureOperator {
            matrix: PressureMatrix { pattern: &self.pattern, laplacian: &self.pressure_full, gradient: &self.gradient_matrix, weight: &self.projection_weight },
            fixed: fixed.then_some(&self.pressure_boundary[..]),
            robin: &self.robin_diagonal,
            scratch: &self.pressure_scratch,
        }
    }

    /// The pressure operator's parts for step length dt and BDF weight a0, and the
    /// preconditioner's set-up.
    pub(super) fn setup_pressure(&mut self, dt: f64, a0: f64) -> Result<(), String> {
        let (rho, mu) = (self.params.rho, self.params.mu);
        self.gamma = dt / (a0 * rho);
        self.pressure_full.fill(0.0);
        self.projection_weight.fill(0.0);
        self.gradient_matrix.fill([0.0; 3]);
        for (e, (t, tet)) in self.tets.iter().zip(&self.geometry).enumerate() {
            let h = tet.size;
            // Tezduyar's τ without the convective part, which would make the operator change
            // with the flow.
            let tau = ((2.0 * rho / dt).powi(2) + (12.0 * mu / (h * h)).powi(2)).powf(-0.5);
            let weight = (self.gamma + tau) * tet.volume;
            for a in 0..4 {
                self.projection_weight[t[a]] += tau * tet.volume / 4.0;
                for b in 0..4 {
                    let ab = self.slots[e][4 * a + b] as usize;
                    self.pressure_full[ab] += weight * dot(tet.grad[a], tet.grad[b]);
                    // (τ_K V_K/4) ∇φ_b: column b of node a's projected gradient.
                    for c in 0..3 {
                        self.gradient_matrix[ab][c] += 0.25 * tau * tet.volume * tet.grad[b][c];
                    }
                }
            }
        }
        // The preconditioner's matrix: (γ + τ) L with the given pressures' rows and columns
        // as identity.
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
        self.lift_pressures.clear();
        self.setup_preconditioner()
    }

    /// The preconditioner on `pressure_reduced` plus the Robin diagonal on the free rows.
    pub(super) fn setup_preconditioner(&mut self) -> Result<(), String> {
        self.preconditioned_robin = None;
        self.preconditioner.copy_from_slice(&self.pressure_reduced);
        for &(i, r) in &self.robin_diagonal {
            if self.pressure_boundary[i] == u32::MAX {
                self.preconditioner[self.pattern.diagonal_slot(i)] += r;
            }
        }
        self.pressure_solver.setup(&self.preconditioner).map_err(|e| format!("pressure matrix ({}): {e}", self.backend.name()))?;
        self.preconditioned_robin = Some(self.robin_diagonal.clone());
        Ok(())
    }

    /// The right-hand side's part that step 1 fixes: Σ_K V_K (γ ∇pⁿ + ū)·∇φ_a.
    pub(super) fn pressure_step_base(&mut self) {
        let n = self.nodes.len();
        self.pressure_base.fill(0.0);
        for (t, tet) in self.tets.iter().zip(&self.geometry) {
            let mut field = [0.0; 3];
            for b in 0..4 {
                for c in 0..3 {
                    field[c] += self.gamma * self.state.p[t[b]] * tet.grad[b][c] + self.tilde[c * n + t[b]] / 4.0;
                }
            }
            for a in 0..4 {
                self.pressure_base[t[a]] += tet.volume * dot(field, tet.grad[a]);
            }
        }
    }

    /// Solve for pⁿ⁺¹ with the end-of-step Dirichlet velocities `given` and traction
    /// pressures; then each traction boundary's flow.
    pub(super) fn solve_pressure(&mut self, given: &[Point], pressures: &[f64], tolerance: &Tolerance) -> Result<SolveInfo, String> {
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
        // Robin–Neumann: the wall's flux is given + n̂ C (p − p_w); its p part is in the
        // operator, its p_w part here (lumped, as the operator's).
        for (&(i, r), p) in self.robin_diagonal.iter().zip(&self.robin_pressure) {
            self.pressure_rhs[i] += r * p;
        }
        // Lift the given pressures out of the free rows: b_F − A_FD p_D. A_FD p_D is kept
        // while the pressures and the operator stay (a coupling subiteration's case).
        if self.lift_pressures != pressures {
            for j in 0..n {
                let k = self.pressure_boundary[j];
                self.pressure_given[j] = if k == u32::MAX { 0.0 } else { pressures[k as usize] };
            }
            let mut lift = std::mem::take(&mut self.lift);
            self.pressure_operator(false).apply(&self.pressure_given, &mut lift);
            self.lift = lift;
            self.lift_pressures.clear();
            self.lift_pressures.extend_from_slice(pressures);
        }
        for j in 0..n {
            if self.pressure_boundary[j] == u32::MAX {
                self.pressure_reduced_rhs[j] = self.pressure_rhs[j] - self.lift[j];
            } else {
                self.pressure_reduced_rhs[j] = self.pressure_given[j];
                self.pressure_new[j] = self.pressure_given[j];
            }
        }
        let op = PressureOperator {
            matrix: PressureMatrix { pattern: &self.pattern, laplacian: &self.pressure_full, gradient: &self.gradient_matrix, weight: &self.projection_weight },
            fixed: Some(&self.pressure_boundary),
            robin: &self.robin_diagonal,
            scratch: &self.pressure_scratch,
        };
        let info = pcg(&op, self.pressure_solver.as_mut(), &self.pressure_reduced_rhs, &mut self.pressure_new, tolerance, &mut self.pressure_work).map_err(|e| format!("pressure step ({}): {e}", self.backend.name()))?;
        if let Some(i) = self.pressure_new.iter().position(|v| !v.is_finite()) {
            return Err(format!("the pressure is not finite at node {i}"));
        }
        // Flow out through each traction boundary: the residual of its nodes' equations.
        let mut applied = std::mem::take(&mut self.pressure_reduced_rhs);
        self.pressure_operator(false).apply(&self.pressure_new, &mut applied);
        for (k, b) in self.traction.iter().enumerate() {
            self.state.flows[k] = b.nodes.iter().map(|&i| self.pressure_rhs[i] - applied[i]).sum();
        }
        self.pressure_reduced_rhs = applied;
        Ok(info)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::three_d::test_support::params;
    use crate::three_d::Boundaries;
    use linalg::solve::SpdBackend;
    use mesh::tube::{Centreline, TubeMesh, TubeSpec};

    #[test]
    fn the_operator_split_into_row_blocks_is_one_sweep_over_all_rows() {
        // 17k nodes: a pattern of more than linalg::parallel::PARALLEL_ENTRIES, so it is split.
        let m = TubeMesh::sweep(&Centreline::straight(2.0), &TubeSpec::uniform(0.5, 64, 16, 16)).unwrap();
        let boundaries = Boundaries { dirichlet: m.wall_nodes.clone(), traction: vec![m.inlet.clone(), m.outlet.clone()], ..Default::default() };
        let mut ns = Projection::new(params(), SpdBackend::AmgCg, m.nodes.clone(), m.tets.clone(), boundaries).unwrap();
        assert!(ns.pattern.blocks().len() > 2, "a split pattern, got blocks {:?}", ns.pattern.blocks());
        ns.setup_pressure(1e-3, 1.5).unwrap();
        let n = ns.nodes.len();
        let x: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin() + 0.01 * i as f64).collect();
        let mut split = vec![0.0; n];
        // Once on another vector first: the blocks' sums must not keep anything from it.
        ns.pressure_operator(false).apply(&vec![1e3; n], &mut split);
        ns.pressure_operator(false).apply(&x, &mut split);
        let op = ns.pressure_operator(false);
        let mut whole = vec![0.0; n];
        sweep(op.matrix, 0..n, &x, &mut whole);
        // Block 1's scattered sums are added after block 0's: the same terms in another
        // order, so equal to round-off.
        let scale = whole.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let worst = split.iter().zip(&whole).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-13 * scale, "largest difference {worst:e} against {scale:e}");
        assert!(split.iter().zip(&whole).filter(|(a, b)| a != b).count() < n / 10, "only rows near the block boundary differ in their bits");
    }
}
