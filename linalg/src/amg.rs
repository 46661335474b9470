//! Smoothed-aggregation algebraic multigrid (SA-AMG), a preconditioner for the symmetric
//! positive definite matrices of P1 Poisson problems (the pressure equation).
//!
//! Method: Vaněk, Mandel & Brezina, "Algebraic multigrid by smoothed aggregation for second and
//! fourth order elliptic problems", Computing 56 (1996) 179–196. Unknowns are grouped greedily
//! into aggregates of strongly connected neighbours; the tentative prolongator T is the
//! piecewise-constant indicator of the aggregates (the constant is the near-null space of a
//! Poisson operator); one damped-Jacobi step on the filtered matrix smooths it,
//! P = (I − ω D_F⁻¹ A_F) T with ω = 4 / (3 ρ(D_F⁻¹ A_F)); the coarse operator is Pᵀ A P; recurse.
//! The V-cycle smooths with forward Gauss–Seidel before and backward Gauss–Seidel after the
//! coarse correction, which makes it a symmetric positive definite operator, so a valid CG
//! preconditioner. The coarsest level is solved by dense Cholesky (faer).
//!
//! Cost: setup is O(nnz) in time and memory per level (aggregation, one sparse product for P,
//! two for Pᵀ A P, each row by row with a marker array), and levels shrink about 10× per level
//! in 3D, so O(n) in all: measured 0.75 µs per unknown on 7-point grids up to 64³. Operator
//! complexity Σ nnz(A_l)/nnz(A_0) is 1.3–1.6 on 3D Poisson (7-point or P1), 1.9 on a grid
//! stretched 10× in one direction. One application costs three passes over each A_l (forward
//! sweep, residual, backward sweep) and one over each P_l and R_l, so a few fine-grid
//! matrix–vector products; it allocates nothing. The cycle reads its matrices in single
//! precision with 32-bit indices (8 bytes per entry, half of double precision and `usize`)
//! and computes in double: a preconditioner needs no more, and CG's own products stay exact.
//! Under CG the iteration count stays flat under refinement (7 at 10³…40³ for a smooth
//! right-hand side; 10–12 at 20³…64³ for a rough one).
//!
//! Use with faer's `conjugate_gradient` (`&Amg` is its `precond`), but with
//! `InitialGuessStatus::MaybeNonZero` and x = 0: in faer 0.24.4 `Zero` never copies b into the
//! residual, so CG iterates on uninitialised memory and reports convergence to a wrong answer.
//!
//! Threads: a level of at least `parallel::PARALLEL_ENTRIES` entries is split into row blocks
//! (`parallel::row_blocks`), a thread each. Its products are split by rows; its Gauss–Seidel
//! is l1 hybrid: each block sweeps its own rows with its newest values and reads the other
//! blocks' values from before the sweep (block Jacobi between blocks, Gauss–Seidel within),
//! a boundary row's diagonal enlarged by its couplings to other blocks, which keeps the
//! cycle positive definite (`CycleMatrix::smoother_inverse_diagonal`). The split depends on
//! the matrix only, so one thread gives the same bits as two.
//!
//! Limits: scalar problems only (one near-null vector, the constant; elasticity would need the
//! rigid-body modes). The cycle is memory-bound (about 7 ns per fine nonzero in cache, 11 ns
//! beyond it, on one thread). The matrix must be definite: a
//! pure-Neumann pressure matrix (singular) fails in the coarse Cholesky with an Err unless one
//! pressure is pinned. Symmetry is assumed, not checked. Anisotropy not aligned with the mesh
//! and high-contrast coefficients slow the convergence; strong aligned anisotropy coarsens
//! along it only (semi-coarsening), which raises the complexity.

use std::fmt;
use std::ops::Range;
use std::sync::{Mutex, PoisonError};

use faer::dyn_stack::{MemStack, StackReq};
use faer::matrix_free::{LinOp, Precond};
use faer::sparse::SparseRowMatRef;
use faer::{Mat, MatMut, MatRef, Par, Side};

use crate::parallel;

