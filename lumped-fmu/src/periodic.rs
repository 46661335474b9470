//! Periodic signals given by a table of samples over one cycle, with linear or Fourier
//! (trigonometric) interpolation; value and time derivative. Used by the inflow waveform and
//! the heart motion.
//!
//! Table files are CSV: `#` starts a comment, the first other line names the columns, the
//! first column is the phase, the fraction of the cycle in [0, 1), strictly increasing.

use std::f64::consts::PI;
use std::path::Path;

use fmi::ModelError;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Interpolation {
    /// Piecewise linear between samples, periodic; the rate is the slope of the segment.
    Linear,
    /// The trigonometric polynomial through equally spaced samples (smooth, periodic).
    Fourier,
}

impl Interpolation {
    pub fn from_code(code: i32) -> Interpolation {
        if code == 1 {
            Interpolation::Fourier
        } else {
            Interpolation::Linear
        }
    }
}

/// A table as read from CSV: column names and rows of numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub columns: Vec<String>,
    pub phase: Vec<f64>,
    /// `values[c][k]`: column c + 1 of the file at row k.
    pub values: Vec<Vec<f64>>,
}

fn malformed(path: &Path, message: String) -> ModelError {
    ModelError::Resource { path: path.to_path_buf(), message }
}

/// Parse a phase table and check it has exactly `expected` columns.
pub fn parse_table(path: &Path, text: &str, expected: &[&str]) -> Result<Table, ModelError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty());
    let (_, header) = lines.next().ok_or_else(|| malformed(path, "the table is empty".into()))?;
    let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    if columns != expected {
        return Err(malformed(path, format!("header is '{header}', expected '{}'", expected.join(","))));
    }
    let mut phase = Vec::new();
    let mut values = vec![Vec::new(); expected.len() - 1];
    for (line, l) in lines {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        if cells.len() != expected.len() {
            return Err(malformed(path, format!("line {line}: {} values, expected {}", cells.len(), expected.len())));
        }
        let mut row = Vec::with_capacity(cells.len());
        for (c, cell) in cells.iter().enumerate() {
            let x: f64 = cell
                .parse()
                .map_err(|_| malformed(path, format!("line {line}, column '{}': '{cell}' is not a number", expected[c])))?;
            if !x.is_finite() {
                return Err(malformed(path, format!("line {line}, column '{}': value {x} is not finite", expected[c])));
            }
            row.push(x);
        }
        let p = row[0];
        if !(0.0..1.0).contains(&p) {
            return Err(malformed(path, format!("line {line}: phase {p} is outside [0, 1)")));
        }
        if let Some(&last) = phase.last() {
            if p <= last {
                return Err(malformed(path, format!("line {line}: phase {p} does not increase (previous {last})")));
            }
        }
        phase.push(p);
        for (c, v) in values.iter_mut().enumerate() {
            v.push(row[c + 1]);
        }
    }
    if phase.len() < 2 {
        return Err(malformed(path, format!("{} rows; a periodic table needs at least 2", phase.len())));
    }
    Ok(Table { columns, phase, values })
}

/// One periodic signal of period T from samples at phases in [0, 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeriodicSignal {
    period: f64,
    kind: Interpolation,
    phase: Vec<f64>,
    samples: Vec<f64>,
    /// Fourier: mean, then (a_k, b_k) for k = 1..; the Nyquist cosine term for even counts.
    mean: f64,
    cos: Vec<f64>,
    sin: Vec<f64>,
    nyquist: f64,
}

impl PeriodicSignal {
    /// Fourier interpolation needs equally spaced phases starting at 0; the error says which
    /// row breaks that.
    pub fn new(period: f64, kind: Interpolation, phase: &[f64], samples: &[f64], path: &Path) -> Result<Self, ModelError> {
        let n = phase.len();
        let mut s = PeriodicSignal {
            period,
            kind,
            phase: phase.to_vec(),
            samples: samples.to_vec(),
            mean: 0.0,
            cos: Vec::new(),
            sin: Vec::new(),
            nyquist: 0.0,
        };
        if kind == Interpolation::Fourier {
            for (k, &p) in phase.iter().enumerate() {
                let want = k as f64 / n as f64;
                if (p - want).abs() > 1e-9 {
                    return Err(malformed(
                        path,
                        format!("Fourier interpolation needs equally spaced phases k/{n}; row {} has phase {p}, expected {want}", k + 1),
                    ));
                }
            }
            s.mean = samples.iter().sum::<f64>() / n as f64;
            for k in 1..n.div_ceil(2) {
                let w = 2.0 * PI * k as f64 / n as f64;
                s.cos.push(2.0 / n as f64 * samples.iter().enumerate().map(|(j, f)| f * (w * j as f64).cos()).sum::<f64>());
                s.sin.push(2.0 / n as f64 * samples.iter().enumerate().map(|(j, f)| f * (w * j as f64).sin()).sum::<f64>());
            }
            if n % 2 == 0 {
                s.nyquist = samples.iter().enumerate().map(|(j, f)| if j % 2 == 0 { *f } else { -*f }).sum::<f64>() / n as f64;
            }
        }
        Ok(s)
    }

