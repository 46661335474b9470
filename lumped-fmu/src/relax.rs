//! Exact integration of the first-order relaxation `τ x' = g(t) − x` over one step when the
//! forcing `g` is linear in time over the step (which it is under the FMI input convention:
//! inputs are linear over a step when the master sets their derivatives, constant otherwise).
//!
//! With a = h/τ, g0 = g(tc), g1 = g(tc + h):
//!
//!   x(tc + h) = e^{−a} x0 + (1 − e^{−a}) g0 + φ(a) (g1 − g0),   φ(a) = 1 − (1 − e^{−a})/a.
//!
//! This form has no cancellation as a → 0 (φ(a) ≈ a/2) and the right limit as a → ∞ (x = g1).
//! φ(a) is also ∂x(tc + h)/∂g1, the derivative of the step map used for implicit coupling.

/// φ(a) = 1 − (1 − e^{−a})/a, with φ(0) = 0 and φ(∞) = 1.
pub fn phi(a: f64) -> f64 {
    if a < 1e-5 {
        // Series: a/2 − a²/6 + a³/24; the next term is below 1e-21.
        a * (0.5 - a * (1.0 / 6.0 - a / 24.0))
    } else if a.is_infinite() {
        1.0
    } else {
        1.0 - (-(-a).exp_m1()) / a
    }
}

/// One exact step of `τ x' = g − x` with g linear from g0 to g1 over a step of length h.
/// τ = 0 means x follows g instantly; τ = ∞ means x does not move.
pub fn relax(x0: f64, g0: f64, g1: f64, tau: f64, h: f64) -> f64 {
    Memo::default().relax(x0, g0, g1, tau, h)
}

/// The three weights of `relax` for one a = h/τ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    a: f64,
    decay: f64,
    gain: f64,
    phi: f64,
}

impl Coefficients {
    pub fn new(a: f64) -> Coefficients {
        Coefficients { a, decay: (-a).exp(), gain: -(-a).exp_m1(), phi: phi(a) }
    }
    pub fn apply(&self, x0: f64, g0: f64, g1: f64) -> f64 {
        self.decay * x0 + self.gain * g0 + self.phi * (g1 - g0)
    }
}

/// The coefficients of the last step, kept while a = h/τ repeats, as it does at a fixed step
/// size: an outlet that steps in about 100 ns spent a third of it in `exp` and `expm1`. The
/// values are those `relax` computes, bit for bit. A cache and not state: it is not saved,
/// and it takes no part in comparing two models.
#[derive(Debug, Clone, Copy, Default)]
pub struct Memo(Option<Coefficients>);

impl Memo {
    /// `relax`, through the cache (τ = 0: x follows g at once).
    pub fn relax(&mut self, x0: f64, g0: f64, g1: f64, tau: f64, h: f64) -> f64 {
        if tau == 0.0 {
            return g1;
        }
        let a = h / tau;
        let c = match self.0 {
            Some(c) if c.a == a => c,
            _ => *self.0.insert(Coefficients::new(a)),
        };
        c.apply(x0, g0, g1)
    }

    /// `phi(h / tau)`, from the cache when the last step had the same a.
    pub fn phi(&self, h: f64, tau: f64) -> f64 {
        let a = h / tau;
        match self.0 {
            Some(c) if c.a == a => c.phi,
            _ => phi(a),
        }
    }
}

impl PartialEq for Memo {
    fn eq(&self, _: &Memo) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_is_continuous_across_the_series_switch() {
        let below = phi(0.999_999e-5);
        let above = phi(1.000_001e-5);
        assert!((below - above).abs() < 1e-11);
        assert!((phi(1.0) - (1.0 - (1.0 - (-1.0f64).exp()))).abs() < 1e-15);
        assert_eq!(phi(0.0), 0.0);
        assert_eq!(phi(f64::INFINITY), 1.0);
    }

    #[test]
    fn relax_is_exact_for_linear_forcing() {
        // τ x' = g0 + k t − x has x(t) = g(t) − τk + (x0 − g0 + τk) e^{−t/τ}.
        let (tau, x0, g0, k, h): (f64, f64, f64, f64, f64) = (0.7, 3.0, 1.0, 2.5, 0.9);
        let exact = g0 + k * h - tau * k + (x0 - g0 + tau * k) * (-h / tau).exp();
        assert!((relax(x0, g0, g0 + k * h, tau, h) - exact).abs() < 1e-14);
    }

    #[test]
    fn the_memo_gives_relax_s_bits_and_follows_a_new_step_size() {
        let mut memo = Memo::default();
        for (x0, tau, h) in [(3.0, 0.7, 0.9), (2.0, 0.7, 0.9), (2.0, 0.7, 0.1), (2.0, 0.3, 0.1), (1.0, 0.0, 0.1), (1.0, 1e9, 1e-6)] {
            assert_eq!(memo.relax(x0, 1.0, 4.0, tau, h).to_bits(), relax(x0, 1.0, 4.0, tau, h).to_bits(), "tau {tau}, h {h}");
            assert_eq!(memo.phi(h, tau).to_bits(), phi(h / tau).to_bits(), "tau {tau}, h {h}");
        }
        assert_eq!(Memo::default().phi(0.2, 0.4), phi(0.5));
    }

    #[test]
    fn phi_is_the_derivative_of_the_step_map() {
        let (tau, h, g1, d) = (0.3, 0.05, 2.0, 1e-6);
        let fd = (relax(1.0, 0.5, g1 + d, tau, h) - relax(1.0, 0.5, g1 - d, tau, h)) / (2.0 * d);
        assert!((fd - phi(h / tau)).abs() < 1e-9);
    }
}
