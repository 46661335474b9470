//! One vessel of a network: the area–flow equations with the inertia-free tube law
//!
//!   ∂A/∂t + ∂Q/∂x = 0,
//!   ∂Q/∂t + ∂(Q²/A + b A^{3/2}/(3ρ))/∂x = −K_R Q/A + (A/ρ) (b′ (√A0 − ⅔√A) + b (√A0)′),
//!   p = p_ext + b (√A − √A0),   b = √π E h / ((1 − ν²) A0)
//!
//! (b is the benchmark's β over A0; the source carries the taper of A0 and b, so that a
//! tapered vessel at rest stays at rest to second order in Δx). Space: cell averages of (A, Q), a linear
//! reconstruction with central slopes and the local Lax–Friedrichs (Rusanov) flux: second
//! order. The slopes are not limited: pulse waves in arteries stay smooth, and a limiter
//! flattens every pressure peak to first order (with the monotonized-central limiter a pulse
//! lost 30% of its peak over 55 cm at 1 mm cells, against 1% unlimited). The two end faces
//! take the physical flux of the states the network's boundary and junction conditions give.

use super::spec::VesselSpec;

/// The tube law and wave speed at one position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Law {
    pub b: f64,
    pub sqrt_a0: f64,
    pub p_ext: f64,
    pub rho: f64,
}

impl Law {
    pub fn pressure(&self, a: f64) -> f64 {
        self.p_ext + self.b * (a.sqrt() - self.sqrt_a0)
    }

    /// Wave speed c = √(A/ρ dp/dA) = √(b √A / (2ρ)).
    pub fn wave_speed(&self, a: f64) -> f64 {
        (self.b * a.sqrt() / (2.0 * self.rho)).sqrt()
    }

    /// The area at pressure p.
    pub fn area(&self, p: f64) -> f64 {
        let s = self.sqrt_a0 + (p - self.p_ext) / self.b;
        s * s
    }

}

pub struct Vessel {
    pub cells: usize,
    pub dx: f64,
    /// At the cell centres: b, √A0, and the taper terms b′/ρ and b (√A0)′/ρ.
    b: Vec<f64>,
    sqrt_a0: Vec<f64>,
    taper_b: Vec<f64>,
    taper_a0: Vec<f64>,
    /// At the faces (cells + 1): b/(3ρ) for the momentum flux and b/(2ρ) for the wave speed.
    face_b3: Vec<f64>,
    face_b2: Vec<f64>,
    /// The law at the source face and at the target face.
    pub end_law: [Law; 2],
    p_ext: f64,
    rho: f64,
    /// Friction K_R = 2π(γ + 2)μ/ρ (cm²/s).
    k_r: f64,
    /// The largest |u| + c over the faces at the last `rates`.
    pub fastest: f64,
    /// |u| + c at each face, at the last `rates`.
    speed: Vec<f64>,
    slope_a: Vec<f64>,
    slope_q: Vec<f64>,
    flux_a: Vec<f64>,
    flux_q: Vec<f64>,
}

/// The largest of positive values, four lanes at a time (a single running maximum is a chain
/// of dependent comparisons the compiler does not vectorize).
#[inline(always)]
fn largest(v: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..4 {
            lanes[k] = if c[k] > lanes[k] { c[k] } else { lanes[k] };
        }
    }
    let m = rest.iter().fold(0.0f64, |m, &s| if s > m { s } else { m });
    lanes.iter().fold(m, |m, &s| if s > m { s } else { m })
}

