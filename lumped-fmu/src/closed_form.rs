//! Closed-form solutions the tests compare with (here, and in other crates' tests).

use std::f64::consts::PI;

use crate::windkessel::Rcr;

/// Pc at the start of the cycle on the periodic state of an RCR driven by the half-sine
/// inflow Q = q_max sin(π s/systole) for s = t mod period < systole, 0 otherwise.
///
/// With Ω = π/systole, the particular solution in systole is
/// x_p(s) = Pd + Rd q_max (sin Ωs − Ωτ cos Ωs)/(1 + Ω²τ²); in diastole Pc relaxes to Pd.
/// Periodicity, with K = Rd q_max Ωτ/(1 + Ω²τ²), e1 = e^{−systole/τ}, e2 = e^{−(period−systole)/τ}:
/// Pc(0) − Pd = K e2 (1 + e1)/(1 − e1 e2).
pub fn half_sine_pc0(m: &Rcr, q_max: f64, period: f64, systole: f64) -> f64 {
    let tau = m.tau();
    let omega = PI / systole;
    let k = m.rd * q_max * omega * tau / (1.0 + (omega * tau).powi(2));
    let (e1, e2) = ((-systole / tau).exp(), (-(period - systole) / tau).exp());
    m.pd + k * e2 * (1.0 + e1) / (1.0 - e1 * e2)
}

/// Pc(t) on that periodic state.
pub fn half_sine_pc(m: &Rcr, q_max: f64, period: f64, systole: f64, t: f64) -> f64 {
    let tau = m.tau();
    let omega = PI / systole;
    let s = t.rem_euclid(period);
    let x0 = half_sine_pc0(m, q_max, period, systole);
    let g = 1.0 + (omega * tau).powi(2);
    let xp = |s: f64| m.pd + m.rd * q_max * ((omega * s).sin() - omega * tau * (omega * s).cos()) / g;
    let a = x0 - xp(0.0);
    if s <= systole {
        xp(s) + a * (-s / tau).exp()
    } else {
        let x_end = xp(systole) + a * (-systole / tau).exp();
        m.pd + (x_end - m.pd) * (-(s - systole) / tau).exp()
    }
}
