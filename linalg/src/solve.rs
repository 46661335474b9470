//! The seam: preconditioners of symmetric positive definite matrices, and a general solver,
//! each set up from values in a fixed [`Pattern`]. The SPD solve itself is
//! [`crate::krylov::pcg`] on any operator, preconditioned by one of these. The physics
//! chooses a backend by name ([`SpdBackend`]) and never touches faer itself.
//!
//! - [`Cholesky`]: faer's sparse supernodal LLᵀ (AMD ordering), symbolic once, numeric per
//!   `setup`: an exact inverse, but its factor grows faster than the matrix (O(n^{4/3})
//!   memory and O(n^{5/3}) per solve on a tube refined in all directions).
//! - [`Multigrid`]: one smoothed-aggregation V-cycle ([`crate::amg`]): O(n) per iteration
//!   of CG and a nearly constant iteration count.
//! - [`JacobiBicgstab`]: BiCGSTAB ([`crate::bicgstab`]) with a diagonal preconditioner, for the
//!   non-symmetric, mass-dominated momentum matrices of small time steps.
//!
//! Nothing allocates in a solve: every workspace is sized in `new` or `setup` (BiCGSTAB's on
//! its first solve).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholesky};
use faer::{Conj, MatMut, Par, Side};

use crate::amg::{Amg, AmgParams};
use crate::bicgstab::{MultiBicgstab, System};
use crate::pattern::Pattern;

/// What a solve did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SolveInfo {
    pub iterations: usize,
    /// Relative residual ‖b − A x‖/‖b‖ at the end (0 for a direct solve).
    pub residual: f64,
    /// The absolute residual the solve stopped at (CG only; 0 otherwise): what a later solve
    /// of a nearby system passes as `Tolerance::absolute` to be as accurate.
    pub threshold: f64,
}

/// Tolerances of an iterative solve: stop when ‖r‖ ≤ max(relative ‖r₀‖, 1e-14 ‖b‖,
/// absolute), with r₀ the residual of the initial guess. Relative to r₀, not b: a solve
/// warm-started from a nearby solution (a coupling subiteration) then still resolves its own
/// change, however small next to b; the floor keeps it above round-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    pub relative: f64,
    pub absolute: f64,
    pub max_iterations: usize,
}

/// Round-off floor of a stopping test, relative to ‖b‖.
pub(crate) const FLOOR: f64 = 1e-14;

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance { relative: 1e-10, absolute: 0.0, max_iterations: 500 }
    }
}

/// Which SPD backend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SpdBackend {
    Cholesky,
    #[default]
    AmgCg,
}

impl SpdBackend {
    pub fn name(self) -> &'static str {
        match self {
            SpdBackend::Cholesky => "cholesky",
            SpdBackend::AmgCg => "amg-cg",
        }
    }
}

/// An approximate inverse of a symmetric positive definite matrix with a fixed pattern: the
/// preconditioner of [`crate::krylov::pcg`], which is the SPD solve.
pub trait SpdSolver: Send {
    /// Take new values of A (in the pattern given at construction).
    fn setup(&mut self, values: &[f64]) -> Result<(), String>;
    /// z ≈ A⁻¹ r with the set-up matrix: one multigrid V-cycle, or the exact solve.
    fn precondition(&mut self, r: &[f64], z: &mut [f64]);
    /// Memory the backend holds beyond the matrix, in bytes (factor or hierarchy).
    fn memory(&self) -> usize;
}

/// The backend by name, for `pattern`.
pub fn spd_solver(backend: SpdBackend, pattern: std::sync::Arc<Pattern>) -> Result<Box<dyn SpdSolver>, String> {
    Ok(match backend {
        SpdBackend::Cholesky => Box::new(Cholesky::new(pattern)?),
        SpdBackend::AmgCg => Box::new(Multigrid::new(pattern)),
    })
}

fn column_mut(x: &mut [f64]) -> MatMut<'_, f64> {
    let n = x.len();
    MatMut::from_column_major_slice_mut(x, n, 1)
}

pub struct Cholesky {
    pattern: std::sync::Arc<Pattern>,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    workspace: MemBuffer,
    ready: bool,
}

impl Cholesky {
    pub fn new(pattern: std::sync::Arc<Pattern>) -> Result<Cholesky, String> {
        let symbolic = factorize_symbolic_cholesky(pattern.symbolic_cols().as_ref(), Side::Lower, Default::default(), Default::default())
            .map_err(|e| format!("symbolic Cholesky: {e:?}"))?;
        let scratch = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        Ok(Cholesky { factor: vec![0.0; symbolic.len_val()], symbolic, pattern, workspace: MemBuffer::new(scratch), ready: false })
    }
}

