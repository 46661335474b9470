//! Tests of the smoothed-aggregation AMG: CG iteration counts on 3D Laplacians, symmetry and
//! positivity of the V-cycle, identity rows, small and stretched problems, bad input.

use super::*;
use faer::dyn_stack::MemBuffer;
use faer::matrix_free::conjugate_gradient::{conjugate_gradient, conjugate_gradient_scratch, CgParams};
use faer::matrix_free::InitialGuessStatus;
use faer::sparse::{SparseRowMat, Triplet};

/// A Dirichlet problem A u = b whose discrete solution `exact` is known.
struct Problem {
    a: SparseRowMat<usize, f64>,
    b: Vec<f64>,
    exact: Vec<f64>,
}

/// Deterministic numbers in [−0.5, 0.5) (xorshift), so failures reproduce.
fn noise(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

fn grid_coords(i: usize, m: usize) -> [usize; 3] {
    [i % m, i / m % m, i / (m * m)]
}

/// Assembles `entries` (a_ij, duplicates summed) with the `fixed` rows as identity rows,
/// b_i = u_i, and their columns moved to the right-hand side so that A stays symmetric.
fn dirichlet_problem(exact: Vec<f64>, mut b: Vec<f64>, fixed: &[bool], entries: &[(usize, usize, f64)]) -> Problem {
    let n = exact.len();
    let mut triplets: Vec<_> = (0..n).filter(|&i| fixed[i]).map(|i| Triplet::new(i, i, 1.0)).collect();
    (0..n).filter(|&i| fixed[i]).for_each(|i| b[i] = exact[i]);
    for &(i, j, v) in entries.iter().filter(|e| !fixed[e.0]) {
        if fixed[j] {
            b[i] -= v * exact[j];
        } else {
            triplets.push(Triplet::new(i, j, v));
        }
    }
    let a = SparseRowMat::try_new_from_triplets(n, n, &triplets).expect("valid triplets");
    Problem { a, b, exact }
}

/// 7-point −Δu = −12 on m³ nodes with spacings h, rows scaled by the cell volume as a P1
/// stiffness is. The stencil is exact on quadratics, so u = 1 + x² + 2y² + 3z² is the
/// discrete solution. Boundary nodes and those `pinned` are Dirichlet.
fn poisson_7pt(m: usize, h: [f64; 3], pinned: impl Fn(usize) -> bool) -> Problem {
    let (n, vol) = (m * m * m, h[0] * h[1] * h[2]);
    let exact = (0..n).map(|i| {
        let x = grid_coords(i, m).map(|c| c as f64);
        1.0 + (x[0] * h[0]).powi(2) + 2.0 * (x[1] * h[1]).powi(2) + 3.0 * (x[2] * h[2]).powi(2)
    });
    let fixed: Vec<bool> = (0..n).map(|i| pinned(i) || grid_coords(i, m).iter().any(|&c| c == 0 || c == m - 1)).collect();
    let mut entries = Vec::new();
    for i in (0..n).filter(|&i| !fixed[i]) {
        for (d, stride) in [1, m, m * m].into_iter().enumerate() {
            let w = vol / (h[d] * h[d]);
            entries.extend([(i, i, 2.0 * w), (i, i - stride, -w), (i, i + stride, -w)]);
        }
    }
    dirichlet_problem(exact.collect(), vec![-12.0 * vol; n], &fixed, &entries)
}

/// P1 Laplacian on m³ jittered nodes of the unit cube, each cell cut into the 6 Kuhn
/// tetrahedra: unstructured-like stencils with positive off-diagonals. u = 1 + x + 2y − 3z
/// lies in the P1 space, so it is the discrete solution.
fn poisson_p1(m: usize, seed: u64) -> Problem {
    let (n, h, mut state) = (m * m * m, 1.0 / (m - 1) as f64, seed);
    let id = |c: [usize; 3]| c[0] + m * (c[1] + m * c[2]);
    let fixed: Vec<bool> = (0..n).map(|i| grid_coords(i, m).iter().any(|&c| c == 0 || c == m - 1)).collect();
    let nodes: Vec<[f64; 3]> = (0..n)
        .map(|i| grid_coords(i, m).map(|c| c as f64 * h + if fixed[i] { 0.0 } else { 0.2 * h * noise(&mut state) }))
        .collect();
    let cross = |p: [f64; 3], q: [f64; 3]| [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]];
    let dot = |p: [f64; 3], q: [f64; 3]| p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
    let mut entries = Vec::new();
    for cell in (0..(m - 1).pow(3)).map(|i| grid_coords(i, m - 1)) {
        for axes in [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]] {
            // The Kuhn tetrahedron walks from the cell's low corner along `axes`.
            let mut corner = cell;
            let mut tet = [id(corner); 4];
            for (v, &axis) in axes.iter().enumerate() {
                corner[axis] += 1;
                tet[v + 1] = id(corner);
            }
            let e = [1, 2, 3].map(|v| [0, 1, 2].map(|d| nodes[tet[v]][d] - nodes[tet[0]][d]));
            let det = dot(e[0], cross(e[1], e[2]));
            // Odd permutations of the axes give negatively oriented tetrahedra: |det| = 6 vol.
            assert!(det.abs() > 1e-3 * h.powi(3), "degenerate tetrahedron");
            // Barycentric gradients: rows of the inverse edge matrix, and minus their sum.
            let g = [cross(e[1], e[2]), cross(e[2], e[0]), cross(e[0], e[1])].map(|r| r.map(|x| x / det));
            let grads = [[0, 1, 2].map(|d| -g[0][d] - g[1][d] - g[2][d]), g[0], g[1], g[2]];
            for (p, q) in (0..16).map(|k| (k / 4, k % 4)) {
                entries.push((tet[p], tet[q], dot(grads[p], grads[q]) * det.abs() / 6.0));
            }
        }
    }
    let exact = nodes.iter().map(|x| 1.0 + x[0] + 2.0 * x[1] - 3.0 * x[2]).collect();
    dirichlet_problem(exact, vec![0.0; n], &fixed, &entries)
}