/// Marks "no aggregate" and "no slot yet" in index arrays.
const NONE: usize = usize::MAX;
/// When coarsening stalls above `coarse_size`, a coarsest level up to this size is still
/// factored densely (O(n³) setup, O(n²) per cycle); beyond it, it is only smoothed.
const DENSE_LIMIT: usize = 2000;
/// A coarsening that keeps more than this fraction of the unknowns has stalled: stop there.
const STALL_RATIO: f64 = 0.9;
/// Power iterations for ρ(D_F⁻¹ A_F); the estimate only sets the damping ω, so a few suffice.
const POWER_ITERATIONS: usize = 15;
/// Symmetric Gauss–Seidel sweeps (each way) on a coarsest level too large to factor.
const COARSE_SWEEPS: usize = 4;

/// Parameters of the setup and the cycle.
#[derive(Clone, Debug)]
pub struct AmgParams {
    /// Strength-of-connection threshold θ on the finest level (dimensionless, in [0, 1)):
    /// a_ij is strong when |a_ij| ≥ θ·sqrt(a_ii·a_jj). Halved on each coarser level, as in
    /// Vaněk et al. Larger θ gives smaller aggregates, more levels and a higher complexity, but
    /// follows anisotropy. Default 0.08 (3D).
    pub strength: f64,
    /// Stop coarsening at a level of at most this many unknowns (≥ 1), solved by dense
    /// Cholesky. Default 500.
    pub coarse_size: usize,
    /// Most levels, the finest included (≥ 1). Default 20.
    pub max_levels: usize,
    /// Gauss–Seidel sweeps before (forward) and after (backward) the coarse correction on each
    /// level (≥ 1). Default 1.
    pub smoothing_sweeps: usize,
}

impl Default for AmgParams {
    fn default() -> Self {
        AmgParams { strength: 0.08, coarse_size: 500, max_levels: 20, smoothing_sweeps: 1 }
    }
}

/// Owned compressed sparse rows, the format of every level (columns need not be sorted).
#[derive(Clone, Debug, Default)]
struct Csr {
    ncols: usize,
    row_ptr: Vec<usize>,
    col_idx: Vec<usize>,
    val: Vec<f64>,
}

impl Csr {
    fn nrows(&self) -> usize {
        self.row_ptr.len() - 1
    }

    fn nnz(&self) -> usize {
        self.val.len()
    }

    fn entries(&self, i: usize) -> std::ops::Range<usize> {
        self.row_ptr[i]..self.row_ptr[i + 1]
    }

    /// Copies faer's view, which may be non-compact (`row_nnz`) and so cannot be used as is.
    fn from_faer(a: SparseRowMatRef<'_, usize, f64>) -> Result<Csr, String> {
        let (n, m) = (a.nrows(), a.ncols());
        if n != m || n == 0 {
            return Err(format!("AMG needs a non-empty square matrix, got {n}×{m}"));
        }
        let symbolic = a.symbolic();
        let (ptr, row_nnz, idx, val) = (symbolic.row_ptr(), symbolic.row_nnz(), symbolic.col_idx(), a.val());
        let mut out = Csr { ncols: n, row_ptr: vec![0], ..Csr::default() };
        for i in 0..n {
            let end = row_nnz.map_or(ptr[i + 1], |nnz| ptr[i] + nnz[i]);
            for k in ptr[i]..end {
                if !val[k].is_finite() {
                    return Err(format!("AMG: matrix entry ({i}, {}) is {}", idx[k], val[k]));
                }
                out.col_idx.push(idx[k]);
                out.val.push(val[k]);
            }
            out.row_ptr.push(out.col_idx.len());
        }
        Ok(out)
    }

    /// The diagonal (duplicates summed); Gauss–Seidel and Jacobi need it positive.
    fn positive_diagonal(&self, level: usize) -> Result<Vec<f64>, String> {
        let mut diag = vec![0.0; self.nrows()];
        for (i, d) in diag.iter_mut().enumerate() {
            *d = self.entries(i).filter(|&k| self.col_idx[k] == i).map(|k| self.val[k]).sum();
            if d.is_nan() || *d <= 0.0 {
                return Err(format!("AMG level {level}: diagonal entry {i} is {d}, not positive definite"));
            }
        }
        Ok(diag)
    }

