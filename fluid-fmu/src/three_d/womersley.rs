//! Womersley's oscillating flow in a rigid straight tube (Womersley 1955), the closed form
//! the 3D fluid is checked against and the inlet profile it can impose.
//!
//! For a flow Q(t) = Re(Q̂ e^{iωt}) in a tube of radius R, with Λ = i^{3/2} α and the
//! Womersley number α = R √(ωρ/μ):
//!
//!   w(r, t) = Re(Q̂ W(r) e^{iωt}),  W(r) = (1 − J0(Λ r/R)/J0(Λ)) / (π R² (1 − 2 J1(Λ)/(Λ J0(Λ)))),
//!   −∂p/∂z = Re(Q̂ iωρ / (π R² (1 − 2 J1(Λ)/(Λ J0(Λ)))) e^{iωt}).

use num_complex::Complex64 as C;
use std::f64::consts::PI;

/// Bessel functions J0 and J1 of a complex argument, by their power series (enough for
/// |z| up to about 15; Womersley numbers in arteries are below 20).
pub fn bessel_j0_j1(z: C) -> (C, C) {
    let q = -(z * z) / 4.0;
    let (mut term0, mut term1) = (C::new(1.0, 0.0), z / 2.0);
    let (mut j0, mut j1) = (term0, term1);
    for k in 1..80 {
        let k = k as f64;
        term0 = term0 * q / (k * k);
        term1 = term1 * q / (k * (k + 1.0));
        j0 += term0;
        j1 += term1;
        if term0.norm() < 1e-18 * j0.norm() && term1.norm() < 1e-18 * j1.norm() {
            break;
        }
    }
    (j0, j1)
}

/// Womersley flow of one harmonic, angular frequency omega, in a tube of radius R.
#[derive(Debug, Clone, Copy)]
pub struct Womersley {
    pub radius: f64,
    pub omega: f64,
    pub rho: f64,
    pub mu: f64,
    lambda: C,
    j0_lambda: C,
    /// 1 − 2 J1(Λ)/(Λ J0(Λ)).
    shape_flux: C,
}

impl Womersley {
    pub fn new(radius: f64, omega: f64, rho: f64, mu: f64) -> Womersley {
        let alpha = radius * (omega * rho / mu).sqrt();
        let lambda = C::from_polar(alpha, 0.75 * PI);
        let (j0, j1) = bessel_j0_j1(lambda);
        Womersley { radius, omega, rho, mu, lambda, j0_lambda: j0, shape_flux: 1.0 - 2.0 * j1 / (lambda * j0) }
    }

    pub fn alpha(&self) -> f64 {
        self.lambda.norm()
    }

    /// The velocity profile of unit complex flow amplitude at radius r.
    pub fn unit_profile(&self, r: f64) -> C {
        let (j0, _) = bessel_j0_j1(self.lambda * (r / self.radius));
        (1.0 - j0 / self.j0_lambda) / (PI * self.radius * self.radius * self.shape_flux)
    }

    /// −∂p/∂z per unit complex flow amplitude.
    pub fn unit_gradient(&self) -> C {
        C::new(0.0, self.omega * self.rho) / (PI * self.radius * self.radius * self.shape_flux)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bessel_functions_match_the_kelvin_function_tables() {
        // J0(x e^{3πi/4}) = ber(x) + i bei(x); Abramowitz and Stegun, Table 9.12.
        for (x, ber, bei) in [(1.0, 0.984_381_781_2, 0.249_566_040_0), (2.0, 0.751_734_182_7, 0.972_291_627_3), (4.0, -2.563_416_557, 2.292_690_323)] {
            let (j0, _) = bessel_j0_j1(C::from_polar(x, 0.75 * PI));
            assert!((j0.re - ber).abs() < 1e-9 && (j0.im - bei).abs() < 1e-9, "x = {x}: {j0}");
        }
        let (j0, j1) = bessel_j0_j1(C::new(1.0, 0.0));
        assert!((j0.re - 0.765_197_686_557_966_6).abs() < 1e-15 && (j1.re - 0.440_050_585_744_933_5).abs() < 1e-15);
    }

    #[test]
    fn slow_oscillation_is_poiseuille_and_the_profile_carries_unit_flow() {
        let w = Womersley::new(0.5, 1e-6, 1.0, 0.04);
        for r in [0.0, 0.2, 0.45] {
            let poiseuille = 2.0 * (1.0 - (r / 0.5f64).powi(2)) / (PI * 0.25);
            assert!((w.unit_profile(r).re - poiseuille).abs() < 1e-6 * poiseuille);
        }
        let w = Womersley::new(0.5, 20.0, 1.06, 0.04);
        assert!((w.alpha() - 0.5 * (20.0f64 * 1.06 / 0.04).sqrt()).abs() < 1e-12);
        // ∫ W 2πr dr = 1 (Simpson on 2000 intervals).
        let n = 2000;
        let f = |k: usize| {
            let r = 0.5 * k as f64 / n as f64;
            w.unit_profile(r) * (2.0 * PI * r)
        };
        let mut sum = f(0) + f(n);
        for k in 1..n {
            sum += f(k) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        let flux = sum * (0.5 / n as f64 / 3.0);
        assert!((flux - 1.0).norm() < 1e-10, "{flux}");
    }
}
