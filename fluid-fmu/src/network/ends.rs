//! The states at vessel ends: each end's outgoing Riemann invariant (W = u ∓ 4c, exact for
//! the tube law on a uniform vessel) plus what the end is joined to: the inlet flow, a
//! terminal (Windkessel, reflection, a pressure from outside) or a junction, where the flows
//! add up to zero and the total pressure p + ρu²/2 is shared.

use super::vessel::Law;

/// Which way an end's outgoing characteristic looks: `+1` at a vessel's target (W = u + 4c),
/// `−1` at its source (W = u − 4c). The velocity for area A is then u = W − side·4c(A).
fn velocity(law: &Law, side: f64, w: f64, a: f64) -> f64 {
    w - side * 4.0 * law.wave_speed(a)
}

/// Newton's method on a scalar g(A), damped so that |g| decreases and A stays positive.
fn solve_area(mut a: f64, what: &str, mut g: impl FnMut(f64) -> (f64, f64)) -> Result<f64, String> {
    let (mut value, mut slope) = g(a);
    for _ in 0..60 {
        let mut step = -value / slope;
        if !step.is_finite() {
            break;
        }
        // Halve the step until it stays positive and lowers |g|; a step near convergence,
        // where |g| is round-off, is taken as it is.
        let mut tries = 0;
        let (next, next_value, next_slope) = loop {
            let next = a + step;
            if next > 0.0 {
                let (v, s) = g(next);
                if v.abs() <= value.abs() || step.abs() <= 1e-8 * a || tries > 40 {
                    break (next, v, s);
                }
            }
            step *= 0.5;
            tries += 1;
        };
        let converged = (next - a).abs() <= 1e-14 * next;
        (a, value, slope) = (next, next_value, next_slope);
        if converged || value == 0.0 {
            return Ok(a);
        }
    }
    Err(format!("{what}: the end state did not converge (last area {a} cm², residual {value:e})"))
}

/// The source end of the inlet vessel with the inlet flow q: A from q/A − 4c(A) = W. An
/// outflow larger than the vessel can carry against W has no such A; the end is then choked
/// at the sonic state u = −c, the nearest it can come (a coupling iteration may ask for one).
pub fn inlet(law: &Law, w: f64, q: f64, guess: f64) -> Result<(f64, f64), String> {
    let g = |a: f64| {
        let c = law.wave_speed(a);
        (q / a - 4.0 * c - w, -q / (a * a) - c / a)
    };
    if q < 0.0 {
        let sonic = (-q / (law.b / (2.0 * law.rho)).sqrt()).powf(0.8);
        if g(sonic).0 < 0.0 {
            return Ok((sonic, q));
        }
    }
    Ok((solve_area(guess, "the inlet", g)?, q))
}

/// The source end of the inlet vessel at the inlet pressure p: A from the tube law, u from
/// the outgoing invariant W = u − 4c.
pub fn pressure_inlet(law: &Law, w: f64, p: f64) -> Result<(f64, f64), String> {
    let a = law.area(p);
    if !(law.sqrt_a0 + (p - law.p_ext) / law.b > 0.0) {
        return Err(format!("the inlet pressure {p} dyn/cm² would collapse the vessel"));
    }
    Ok((a, a * (w + 4.0 * law.wave_speed(a))))
}

/// A target end at which p(A) − r A u = p_given (a Windkessel's R1 in front of its
/// capacitor's pressure, or a port's dP/dQ in front of the pressure it is given).
pub fn pressure_outlet(law: &Law, w: f64, r: f64, p_given: f64, guess: f64) -> Result<(f64, f64), String> {
    let a = solve_area(guess, "an outlet", |a| {
        let (c, u) = (law.wave_speed(a), velocity(law, 1.0, w, a));
        (law.pressure(a) - r * a * u - p_given, law.b / (2.0 * a.sqrt()) - r * (u - c))
    })?;
    Ok((a, a * velocity(law, 1.0, w, a)))
}

/// A target end whose incoming invariant is −rt times the outgoing one's change from rest.
pub fn reflecting_outlet(law: &Law, w: f64, rt: f64) -> (f64, f64) {
    let a0 = law.sqrt_a0 * law.sqrt_a0;
    let w_rest = 4.0 * law.wave_speed(a0);
    let w_in = -w_rest - rt * (w - w_rest);
    let (u, c) = (0.5 * (w + w_in), (w - w_in) / 8.0);
    let s = 2.0 * law.rho * c * c / law.b;
    (s * s, s * s * u)
}