    /// Transpose by counting sort (rows of the result come out sorted).
    fn transpose(&self) -> Csr {
        let mut row_ptr = vec![0; self.ncols + 1];
        for &j in &self.col_idx {
            row_ptr[j + 1] += 1;
        }
        for j in 0..self.ncols {
            row_ptr[j + 1] += row_ptr[j];
        }
        let (mut col_idx, mut val, mut next) = (vec![0; self.nnz()], vec![0.0; self.nnz()], row_ptr.clone());
        for i in 0..self.nrows() {
            for k in self.entries(i) {
                let slot = &mut next[self.col_idx[k]];
                (col_idx[*slot], val[*slot]) = (i, self.val[k]);
                *slot += 1;
            }
        }
        Csr { ncols: self.nrows(), row_ptr, col_idx, val }
    }

    /// self · other, row by row (Gustavson): `slot[j]` is where column j of the row being
    /// built sits, so each row costs its number of scalar products, with no search or sort.
    fn multiply(&self, other: &Csr) -> Csr {
        let mut slot = vec![NONE; other.ncols];
        let mut out = Csr { ncols: other.ncols, row_ptr: vec![0], ..Csr::default() };
        for i in 0..self.nrows() {
            let row_start = out.col_idx.len();
            for k in self.entries(i) {
                let (mid, a_ik) = (self.col_idx[k], self.val[k]);
                for m in other.entries(mid) {
                    let (j, product) = (other.col_idx[m], a_ik * other.val[m]);
                    if slot[j] != NONE && slot[j] >= row_start {
                        out.val[slot[j]] += product;
                    } else {
                        slot[j] = out.col_idx.len();
                        out.col_idx.push(j);
                        out.val.push(product);
                    }
                }
            }
            out.row_ptr.push(out.col_idx.len());
        }
        out
    }
}

/// A level's matrix as the cycle reads it: single-precision values and 32-bit columns, half
/// the bytes of `Csr` per entry (the cycle is memory-bound). The cycle computes in double
/// precision on the rounded matrices; Rᵀ = P and the symmetry of A survive rounding, so the
/// V-cycle is still a symmetric positive definite operator, of a hierarchy within 6e-8 of the
/// exact one.
#[derive(Debug)]
struct CycleMatrix {
    row_ptr: Vec<u32>,
    col_idx: Vec<u32>,
    val: Vec<f32>,
    /// Row blocks (`parallel::row_blocks`): products run a thread per block, and Gauss–Seidel
    /// is hybrid across blocks.
    blocks: Vec<usize>,
}

impl CycleMatrix {
    fn new(a: &Csr) -> Result<CycleMatrix, String> {
        if a.nnz() > u32::MAX as usize || a.ncols > u32::MAX as usize {
            return Err(format!("AMG: a level of {} rows, {} columns and {} entries exceeds 32-bit indices", a.nrows(), a.ncols, a.nnz()));
        }
        let val: Vec<f32> = a.val.iter().map(|&v| v as f32).collect();
        // Overflow to infinity changes the matrix; so does underflow below the normal range,
        // but only for an entry that single precision would resolve beside its row's largest
        // (round-off residues of cancelled element terms, 1e-39 beside 1e-5, stay subnormal:
        // rounding the large entries changes the row more).
        for row in 0..a.nrows() {
            let range = a.row_ptr[row]..a.row_ptr[row + 1];
            let largest = a.val[range.clone()].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let lost = |k: &usize| !val[*k].is_finite() || (a.val[*k].abs() > f32::EPSILON as f64 * largest && val[*k].abs() < f32::MIN_POSITIVE);
            if let Some(k) = range.clone().find(lost) {
                return Err(format!("AMG: matrix entry ({row}, {}) = {:e} is outside single precision's range", a.col_idx[k], a.val[k]));
            }
        }
        let blocks = parallel::row_blocks(&a.row_ptr);
        Ok(CycleMatrix { row_ptr: a.row_ptr.iter().map(|&p| p as u32).collect(), col_idx: a.col_idx.iter().map(|&j| j as u32).collect(), val, blocks })
    }

    fn nrows(&self) -> usize {
        self.row_ptr.len() - 1
    }

    fn nnz(&self) -> usize {
        self.val.len()
    }