impl SpdSolver for Cholesky {
    fn setup(&mut self, values: &[f64]) -> Result<(), String> {
        self.ready = false;
        let a = self.pattern.csc_of_symmetric(values);
        self.symbolic
            .factorize_numeric_llt(&mut self.factor, a, Side::Lower, Default::default(), Par::Seq, MemStack::new(&mut self.workspace), Default::default())
            .map_err(|e| format!("the Cholesky factorization failed ({e:?}): the matrix is not positive definite"))?;
        self.ready = true;
        Ok(())
    }

    fn precondition(&mut self, r: &[f64], z: &mut [f64]) {
        assert!(self.ready, "setup before solve");
        z.copy_from_slice(r);
        LltRef::new(&self.symbolic, &self.factor).solve_in_place_with_conj(Conj::No, column_mut(z), Par::Seq, MemStack::new(&mut self.workspace));
    }

    fn memory(&self) -> usize {
        8 * self.factor.len()
    }
}

/// One smoothed-aggregation V-cycle ([`crate::amg`]) of the set-up matrix.
pub struct Multigrid {
    pattern: std::sync::Arc<Pattern>,
    amg: Option<Amg>,
}

impl Multigrid {
    pub fn new(pattern: std::sync::Arc<Pattern>) -> Multigrid {
        Multigrid { pattern, amg: None }
    }
}

impl SpdSolver for Multigrid {
    fn setup(&mut self, values: &[f64]) -> Result<(), String> {
        self.amg = Some(Amg::new(self.pattern.csr(values), &AmgParams::default())?);
        Ok(())
    }

    fn precondition(&mut self, r: &[f64], z: &mut [f64]) {
        self.amg.as_ref().expect("setup before solve").apply(r, z);
    }

    fn memory(&self) -> usize {
        self.amg.as_ref().map_or(0, |a| (a.operator_complexity() * self.pattern.nnz() as f64 * 16.0) as usize)
    }
}

/// BiCGSTAB with the Jacobi preconditioner on the right (`bicgstab::MultiBicgstab`: the
/// columns of one solve share the passes over the matrix).
pub struct JacobiBicgstab {
    pattern: std::sync::Arc<Pattern>,
    inverse_diagonal: Vec<f64>,
    tolerance: Tolerance,
    solver: MultiBicgstab,
    /// Per column, the absolute part of its stopping threshold.
    floors: Vec<f64>,
}

impl JacobiBicgstab {
    pub fn new(pattern: std::sync::Arc<Pattern>, tolerance: Tolerance) -> JacobiBicgstab {
        JacobiBicgstab { inverse_diagonal: vec![1.0; pattern.n()], pattern, tolerance, solver: MultiBicgstab::default(), floors: Vec::new() }
    }

    /// Solve A X = B for the columns of B (column-major, n × columns); X holds the initial
    /// guess on entry. The iterations returned are summed over the columns.
    pub fn solve(&mut self, values: &[f64], b: &[f64], x: &mut [f64]) -> Result<SolveInfo, String> {
        let n = self.pattern.n();
        for i in 0..n {
            let d = values[self.pattern.diagonal_slot(i)];
            if !(d.abs() > 0.0) {
                return Err(format!("the diagonal of row {i} is {d}: the Jacobi preconditioner needs it nonzero"));
            }
            self.inverse_diagonal[i] = 1.0 / d;
        }
        // Each column its own recurrence (faer's block BiCGSTAB broke down when the columns
        // were nearly dependent: a flow along one axis leaves the other two components'
        // right-hand sides near zero). The floor is relative to the norm of all columns.
        let norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        self.floors.clear();
        self.floors.resize(b.len() / n, (FLOOR * norm).max(self.tolerance.absolute));
        let system = System { pattern: &self.pattern, values, inverse_diagonal: &self.inverse_diagonal };
        let columns = self.solver.solve(&system, b, x, self.tolerance.relative, &self.floors, self.tolerance.max_iterations)?;
        let mut total = SolveInfo::default();
        for &(iterations, residual) in columns {
            total.iterations += iterations;
            total.residual = total.residual.max(if norm > 0.0 { residual / norm } else { 0.0 });
        }
        Ok(total)
    }
}
