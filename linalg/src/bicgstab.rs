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

/// A matrix on its pattern with the inverse of its diagonal (the right preconditioner).
pub struct System<'a> {
    pub pattern: &'a Pattern,
    pub values: &'a [f64],
    pub inverse_diagonal: &'a [f64],
}

/// The work vectors, n × columns each (column-major), kept from solve to solve.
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
    /// The columns still running, and those past their first half-step.
    running: Vec<usize>,
    half: Vec<usize>,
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

/// One pass for K columns: the row's entries and column indices as slices, so that the
/// inner loop has no bounds checks on the matrix.
#[inline(always)]
fn multiply_pass<const K: usize>(pattern: &Pattern, values: &[f64], x: [&[f64]; K], y: &mut [f64], columns: [usize; K]) {
    let n = pattern.n();
    for i in 0..n {
        let (start, row) = (pattern.row_start(i), pattern.row(i));
        let mut acc = [0.0; K];
        for (&a, &j) in values[start..start + row.len()].iter().zip(row) {
            for c in 0..K {
                acc[c] += a * x[c][j];
            }
        }
        for c in 0..K {
            y[columns[c] * n + i] = acc[c];
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl MultiBicgstab {
    /// Solve A x_c = b_c for every column c of `b` (column-major, n × columns) from the guesses
    /// in `x`, with the system's inverse diagonal as the right preconditioner. Column c stops when its
    /// residual is at most `thresholds[c]`. Returns per column its iterations and the norm of
    /// its last residual (the recurrence's, which differs from b − A x by round-off).
    pub fn solve(&mut self, system: &System, b: &[f64], x: &mut [f64], thresholds: &[f64], max_iterations: usize) -> Result<Vec<(usize, f64)>, String> {
        let System { pattern, values, inverse_diagonal } = *system;
        let n = pattern.n();
        let columns = thresholds.len();
        assert_eq!(b.len(), n * columns, "b is n × columns");
        assert_eq!(x.len(), n * columns, "x is n × columns");
        for w in [&mut self.r, &mut self.shadow, &mut self.p, &mut self.v, &mut self.s, &mut self.t, &mut self.p_hat, &mut self.s_hat] {
            w.resize(n * columns, 0.0);
        }
        let col = |c: usize| c * n..(c + 1) * n;
        let all: Vec<usize> = (0..columns).collect();
        multiply_columns(pattern, values, x, &mut self.r, &all);
        for (r, b) in self.r.iter_mut().zip(b) {
            *r = b - *r;
        }
        self.shadow.copy_from_slice(&self.r);
        self.p.fill(0.0);
        self.v.fill(0.0);
        let mut state: Vec<Column> = (0..columns)
            .map(|c| {
                let r0 = dot(&self.r[col(c)], &self.r[col(c)]).sqrt();
                if r0 <= thresholds[c] { Column::Done(0, r0) } else { Column::Running }
            })
            .collect();
        let (mut rho, mut alpha, mut omega) = (vec![1.0; columns], vec![1.0; columns], vec![1.0; columns]);
        let mut rho_new = vec![0.0; columns];
        let (mut running, mut half) = (std::mem::take(&mut self.running), std::mem::take(&mut self.half));
        for iteration in 1..=max_iterations {
            running.clear();
            running.extend((0..columns).filter(|&c| state[c] == Column::Running));
            if running.is_empty() {
                break;
            }
            for &c in &running {
                let range = col(c);
                rho_new[c] = dot(&self.shadow[range.clone()], &self.r[range.clone()]);
                if rho_new[c] == 0.0 || !rho_new[c].is_finite() {
                    return Err(format!("BiCGSTAB broke down in column {c} at iteration {iteration} (ρ = {:e})", rho_new[c]));
                }
                let beta = (rho_new[c] / rho[c]) * (alpha[c] / omega[c]);
                for k in range {
                    self.p[k] = self.r[k] + beta * (self.p[k] - omega[c] * self.v[k]);
                    self.p_hat[k] = inverse_diagonal[k - c * n] * self.p[k];
                }
            }
            multiply_columns(pattern, values, &self.p_hat, &mut self.v, &running);
            half.clear();
            for &c in &running {
                let range = col(c);
                let shadow_v = dot(&self.shadow[range.clone()], &self.v[range.clone()]);
                if shadow_v == 0.0 || !shadow_v.is_finite() {
                    return Err(format!("BiCGSTAB broke down in column {c} at iteration {iteration} (r̂·v = {shadow_v:e})"));
                }
                alpha[c] = rho_new[c] / shadow_v;
                for k in range.clone() {
                    self.s[k] = self.r[k] - alpha[c] * self.v[k];
                }
                let size = dot(&self.s[range.clone()], &self.s[range.clone()]).sqrt();
                if size <= thresholds[c] {
                    for k in range {
                        x[k] += alpha[c] * self.p_hat[k];
                    }
                    state[c] = Column::Done(iteration, size);
                } else {
                    for k in range {
                        self.s_hat[k] = inverse_diagonal[k - c * n] * self.s[k];
                    }
                    half.push(c);
                }
            }
            multiply_columns(pattern, values, &self.s_hat, &mut self.t, &half);
            for &c in &half {
                let range = col(c);
                let tt = dot(&self.t[range.clone()], &self.t[range.clone()]);
                if tt == 0.0 || !tt.is_finite() {
                    return Err(format!("BiCGSTAB broke down in column {c} at iteration {iteration} (t·t = {tt:e})"));
                }
                omega[c] = dot(&self.t[range.clone()], &self.s[range.clone()]) / tt;
                for k in range.clone() {
                    x[k] += alpha[c] * self.p_hat[k] + omega[c] * self.s_hat[k];
                    self.r[k] = self.s[k] - omega[c] * self.t[k];
                }
                let size = dot(&self.r[range.clone()], &self.r[range]).sqrt();
                if size <= thresholds[c] {
                    state[c] = Column::Done(iteration, size);
                } else if omega[c] == 0.0 {
                    return Err(format!("BiCGSTAB broke down in column {c} at iteration {iteration} (ω = 0)"));
                }
                rho[c] = rho_new[c];
            }
        }
        (self.running, self.half) = (running, half);
        state
            .iter()
            .enumerate()
            .map(|(c, s)| match s {
                Column::Done(k, size) => Ok((*k, *size)),
                Column::Running => {
                    let residual = dot(&self.r[col(c)], &self.r[col(c)]).sqrt();
                    Err(format!("BiCGSTAB did not converge in {max_iterations} iterations: column {c}'s residual {residual:e}, wanted {:e}", thresholds[c]))
                }
            })
            .collect()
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
        let iterations = MultiBicgstab::default().solve(&System { pattern: &pattern, values: &values, inverse_diagonal: &inverse }, &b, &mut x, &thresholds, 500).unwrap();
        let iterations: Vec<usize> = iterations.iter().map(|c| c.0).collect();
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
        let one = MultiBicgstab::default().solve(&System { pattern: &pattern, values: &values, inverse_diagonal: &inverse }, &b[..n], &mut alone, &thresholds[..1], 500).unwrap();
        assert_eq!(one[0].0, iterations[0]);
        assert!(alone.iter().zip(&x[..n]).all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn too_few_iterations_are_an_error_that_names_the_column() {
        let (pattern, values) = matrix(200, 0.01, 0.3);
        let inverse: Vec<f64> = (0..200).map(|i| 1.0 / values[pattern.diagonal_slot(i)]).collect();
        let b = vec![1.0; 200];
        let mut x = vec![0.0; 200];
        let e = MultiBicgstab::default().solve(&System { pattern: &pattern, values: &values, inverse_diagonal: &inverse }, &b, &mut x, &[1e-14], 2).unwrap_err();
        assert!(e.contains("did not converge in 2 iterations") && e.contains("column 0"), "{e}");
    }
}