    #[inline(always)]
    fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let (start, end) = (self.row_ptr[i] as usize, self.row_ptr[i + 1] as usize);
        self.col_idx[start..end].iter().zip(&self.val[start..end]).map(|(&j, &v)| v as f64 * x[j as usize]).sum()
    }

    /// Row i times x, with x's entries of the rows `own` read from `part` (x[own]) and the
    /// others from `x`.
    #[inline(always)]
    fn row_dot_within(&self, i: usize, own: &Range<usize>, part: &[f64], x: &[f64]) -> f64 {
        let (start, end) = (self.row_ptr[i] as usize, self.row_ptr[i + 1] as usize);
        let mut sum = 0.0;
        for (&j, &v) in self.col_idx[start..end].iter().zip(&self.val[start..end]) {
            let (j, k) = (j as usize, (j as usize).wrapping_sub(own.start));
            sum += v as f64 * if k < part.len() { part[k] } else { x[j] };
        }
        sum
    }

    /// The smoother's inverse diagonal: 1/a_ii, and on a split matrix 1/(a_ii + Σ|a_ij|) with
    /// the sum over the columns j of other blocks (l1 hybrid Gauss–Seidel: Baker, Falgout,
    /// Kolev and Yang, SIAM J. Sci. Comput. 33 (2011) 2864–2887). With it M + Mᵀ − A
    /// = D + 2 l1 − A_off is diagonally dominant, so the V-cycle stays positive definite
    /// however strongly the blocks are coupled; only rows on a block boundary change.
    fn smoother_inverse_diagonal(&self, diag: &[f64]) -> Vec<f64> {
        let mut inverse: Vec<f64> = diag.iter().map(|d| 1.0 / d).collect();
        if self.blocks.len() > 2 {
            for w in self.blocks.windows(2) {
                for i in w[0]..w[1] {
                    let (start, end) = (self.row_ptr[i] as usize, self.row_ptr[i + 1] as usize);
                    let off: f64 = self.col_idx[start..end].iter().zip(&self.val[start..end]).filter(|(&j, _)| !(w[0]..w[1]).contains(&(j as usize))).map(|(_, &v)| (v as f64).abs()).sum();
                    if off > 0.0 {
                        inverse[i] = 1.0 / (diag[i] + off);
                    }
                }
            }
        }
        inverse
    }

    /// y = self · x, or y += self · x when `accumulate`; a thread per row block.
    fn spmv(&self, x: &[f64], y: &mut [f64], accumulate: bool) {
        parallel::for_blocks(y, 1, &self.blocks, |_, rows, part| {
            for (i, yi) in rows.zip(part) {
                let product = self.row_dot(i, x);
                *yi = if accumulate { *yi + product } else { product };
            }
        });
    }

    /// y = b − self · x, a thread per row block.
    fn residual(&self, b: &[f64], x: &[f64], y: &mut [f64]) {
        parallel::for_blocks(y, 1, &self.blocks, |_, rows, part| {
            for (i, yi) in rows.zip(part) {
                *yi = b[i] - self.row_dot(i, x);
            }
        });
    }
}

/// One Gauss–Seidel sweep, x_i += (b_i − (A x)_i) / a_ii, in increasing or decreasing order:
/// hybrid across the matrix's row blocks, a thread each. Within a block it reads the block's
/// newest values; across blocks, the values from before the sweep (kept in `before`), as
/// block Jacobi would, with `inv_diag` from `smoother_inverse_diagonal`. The backward sweep
/// is still the forward one's adjoint (both take the same blocks), so the V-cycle stays
/// symmetric. One block is plain Gauss–Seidel.
fn gauss_seidel(a: &CycleMatrix, inv_diag: &[f64], b: &[f64], x: &mut [f64], forward: bool, before: &mut [f64]) {
    if a.blocks.len() == 2 {
        let mut relax = |i: usize| x[i] += (b[i] - a.row_dot(i, x)) * inv_diag[i];
        if forward {
            (0..a.nrows()).for_each(&mut relax);
        } else {
            (0..a.nrows()).rev().for_each(&mut relax);
        }
        return;
    }
    before.copy_from_slice(x);
    let before = &*before;
    parallel::for_blocks(x, 1, &a.blocks, |_, rows, part| {
        let start = rows.start;
        let mut relax = |i: usize| part[i - start] += (b[i] - a.row_dot_within(i, &rows, part, before)) * inv_diag[i];
        if forward {
            rows.clone().for_each(&mut relax);
        } else {
            rows.clone().rev().for_each(&mut relax);
        }
    });
}

