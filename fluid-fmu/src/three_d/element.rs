//! Element geometry, and the SUPG-stabilized P1 element terms of the momentum equation (the
//! projection's velocity step).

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
}

/// The element terms of node pair (a, b), with the convecting velocity of the element:
///
/// - `k`: velocity–velocity, the same for each component (mass, viscosity, convection,
///   SUPG): ρa0/Δt (φ_b, φ_a) + μ(∇φ_b, ∇φ_a) + ρ(u*·∇φ_b, φ_a) + τ(ρa0/Δt φ_b + ρ ū·∇φ_b, ū·∇φ_a);
/// - `g[c]`: pressure in momentum row c: −(φ_b, ∂φ_a/∂x_c) + τ(∂φ_b/∂x_c, ū·∇φ_a).
#[derive(Debug, Clone, Copy, Default)]
pub struct PairTerms {
    pub k: f64,
    pub g: [f64; 3],
}

/// Per element, what the pair terms and the right-hand side need.
pub struct ElementState {
    pub tau: f64,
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
        // τ holds the transient term 2ρ/Δt: SUPG's residual (inertia, convection, ∇pⁿ) is
        // consistent, so τ ∝ Δt costs no order in time.
        let tau = ((2.0 * c.rho / c.dt).powi(2) + (2.0 * c.rho * speed / h).powi(2) + (12.0 * c.mu / (h * h)).powi(2)).powf(-0.5);
        let v20 = tet.volume / 20.0;
        let weighted = [0, 1, 2, 3].map(|a| [0, 1, 2].map(|i| v20 * (4.0 * mean[i] + conv[a][i])));
        let streamline = [0, 1, 2, 3].map(|a| dot(mean, tet.grad[a]));
        ElementState { tau, weighted, streamline }
    }

    pub fn pair(&self, tet: &Tet, c: &StepCoefficients, a: usize, b: usize) -> PairTerms {
        let (ga, gb, v) = (tet.grad[a], tet.grad[b], tet.volume);
        let (tau, sa) = (self.tau, self.streamline[a]);
        let g = [0, 1, 2].map(|i| -v / 4.0 * ga[i] + tau * v * gb[i] * sa);
        PairTerms { k: self.pair_k(tet, c, a, b), g }
    }

    /// The velocity–velocity term `k` of `pair` alone: all that a row without a reaction
    /// needs, 16 times per element in the velocity step's assembly.
    #[inline(always)]
    pub fn pair_k(&self, tet: &Tet, c: &StepCoefficients, a: usize, b: usize) -> f64 {
        let (ga, gb, v) = (tet.grad[a], tet.grad[b], tet.volume);
        let mass = mass(tet, a, b);
        let inertia = c.rho * c.a0 / c.dt;
        let tau = self.tau;
        let (sa, sb) = (self.streamline[a], self.streamline[b]);
        inertia * mass + c.mu * v * dot(ga, gb) + c.rho * dot(self.weighted[a], gb) + tau * (inertia * v / 4.0 * sa + c.rho * v * sb * sa)
    }
}

/// The consistent P1 mass of node pair (a, b) on a tet: V/20 (1 + δ_ab).
#[inline(always)]
pub fn mass(tet: &Tet, a: usize, b: usize) -> f64 {
    tet.volume / 20.0 * if a == b { 2.0 } else { 1.0 }
}

impl ElementState {
    /// The history's load on each node a: ρ(h, φ_a) + τρ(h, ū·∇φ_a), with h the nodal history
    /// (BDF terms of past velocities over Δt); the element's sums taken once.
    #[inline(always)]
    pub fn history_loads(&self, tet: &Tet, rho: f64, hist: &[Point; 4]) -> [Point; 4] {
        let mut sum = [0.0; 3];
        for k in 0..3 {
            sum[k] = hist[0][k] + hist[1][k] + hist[2][k] + hist[3][k];
        }
        let (v20, supg) = (tet.volume / 20.0, self.tau * rho * tet.volume / 4.0);
        let mut loads = [[0.0; 3]; 4];
        for a in 0..4 {
            for k in 0..3 {
                // ρ m_ab h_b with m_ab = V/20 (1 + δ_ab), summed over b in order from −0
                // as `Iterator::sum` does.
                let mut m = -0.0;
                for (b, h) in hist.iter().enumerate() {
                    m += rho * (v20 * if a == b { 2.0 } else { 1.0 }) * h[k];
                }
                loads[a][k] = m + supg * self.streamline[a] * sum[k];
            }
        }
        loads
    }
}

/// Each tet's geometry, refusing inverted or flat ones.
pub fn checked_geometry(nodes: &[Point], tets: &[[usize; 4]]) -> Result<Vec<Tet>, String> {
    let geometry: Vec<Tet> = tets.iter().map(|t| Tet::new(t.map(|i| nodes[i]))).collect();
    match geometry.iter().position(|g| !(g.volume > 0.0)) {
        Some(k) => Err(format!("tetrahedron {k} is inverted or flat (volume {:e})", geometry[k].volume)),
        None => Ok(geometry),
    }
}

/// Node → its position among the Dirichlet nodes, or u32::MAX; a node given twice is refused.
pub fn dirichlet_positions(nodes: usize, dirichlet: &[usize]) -> Result<Vec<u32>, String> {
    let mut index = vec![u32::MAX; nodes];
    for (d, &i) in dirichlet.iter().enumerate() {
        if index[i] != u32::MAX {
            return Err(format!("node {i} is given twice as a Dirichlet node"));
        }
        index[i] = d as u32;
    }
    Ok(index)
}

/// Area-weighted mean of a nodal field over triangles.
pub fn mean_over(nodes: &[Point], field: &[f64], triangles: &[[usize; 3]]) -> f64 {
    let (mut sum, mut area) = (0.0, 0.0);
    for t in triangles {
        let av = area_vector(t.map(|i| nodes[i]));
        let a = dot(av, av).sqrt();
        sum += a * t.iter().map(|&i| field[i]).sum::<f64>() / 3.0;
        area += a;
    }
    sum / area
}

/// ∫ u·n over triangles (outward by their orientation): a P1 velocity's exact flux.
pub fn flux_through(nodes: &[Point], u: &[Point], triangles: &[[usize; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let mean: Point = [0, 1, 2].map(|c| t.iter().map(|&i| u[i][c]).sum::<f64>() / 3.0);
            dot(mean, area_vector(t.map(|i| nodes[i])))
        })
        .sum()
}
