//! Robin–Neumann coupling of the projection fluid: the wall's compliance in the pressure
//! step (the operator's diagonal and right-hand side are in `pressure.rs`, the end-of-step
//! wall velocity in `Projection::step`).

use super::Projection;
use crate::three_d::Point;

impl Projection {
    /// Robin–Neumann coupling for the steps that follow: per Dirichlet node, the wall's
    /// compliance C = ∂(u·n̂)/∂p (0 keeps the node Dirichlet) and the pressure p_w its given
    /// velocity answers. The end-of-step velocity there is then given + n̂ C (pⁿ⁺¹ − p_w), and
    /// the pressure equation takes its flux: a Robin condition for the pressure,
    /// Σ |N| C pⁿ⁺¹ q more on the left (still symmetric positive definite), |N| C p_w on the
    /// right, lumped (Astorino, Chouly and Fernández 2009). A converged coupling has
    /// pⁿ⁺¹ = p_w: the Dirichlet step. All compliances 0 (or empty) is Dirichlet.
    pub fn set_robin(&mut self, compliance: &[f64], pressure: &[f64]) -> Result<(), String> {
        let nd = self.dirichlet.len();
        if compliance.iter().all(|&c| c == 0.0) {
            self.robin_diagonal.clear();
            return Ok(());
        }
        assert!(compliance.len() == nd && pressure.len() == nd, "one compliance and pressure per Dirichlet node");
        if let Some(d) = compliance.iter().zip(pressure).position(|(c, p)| !(c.is_finite() && *c >= 0.0 && p.is_finite())) {
            return Err(format!("the Robin data at Dirichlet node {d} are not usable: compliance {} (must be finite and non-negative), pressure {}", compliance[d], pressure[d]));
        }
        self.robin_diagonal.clear();
        self.robin_diagonal.extend(self.dirichlet.iter().zip(&self.dirichlet_normal).zip(compliance).map(|((&i, &(_, area)), c)| (i, area * c)));
        self.robin_compliance.clear();
        self.robin_compliance.extend_from_slice(compliance);
        self.robin_pressure.clear();
        self.robin_pressure.extend_from_slice(pressure);
        Ok(())
    }

    /// The end-of-step Dirichlet velocities with the Robin correction n̂ C (pⁿ⁺¹ − p_w), for
    /// the new pressure (the buffer is `robin_given`'s, handed back by the caller).
    pub(super) fn robin_velocities(&mut self, given: &[Point]) -> Vec<Point> {
        let mut robin = std::mem::take(&mut self.robin_given);
        robin.clear();
        robin.extend(given.iter().enumerate().map(|(d, g)| {
            let i = self.dirichlet[d];
            let (normal, _) = self.dirichlet_normal[d];
            let un = self.robin_compliance[d] * (self.pressure_new[i] - self.robin_pressure[d]);
            [0, 1, 2].map(|c| g[c] + un * normal[c])
        }));
        robin
    }
}