/// Marks the strong off-diagonal entries (aligned with `a.val`): |a_ij| ≥ θ sqrt(a_ii a_jj).
fn strong_entries(a: &Csr, diag: &[f64], theta: f64) -> Vec<bool> {
    let mut strong = vec![false; a.nnz()];
    for i in 0..a.nrows() {
        for k in a.entries(i) {
            let (j, magnitude) = (a.col_idx[k], a.val[k].abs());
            strong[k] = j != i && magnitude > 0.0 && magnitude >= theta * (diag[i] * diag[j]).sqrt();
        }
    }
    strong
}

/// Greedy aggregation in the three passes of Vaněk et al. Returns each unknown's aggregate and
/// their count. Unknowns without strong connections (Dirichlet identity rows, weakly coupled
/// nodes) get none: their rows of P are zero and the smoother alone resolves them.
fn aggregate(a: &Csr, strong: &[bool]) -> (Vec<usize>, usize) {
    let n = a.nrows();
    let strong_neighbours = |i: usize| {
        a.entries(i).filter(|&k| strong[k]).map(|k| (a.col_idx[k], a.val[k].abs()))
    };
    let has_strong = |i: usize| strong_neighbours(i).next().is_some();
    let (mut agg, mut count) = (vec![NONE; n], 0);
    // Pass 1: an unknown whose whole strong neighbourhood is free makes it an aggregate.
    for i in 0..n {
        if agg[i] == NONE && has_strong(i) && strong_neighbours(i).all(|(j, _)| agg[j] == NONE) {
            agg[i] = count;
            strong_neighbours(i).for_each(|(j, _)| agg[j] = count);
            count += 1;
        }
    }
    // Pass 2: a leftover joins the pass-1 aggregate it is most strongly connected to (it has
    // one, or pass 1 would have taken it).
    let seeded = agg.clone();
    for i in 0..n {
        if agg[i] == NONE {
            let seeded_neighbours = strong_neighbours(i).filter(|&(j, _)| seeded[j] != NONE);
            if let Some((j, _)) = seeded_neighbours.max_by(|p, q| p.1.total_cmp(&q.1)) {
                agg[i] = seeded[j];
            }
        }
    }
    // Pass 3, a guard: leftovers with strong neighbours form aggregates with the free ones.
    for i in 0..n {
        if agg[i] == NONE && has_strong(i) {
            agg[i] = count;
            for (j, _) in strong_neighbours(i) {
                if agg[j] == NONE {
                    agg[j] = count;
                }
            }
            count += 1;
        }
    }
    (agg, count)
}

/// P = (I − ω D_F⁻¹ A_F) T. A_F keeps the strong entries of A and lumps the weak ones onto the
/// diagonal, so that A_F 1 = A 1 (P keeps the constants) and P stays as sparse as the aggregates.
fn smoothed_prolongator(a: &Csr, diag: &[f64], strong: &[bool], agg: &[usize], n_coarse: usize) -> Csr {
    let n = a.nrows();
    let weak_sum = |i: usize| a.entries(i).filter(|&k| a.col_idx[k] != i && !strong[k]).map(|k| a.val[k]).sum::<f64>();
    let filtered_diag: Vec<f64> = (0..n).map(|i| diag[i] + weak_sum(i)).collect();
    // Jacobi scaling D_F, or A's diagonal where lumping (positive entries from obtuse P1
    // tetrahedra, or a zero row sum) leaves it non-positive.
    let scaling: Vec<f64> = (0..n).map(|i| if filtered_diag[i] > 0.0 { filtered_diag[i] } else { diag[i] }).collect();
    let strong_entries = |i: usize| a.entries(i).filter(|&k| strong[k]);
    let filtered_row_dot =
        |i: usize, x: &[f64]| filtered_diag[i] * x[i] + strong_entries(i).map(|k| a.val[k] * x[a.col_idx[k]]).sum::<f64>();
    let gershgorin = (0..n)
        .map(|i| (filtered_diag[i].abs() + strong_entries(i).map(|k| a.val[k].abs()).sum::<f64>()) / scaling[i])
        .fold(0.0, f64::max);
    let rho = jacobi_spectral_radius(&scaling, filtered_row_dot).map_or(gershgorin, |rho| rho.min(gershgorin));
    let omega = 4.0 / (3.0 * rho);
    let mut slot = vec![NONE; n_coarse];
    let mut p = Csr { ncols: n_coarse, row_ptr: vec![0], ..Csr::default() };
    for i in 0..n {
        if agg[i] != NONE {
            let row_start = p.col_idx.len();
            let mut add = |coarse: usize, v: f64| {
                if slot[coarse] != NONE && slot[coarse] >= row_start {
                    p.val[slot[coarse]] += v;
                } else {
                    slot[coarse] = p.col_idx.len();
                    p.col_idx.push(coarse);
                    p.val.push(v);
                }
            };
            let weight = omega / scaling[i];
            add(agg[i], 1.0 - weight * filtered_diag[i]);
            for k in strong_entries(i).filter(|&k| agg[a.col_idx[k]] != NONE) {
                add(agg[a.col_idx[k]], -weight * a.val[k]);
            }
        }
        p.row_ptr.push(p.col_idx.len());
    }
    p
}