/// faer's CG preconditioned by `amg` to relative residual 1e-8, from x = 0. Checks the true
/// residual and the error against the exact solution; returns the iteration count.
fn solve(problem: &Problem, amg: &Amg) -> usize {
    let (a, n) = (problem.a.as_ref(), problem.b.len());
    let rhs = Mat::from_fn(n, 1, |i, _| problem.b[i]);
    let mut x = Mat::<f64>::zeros(n, 1);
    // Not InitialGuessStatus::Zero: with it, faer 0.24.4 never copies b into its residual
    // (conjugate_gradient.rs) and iterates on uninitialised memory.
    let params = CgParams { rel_tolerance: 1e-8, max_iters: 200, initial_guess: InitialGuessStatus::MaybeNonZero, ..Default::default() };
    let mut buffer = MemBuffer::new(conjugate_gradient_scratch(amg, a, 1, Par::Seq));
    let info = conjugate_gradient(x.as_mut(), amg, a, rhs.as_ref(), params, |_| {}, Par::Seq, MemStack::new(&mut buffer))
        .expect("PCG converges");
    let residual = (&rhs - a * &x).norm_l2() / rhs.norm_l2();
    let error = (0..n).map(|i| (x[(i, 0)] - problem.exact[i]).abs()).fold(0.0, f64::max);
    let scale = problem.exact.iter().fold(0.0f64, |m, u| m.max(u.abs()));
    assert!(residual < 2e-8, "true relative residual {residual:e}");
    assert!(error < 1e-6 * scale, "max error {error:e} against the manufactured solution");
    info.iter_count
}

/// Sets up, solves, prints the numbers; returns the PCG iteration count and the hierarchy.
fn report(name: &str, problem: &Problem) -> (usize, Amg) {
    let amg = Amg::new(problem.a.as_ref(), &AmgParams::default()).expect("AMG setup");
    let iterations = solve(problem, &amg);
    let (n, complexity) = (problem.b.len(), amg.operator_complexity());
    eprintln!("{name}: n = {n}, PCG iterations {iterations}, levels {:?}, operator complexity {complexity:.2}", amg.sizes());
    (iterations, amg)
}

