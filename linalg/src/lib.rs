//! The linear-algebra seam of the solvers.
//!
//! A physics kernel assembles its operator into a fixed sparsity pattern ([`pattern`]),
//! sets up a preconditioner for it ([`solve`]) and solves with CG ([`krylov`]) or BiCGSTAB
//! ([`solve::JacobiBicgstab`], on [`bicgstab`]); it does not know which backend answers. The backends here
//! are in-process (faer's sparse Cholesky, this crate's multigrid and BiCGSTAB); the
//! multigrid's and BiCGSTAB's products on large matrices run a thread per row block
//! ([`parallel`]), with results that do not depend on the threads. A distributed backend
//! (PETSc or hypre over MPI) would implement the same traits.

pub mod amg;
pub mod banded;
pub mod bicgstab;
pub mod krylov;
pub mod parallel;
pub mod pattern;
pub mod solve;