impl Vessel {
    /// The grid of `spec`, refined `refine` times.
    pub fn new(spec: &VesselSpec, rho: f64, mu: f64, refine: usize) -> Vessel {
        let cells = spec.cells * refine.max(1);
        let dx = spec.length / cells as f64;
        let radius = |x: f64| spec.r_source + (spec.r_target - spec.r_source) * x / spec.length;
        let coefficient = |r: f64| spec.young * spec.thickness.at(r) / ((1.0 - spec.poisson * spec.poisson) * std::f64::consts::PI.sqrt() * r * r);
        let law = |x: f64| Law { b: coefficient(radius(x)), sqrt_a0: std::f64::consts::PI.sqrt() * radius(x), p_ext: spec.p_ext, rho };
        let slope = (spec.r_target - spec.r_source) / spec.length;
        let centres: Vec<Law> = (0..cells).map(|i| law((i as f64 + 0.5) * dx)).collect();
        let faces: Vec<Law> = (0..=cells).map(|f| law(f as f64 * dx)).collect();
        let taper_b = (0..cells)
            .map(|i| {
                let r = radius((i as f64 + 0.5) * dx);
                let d = 1e-6 * r;
                (coefficient(r + d) - coefficient(r - d)) / (2.0 * d) * slope / rho
            })
            .collect();
        Vessel {
            cells,
            dx,
            b: centres.iter().map(|l| l.b).collect(),
            sqrt_a0: centres.iter().map(|l| l.sqrt_a0).collect(),
            taper_b,
            taper_a0: centres.iter().map(|l| l.b * std::f64::consts::PI.sqrt() * slope / rho).collect(),
            face_b3: faces.iter().map(|l| l.b / (3.0 * rho)).collect(),
            face_b2: faces.iter().map(|l| l.b / (2.0 * rho)).collect(),
            end_law: [faces[0], faces[cells]],
            p_ext: spec.p_ext,
            rho,
            k_r: 2.0 * std::f64::consts::PI * (spec.gamma_profile + 2.0) * mu / rho,
            fastest: 0.0,
            slope_a: vec![0.0; cells],
            slope_q: vec![0.0; cells],
            flux_a: vec![0.0; cells + 1],
            flux_q: vec![0.0; cells + 1],
            speed: vec![0.0; cells + 1],
        }
    }

    /// The tube law at the centre of cell i.
    pub fn law(&self, i: usize) -> Law {
        Law { b: self.b[i], sqrt_a0: self.sqrt_a0[i], p_ext: self.p_ext, rho: self.rho }
    }

    /// Areas at rest.
    pub fn rest_area(&self) -> Vec<f64> {
        self.sqrt_a0.iter().map(|s| s * s).collect()
    }

    /// Slopes of (A, Q) in every cell: central, one-sided in the two end cells; an area slope
    /// that would make a face's area not positive is dropped (the cell is then constant).
    pub fn reconstruct(&mut self, a: &[f64], q: &[f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.reconstruct_avx2(a, q) };
        }
        self.reconstruct_portable(a, q)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn reconstruct_avx2(&mut self, a: &[f64], q: &[f64]) {
        self.reconstruct_portable(a, q)
    }

    #[inline(always)]
    fn reconstruct_portable(&mut self, a: &[f64], q: &[f64]) {
        let n = self.cells;
        if n == 1 {
            self.slope_a[0] = 0.0;
            self.slope_q[0] = 0.0;
            return;
        }
        let (sa, sq) = (&mut self.slope_a[..n], &mut self.slope_q[..n]);
        let (a, q) = (&a[..n], &q[..n]);
        // Slices of one length, so that the loop has no bounds checks and vectorizes.
        let m = n - 2;
        let (a_r, a_l, a_c, q_r, q_l) = (&a[2..], &a[..m], &a[1..n - 1], &q[2..], &q[..m]);
        let (sa_c, sq_c) = (&mut sa[1..n - 1], &mut sq[1..n - 1]);
        for j in 0..m {
            let keep = (0.5 * (a_r[j] - a_l[j])).abs() < 2.0 * a_c[j];
            sa_c[j] = if keep { 0.5 * (a_r[j] - a_l[j]) } else { 0.0 };
            sq_c[j] = if keep { 0.5 * (q_r[j] - q_l[j]) } else { 0.0 };
        }
        for (i, (da, dq)) in [(0, (a[1] - a[0], q[1] - q[0])), (n - 1, (a[n - 1] - a[n - 2], q[n - 1] - q[n - 2]))] {
            let keep = da.abs() < 2.0 * a[i];
            sa[i] = if keep { da } else { 0.0 };
            sq[i] = if keep { dq } else { 0.0 };
        }
    }

    /// (A, Q) extrapolated to the source face and to the target face, after `reconstruct`.
    pub fn end_states(&self, a: &[f64], q: &[f64]) -> [(f64, f64); 2] {
        let n = self.cells;
        [(a[0] - 0.5 * self.slope_a[0], q[0] - 0.5 * self.slope_q[0]), (a[n - 1] + 0.5 * self.slope_a[n - 1], q[n - 1] + 0.5 * self.slope_q[n - 1])]
    }