/// Mesh independence: the most iterations within 1.5× the fewest, and few in all.
fn assert_flat(counts: &[usize]) {
    let (fewest, most) = (counts.iter().min().copied().unwrap_or(0), counts.iter().max().copied().unwrap_or(0));
    assert!(most as f64 <= 1.5 * fewest as f64 && most <= 25, "iteration counts {counts:?} grow with the mesh");
}

#[test]
fn iterations_stay_flat_under_refinement_7_point() {
    let counts = [10, 20, 40].map(|m| {
        let (iterations, amg) = report(&format!("7-point {m}³"), &poisson_7pt(m, [1.0 / (m - 1) as f64; 3], |_| false));
        assert!(amg.operator_complexity() < 2.0);
        iterations
    });
    assert_flat(&counts);
}

#[test]
fn iterations_stay_flat_under_refinement_p1_tetrahedra() {
    let counts = [10, 20, 32].map(|m| {
        let (iterations, amg) = report(&format!("P1 jittered Kuhn tetrahedra {m}³"), &poisson_p1(m, 7));
        assert!(amg.operator_complexity() < 2.0);
        iterations
    });
    assert_flat(&counts);
}

#[test]
fn vcycle_is_symmetric_positive_definite() {
    // 16³: one row block per level; 30³ (300k entries): the finest level split, its
    // Gauss–Seidel hybrid across the blocks.
    for (m, split) in [(16, 0), (30, 1)] {
        let problem = poisson_p1(m, 3);
        let amg = Amg::new(problem.a.as_ref(), &AmgParams { coarse_size: 50, ..AmgParams::default() }).expect("AMG setup");
        assert_eq!(amg.split_levels(), split, "levels split into row blocks at {m}³");
        assert_symmetric_positive_definite(&amg, problem.b.len());
    }
}

fn assert_symmetric_positive_definite(amg: &Amg, n: usize) {
    assert!(amg.levels() >= 3, "a hierarchy deep enough to test, got {:?}", amg.sizes());
    let dot = |p: &[f64], q: &[f64]| p.iter().zip(q).map(|(a, b)| a * b).sum::<f64>();
    let mut state = 12345;
    for _ in 0..5 {
        let x: Vec<f64> = (0..n).map(|_| noise(&mut state)).collect();
        let y: Vec<f64> = (0..n).map(|_| noise(&mut state)).collect();
        let (mut mx, mut my) = (vec![0.0; n], vec![0.0; n]);
        amg.apply(&x, &mut mx);
        amg.apply(&y, &mut my);
        let asymmetry = (dot(&mx, &y) - dot(&x, &my)).abs() / (dot(&mx, &mx) * dot(&y, &y)).sqrt();
        let rayleigh = dot(&mx, &x) / dot(&x, &x);
        eprintln!("V-cycle M: |<Mx,y> − <x,My>| / (|Mx| |y|) = {asymmetry:.1e}, <Mx,x>/<x,x> = {rayleigh:.3}");
        assert!(asymmetry < 1e-12 && rayleigh > 0.0);
    }
}

