//! BiCGSTAB (van der Vorst 1992) with a Jacobi preconditioner on the right, for several
//! right-hand sides of one matrix at once: each column keeps its own recurrence and its own
//! stopping test, and the two products per iteration go over the matrix once for all the
//! columns still running. The 3D fluid's velocity step solves its three components with
//! one matrix; column by column, each product read the whole matrix (16 bytes an entry) for
//! one vector. A column whose residual meets its threshold stops; the others go on.
//!
//! Not block BiCGSTAB: the columns share no Krylov space, so a flow along one axis, which
//! leaves the other components' right-hand sides nearly zero or nearly dependent, cannot
//! make them break down together.

use crate::parallel;
use crate::pattern::Pattern;

/// Columns per pass over the matrix: the accumulators of one row stay in registers.
const PASS: usize = 4;

/// Where a column is: running, or done after its iterations with the norm of its last
/// residual (the recurrence's).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Column {
    Running,
    Done(usize, f64),
}

/// A column's recurrence scalars.
#[derive(Debug, Clone, Copy)]
struct Scalars {
    rho: f64,
    rho_new: f64,
    alpha: f64,
    omega: f64,
    state: Column,
}

/// A matrix on its pattern with the inverse of its diagonal (the right preconditioner).
pub struct System<'a> {
    pub pattern: &'a Pattern,
    pub values: &'a [f64],
    pub inverse_diagonal: &'a [f64],
}

/// The work vectors, n × columns each (column-major), and the per-column scalars, sized on
/// the first solve and kept: a solve of the same size allocates nothing.
#[derive(Default)]
pub struct MultiBicgstab {
    r: Vec<f64>,
    shadow: Vec<f64>,
    p: Vec<f64>,
    v: Vec<f64>,
    s: Vec<f64>,
    t: Vec<f64>,
    p_hat: Vec<f64>,
    s_hat: Vec<f64>,
    scalars: Vec<Scalars>,
    thresholds: Vec<f64>,
    /// The columns still running, and those past their first half-step.
    running: Vec<usize>,
    half: Vec<usize>,
    done: Vec<(usize, f64)>,
}

/// y_c = A x_c for the listed columns c, over the rows once per PASS columns. Each sum runs
/// over a row's entries in order from 0, as `Pattern::multiply` does: the same bits.
fn multiply_columns(pattern: &Pattern, values: &[f64], x: &[f64], y: &mut [f64], columns: &[usize]) {
    let n = pattern.n();
    for pass in columns.chunks(PASS) {
        match *pass {
            [a] => multiply_pass::<1>(pattern, values, [&x[a * n..(a + 1) * n]], y, [a]),
            [a, b] => multiply_pass::<2>(pattern, values, [&x[a * n..(a + 1) * n], &x[b * n..(b + 1) * n]], y, [a, b]),
            [a, b, c] => multiply_pass::<3>(pattern, values, [&x[a * n..(a + 1) * n], &x[b * n..(b + 1) * n], &x[c * n..(c + 1) * n]], y, [a, b, c]),
            [a, b, c, d] => multiply_pass::<4>(pattern, values, [&x[a * n..(a + 1) * n], &x[b * n..(b + 1) * n], &x[c * n..(c + 1) * n], &x[d * n..(d + 1) * n]], y, [a, b, c, d]),
            _ => unreachable!("chunks of at most PASS"),
        }
    }
}

/// One pass for K columns, a thread per row block.
#[inline(always)]
fn multiply_pass<const K: usize>(pattern: &Pattern, values: &[f64], x: [&[f64]; K], y: &mut [f64], columns: [usize; K]) {
    let n = pattern.n();
    let bounds = pattern.blocks();
    if bounds.len() == 2 {
        // One block: straight into y, with nothing to collect.
        return multiply_rows(pattern, values, &x, 0..n, |i, acc| (0..K).for_each(|c| y[columns[c] * n + i] = acc[c]));
    }
    // The K output columns (distinct), each cut at the blocks, regrouped by block.
    let mut all: Vec<Option<&mut [f64]>> = y.chunks_mut(n).map(Some).collect();
    let mut cut: Vec<_> = columns.iter().map(|&c| parallel::split_rows(all[c].take().expect("distinct columns"), 1, bounds).into_iter()).collect();
    let parts: Vec<[&mut [f64]; K]> = (0..bounds.len() - 1).map(|_| std::array::from_fn(|c| cut[c].next().expect("a part per block"))).collect();
    parallel::run(parts, |b, mut out| {
        let start = bounds[b];
        multiply_rows(pattern, values, &x, start..bounds[b + 1], |i, acc| (0..K).for_each(|c| out[c][i - start] = acc[c]));
    });
}

