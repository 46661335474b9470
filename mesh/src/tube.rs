//! Tetrahedral meshes of tubes swept along a centreline, with named boundary regions.
//!
//! The cross-section is a disk meshed by rings: a centre node and `rings` rings of `around`
//! nodes each (the last on the wall), triangles between rings and a fan at the centre. The
//! section is swept along the centreline into `along` cells, positioned by a rotation-
//! minimizing frame (parallel transport), so bends and arches do not twist. Each prism splits
//! into three tetrahedra; the diagonal of every quadrilateral face starts at its lowest node
//! number, which makes neighbouring splits agree (the mesh is conforming) and never cycles.
//!
//! Wall nodes are numbered slice by slice, angle by angle: the order fluid and wall share.

use std::f64::consts::PI;

use crate::vessel::{Station, VesselMesh};

pub type Point = [f64; 3];

/// A centreline: points through which the tube's axis passes, joined by straight segments.
/// Use enough points for a smooth curve (an arch of 90 points, say).
#[derive(Debug, Clone, PartialEq)]
pub struct Centreline {
    pub points: Vec<Point>,
}

pub(crate) fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(crate) fn add(a: Point, b: Point) -> Point {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub(crate) fn scale(a: Point, s: f64) -> Point {
    [a[0] * s, a[1] * s, a[2] * s]
}
pub(crate) fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(crate) fn cross(a: Point, b: Point) -> Point {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub(crate) fn norm(a: Point) -> f64 {
    dot(a, a).sqrt()
}
pub(crate) fn unit(a: Point) -> Point {
    scale(a, 1.0 / norm(a))
}

impl Centreline {
    pub fn straight(length: f64) -> Centreline {
        Centreline { points: vec![[0.0, 0.0, 0.0], [0.0, 0.0, length]] }
    }

    /// A circular arc of `radius` through `angle` radians in the x–z plane, starting along +z.
    pub fn arc(radius: f64, angle: f64, segments: usize) -> Centreline {
        let points = (0..=segments)
            .map(|k| {
                let a = angle * k as f64 / segments as f64;
                [radius * (1.0 - a.cos()), 0.0, radius * a.sin()]
            })
            .collect();
        Centreline { points }
    }

    /// A Catmull–Rom spline through `points` (uniform parameter), sampled at
    /// `samples` points per segment: a smooth centreline through a few control points, such
    /// as an aortic arch.
    pub fn spline(points: &[Point], samples: usize) -> Centreline {
        let n = points.len();
        if n < 3 || samples < 1 {
            return Centreline { points: points.to_vec() };
        }
        // Extend past the ends by the quadratic through the last three points,
        // p₋₁ = 3p₀ − 3p₁ + p₂, so that the end segments curve like their neighbours.
        let quadratic = |a: Point, b: Point, c: Point| add(sub(scale(a, 3.0), scale(b, 3.0)), c);
        let at = |i: isize| -> Point {
            if i < 0 {
                quadratic(points[0], points[1], points[2])
            } else if i as usize >= n {
                quadratic(points[n - 1], points[n - 2], points[n - 3])
            } else {
                points[i as usize]
            }
        };
        let mut out = Vec::with_capacity((n - 1) * samples + 1);
        for k in 0..n - 1 {
            let (p0, p1, p2, p3) = (at(k as isize - 1), at(k as isize), at(k as isize + 1), at(k as isize + 2));
            for j in 0..samples {
                let t = j as f64 / samples as f64;
                let (t2, t3) = (t * t, t * t * t);
                // 0.5 (2p1 + (−p0 + p2) t + (2p0 − 5p1 + 4p2 − p3) t² + (−p0 + 3p1 − 3p2 + p3) t³)
                let c = [0, 1, 2].map(|d| {
                    0.5 * (2.0 * p1[d] + (p2[d] - p0[d]) * t + (2.0 * p0[d] - 5.0 * p1[d] + 4.0 * p2[d] - p3[d]) * t2 + (3.0 * p1[d] - p0[d] - 3.0 * p2[d] + p3[d]) * t3)
                });
                out.push(c);
            }
        }
        out.push(points[n - 1]);
        Centreline { points: out }
    }

    /// Cumulative arc length at each point.
    fn stations(&self) -> Vec<f64> {
        let mut s = vec![0.0];
        for w in self.points.windows(2) {
            s.push(s.last().unwrap() + norm(sub(w[1], w[0])));
        }
        s
    }

    pub fn length(&self) -> f64 {
        *self.stations().last().unwrap()
    }

    /// `count` (≥ 2) evenly spaced samples from start to end: arc length, position, unit
    /// tangent and the normal of a rotation-minimizing frame (the normal transported from
    /// sample to sample, so bends and arches do not twist).
    pub fn frames(&self, count: usize) -> Vec<(f64, Point, Point, Point)> {
        let length = self.length();
        let (_, t0) = self.at(0.0);
        let helper = if t0[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
        let mut normal = unit(cross(cross(t0, helper), t0));
        (0..count)
            .map(|k| {
                let s = length * k as f64 / (count - 1) as f64;
                let (centre, t) = self.at(s);
                // Project the previous normal onto the plane of the new tangent.
                normal = unit(sub(normal, scale(t, dot(normal, t))));
                (s, centre, t, normal)
            })
            .collect()
    }

    /// Position and unit tangent at arc length s (linear between points; the tangent of a
    /// point is the mean of its segments').
    fn at(&self, s: f64) -> (Point, Point) {
        let st = self.stations();
        let n = self.points.len();
        let k = st.iter().rposition(|&x| x <= s).unwrap_or(0).min(n - 2);
        let f = ((s - st[k]) / (st[k + 1] - st[k])).clamp(0.0, 1.0);
        let p = add(self.points[k], scale(sub(self.points[k + 1], self.points[k]), f));
        let tangent_at = |i: usize| {
            let before = if i > 0 { Some(unit(sub(self.points[i], self.points[i - 1]))) } else { None };
            let after = if i + 1 < n { Some(unit(sub(self.points[i + 1], self.points[i]))) } else { None };
            match (before, after) {
                (Some(a), Some(b)) => unit(add(a, b)),
                (Some(a), None) | (None, Some(a)) => a,
                (None, None) => [0.0, 0.0, 1.0],
            }
        };
        let t = unit(add(scale(tangent_at(k), 1.0 - f), scale(tangent_at(k + 1), f)));
        (p, t)
    }
}

/// Resolution and size of a tube mesh.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TubeSpec {
    pub radius: f64,
    /// Nodes around the circumference.
    pub around: usize,
    /// Rings from the centre to the wall.
    pub rings: usize,
    /// Cells along the centreline.
    pub along: usize,
    /// The wall ring's thickness over the uniform R/rings, in [0.001, 1]: 1 spaces the rings
    /// evenly; below 1 they thin geometrically towards the wall, to resolve the boundary layer
    /// there.
    pub wall_layer: f64,
}

impl TubeSpec {
    /// Uniform rings.
    pub fn uniform(radius: f64, around: usize, rings: usize, along: usize) -> TubeSpec {
        TubeSpec { radius, around, rings, along, wall_layer: 1.0 }
    }

    /// Each ring's radius over R, centre to wall (`rings` values, the last 1). With
    /// `wall_layer` = w < 1 the thicknesses from the wall inward are t, t q, t q², … with
    /// t = w/rings and q > 1 such that they add up to 1.
    pub fn ring_fractions(&self) -> Result<Vec<f64>, String> {
        let (n, w) = (self.rings, self.wall_layer);
        if !(w >= 1e-3 && w <= 1.0) {
            return Err(format!("wall_layer = {w}: must be in [0.001, 1] (the wall ring's thickness over the uniform one)"));
        }
        if w == 1.0 {
            return Ok((1..=n).map(|r| r as f64 / n as f64).collect());
        }
        if n < 2 {
            return Err(format!("wall_layer = {w} needs rings ≥ 2 (one ring spans the whole radius)"));
        }
        let t = w / n as f64;
        let total = |q: f64| (0..n).map(|k| t * q.powi(k as i32)).sum::<f64>();
        // total(1) = w < 1 and total grows with q; the innermost thickness t q^(n−1) ≤ 1 bounds q.
        let (mut lo, mut hi) = (1.0, (1.0 / t).powf(1.0 / (n as f64 - 1.0)) + 1.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if total(mid) < 1.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let q = 0.5 * (lo + hi);
        // From the wall inward, each ring sits one layer further in; the wall ring is exactly 1.
        let mut fractions = vec![1.0; n];
        for k in (0..n - 1).rev() {
            fractions[k] = fractions[k + 1] - t * q.powi((n - 2 - k) as i32);
        }
        Ok(fractions)
    }
}

/// A tube mesh: nodes, tetrahedra, boundary triangles by region, and the wall's node order.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TubeMesh {
    pub nodes: Vec<Point>,
    pub tets: Vec<[usize; 4]>,
    pub inlet: Vec<[usize; 3]>,
    pub outlet: Vec<[usize; 3]>,
    pub wall: Vec<[usize; 3]>,
    /// Wall nodes, slice by slice and angle by angle (`along + 1` slices of `around`).
    pub wall_nodes: Vec<usize>,
    /// For each wall node: arc length along the centreline and angle around it (rad, in
    /// [0, 2π), measured from the frame's first normal).
    pub wall_coordinates: Vec<(f64, f64)>,
    /// Each slice's centre, unit tangent and arc length (`along + 1` slices).
    pub slices: Vec<Slice>,
    pub spec: TubeSpec,
}

/// A cross-section of the swept tube: its centre node's position, the centreline's unit
/// tangent there, and its arc length.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Slice {
    pub centre: Point,
    pub tangent: Point,
    pub s: f64,
}

impl TubeMesh {
    /// Sweep the ring-meshed disk of `spec` along `line`.
    pub fn sweep(line: &Centreline, spec: &TubeSpec) -> Result<TubeMesh, String> {
        if spec.around < 3 || spec.rings < 1 || spec.along < 1 || !(spec.radius > 0.0) {
            return Err(format!("a tube needs around ≥ 3, rings ≥ 1, along ≥ 1 and a positive radius (got {spec:?})"));
        }
        if line.points.len() < 2 || !(line.length() > 0.0) {
            return Err("the centreline needs at least two distinct points".into());
        }
        let fractions = spec.ring_fractions()?;
        let per_slice = 1 + spec.rings * spec.around;
        let mut nodes = Vec::with_capacity(per_slice * (spec.along + 1));
        let mut wall_coordinates = Vec::new();
        let mut slices = Vec::with_capacity(spec.along + 1);
        for (s, centre, t, normal) in line.frames(spec.along + 1) {
            slices.push(Slice { centre, tangent: t, s });
            let binormal = cross(t, normal);
            nodes.push(centre);
            for r in 1..=spec.rings {
                let rho = spec.radius * fractions[r - 1];
                for a in 0..spec.around {
                    let phi = 2.0 * PI * a as f64 / spec.around as f64;
                    let offset = add(scale(normal, rho * phi.cos()), scale(binormal, rho * phi.sin()));
                    nodes.push(add(centre, offset));
                    if r == spec.rings {
                        wall_coordinates.push((s, phi));
                    }
                }
            }
        }
        let id = |k: usize, r: usize, a: usize| -> usize {
            if r == 0 {
                k * per_slice
            } else {
                k * per_slice + 1 + (r - 1) * spec.around + a % spec.around
            }
        };
        // The section's triangles, counter-clockwise seen along the tangent.
        let mut section: Vec<[(usize, usize); 3]> = Vec::new();
        for a in 0..spec.around {
            section.push([(0, 0), (1, a), (1, a + 1)]);
        }
        for r in 1..spec.rings {
            for a in 0..spec.around {
                section.push([(r, a), (r + 1, a), (r + 1, a + 1)]);
                section.push([(r, a), (r + 1, a + 1), (r, a + 1)]);
            }
        }
        let mut tets = Vec::new();
        for k in 0..spec.along {
            for tri in &section {
                let bottom = tri.map(|(r, a)| id(k, r, a));
                let top = tri.map(|(r, a)| id(k + 1, r, a));
                tets.extend(split_prism(bottom, top));
            }
        }
        for t in &mut tets {
            if signed_volume(&nodes, *t) < 0.0 {
                t.swap(2, 3);
            }
        }
        let inlet = section.iter().map(|tri| {
            let [a, b, c] = tri.map(|(r, a)| id(0, r, a));
            [a, c, b] // outward normal: against the tangent
        }).collect();
        let outlet = section.iter().map(|tri| tri.map(|(r, a)| id(spec.along, r, a))).collect();
        let mut wall = Vec::new();
        let mut wall_nodes = Vec::new();
        for k in 0..=spec.along {
            for a in 0..spec.around {
                wall_nodes.push(id(k, spec.rings, a));
            }
        }
        for k in 0..spec.along {
            for a in 0..spec.around {
                let (p, q, r, s) = (id(k, spec.rings, a), id(k, spec.rings, a + 1), id(k + 1, spec.rings, a + 1), id(k + 1, spec.rings, a));
                // Same diagonal as the prism split: from the lowest node number.
                let m = p.min(q).min(r).min(s);
                if m == p || m == r {
                    wall.push([p, q, r]);
                    wall.push([p, r, s]);
                } else {
                    wall.push([q, r, s]);
                    wall.push([q, s, p]);
                }
            }
        }
        Ok(TubeMesh { nodes, tets, inlet, outlet, wall, wall_nodes, wall_coordinates, slices, spec: spec.clone() })
    }

    pub fn volume(&self) -> f64 {
        self.tets.iter().map(|t| signed_volume(&self.nodes, *t)).sum()
    }

    /// The centreline's arc length from inlet to outlet.
    pub fn length(&self) -> f64 {
        self.slices[self.spec.along].s
    }

    pub fn area(&self, triangles: &[[usize; 3]]) -> f64 {
        triangles.iter().map(|t| 0.5 * norm(triangle_normal(&self.nodes, *t))).sum()
    }

    /// Wall nodes whose arc length is in [s0, s1] and angle in [a0, a1] (radians; a0 > a1
    /// wraps through 0). Positions in `wall_nodes`.
    pub fn wall_region(&self, s0: f64, s1: f64, a0: f64, a1: f64) -> Vec<usize> {
        let in_angle = |a: f64| if a0 <= a1 { a0 <= a && a <= a1 } else { a >= a0 || a <= a1 };
        self.wall_coordinates
            .iter()
            .enumerate()
            .filter(|(_, &(s, a))| s0 - 1e-12 <= s && s <= s1 + 1e-12 && in_angle(a))
            .map(|(i, _)| i)
            .collect()
    }

    /// Nodes per cross-section: the centre, then `rings` rings of `around`.
    pub fn per_slice(&self) -> usize {
        1 + self.spec.rings * self.spec.around
    }

    /// The centre node of slice k.
    pub fn centre_node(&self, k: usize) -> usize {
        k * self.per_slice()
    }

    /// The section triangles of slice k, counter-clockwise seen along the tangent (their
    /// normal is the tangent, the direction of positive flow).
    pub fn section(&self, k: usize) -> Vec<[usize; 3]> {
        let shift = (self.spec.along - k) * self.per_slice();
        self.outlet.iter().map(|t| t.map(|i| i - shift)).collect()
    }

    /// The slice nearest to arc length s.
    pub fn nearest_slice(&self, s: f64) -> usize {
        let ds = self.slices[self.spec.along].s / self.spec.along as f64;
        ((s / ds).round().max(0.0) as usize).min(self.spec.along)
    }

    /// The wall nodes' positions, in the wall's order.
    pub fn wall_points(&self) -> Vec<Point> {
        self.wall_nodes.iter().map(|&i| self.nodes[i]).collect()
    }

    /// The wall triangles in wall-node numbering (positions in `wall_nodes`): the interface
    /// mesh that fluid and wall share. Their orientation gives the outward normal.
    pub fn wall_surface(&self) -> Vec<[usize; 3]> {
        let mut position = vec![usize::MAX; self.nodes.len()];
        for (k, &n) in self.wall_nodes.iter().enumerate() {
            position[n] = k;
        }
        self.wall.iter().map(|t| t.map(|i| position[i])).collect()
    }

    /// The wall nodes of the inlet ring and the outlet ring (positions in `wall_nodes`).
    pub fn end_rings(&self) -> (Vec<usize>, Vec<usize>) {
        let n = self.spec.around;
        ((0..n).collect(), (self.wall_nodes.len() - n..self.wall_nodes.len()).collect())
    }

    /// The mesh as the components use it: the slices become the centreline's stations, each
    /// with the frame's first normal (towards its wall node at angle 0) and the tube's radius.
    pub fn vessel(&self) -> VesselMesh {
        let around = self.spec.around;
        let stations = self
            .slices
            .iter()
            .enumerate()
            .map(|(k, sl)| Station { centre: sl.centre, tangent: sl.tangent, normal: unit(sub(self.nodes[self.wall_nodes[k * around]], sl.centre)), s: sl.s, radius: self.spec.radius })
            .collect();
        VesselMesh {
            nodes: self.nodes.clone(),
            tets: self.tets.clone(),
            inlet: self.inlet.clone(),
            outlet: self.outlet.clone(),
            wall: self.wall.clone(),
            wall_nodes: self.wall_nodes.clone(),
            stations,
        }
    }
}

/// Three tetrahedra filling the prism `bottom`–`top` (top[i] above bottom[i]); every quad
/// face is cut from its lowest node.
fn split_prism(b: [usize; 3], t: [usize; 3]) -> Vec<[usize; 4]> {
    // Rotate so that the lowest node of the prism is on the bottom (swap roles if on top).
    let all = [b[0], b[1], b[2], t[0], t[1], t[2]];
    let lowest = (0..6).min_by_key(|&i| all[i]).unwrap();
    let (b, t) = if lowest < 3 { (b, t) } else { (t, b) };
    let i = (0..3).find(|&i| b[i] == all[lowest]).unwrap();
    let (b0, b1, b2) = (b[i], b[(i + 1) % 3], b[(i + 2) % 3]);
    let (t0, t1, t2) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
    // The lowest node b0 takes the diagonals of both quads through it; the third quad
    // (b1 b2 t2 t1) is cut from its own lowest node.
    if b1.min(t2) < b2.min(t1) {
        vec![[b0, b1, b2, t2], [b0, b1, t2, t1], [b0, t1, t2, t0]]
    } else {
        vec![[b0, b1, b2, t1], [b0, t1, b2, t2], [b0, t1, t2, t0]]
    }
}

pub fn signed_volume(nodes: &[Point], t: [usize; 4]) -> f64 {
    let (a, b, c, d) = (nodes[t[0]], nodes[t[1]], nodes[t[2]], nodes[t[3]]);
    dot(sub(b, a), cross(sub(c, a), sub(d, a))) / 6.0
}

pub fn triangle_normal(nodes: &[Point], t: [usize; 3]) -> Point {
    let (a, b, c) = (nodes[t[0]], nodes[t[1]], nodes[t[2]]);
    cross(sub(b, a), sub(c, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn graded_rings_thin_geometrically_towards_the_wall() {
        let s = TubeSpec { wall_layer: 0.2, ..TubeSpec::uniform(0.5, 16, 6, 10) };
        let f = s.ring_fractions().unwrap();
        assert_eq!(f.len(), 6);
        assert_eq!(f[5], 1.0);
        let thickness: Vec<f64> = (0..6).map(|k| f[5 - k] - if k == 5 { 0.0 } else { f[4 - k] }).collect();
        // The wall ring is 0.2 of the uniform 1/6; each next one inward a fixed ratio thicker.
        assert!((thickness[0] - 0.2 / 6.0).abs() < 1e-12, "{thickness:?}");
        let q = thickness[1] / thickness[0];
        assert!(q > 1.0 && thickness.windows(2).all(|w| (w[1] / w[0] - q).abs() < 1e-9), "{thickness:?}");
        assert!(f.windows(2).all(|w| w[1] > w[0]) && f[0] > 0.0);
        // The mesh keeps its wall on the radius and its volume (the polygon's, to 1e-12).
        let m = TubeMesh::sweep(&Centreline::straight(1.0), &s).unwrap();
        assert!(m.tets.iter().all(|t| signed_volume(&m.nodes, *t) > 0.0));
        assert!((m.volume() - polygon_area(&s)).abs() < 1e-12, "{} vs {}", m.volume(), polygon_area(&s));
        for &i in &m.wall_nodes {
            let p = m.nodes[i];
            assert!(((p[0] * p[0] + p[1] * p[1]).sqrt() - 0.5).abs() < 1e-12);
        }
        assert_eq!(TubeSpec::uniform(0.5, 16, 4, 10).ring_fractions().unwrap(), vec![0.25, 0.5, 0.75, 1.0]);
        for bad in [0.0, 1e-300, 1.5, f64::NAN] {
            assert!(TubeSpec { wall_layer: bad, ..s.clone() }.ring_fractions().unwrap_err().contains("wall_layer"));
        }
        assert!(TubeSpec { wall_layer: 0.5, ..TubeSpec::uniform(0.5, 16, 1, 10) }.ring_fractions().unwrap_err().contains("rings ≥ 2"));
    }

    fn spec() -> TubeSpec {
        TubeSpec::uniform(0.5, 16, 3, 20)
    }

    /// Area of the regular polygon of the section.
    fn polygon_area(s: &TubeSpec) -> f64 {
        0.5 * s.around as f64 * s.radius * s.radius * (2.0 * PI / s.around as f64).sin()
    }

    #[test]
    fn a_straight_tube_has_the_volume_and_wall_area_of_its_prism() {
        let m = TubeMesh::sweep(&Centreline::straight(5.0), &spec()).unwrap();
        assert!((m.volume() - polygon_area(&m.spec) * 5.0).abs() < 1e-12);
        let perimeter = 2.0 * m.spec.around as f64 * 0.5 * (PI / m.spec.around as f64).sin();
        assert!((m.area(&m.wall) - perimeter * 5.0).abs() < 1e-12);
        assert!((m.area(&m.inlet) - polygon_area(&m.spec)).abs() < 1e-12);
        assert_eq!(m.wall_nodes.len(), 21 * 16);
        assert!(m.tets.iter().all(|t| signed_volume(&m.nodes, *t) > 0.0));
    }

    #[test]
    fn the_boundary_is_closed_and_faces_outward() {
        // Σ (outward normal × area) over a closed surface vanishes; the divergence theorem gives
        // the volume from x·n.
        let m = TubeMesh::sweep(&Centreline::arc(3.0, PI / 2.0, 40), &spec()).unwrap();
        let mut total = [0.0; 3];
        let mut flux = 0.0;
        for t in m.inlet.iter().chain(&m.outlet).chain(&m.wall) {
            let n = triangle_normal(&m.nodes, *t);
            total = add(total, scale(n, 0.5));
            let c = scale(add(add(m.nodes[t[0]], m.nodes[t[1]]), m.nodes[t[2]]), 1.0 / 3.0);
            flux += dot(c, n) / 6.0;
        }
        assert!(norm(total) < 1e-10, "{total:?}");
        assert!((flux - m.volume()).abs() < 1e-9 * m.volume(), "{flux} vs {}", m.volume());
    }

    #[test]
    fn a_bend_has_pappus_volume_and_every_element_the_right_way_round() {
        let line = Centreline::arc(3.0, PI / 2.0, 200);
        let s = TubeSpec { along: 100, ..spec() };
        let m = TubeMesh::sweep(&line, &s).unwrap();
        // Pappus: section area × length of the centroid's path (the section is centred).
        let expected = polygon_area(&s) * 3.0 * PI / 2.0;
        assert!((m.volume() - expected).abs() < 1e-3 * expected, "{} vs {expected}", m.volume());
        assert!(m.tets.iter().all(|t| signed_volume(&m.nodes, *t) > 0.0));
    }

    #[test]
    fn a_spline_passes_through_its_control_points_and_follows_the_arc_they_sample() {
        // Seven points on a quarter circle of radius 3.
        let control: Vec<Point> = (0..7).map(|k| {
            let a = PI / 2.0 * k as f64 / 6.0;
            [3.0 * (1.0 - a.cos()), 0.0, 3.0 * a.sin()]
        }).collect();
        let line = Centreline::spline(&control, 16);
        for (k, c) in control.iter().enumerate() {
            assert_eq!(line.points[16 * k], *c);
        }
        let off = line.points.iter().map(|p| ((p[0] - 3.0).powi(2) + p[2] * p[2]).sqrt() - 3.0).fold(0.0f64, |a, b| a.max(b.abs()));
        let length_error = (line.length() - 1.5 * PI).abs() / (1.5 * PI);
        eprintln!("spline through 7 points of a quarter circle: largest distance from the circle {off:.2e} cm, length error {length_error:.2e}");
        // Measured: 4.34e-4 cm and 7.5e-5.
        assert!(off < 1e-3 && length_error < 2e-4, "{off} {length_error}");
        let m = TubeMesh::sweep(&line, &TubeSpec { along: 60, ..spec() }).unwrap();
        assert!(m.tets.iter().all(|t| signed_volume(&m.nodes, *t) > 0.0));
    }

    #[test]
    fn the_mesh_is_conforming() {
        // Every face of a tetrahedron is shared with exactly one other, or lies on the boundary.
        use std::collections::HashMap;
        let m = TubeMesh::sweep(&Centreline::arc(3.0, PI / 3.0, 30), &spec()).unwrap();
        let mut faces: HashMap<[usize; 3], usize> = HashMap::new();
        for t in &m.tets {
            for f in [[t[0], t[1], t[2]], [t[0], t[1], t[3]], [t[0], t[2], t[3]], [t[1], t[2], t[3]]] {
                let mut f = f;
                f.sort();
                *faces.entry(f).or_default() += 1;
            }
        }
        assert!(faces.values().all(|&c| c <= 2));
        let mut boundary: Vec<[usize; 3]> = faces.iter().filter(|(_, &c)| c == 1).map(|(f, _)| *f).collect();
        let mut declared: Vec<[usize; 3]> = m.inlet.iter().chain(&m.outlet).chain(&m.wall).map(|t| {
            let mut t = *t;
            t.sort();
            t
        }).collect();
        boundary.sort();
        declared.sort();
        assert_eq!(boundary, declared);
    }

    #[test]
    fn quality_of_the_default_resolution_is_pinned() {
        let m = TubeMesh::sweep(&Centreline::straight(5.0), &TubeSpec::uniform(0.5, 16, 4, 40)).unwrap();
        let q = crate::quality::quality(&m.nodes, &m.tets);
        assert_eq!(q.inverted, 0);
        // The narrowest elements are those of the centre fan; pinned so that a change shows.
        assert!((q.min_dihedral_deg - 18.5).abs() < 0.1, "{q}");
    }

    #[test]
    fn wall_regions_select_by_arc_length_and_angle() {
        let m = TubeMesh::sweep(&Centreline::straight(5.0), &spec()).unwrap();
        let half = m.wall_region(0.0, 2.5, 0.0, 2.0 * PI);
        assert_eq!(half.len(), 11 * 16);
        let quarter = m.wall_region(0.0, 5.0, 7.0 * PI / 4.0, PI / 4.0);
        assert_eq!(quarter.len(), 21 * 5, "wraps through 0: angles 7π/4 .. π/4 hold 5 of 16");
        let (inlet, outlet) = m.end_rings();
        assert!(inlet.iter().all(|&i| m.wall_coordinates[i].0 == 0.0));
        assert!(outlet.iter().all(|&i| (m.wall_coordinates[i].0 - 5.0).abs() < 1e-12));
    }
}