/// ρ(D⁻¹ B) for symmetric B (given by rows) and positive D, by power iteration in the D inner
/// product, where D⁻¹ B is self-adjoint: the Rayleigh quotients approach ρ from below. None if
/// the iteration breaks down.
fn jacobi_spectral_radius(d: &[f64], row_dot: impl Fn(usize, &[f64]) -> f64) -> Option<f64> {
    let n = d.len();
    // A fixed pseudo-random start (a multiplicative hash), reproducible and rich in all modes.
    let hash = |i: usize| ((i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    let (mut x, mut y, mut rho) = ((0..n).map(hash).collect::<Vec<f64>>(), vec![0.0; n], 0.0);
    for _ in 0..POWER_ITERATIONS {
        let norm = x.iter().zip(d).map(|(xi, di)| di * xi * xi).sum::<f64>().sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        x.iter_mut().for_each(|xi| *xi /= norm);
        (0..n).for_each(|i| y[i] = row_dot(i, &x));
        rho = x.iter().zip(&y).map(|(xi, yi)| xi * yi).sum();
        (0..n).for_each(|i| x[i] = y[i] / d[i]);
    }
    (rho > 0.0).then_some(rho)
}

/// A level above the coarsest: its operator, smoother and transfers to the next level.
struct Level {
    a: CycleMatrix,
    inv_diag: Vec<f64>,
    prolongation: CycleMatrix,
    restriction: CycleMatrix,
}

enum CoarseSolver {
    /// Row-major n×n Cholesky factor L of the coarsest operator (upper part zero).
    Cholesky(Vec<f64>),
    /// Coarsening stalled on a level too large to factor: symmetric Gauss–Seidel only.
    Smoother(Vec<f64>),
}

impl CoarseSolver {
    /// `cycle`: the coarsest level as the smoother reads it.
    fn new(a: &Csr, cycle: &CycleMatrix, diag: &[f64], dense_limit: usize) -> Result<CoarseSolver, String> {
        let n = a.nrows();
        if n > dense_limit {
            return Ok(CoarseSolver::Smoother(cycle.smoother_inverse_diagonal(diag)));
        }
        let mut dense = Mat::<f64>::zeros(n, n);
        for i in 0..n {
            a.entries(i).for_each(|k| dense[(i, a.col_idx[k])] += a.val[k]);
        }
        let llt = dense.llt(Side::Lower).map_err(|e| {
            format!("AMG: the coarsest operator ({n} unknowns) is not positive definite ({e:?}): is the matrix singular, e.g. a pure-Neumann pressure with no pinned value?")
        })?;
        let l = llt.L();
        Ok(CoarseSolver::Cholesky((0..n * n).map(|k| l[(k / n, k % n)]).collect()))
    }
}

/// Per-level vectors of the cycle, allocated once in the setup.
struct Work {
    x: Vec<f64>,
    b: Vec<f64>,
    residual: Vec<f64>,
    /// x before a hybrid Gauss–Seidel sweep.
    before: Vec<f64>,
}

/// The SA-AMG hierarchy; `apply` performs one V-cycle.
pub struct Amg {
    levels: Vec<Level>,
    coarsest: CycleMatrix,
    coarse_solver: CoarseSolver,
    sweeps: usize,
    work: Mutex<Vec<Work>>,
}

impl Amg {
    /// `a`: the matrix in CSR, square, symmetric, positive definite (rows of Dirichlet
    /// unknowns may be identity rows with no off-diagonal entries: they get no aggregate).
    pub fn new(a: SparseRowMatRef<'_, usize, f64>, params: &AmgParams) -> Result<Amg, String> {
        let positive = [params.coarse_size, params.max_levels, params.smoothing_sweeps].iter().all(|&p| p > 0);
        if !(0.0..1.0).contains(&params.strength) || !positive {
            return Err(format!("AMG parameters out of range: {params:?}"));
        }
        let mut a = Csr::from_faer(a)?;
        let mut levels = Vec::new();
        let mut diag = a.positive_diagonal(0)?;
        while a.nrows() > params.coarse_size && levels.len() + 1 < params.max_levels {
            let theta = params.strength * 0.5f64.powi(levels.len() as i32);
            let strong = strong_entries(&a, &diag, theta);
            let (agg, n_coarse) = aggregate(&a, &strong);
            if n_coarse == 0 || n_coarse as f64 > STALL_RATIO * a.nrows() as f64 {
                break;
            }
            let prolongation = smoothed_prolongator(&a, &diag, &strong, &agg, n_coarse);
            let restriction = prolongation.transpose();
            let coarse = restriction.multiply(&a.multiply(&prolongation));
            let coarse_diag = coarse.positive_diagonal(levels.len() + 1)?;
            let fine = CycleMatrix::new(&std::mem::replace(&mut a, coarse))?;
            let inv_diag = fine.smoother_inverse_diagonal(&diag);
            levels.push(Level { a: fine, inv_diag, prolongation: CycleMatrix::new(&prolongation)?, restriction: CycleMatrix::new(&restriction)? });
            diag = coarse_diag;
        }
        let coarsest = CycleMatrix::new(&a)?;
        let coarse_solver = CoarseSolver::new(&a, &coarsest, &diag, params.coarse_size.max(DENSE_LIMIT))?;
        let sizes = levels.iter().map(|l| l.a.nrows()).chain([a.nrows()]);
        let work = sizes.map(|m| Work { x: vec![0.0; m], b: vec![0.0; m], residual: vec![0.0; m], before: vec![0.0; m] }).collect();
        Ok(Amg { levels, coarsest, coarse_solver, sweeps: params.smoothing_sweeps, work: Mutex::new(work) })
    }

    /// One V-cycle, z ≈ A⁻¹ r, from z = 0: a symmetric positive definite operator. Panics if
    /// `r` or `z` is not of the matrix's size. Concurrent calls take turns (one work set).
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        let mut work = self.work.lock().unwrap_or_else(PoisonError::into_inner);
        work[0].b.copy_from_slice(r);
        self.vcycle(&mut work);
        z.copy_from_slice(&work[0].x);
    }

    /// Number of levels, the finest and the coarsest included.
    pub fn levels(&self) -> usize {
        self.levels.len() + 1
    }

    /// Σ nnz(A_l) / nnz(A_0): the cost of a cycle relative to the smoothing on the finest level.
    pub fn operator_complexity(&self) -> f64 {
        let total: usize = self.levels.iter().map(|l| l.a.nnz()).sum::<usize>() + self.coarsest.nnz();
        total as f64 / self.levels.first().map_or(self.coarsest.nnz(), |l| l.a.nnz()) as f64
    }

    /// Levels whose matrix is split into row blocks (a thread each, hybrid Gauss–Seidel).
    pub fn split_levels(&self) -> usize {
        self.levels.iter().map(|l| &l.a).chain([&self.coarsest]).filter(|a| a.blocks.len() > 2).count()
    }

    /// Unknowns per level, finest first.
    pub fn sizes(&self) -> Vec<usize> {
        self.levels.iter().map(|l| l.a.nrows()).chain([self.coarsest.nrows()]).collect()
    }

    fn dim(&self) -> usize {
        self.sizes()[0]
    }

    /// V-cycle on `work[0].b` into `work[0].x`. The post-smoother is the adjoint of the
    /// pre-smoother (backward versus forward sweeps), which makes the cycle symmetric.
    fn vcycle(&self, work: &mut [Work]) {
        for (l, level) in self.levels.iter().enumerate() {
            let (fine, coarse) = work.split_at_mut(l + 1);
            let w = &mut fine[l];
            w.x.fill(0.0);
            for _ in 0..self.sweeps {
                gauss_seidel(&level.a, &level.inv_diag, &w.b, &mut w.x, true, &mut w.before);
            }
            level.a.residual(&w.b, &w.x, &mut w.residual);
            level.restriction.spmv(&w.residual, &mut coarse[0].b, false);
        }
        if let Some(w) = work.last_mut() {
            self.solve_coarsest(&w.b, &mut w.x, &mut w.before);
        }
        for (l, level) in self.levels.iter().enumerate().rev() {
            let (fine, coarse) = work.split_at_mut(l + 1);
            let w = &mut fine[l];
            level.prolongation.spmv(&coarse[0].x, &mut w.x, true);
            for _ in 0..self.sweeps {
                gauss_seidel(&level.a, &level.inv_diag, &w.b, &mut w.x, false, &mut w.before);
            }
        }
    }

    fn solve_coarsest(&self, b: &[f64], x: &mut [f64], before: &mut [f64]) {
        let n = b.len();
        match &self.coarse_solver {
            CoarseSolver::Cholesky(l) => {
                for i in 0..n {
                    let row = &l[i * n..i * n + i];
                    x[i] = (b[i] - row.iter().zip(&x[..i]).map(|(lij, xj)| lij * xj).sum::<f64>()) / l[i * n + i];
                }
                // Lᵀ x = y by columns of Lᵀ, i.e. contiguous rows of L.
                for i in (0..n).rev() {
                    x[i] /= l[i * n + i];
                    let xi = x[i];
                    l[i * n..i * n + i].iter().zip(&mut x[..i]).for_each(|(lij, xj)| *xj -= lij * xi);
                }
            }
            CoarseSolver::Smoother(inv_diag) => {
                x.fill(0.0);
                (0..COARSE_SWEEPS).for_each(|_| gauss_seidel(&self.coarsest, inv_diag, b, x, true, before));
                (0..COARSE_SWEEPS).for_each(|_| gauss_seidel(&self.coarsest, inv_diag, b, x, false, before));
            }
        }
    }
}

impl fmt::Debug for Amg {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Amg").field("sizes", &self.sizes()).field("operator_complexity", &self.operator_complexity()).finish()
    }
}