/// Rows `rows` of A times the K columns x, each row's K sums handed to `store`: the row's
/// entries and column indices as slices, so that the inner loop has no bounds checks on the
/// matrix.
#[inline(always)]
fn multiply_rows<const K: usize>(pattern: &Pattern, values: &[f64], x: &[&[f64]; K], rows: std::ops::Range<usize>, mut store: impl FnMut(usize, [f64; K])) {
    for i in rows {
        let (first, row) = (pattern.row_start(i), pattern.row(i));
        let mut acc = [0.0; K];
        for (&a, &j) in values[first..first + row.len()].iter().zip(row) {
            for c in 0..K {
                acc[c] += a * x[c][j];
            }
        }
        store(i, acc);
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl MultiBicgstab {
    /// Solve A x_c = b_c for every column c of `b` (column-major, n × columns) from the guesses
    /// in `x`, with the system's inverse diagonal as the right preconditioner. Column c stops when its
    /// residual is at most max(`relative` ‖r₀‖, `absolute[c]`), r₀ its initial residual.
    /// Returns per column its iterations and the norm of its last residual (the recurrence's,
    /// which differs from b − A x by round-off).
    pub fn solve(&mut self, system: &System, b: &[f64], x: &mut [f64], relative: f64, absolute: &[f64], max_iterations: usize) -> Result<&[(usize, f64)], String> {
        let System { pattern, values, inverse_diagonal } = *system;
        let MultiBicgstab { r, shadow, p, v, s, t, p_hat, s_hat, scalars, thresholds, running, half, done } = self;
        let n = pattern.n();
        let columns = absolute.len();
        assert_eq!(b.len(), n * columns, "b is n × columns");
        assert_eq!(x.len(), n * columns, "x is n × columns");
        for w in [&mut *r, &mut *shadow, &mut *p, &mut *v, &mut *s, &mut *t, &mut *p_hat, &mut *s_hat] {
            w.resize(n * columns, 0.0);
        }
        let col = |c: usize| c * n..(c + 1) * n;
        running.clear();
        running.extend(0..columns);
        multiply_columns(pattern, values, x, r, running);
        for (r, b) in r.iter_mut().zip(b) {
            *r = b - *r;
        }
        shadow.copy_from_slice(r);
        p.fill(0.0);
        v.fill(0.0);
        scalars.clear();
        thresholds.clear();
        scalars.extend((0..columns).map(|c| {
            let r0 = dot(&r[col(c)], &r[col(c)]).sqrt();
            thresholds.push((relative * r0).max(absolute[c]));
            let state = if r0 <= thresholds[c] { Column::Done(0, r0) } else { Column::Running };
            Scalars { rho: 1.0, rho_new: 0.0, alpha: 1.0, omega: 1.0, state }
        }));
        for iteration in 1..=max_iterations {
            running.clear();
            running.extend((0..columns).filter(|&c| scalars[c].state == Column::Running));
            if running.is_empty() {
                break;
            }
            for &c in running.iter() {
                let (range, k) = (col(c), &mut scalars[c]);
                k.rho_new = dot(&shadow[range.clone()], &r[range.clone()]);
                if k.rho_new == 0.0 || !k.rho_new.is_finite() {
                    return Err(format!("BiCGSTAB broke down in column {c} at iteration {iteration} (ρ = {:e})", k.rho_new));
                }
                let beta = (k.rho_new / k.rho) * (k.alpha / k.omega);
                for i in range {
                    p[i] = r[i] + beta * (p[i] - k.omega * v[i]);
                    p_hat[i] = inverse_diagonal[i - c * n] * p[i];
                }
            }
            multiply_columns(pattern, values, p_hat, v, running);
            half.clear();
            for &c in running.iter() {
                let (range, k) = (col(c), &mut scalars[c]);
                let shadow_v = dot(&shadow[range.clone()], &v[range.clone()]);
                if shadow_v == 0.0 || !shadow_v.is_finite() {
                    return Err(format!("BiCGSTAB broke down in column {c} at iteration {iteration} (r̂·v = {shadow_v:e})"));
                }
                k.alpha = k.rho_new / shadow_v;
                for i in range.clone() {
                    s[i] = r[i] - k.alpha * v[i];
                }
                let size = dot(&s[range.clone()], &s[range.clone()]).sqrt();
                if size <= thresholds[c] {
                    for i in range {
                        x[i] += k.alpha * p_hat[i];
                    }
                    k.state = Column::Done(iteration, size);
                } else {
                    for i in range {
                        s_hat[i] = inverse_diagonal[i - c * n] * s[i];
                    }
                    half.push(c);
                }
            }
            multiply_columns(pattern, values, s_hat, t, half);
            for &c in half.iter() {
                let (range, k) = (col(c), &mut scalars[c]);
                let tt = dot(&t[range.clone()], &t[range.clone()]);
                if tt == 0.0 || !tt.is_finite() {
                    return Err(format!("BiCGSTAB broke down in column {c} at iteration {iteration} (t·t = {tt:e})"));
                }
                k.omega = dot(&t[range.clone()], &s[range.clone()]) / tt;
                for i in range.clone() {
                    x[i] += k.alpha * p_hat[i] + k.omega * s_hat[i];
                    r[i] = s[i] - k.omega * t[i];
                }
                let size = dot(&r[range.clone()], &r[range]).sqrt();
                if size <= thresholds[c] {
                    k.state = Column::Done(iteration, size);
                } else if k.omega == 0.0 {
                    return Err(format!("BiCGSTAB broke down in column {c} at iteration {iteration} (ω = 0)"));
                }
                k.rho = k.rho_new;
            }
        }
        done.clear();
        for (c, k) in scalars.iter().enumerate() {
            match k.state {
                Column::Done(iterations, size) => done.push((iterations, size)),
                Column::Running => {
                    let residual = dot(&r[col(c)], &r[col(c)]).sqrt();
                    return Err(format!("BiCGSTAB did not converge in {max_iterations} iterations: column {c}'s residual {residual:e}, wanted {:e}", thresholds[c]));
                }
            }
        }
        Ok(done)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1D convection–diffusion–reaction matrix (non-symmetric), mass-dominated like the
    /// velocity step's.
    fn matrix(n: usize, mass: f64, convection: f64) -> (Pattern, Vec<f64>) {
        let elements: Vec<[usize; 2]> = (0..n - 1).map(|i| [i, i + 1]).collect();
        let pattern = Pattern::from_elements(n, &elements);
        let mut values = vec![0.0; pattern.nnz()];
        for i in 0..n {
            for &j in pattern.row(i) {
                values[pattern.slot(i, j)] = if i == j { mass + 2.0 } else if j > i { -1.0 + convection } else { -1.0 - convection };
            }
        }
        (pattern, values)
    }

    fn residual(pattern: &Pattern, values: &[f64], b: &[f64], x: &[f64]) -> f64 {
        let mut ax = vec![0.0; b.len()];
        pattern.multiply(values, x, &mut ax);
        b.iter().zip(&ax).map(|(b, a)| (b - a) * (b - a)).sum::<f64>().sqrt()
    }

    #[test]
    fn the_products_of_several_columns_are_those_of_one() {
        let (pattern, values) = matrix(50, 3.0, 0.4);
        let x: Vec<f64> = (0..250).map(|k| (k as f64 * 0.37).sin()).collect();
        let mut y = vec![0.0; 250];
        multiply_columns(&pattern, &values, &x, &mut y, &[0, 1, 2, 3, 4]);
        for c in 0..5 {
            let mut one = vec![0.0; 50];
            pattern.multiply(&values, &x[c * 50..(c + 1) * 50], &mut one);
            assert!(one.iter().zip(&y[c * 50..(c + 1) * 50]).all(|(a, b)| a.to_bits() == b.to_bits()), "column {c}");
        }
    }

    #[test]
    fn the_products_of_a_matrix_split_into_row_blocks_are_those_of_one_thread() {
        let n = 80_000;
        let (pattern, values) = matrix(n, 3.0, 0.4);
        assert!(pattern.blocks().len() > 2, "a split pattern");
        let x: Vec<f64> = (0..3 * n).map(|k| (k as f64 * 0.37).sin()).collect();
        let mut y = vec![0.0; 3 * n];
        multiply_columns(&pattern, &values, &x, &mut y, &[0, 2]);
        for c in [0, 2] {
            for i in 0..n {
                let sum = pattern.row(i).iter().enumerate().fold(0.0, |s, (k, &j)| s + values[pattern.row_start(i) + k] * x[c * n + j]);
                assert_eq!(sum.to_bits(), y[c * n + i].to_bits(), "column {c}, row {i}");
            }
        }
        assert!(y[n..2 * n].iter().all(|&v| v == 0.0), "a column not listed is left alone");
    }

    #[test]
    fn each_column_meets_its_own_threshold() {
        let n = 400;
        let (pattern, values) = matrix(n, 0.5, 0.6);
        let inverse: Vec<f64> = (0..n).map(|i| 1.0 / values[pattern.diagonal_slot(i)]).collect();
        // Three columns: a smooth one, a rough one, and one already solved by its guess.
        let exact: Vec<f64> = (0..3 * n).map(|k| if k < n { (k as f64 * 0.01).sin() } else if k < 2 * n { ((k * 7919) % 13) as f64 } else { 1.0 }).collect();
        let mut b = vec![0.0; 3 * n];
        for c in 0..3 {
            let (x, y) = (&exact[c * n..(c + 1) * n], &mut b[c * n..(c + 1) * n]);
            pattern.multiply(&values, x, y);
        }
        let mut x = vec![0.0; 3 * n];
        x[2 * n..].copy_from_slice(&exact[2 * n..]);
        let thresholds = [1e-10, 1e-6, 1e-10];
        let mut solver = MultiBicgstab::default();
        let iterations: Vec<usize> = solver.solve(&System { pattern: &pattern, values: &values, inverse_diagonal: &inverse }, &b, &mut x, 0.0, &thresholds, 500).unwrap().iter().map(|c| c.0).collect();
        eprintln!("iterations per column: {iterations:?}");
        for c in 0..3 {
            let r = residual(&pattern, &values, &b[c * n..(c + 1) * n], &x[c * n..(c + 1) * n]);
            // The recurrence's residual drifts from the true one by round-off only.
            assert!(r <= thresholds[c] * 1.01 + 1e-12, "column {c}: residual {r:e}");
        }
        assert_eq!(iterations[2], 0, "a solved column does not iterate");
        assert!(iterations[0] > 1 && iterations[1] > 1, "{iterations:?}");
        // Solved alone, a column takes the same iterations and the same bits.
        let mut alone = vec![0.0; n];
        let one = MultiBicgstab::default().solve(&System { pattern: &pattern, values: &values, inverse_diagonal: &inverse }, &b[..n], &mut alone, 0.0, &thresholds[..1], 500).unwrap()[0];
        assert_eq!(one.0, iterations[0]);
        assert!(alone.iter().zip(&x[..n]).all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn too_few_iterations_are_an_error_that_names_the_column() {
        let (pattern, values) = matrix(200, 0.01, 0.3);
        let inverse: Vec<f64> = (0..200).map(|i| 1.0 / values[pattern.diagonal_slot(i)]).collect();
        let b = vec![1.0; 200];
        let mut x = vec![0.0; 200];
        let e = MultiBicgstab::default().solve(&System { pattern: &pattern, values: &values, inverse_diagonal: &inverse }, &b, &mut x, 0.0, &[1e-14], 2).unwrap_err();
        assert!(e.contains("did not converge in 2 iterations") && e.contains("column 0"), "{e}");
    }
}