    /// The outgoing Riemann invariants at the two ends: u − 4c at the source (it leaves
    /// through the source face), u + 4c at the target.
    pub fn outgoing(&self, ends: &[(f64, f64); 2]) -> [f64; 2] {
        let [(a0, q0), (a1, q1)] = *ends;
        [q0 / a0 - 4.0 * self.end_law[0].wave_speed(a0), q1 / a1 + 4.0 * self.end_law[1].wave_speed(a1)]
    }

    /// dA/dt and dQ/dt of every cell, after `reconstruct`, given the states at the two end
    /// faces; sets `fastest`.
    pub fn rates(&mut self, a: &[f64], q: &[f64], source: (f64, f64), target: (f64, f64), ra: &mut [f64], rq: &mut [f64]) {
        // The same loops compiled for AVX2 where the CPU has it: twice the lanes for the square
        // roots and divisions that bound this loop. Rust does not contract a·b + c into an FMA,
        // so both paths give the same bits.
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.rates_avx2(a, q, source, target, ra, rq) };
        }
        self.rates_portable(a, q, source, target, ra, rq)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn rates_avx2(&mut self, a: &[f64], q: &[f64], source: (f64, f64), target: (f64, f64), ra: &mut [f64], rq: &mut [f64]) {
        self.rates_portable(a, q, source, target, ra, rq)
    }

    #[inline(always)]
    fn rates_portable(&mut self, a: &[f64], q: &[f64], source: (f64, f64), target: (f64, f64), ra: &mut [f64], rq: &mut [f64]) {
        let n = self.cells;
        let (sa, sq) = (&self.slope_a[..n], &self.slope_q[..n]);
        let (a, q) = (&a[..n], &q[..n]);
        // Interior faces: one pass over slices of one length, which the compiler vectorizes.
        let m = n - 1;
        let (a_l, q_l, sa_l, sq_l) = (&a[..m], &q[..m], &sa[..m], &sq[..m]);
        let (a_r, q_r, sa_r, sq_r) = (&a[1..], &q[1..], &sa[1..], &sq[1..]);
        let (b2, b3) = (&self.face_b2[1..n], &self.face_b3[1..n]);
        let (out_a, out_q, out_speed) = (&mut self.flux_a[1..n], &mut self.flux_q[1..n], &mut self.speed[1..n]);
        for j in 0..m {
            // `reconstruct` keeps both reconstructed areas positive.
            let (al, ql) = (a_l[j] + 0.5 * sa_l[j], q_l[j] + 0.5 * sq_l[j]);
            let (ar, qr) = (a_r[j] - 0.5 * sa_r[j], q_r[j] - 0.5 * sq_r[j]);
            let (sl, sr) = (al.sqrt(), ar.sqrt());
            let (ul, ur) = (ql / al, qr / ar);
            let speed = ul.abs().max(ur.abs()) + (b2[j] * sl.max(sr)).sqrt();
            out_speed[j] = speed;
            out_a[j] = 0.5 * (ql + qr - speed * (ar - al));
            out_q[j] = 0.5 * (ql * ul + qr * ur + b3[j] * (al * sl + ar * sr) - speed * (qr - ql));
        }
        // The end faces' states count too (a single cell has no interior face).
        for (f, law, (a, q)) in [(0, &self.end_law[0], source), (n, &self.end_law[1], target)] {
            self.speed[f] = (q / a).abs() + law.wave_speed(a);
        }
        self.fastest = largest(&self.speed);
        let end_flux = |law: &Law, (a, q): (f64, f64)| q * q / a + law.b * a * a.sqrt() / (3.0 * law.rho);
        self.flux_a[0] = source.1;
        self.flux_q[0] = end_flux(&self.end_law[0], source);
        self.flux_a[n] = target.1;
        self.flux_q[n] = end_flux(&self.end_law[1], target);
        let inv_dx = 1.0 / self.dx;
        let (fa, fq) = (&self.flux_a[..=n], &self.flux_q[..=n]);
        let (ra, rq) = (&mut ra[..n], &mut rq[..n]);
        for i in 0..n {
            let (ai, qi) = (a[i], q[i]);
            let taper = ai * (self.taper_b[i] * (self.sqrt_a0[i] - 2.0 / 3.0 * ai.sqrt()) + self.taper_a0[i]);
            ra[i] = (fa[i] - fa[i + 1]) * inv_dx;
            rq[i] = (fq[i] - fq[i + 1]) * inv_dx - self.k_r * qi / ai + taper;
        }
    }
}