    /// Value and time derivative at time t.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let x = (t / self.period).rem_euclid(1.0);
        match self.kind {
            Interpolation::Linear => {
                let n = self.phase.len();
                // The segment [phase[i], phase[i+1]) containing x, wrapping past the last sample.
                let i = match self.phase.iter().rposition(|&p| p <= x) {
                    Some(i) => i,
                    None => n - 1,
                };
                let j = (i + 1) % n;
                let (p0, mut p1) = (self.phase[i], self.phase[j]);
                let mut xi = x;
                if p1 <= p0 {
                    p1 += 1.0;
                }
                if xi < p0 {
                    xi += 1.0;
                }
                let slope = (self.samples[j] - self.samples[i]) / (p1 - p0);
                (self.samples[i] + slope * (xi - p0), slope / self.period)
            }
            Interpolation::Fourier => {
                let w = 2.0 * PI / self.period;
                let (mut v, mut d) = (self.mean, 0.0);
                for (k, (a, b)) in self.cos.iter().zip(&self.sin).enumerate() {
                    let kw = (k + 1) as f64 * w;
                    let (sn, cs) = (kw * t).sin_cos();
                    v += a * cs + b * sn;
                    d += kw * (b * cs - a * sn);
                }
                if self.nyquist != 0.0 {
                    let kw = (self.phase.len() / 2) as f64 * w;
                    v += self.nyquist * (kw * t).cos();
                    d -= self.nyquist * kw * (kw * t).sin();
                }
                (v, d)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("test.csv")
    }

    #[test]
    fn both_interpolations_pass_through_the_samples() {
        let phase: Vec<f64> = (0..10).map(|k| k as f64 / 10.0).collect();
        let samples: Vec<f64> = phase.iter().map(|x| (2.0 * PI * x).sin() + 0.3 * (6.0 * PI * x).cos()).collect();
        for kind in [Interpolation::Linear, Interpolation::Fourier] {
            let s = PeriodicSignal::new(2.0, kind, &phase, &samples, p()).unwrap();
            for (x, f) in phase.iter().zip(&samples) {
                assert!((s.eval(2.0 * x).0 - f).abs() < 1e-12, "{kind:?} at {x}");
                assert!((s.eval(2.0 * x + 6.0).0 - f).abs() < 1e-12, "{kind:?} periodic at {x}");
            }
        }
    }

    #[test]
    fn fourier_reproduces_a_band_limited_signal_and_its_rate() {
        let phase: Vec<f64> = (0..10).map(|k| k as f64 / 10.0).collect();
        let f = |t: f64| 1.0 + (2.0 * PI * t / 0.9).sin() - 0.5 * (4.0 * PI * t / 0.9).cos();
        let df = |t: f64| 2.0 * PI / 0.9 * (2.0 * PI * t / 0.9).cos() + 0.5 * 4.0 * PI / 0.9 * (4.0 * PI * t / 0.9).sin();
        let samples: Vec<f64> = phase.iter().map(|x| f(0.9 * x)).collect();
        let s = PeriodicSignal::new(0.9, Interpolation::Fourier, &phase, &samples, p()).unwrap();
        for t in [0.013, 0.31, 0.77, 1.5] {
            let (v, d) = s.eval(t);
            assert!((v - f(t)).abs() < 1e-12 && (d - df(t)).abs() < 1e-10);
        }
    }

    #[test]
    fn linear_rate_is_the_segment_slope_including_the_wrap() {
        let s = PeriodicSignal::new(1.0, Interpolation::Linear, &[0.0, 0.5], &[0.0, 1.0], p()).unwrap();
        assert_eq!(s.eval(0.25), (0.5, 2.0));
        assert_eq!(s.eval(0.75), (0.5, -2.0));
    }

    #[test]
    fn malformed_tables_are_named() {
        let e = parse_table(p(), "phase,flow\n0,1\n0.5,x\n", &["phase", "flow"]).unwrap_err();
        assert!(e.to_string().contains("line 3") && e.to_string().contains("'x'"), "{e}");
        let e = parse_table(p(), "phase,flow\n0.5,1\n0.2,1\n", &["phase", "flow"]).unwrap_err();
        assert!(e.to_string().contains("does not increase"), "{e}");
        let e = parse_table(p(), "t,flow\n0,1\n", &["phase", "flow"]).unwrap_err();
        assert!(e.to_string().contains("expected 'phase,flow'"), "{e}");
        let e = PeriodicSignal::new(1.0, Interpolation::Fourier, &[0.0, 0.3], &[1.0, 2.0], p()).unwrap_err();
        assert!(e.to_string().contains("equally spaced"), "{e}");
    }
}