#[test]
fn dirichlet_rows_inside_and_tiny_matrices_work() {
    // About a tenth of the interior pinned: identity rows scattered through the matrix.
    let mut state = 99;
    let pinned: Vec<bool> = (0..24usize.pow(3)).map(|_| noise(&mut state) < -0.4).collect();
    let (iterations, _) = report("7-point 24³, scattered Dirichlet rows", &poisson_7pt(24, [1.0 / 23.0; 3], |i| pinned[i]));
    assert!(iterations <= 25);
    // Smaller than coarse_size: one level, and the V-cycle is the exact solve.
    let tiny = poisson_7pt(5, [0.25; 3], |_| false);
    let amg = Amg::new(tiny.a.as_ref(), &AmgParams::default()).expect("AMG setup");
    assert_eq!((amg.levels(), amg.sizes()), (1, vec![125]));
    let mut z = vec![0.0; 125];
    amg.apply(&tiny.b, &mut z);
    let error = z.iter().zip(&tiny.exact).map(|(z, u)| (z - u).abs()).fold(0.0, f64::max);
    assert!(error < 1e-12, "coarse solve error {error:e}");
    assert_eq!(solve(&tiny, &amg), 1);
    // All Dirichlet (no aggregate can form) and too large to factor: smoothing only.
    let n = 3 * DENSE_LIMIT;
    let all_fixed = dirichlet_problem((0..n).map(|i| i as f64).collect(), vec![0.0; n], &vec![true; n], &[]);
    let amg = Amg::new(all_fixed.a.as_ref(), &AmgParams::default()).expect("AMG setup");
    assert_eq!((amg.levels(), solve(&all_fixed, &amg)), (1, 1));
}

#[test]
fn stretched_grid_converges() {
    // Spacing 10× smaller in z: the z couplings are 100× the others.
    for m in [20, 40] {
        let h = 1.0 / (m - 1) as f64;
        let (iterations, _) = report(&format!("7-point {m}³, h_z = h/10"), &poisson_7pt(m, [h, h, h / 10.0], |_| false));
        assert!(iterations <= 25);
    }
}

#[test]
fn bad_input_is_an_error() {
    let matrix = |n: usize, m: usize, entries: &[(usize, usize, f64)]| {
        let triplets: Vec<_> = entries.iter().map(|&(i, j, v)| Triplet::new(i, j, v)).collect();
        SparseRowMat::<usize, f64>::try_new_from_triplets(n, m, &triplets).expect("valid triplets")
    };
    assert!(Amg::new(matrix(2, 3, &[(0, 0, 1.0)]).as_ref(), &AmgParams::default()).is_err());
    assert!(Amg::new(matrix(2, 2, &[(0, 0, 1.0), (1, 1, -1.0)]).as_ref(), &AmgParams::default()).is_err());
    assert!(Amg::new(matrix(1, 1, &[(0, 0, f64::NAN)]).as_ref(), &AmgParams::default()).is_err());
    assert!(Amg::new(matrix(1, 1, &[(0, 0, 1.0)]).as_ref(), &AmgParams { strength: 1.5, ..AmgParams::default() }).is_err());
    // Pure-Neumann 1D Laplacian: singular, caught by the coarse Cholesky.
    let neumann: Vec<_> = (0..10)
        .flat_map(|i: usize| [(i, i, if i == 0 || i == 9 { 1.0 } else { 2.0 }), (i, i.wrapping_sub(1), -1.0), (i, i + 1, -1.0)])
        .filter(|&(_, j, _)| j < 10)
        .collect();
    let message = Amg::new(matrix(10, 10, &neumann).as_ref(), &AmgParams::default()).err();
    eprintln!("singular matrix: {message:?}");
    assert!(message.is_some());
    // The cycle stores single precision: an entry beyond its range is named, not rounded away.
    for tiny in [1e40, 1e-40] {
        let message = Amg::new(matrix(2, 2, &[(0, 0, 2.0 * tiny), (0, 1, -tiny), (1, 0, -tiny), (1, 1, 2.0 * tiny)]).as_ref(), &AmgParams::default()).err();
        eprintln!("entries of size {tiny:e}: {message:?}");
        assert!(message.is_some_and(|m| m.contains("single precision") && m.contains("(0, 0)")));
    }
    // A round-off residue far below its row's scale (the pressure matrix at Δt = 2.5e-5 has
    // 4e-39 beside 1e-5) is no loss: single precision could not resolve it anyway.
    let residue = matrix(2, 2, &[(0, 0, 2e-5), (0, 1, -4e-39), (1, 0, -4e-39), (1, 1, 2e-5)]);
    assert!(Amg::new(residue.as_ref(), &AmgParams::default()).is_ok());
}
