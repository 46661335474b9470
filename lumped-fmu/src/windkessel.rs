//! Windkessel outlet models, as plain physics types (no FMI). Each takes the flow Q entering
//! the outlet (cm³/s) and gives the pressure P at its inlet (dyn/cm²). Flow is linear over a
//! step from `q0` to `q1`; every model is integrated exactly for such a flow.
//!
//! Each model also gives `dp_dq(h)`: the derivative of the step map, ∂P(tc + h)/∂Q(tc + h),
//! which an implicit (Robin-type) outlet coupling uses.

use serde::{Deserialize, Serialize};

use crate::relax::Memo;

/// Pure resistance: P = Pd + R Q.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Resistance {
    /// Resistance R (dyn·s/cm⁵), ≥ 0.
    pub r: f64,
    /// Distal pressure Pd (dyn/cm²).
    pub pd: f64,
}

impl Resistance {
    pub fn pressure(&self, q: f64) -> f64 {
        self.pd + self.r * q
    }
    pub fn dp_dq(&self) -> f64 {
        self.r
    }
}

/// Two-element Windkessel: compliance C in parallel with resistance R.
/// C dP/dt = Q − (P − Pd)/R; the pressure is the state (no direct feedthrough).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rc {
    pub r: f64,
    pub c: f64,
    pub pd: f64,
    /// Pressure (state).
    pub p: f64,
    #[serde(skip)]
    memo: Memo,
}

impl Rc {
    pub fn new(r: f64, c: f64, pd: f64, p: f64) -> Rc {
        Rc { r, c, pd, p, memo: Memo::default() }
    }
    pub fn tau(&self) -> f64 {
        self.r * self.c
    }
    pub fn step(&mut self, q0: f64, q1: f64, h: f64) {
        self.p = self.memo.relax(self.p, self.pd + self.r * q0, self.pd + self.r * q1, self.tau(), h);
    }
    pub fn dp_dq(&self, h: f64) -> f64 {
        self.r * self.memo.phi(h, self.tau())
    }
}

/// Three-element Windkessel (RCR): proximal resistance Rp in series with C ∥ Rd.
/// P = Pc + Rp Q,  C dPc/dt = Q − (Pc − Pd)/Rd.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rcr {
    pub rp: f64,
    pub c: f64,
    pub rd: f64,
    pub pd: f64,
    /// Pressure across the compliance (state).
    pub pc: f64,
    #[serde(skip)]
    memo: Memo,
}

impl Rcr {
    pub fn new(rp: f64, c: f64, rd: f64, pd: f64, pc: f64) -> Rcr {
        Rcr { rp, c, rd, pd, pc, memo: Memo::default() }
    }
    pub fn tau(&self) -> f64 {
        self.rd * self.c
    }
    pub fn pressure(&self, q: f64) -> f64 {
        self.pc + self.rp * q
    }
    pub fn step(&mut self, q0: f64, q1: f64, h: f64) {
        self.pc = self.memo.relax(self.pc, self.pd + self.rd * q0, self.pd + self.rd * q1, self.tau(), h);
    }
    pub fn dp_dq(&self, h: f64) -> f64 {
        self.rp + self.rd * self.memo.phi(h, self.tau())
    }
}

/// Four-element Windkessel, the parallel variant (Stergiopulos, Westerhof and Westerhof 1999):
/// an inertance L in parallel with Rp, both in series with C ∥ Rd.
/// P = Pc + Rp (Q − QL),  L dQL/dt = Rp (Q − QL),  C dPc/dt = Q − (Pc − Pd)/Rd.
/// At low frequency the inertance shorts Rp (P → Pc); at high frequency it is the RCR.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wk4 {
    pub rp: f64,
    pub l: f64,
    pub c: f64,
    pub rd: f64,
    pub pd: f64,
    /// Pressure across the compliance (state).
    pub pc: f64,
    /// Flow through the inertance (state).
    pub ql: f64,
    #[serde(skip)]
    memo_c: Memo,
    #[serde(skip)]
    memo_l: Memo,
}