/// faer's Krylov solvers apply the preconditioner column by column through these traits.
impl LinOp<f64> for Amg {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }

    fn nrows(&self) -> usize {
        self.dim()
    }

    fn ncols(&self) -> usize {
        self.dim()
    }

    fn apply(&self, mut out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _par: Par, _stack: &mut MemStack) {
        out.copy_from(rhs);
        self.apply_in_place(out, Par::Seq, MemStack::new(&mut []));
    }

    fn conj_apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, par: Par, stack: &mut MemStack) {
        LinOp::apply(self, out, rhs, par, stack)
    }
}

impl Precond<f64> for Amg {
    fn apply_in_place_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }

    fn apply_in_place(&self, mut rhs: MatMut<'_, f64>, _par: Par, _stack: &mut MemStack) {
        let mut work = self.work.lock().unwrap_or_else(PoisonError::into_inner);
        for c in 0..rhs.ncols() {
            // Through the work vectors: faer's columns need not be contiguous.
            (0..rhs.nrows()).for_each(|i| work[0].b[i] = rhs[(i, c)]);
            self.vcycle(&mut work);
            (0..rhs.nrows()).for_each(|i| rhs[(i, c)] = work[0].x[i]);
        }
    }

    fn conj_apply_in_place(&self, rhs: MatMut<'_, f64>, par: Par, stack: &mut MemStack) {
        self.apply_in_place(rhs, par, stack)
    }
}

#[cfg(test)]
#[path = "amg_tests.rs"]
mod tests;