/// Working space of [`junction`], kept between calls so that a step does not allocate.
#[derive(Debug, Clone, Default)]
pub struct JunctionScratch {
    a: Vec<f64>,
    /// Per end, at the current areas: d(±Q)/dA, dH/dA, and the residual (row 0: the sum of
    /// ±Q; row i > 0: H_i − H_0).
    mass_slope: Vec<f64>,
    head_slope: Vec<f64>,
    residual: Vec<f64>,
}

/// One vessel end at a junction: its law, its outgoing invariant, whether it is the vessel's
/// target (flow Q > 0 enters the junction), and a first guess of its area.
#[derive(Debug, Clone, Copy)]
pub struct JunctionEnd {
    pub law: Law,
    pub w: f64,
    pub is_target: bool,
    pub guess: f64,
}

/// The junction's end states (A, Q), one per end: Newton on the areas for Σ ±Q = 0 and equal
/// total pressures H = p + ρu²/2; the last flow is then set from the others, so that the flows
/// add up to zero to round-off.
///
/// The Jacobian is an arrow: the mass row is full, and the row of H_i − H_0 has entries only
/// in columns 0 and i. So the Newton step is solved in O(n): δ_i = (F_i + H_0′ δ_0)/H_i′ from
/// the rows i > 0, and δ_0 from the mass row. H′ = (ρc/A)(c − s u) is positive for subsonic
/// flow, so no pivoting is needed.
pub fn junction(ends: &[JunctionEnd], out: &mut Vec<(f64, f64)>, scratch: &mut JunctionScratch) -> Result<(), String> {
    let n = ends.len();
    let JunctionScratch { a, mass_slope, head_slope, residual } = scratch;
    a.clear();
    a.extend(ends.iter().map(|e| e.guess));
    for v in [&mut *mass_slope, &mut *head_slope, &mut *residual] {
        v.resize(n, 0.0);
    }
    let side = |e: &JunctionEnd| if e.is_target { 1.0 } else { -1.0 };
    let mut converged = false;
    for _ in 0..50 {
        let mut mass = 0.0;
        let mut h0 = 0.0;
        for (i, e) in ends.iter().enumerate() {
            let (s, law) = (side(e), &e.law);
            let root = a[i].sqrt();
            let c = (law.b * root / (2.0 * law.rho)).sqrt();
            let u = e.w - s * 4.0 * c;
            mass += s * a[i] * u;
            mass_slope[i] = s * (u - s * c);
            head_slope[i] = law.b / (2.0 * root) - s * law.rho * u * c / a[i];
            let head = law.p_ext + law.b * (root - law.sqrt_a0) + 0.5 * law.rho * u * u;
            if i == 0 {
                h0 = head;
            }
            residual[i] = head - h0;
        }
        residual[0] = mass;
        // The arrow's elimination: Σ_i mass_slope_i δ_i = F_0 with δ_i (i > 0) from δ_0.
        let (mut numerator, mut denominator) = (residual[0], mass_slope[0]);
        for i in 1..n {
            numerator -= mass_slope[i] * residual[i] / head_slope[i];
            denominator += mass_slope[i] * head_slope[0] / head_slope[i];
        }
        let delta0 = numerator / denominator;
        let mut largest = 0.0f64;
        for i in 0..n {
            let delta = if i == 0 { delta0 } else { (residual[i] + head_slope[0] * delta0) / head_slope[i] };
            let mut step = -delta;
            if !step.is_finite() {
                return Err(format!("a junction's Newton step is {step} (areas {a:?} cm²)"));
            }
            while a[i] + step <= 0.0 {
                step *= 0.5;
            }
            a[i] += step;
            largest = largest.max((step / a[i]).abs());
        }
        if largest <= 1e-14 {
            converged = true;
            break;
        }
    }
    if !converged || a.iter().any(|x| !x.is_finite()) {
        return Err(format!("a junction's end states did not converge (areas {a:?} cm²)"));
    }
    out.clear();
    let mut sum = 0.0;
    for (i, e) in ends.iter().enumerate() {
        let s = side(e);
        let q = a[i] * velocity(&e.law, s, e.w, a[i]);
        out.push((a[i], q));
        if i + 1 < n {
            sum += s * q;
        }
    }
    // The last end's flow makes the sum exactly zero.
    out[n - 1].1 = -side(&ends[n - 1]) * sum;
    Ok(())
}
