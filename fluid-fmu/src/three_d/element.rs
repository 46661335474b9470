//! Element geometry and the stabilized P1–P1 element terms.

pub type Point = [f64; 3];

pub fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(u: Point, v: Point) -> Point {
    [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
}

/// A tetrahedron's basis gradients, volume and size (the edge of the regular tetrahedron of
/// the same volume), fixed for the fixed mesh.
#[derive(Debug, Clone, Copy)]
pub struct Tet {
    pub grad: [Point; 4],
    pub volume: f64,
    pub size: f64,
}

impl Tet {
    pub fn new(p: [Point; 4]) -> Tet {
        let e = |i: usize| [p[i][0] - p[0][0], p[i][1] - p[0][1], p[i][2] - p[0][2]];
        let (a, b, c) = (e(1), e(2), e(3));
        let det = dot(a, cross(b, c));
        // The rows of the inverse Jacobian are the gradients of basis functions 1..3.
        let g1 = cross(b, c).map(|x| x / det);
        let g2 = cross(c, a).map(|x| x / det);
        let g3 = cross(a, b).map(|x| x / det);
        let g0 = [-(g1[0] + g2[0] + g3[0]), -(g1[1] + g2[1] + g3[1]), -(g1[2] + g2[2] + g3[2])];
        let volume = det / 6.0;
        Tet { grad: [g0, g1, g2, g3], volume, size: (6.0 * std::f64::consts::SQRT_2 * volume).cbrt() }
    }
}

/// Area vector of a triangle (normal times area), by its orientation.
pub fn area_vector(p: [Point; 3]) -> Point {
    let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
    let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
    cross(e1, e2).map(|x| 0.5 * x)
}

/// What one time step's coefficients are: BDF weights and the fluid's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepCoefficients {
    pub rho: f64,
    pub mu: f64,
    pub dt: f64,
    /// ∂u/∂t ≈ a0 u/dt − history.
    pub a0: f64,
    /// Whether τ holds the 2ρ/Δt term.
    pub transient_tau: bool,
}

/// The element terms of node pair (a, b), with the convecting velocity of the element:
///
/// - `k`: velocity–velocity, the same for each component (mass, viscosity, convection,
///   SUPG): ρa0/Δt (φ_b, φ_a) + μ(∇φ_b, ∇φ_a) + ρ(u*·∇φ_b, φ_a) + τ(ρa0/Δt φ_b + ρ ū·∇φ_b, ū·∇φ_a);
/// - `g[c]`: pressure in momentum row c: −(φ_b, ∂φ_a/∂x_c) + τ(∂φ_b/∂x_c, ū·∇φ_a);
/// - `d[c]`: velocity component c in the continuity row: (∂φ_b/∂x_c, φ_a) + PSPG;
/// - `s`: pressure–pressure (PSPG): τ(∇φ_b, ∇φ_a).
#[derive(Debug, Clone, Copy, Default)]
pub struct PairTerms {
    pub k: f64,
    pub g: [f64; 3],
    pub d: [f64; 3],
    pub s: f64,
}

/// Per element, what the pair terms and the right-hand side need.
pub struct ElementState {
    pub tau: f64,
    /// Mean convecting velocity.
    pub mean: Point,
    /// (V/20)(Σ u* + u*_a) for each local node: ∫ u* φ_a.
    pub weighted: [Point; 4],
    /// ū·∇φ_a.
    pub streamline: [f64; 4],
}

impl ElementState {
    pub fn new(tet: &Tet, conv: [Point; 4], c: &StepCoefficients) -> ElementState {
        let mean: Point = [0, 1, 2].map(|i| (conv[0][i] + conv[1][i] + conv[2][i] + conv[3][i]) / 4.0);
        let speed = dot(mean, mean).sqrt();
        let h = tet.size;
        // The 2ρ/Δt term is optional: with it τ ∝ Δt at small steps and the stabilization is
        // first order in time; without it, τ ≈ h²/(12μ) is large at small steps and the
        // stabilization's inconsistency damps and speeds up pressure waves.
        let transient = if c.transient_tau { (2.0 * c.rho / c.dt).powi(2) } else { 0.0 };
        let tau = (transient + (2.0 * c.rho * speed / h).powi(2) + (12.0 * c.mu / (h * h)).powi(2)).powf(-0.5);
        let v20 = tet.volume / 20.0;
        let weighted = [0, 1, 2, 3].map(|a| [0, 1, 2].map(|i| v20 * (4.0 * mean[i] + conv[a][i])));
        let streamline = [0, 1, 2, 3].map(|a| dot(mean, tet.grad[a]));
        ElementState { tau, mean, weighted, streamline }
    }

    pub fn pair(&self, tet: &Tet, c: &StepCoefficients, a: usize, b: usize) -> PairTerms {
        let (ga, gb, v) = (tet.grad[a], tet.grad[b], tet.volume);
        let mass = v / 20.0 * if a == b { 2.0 } else { 1.0 };
        let inertia = c.rho * c.a0 / c.dt;
        let tau = self.tau;
        let (sa, sb) = (self.streamline[a], self.streamline[b]);
        let k = inertia * mass + c.mu * v * dot(ga, gb) + c.rho * dot(self.weighted[a], gb) + tau * (inertia * v / 4.0 * sa + c.rho * v * sb * sa);
        let g = [0, 1, 2].map(|i| -v / 4.0 * ga[i] + tau * v * gb[i] * sa);
        let d = [0, 1, 2].map(|i| v / 4.0 * gb[i] + tau * (inertia * v / 4.0 * ga[i] + c.rho * v * sb * ga[i]));
        PairTerms { k, g, d, s: tau * v * dot(ga, gb) }
    }
}
