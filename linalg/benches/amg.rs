//! Scaling of the smoothed-aggregation AMG preconditioner under faer's CG on the 7-point
//! Dirichlet Laplacian of m³ grids: setup time, time per V-cycle, CG iterations to relative
//! residual 1e-8 and time per solve, then the log–log slope of those times against n (1 means
//! O(n)). Run: `cargo bench -p linalg --bench amg` (serial; times are wall clock, best of 3).

use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::matrix_free::conjugate_gradient::{conjugate_gradient, conjugate_gradient_scratch, CgParams};
use faer::matrix_free::InitialGuessStatus;
use faer::sparse::{SparseRowMat, Triplet};
use faer::{Mat, Par};
use linalg::amg::{Amg, AmgParams};

/// 7-point Laplacian on m³ nodes of the unit cube, rows scaled by h³ like a P1 stiffness;
/// boundary nodes are identity rows with their columns eliminated (the matrix is symmetric).
fn laplacian(m: usize) -> SparseRowMat<usize, f64> {
    let (n, h) = (m * m * m, 1.0 / (m - 1) as f64);
    let boundary = |i: usize| [i % m, i / m % m, i / (m * m)].iter().any(|&c| c == 0 || c == m - 1);
    let mut triplets = Vec::with_capacity(7 * n);
    for i in 0..n {
        if boundary(i) {
            triplets.push(Triplet::new(i, i, 1.0));
            continue;
        }
        triplets.push(Triplet::new(i, i, 6.0 * h));
        for j in [i - 1, i + 1, i - m, i + m, i - m * m, i + m * m].into_iter().filter(|&j| !boundary(j)) {
            triplets.push(Triplet::new(i, j, -h));
        }
    }
    SparseRowMat::try_new_from_triplets(n, n, &triplets).expect("valid triplets")
}

/// Best wall time of `runs` calls, in seconds, and the last result.
fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = (f64::INFINITY, None);
    for _ in 0..runs {
        let start = Instant::now();
        let value = f();
        best = (best.0.min(start.elapsed().as_secs_f64()), Some(value));
    }
    (best.0, best.1.expect("runs ≥ 1"))
}

/// Least-squares slope of log y against log x.
fn log_log_slope(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<(f64, f64)> = points.iter().map(|&(x, y)| (x.ln(), y.ln())).collect();
    let k = logs.len() as f64;
    let (mx, my) = (logs.iter().map(|p| p.0).sum::<f64>() / k, logs.iter().map(|p| p.1).sum::<f64>() / k);
    let covariance: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    covariance / logs.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>()
}

fn main() {
    let header = ["m", "n", "levels", "O.C.", "setup ms", "V-cycle ms", "ns/nnz", "iters", "solve ms", "µs/node"];
    println!("{:>4} {:>7} {:>6} {:>5} {:>9} {:>10} {:>6} {:>5} {:>9} {:>7}  sizes", header[0], header[1], header[2], header[3], header[4], header[5], header[6], header[7], header[8], header[9]);
    let (mut setups, mut solves) = (Vec::new(), Vec::new());
    for m in [20, 32, 40, 50, 64] {
        let a = laplacian(m);
        let n = a.nrows();
        let (setup, amg) = best_of(3, || Amg::new(a.as_ref(), &AmgParams::default()).expect("AMG setup"));
        let (r, mut z) = (vec![1.0; n], vec![0.0; n]);
        let (cycle, ()) = best_of(3, || amg.apply(&r, &mut z));
        let rhs = Mat::from_fn(n, 1, |i, _| 1.0 + (i % 7) as f64);
        let mut buffer = MemBuffer::new(conjugate_gradient_scratch(&amg, a.as_ref(), 1, Par::Seq));
        // MaybeNonZero with x = 0: faer 0.24.4's Zero mode never initialises its residual.
        let params = CgParams { rel_tolerance: 1e-8, max_iters: 200, initial_guess: InitialGuessStatus::MaybeNonZero, ..Default::default() };
        let (solve, iterations) = best_of(3, || {
            let mut x = Mat::<f64>::zeros(n, 1);
            let info = conjugate_gradient(x.as_mut(), &amg, a.as_ref(), rhs.as_ref(), params, |_| {}, Par::Seq, MemStack::new(&mut buffer));
            info.expect("PCG converges").iter_count
        });
        // Time per V-cycle per stored entry of A: flat when the cycle is O(nnz), rising when
        // the hierarchy outgrows the caches (the cycle is memory-bound).
        let per_nnz = cycle * 1e9 / a.compute_nnz() as f64;
        println!(
            "{m:>4} {n:>7} {:>6} {:>5.2} {:>9.1} {:>10.2} {per_nnz:>6.2} {iterations:>5} {:>9.1} {:>7.2}  {:?}",
            amg.levels(),
            amg.operator_complexity(),
            setup * 1e3,
            cycle * 1e3,
            solve * 1e3,
            solve * 1e6 / n as f64,
            amg.sizes()
        );
        setups.push((n as f64, setup));
        solves.push((n as f64, solve));
    }
    println!("log–log slope against n: setup {:.2}, solve {:.2} (1 = linear)", log_log_slope(&setups), log_log_slope(&solves));
}
