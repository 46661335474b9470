//! The linear-algebra seam of the solvers.
//!
//! A physics kernel assembles its operator into a fixed sparsity pattern ([`pattern`]) and
//! asks a solver ([`solve`]) for solutions; it does not know which backend answers. The
//! backends here are serial and in-process (faer's sparse Cholesky, faer's CG and BiCGSTAB
//! with the preconditioners of this crate). A distributed backend (PETSc or hypre over MPI)
//! would implement the same traits.

pub mod amg;
pub mod krylov;
pub mod pattern;
pub mod solve;