impl Wk4 {
    #[allow(clippy::too_many_arguments)]
    pub fn new(rp: f64, l: f64, c: f64, rd: f64, pd: f64, pc: f64, ql: f64) -> Wk4 {
        Wk4 { rp, l, c, rd, pd, pc, ql, memo_c: Memo::default(), memo_l: Memo::default() }
    }
    fn tau_c(&self) -> f64 {
        self.rd * self.c
    }
    /// τ_L = L/Rp; infinite when Rp = 0 (then no flow ever diverts through L).
    fn tau_l(&self) -> f64 {
        if self.rp == 0.0 {
            f64::INFINITY
        } else {
            self.l / self.rp
        }
    }
    pub fn pressure(&self, q: f64) -> f64 {
        self.pc + self.rp * (q - self.ql)
    }
    pub fn step(&mut self, q0: f64, q1: f64, h: f64) {
        self.pc = self.memo_c.relax(self.pc, self.pd + self.rd * q0, self.pd + self.rd * q1, self.tau_c(), h);
        if self.tau_l().is_finite() {
            self.ql = self.memo_l.relax(self.ql, q0, q1, self.tau_l(), h);
        }
    }
    pub fn dp_dq(&self, h: f64) -> f64 {
        let through_l = if self.tau_l().is_finite() { self.memo_l.phi(h, self.tau_l()) } else { 0.0 };
        self.rd * self.memo_c.phi(h, self.tau_c()) + self.rp * (1.0 - through_l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_form::{half_sine_pc, half_sine_pc0};
    use std::f64::consts::PI;

    /// Seed Table 1, outlet 1, with C = 0.95e-4 cm⁵/dyn (see DESIGN.md).
    fn outlet1() -> Rcr {
        Rcr::new(500.0, 0.95e-4, 8500.0, 0.0, 0.0)
    }

    /// Drive a model with Q(t) sampled at the step ends; return max |P − P_exact| over the
    /// last period, and the amplitude of P_exact.
    fn periodic_error(h: f64, omega: f64, q_mean: f64, q_amp: f64) -> (f64, f64) {
        let mut m = outlet1();
        let q = |t: f64| q_mean + q_amp * (omega * t).sin();
        // Closed form of the periodic state: P = Z(0) Q_mean + Re(Z(iω) Q̂ e^{iωt}),
        // Z(iω) = Rp + Rd/(1 + iωRdC).
        let (a, b) = (1.0, omega * m.rd * m.c);
        let den = a * a + b * b;
        let (zr, zi) = (m.rp + m.rd * a / den, -m.rd * b / den);
        let (rp, rd) = (m.rp, m.rd);
        let exact = |t: f64| (rp + rd) * q_mean + q_amp * (zr * (omega * t).sin() + zi * (omega * t).cos());
        let period = 2.0 * PI / omega;
        // Start on the periodic state, so that what remains is the discretization error.
        m.pc = exact(0.0) - rp * q(0.0);
        let n = (3.0 * period / h).round() as usize;
        let mut err: f64 = 0.0;
        let mut amp: f64 = 0.0;
        for k in 0..n {
            let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
            m.step(q(t0), q(t1), h);
            if t1 > (n as f64 * h) - period {
                err = err.max((m.pressure(q(t1)) - exact(t1)).abs());
                amp = amp.max(exact(t1).abs());
            }
        }
        (err, amp)
    }

    #[test]
    fn rcr_matches_the_impedance_for_a_sinusoid_at_second_order() {
        let omega = 2.0 * PI / (60.0 / 67.0);
        let (e1, amp) = periodic_error(2e-3, omega, 80.0, 60.0);
        let (e2, _) = periodic_error(1e-3, omega, 80.0, 60.0);
        let order = (e1 / e2).log2();
        eprintln!("sinusoid: relative error {:e} at h = 2e-3, {:e} at h = 1e-3, order {order:.3}", e1 / amp, e2 / amp);
        assert!(e2 / amp < 1e-5, "relative error {} at h = 1e-3", e2 / amp);
        assert!((order - 2.0).abs() < 0.1, "observed order {order} (errors {e1:e}, {e2:e})");
    }

    #[test]
    fn rcr_periodic_state_under_the_half_sine_inflow() {
        let (period, systole) = (60.0 / 67.0, 60.0 / 67.0 / 3.0);
        let q_max = 5000.0 / 60.0 * 3.0 * PI / 2.0;
        let q = |t: f64| {
            let s = t.rem_euclid(period);
            if s < systole { q_max * (PI * s / systole).sin() } else { 0.0 }
        };
        let run = |n_per_cycle: usize| {
            let mut m = outlet1();
            m.pc = half_sine_pc0(&m, q_max, period, systole);
            let h = period / n_per_cycle as f64;
            let mut err: f64 = 0.0;
            let cycles = 3;
            for k in 0..cycles * n_per_cycle {
                let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
                m.step(q(t0), q(t1), h);
                if k >= (cycles - 1) * n_per_cycle {
                    err = err.max((m.pc - half_sine_pc(&m, q_max, period, systole, t1)).abs());
                }
            }
            err
        };
        // The half-sine has a kink at the ends of systole, so the grid is aligned with it.
        let (e1, e2) = (run(300), run(600));
        let pc0 = half_sine_pc0(&outlet1(), q_max, period, systole);
        eprintln!("half-sine: e1 = {e1:e}, e2 = {e2:e}, pc0 = {pc0}");
        assert!(e2 / pc0 < 1e-4, "relative error {}", e2 / pc0);
        assert!(((e1 / e2).log2() - 2.0).abs() < 0.15, "order {}", (e1 / e2).log2());
    }

    #[test]
    fn step_responses_match_closed_forms() {
        // RC charged by a constant flow from Pd: P(t) = Pd + R Q (1 − e^{−t/RC}).
        let mut rc = Rc::new(1000.0, 1e-4, 100.0, 100.0);
        for _ in 0..37 {
            rc.step(50.0, 50.0, 0.0037);
        }
        let t = 37.0 * 0.0037;
        let exact = 100.0 + 1000.0 * 50.0 * (1.0 - (-t / 0.1f64).exp());
        assert!((rc.p - exact).abs() < 1e-9 * exact);

        // WK4: a flow step Q from rest. QL relaxes with τL = L/Rp, so
        // P(t) = Pc(t) + Rp Q e^{−t/τL}: at t = 0+ the full Rp, at late times Rd Q.
        let mut w = Wk4::new(500.0, 10.0, 1e-4, 8000.0, 0.0, 0.0, 0.0);
        let q = 20.0;
        let h = 1e-4;
        for _ in 0..100 {
            w.step(q, q, h);
        }
        let t = 100.0 * h;
        let exact = 8000.0 * q * (1.0 - (-t / 0.8f64).exp()) + 500.0 * q * (-t / 0.02f64).exp();
        assert!((w.pressure(q) - exact).abs() < 1e-9 * exact, "{} vs {exact}", w.pressure(q));
    }

    #[test]
    fn a_resistance_is_ohms_law() {
        let r = Resistance { r: 731.06, pd: -10.0 };
        assert_eq!(r.pressure(2.0), -10.0 + 2.0 * 731.06);
        assert_eq!(r.dp_dq(), 731.06);
    }

    #[test]
    fn step_map_derivatives_match_finite_differences() {
        let h = 2e-3;
        let fd = |f: &dyn Fn(f64) -> f64| (f(10.0 + 1e-4) - f(10.0 - 1e-4)) / 2e-4;
        let rcr = Rcr { pc: 5e4, ..outlet1() };
        let d = fd(&|q1| {
            let mut m = rcr;
            m.step(3.0, q1, h);
            m.pressure(q1)
        });
        assert!((d - rcr.dp_dq(h)).abs() < 1e-6 * d);
        let wk4 = Wk4::new(500.0, 10.0, 1e-4, 8000.0, 0.0, 1e4, 2.0);
        let d = fd(&|q1| {
            let mut m = wk4;
            m.step(3.0, q1, h);
            m.pressure(q1)
        });
        assert!((d - wk4.dp_dq(h)).abs() < 1e-6 * d);
        let rc = Rc::new(1000.0, 1e-4, 0.0, 1e4);
        let d = fd(&|q1| {
            let mut m = rc;
            m.step(3.0, q1, h);
            m.p
        });
        assert!((d - rc.dp_dq(h)).abs() < 1e-6 * d);
    }
}
