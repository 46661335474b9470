//! A vessel's mesh as the components use it, whatever made it (the swept tube, a Gmsh file):
//! tetrahedra, the boundary triangles by part, all facing out of the blood, the wall's node
//! order, and where it is known a sampled centreline. What the fluid and the wall need from
//! the geometry (the wall's boundary rings, its outward normals, the node nearest a point) is
//! worked out here from the surfaces, not from how a mesher numbered its nodes.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use crate::tube::{cross, dot, norm, signed_volume, sub, triangle_normal, Point};

/// A sample of the centreline: position, unit tangent (the direction of flow), the unit
/// normal from which angles around it are measured, arc length from the inlet, and the
/// vessel's radius there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Station {
    pub centre: Point,
    pub tangent: Point,
    pub normal: Point,
    pub s: f64,
    pub radius: f64,
}

impl Station {
    /// The point on a circle of the station's radius at `angle` (radians from its normal,
    /// counter-clockwise seen along the tangent).
    pub fn wall_point(&self, angle: f64) -> Point {
        let b = cross(self.tangent, self.normal);
        [0, 1, 2].map(|d| self.centre[d] + self.radius * (angle.cos() * self.normal[d] + angle.sin() * b[d]))
    }
}

/// The mesh every component uses (the swept tube's `TubeMesh::vessel`, or an imported one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VesselMesh {
    pub nodes: Vec<Point>,
    /// Positively oriented tetrahedra.
    pub tets: Vec<[usize; 4]>,
    /// Boundary triangles (mesh numbering), each facing out of the blood.
    pub inlet: Vec<[usize; 3]>,
    pub outlet: Vec<[usize; 3]>,
    pub wall: Vec<[usize; 3]>,
    /// The wall's nodes: the order of every interface vector between fluid and wall.
    pub wall_nodes: Vec<usize>,
    /// The centreline from the inlet, or none (an imported mesh without one).
    pub stations: Vec<Station>,
}

impl VesselMesh {
    pub fn volume(&self) -> f64 {
        self.tets.iter().map(|t| signed_volume(&self.nodes, *t)).sum()
    }

    /// The centreline's arc length (0 without one).
    pub fn length(&self) -> f64 {
        self.stations.last().map_or(0.0, |s| s.s)
    }

    pub fn area(&self, triangles: &[[usize; 3]]) -> f64 {
        triangles.iter().map(|t| 0.5 * norm(triangle_normal(&self.nodes, *t))).sum()
    }

    /// The area-weighted centroid of some triangles (the inlet's centre, say).
    pub fn centroid(&self, triangles: &[[usize; 3]]) -> Point {
        let (mut sum, mut area) = ([0.0; 3], 0.0);
        for t in triangles {
            let a = 0.5 * norm(triangle_normal(&self.nodes, *t));
            t.iter().for_each(|&i| (0..3).for_each(|d| sum[d] += a * self.nodes[i][d] / 3.0));
            area += a;
        }
        sum.map(|x| x / area)
    }

    /// The station whose centre is nearest to `x` (None without a centreline).
    pub fn nearest_station_to(&self, x: Point) -> Option<usize> {
        nearest_centre(&self.stations, x)
    }

    /// The station nearest arc length s (None without a centreline).
    pub fn nearest_station(&self, s: f64) -> Option<usize> {
        (0..self.stations.len()).min_by(|&a, &b| (self.stations[a].s - s).abs().total_cmp(&(self.stations[b].s - s).abs()))
    }

    /// The wall nodes' positions, in the wall's order.
    pub fn wall_points(&self) -> Vec<Point> {
        self.wall_nodes.iter().map(|&i| self.nodes[i]).collect()
    }

    /// The wall triangles in wall-node numbering (positions in `wall_nodes`): the interface
    /// mesh that fluid and wall share. Their orientation gives the outward normal.
    pub fn wall_surface(&self) -> Vec<[usize; 3]> {
        let position = self.wall_position();
        self.wall.iter().map(|t| t.map(|i| position[i])).collect()
    }

    /// Per mesh node, its position in `wall_nodes` (usize::MAX off the wall).
    pub fn wall_position(&self) -> Vec<usize> {
        let mut position = vec![usize::MAX; self.nodes.len()];
        for (k, &n) in self.wall_nodes.iter().enumerate() {
            position[n] = k;
        }
        position
    }

    /// Per wall node, the outward unit normal: the area-weighted mean of its triangles'.
    pub fn wall_normals(&self) -> Vec<Point> {
        let mut normals = vec![[0.0; 3]; self.wall_nodes.len()];
        for t in self.wall_surface() {
            let n = triangle_normal(&self.nodes, t.map(|i| self.wall_nodes[i]));
            t.iter().for_each(|&i| (0..3).for_each(|d| normals[i][d] += n[d]));
        }
        normals.into_iter().map(|n| n.map(|x| x / norm(n))).collect()
    }

    /// Arc length and angle (radians in [0, 2π) from the station's normal, counter-clockwise
    /// seen along its tangent) of a point, measured from its nearest station; None without a
    /// centreline.
    pub fn coordinates(&self, x: Point) -> Option<(f64, f64)> {
        let st = self.stations[self.nearest_station_to(x)?];
        let r = sub(x, st.centre);
        let angle = dot(r, cross(st.tangent, st.normal)).atan2(dot(r, st.normal)).rem_euclid(2.0 * std::f64::consts::PI);
        // Rounding below 0 would wrap to 2π.
        let angle = if angle > 2.0 * std::f64::consts::PI - 1e-12 { 0.0 } else { angle };
        Some((st.s + dot(r, st.tangent), angle))
    }

    /// The wall node nearest to `point` (position in `wall_nodes`).
    pub fn nearest_wall_node(&self, point: Point) -> usize {
        let distance = |i: &usize| norm(sub(self.nodes[self.wall_nodes[*i]], point));
        (0..self.wall_nodes.len()).min_by(|a, b| distance(a).total_cmp(&distance(b))).expect("a wall has nodes")
    }

    /// The wall's boundary rings (positions in `wall_nodes`, each in order around its loop):
    /// the one on the inlet first, then the others (the outlet's and any branch ends') in
    /// the order of their lowest wall node.
    pub fn wall_rings(&self) -> Result<(Vec<usize>, Vec<Vec<usize>>), String> {
        let mut loops = boundary_loops(&self.wall_surface())?;
        let position = self.wall_position();
        let mut on_inlet = vec![false; self.wall_nodes.len()];
        self.inlet.iter().flatten().filter(|&&i| position[i] != usize::MAX).for_each(|&i| on_inlet[position[i]] = true);
        let Some(k) = loops.iter().position(|l| l.iter().all(|&i| on_inlet[i])) else {
            return Err(format!("none of the wall's {} boundary rings lies on the inlet: the inlet faces do not meet the wall", loops.len()));
        };
        let inlet = loops.remove(k);
        loops.sort_by_key(|l| l.iter().copied().min());
        Ok((inlet, loops))
    }

    /// The tetrahedron that holds `point`, with the point's barycentric coordinates (the one
    /// it is deepest in; None if it is outside every one by more than rounding).
    pub fn locate(&self, point: Point) -> Option<(usize, [f64; 4])> {
        let volume = |p: [Point; 4]| dot(sub(p[1], p[0]), cross(sub(p[2], p[0]), sub(p[3], p[0]))) / 6.0;
        // Barycentric coordinate j: the volume with corner j moved to the point, over the whole.
        let mut best: Option<(usize, [f64; 4], f64)> = None;
        for (k, t) in self.tets.iter().enumerate() {
            let corners = t.map(|i| self.nodes[i]);
            let v = volume(corners);
            let w: [f64; 4] = [0, 1, 2, 3].map(|j| {
                let mut p = corners;
                p[j] = point;
                volume(p) / v
            });
            let depth = w.iter().copied().fold(f64::INFINITY, f64::min);
            if best.is_none_or(|(_, _, d)| depth > d) {
                best = Some((k, w, depth));
            }
        }
        best.filter(|&(_, _, depth)| depth > -1e-9).map(|(k, w, _)| (k, w))
    }

    /// What every component may rely on: indices in range, tetrahedra the right way round,
    /// the wall's triangles on its nodes and its nodes listed once, and a closed boundary
    /// whose every triangle is a face of a tetrahedron, facing out, in exactly one part
    /// (`ends` are further outlet faces, the branch ends). Errors say what and where.
    pub fn check(&self, ends: &[&[[usize; 3]]]) -> Result<(), String> {
        let n = self.nodes.len();
        if self.tets.is_empty() || self.wall.is_empty() || self.inlet.is_empty() || self.outlet.is_empty() {
            return Err(format!(
                "the mesh needs tetrahedra, wall, inlet and outlet triangles (it has {}, {}, {} and {})",
                self.tets.len(),
                self.wall.len(),
                self.inlet.len(),
                self.outlet.len()
            ));
        }
        if let Some(p) = self.nodes.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
            return Err(format!("node {p} is at {:?}, not a finite point", self.nodes[p]));
        }
        let faces = self.inlet.iter().chain(&self.outlet).chain(&self.wall).chain(ends.iter().copied().flatten());
        if let Some(i) = self.tets.iter().flatten().chain(faces.clone().flatten()).chain(&self.wall_nodes).copied().find(|&i| i >= n) {
            return Err(format!("node {i} is referred to, but the mesh has {n} nodes"));
        }
        if let Some(k) = self.tets.iter().position(|t| !(signed_volume(&self.nodes, *t) > 0.0)) {
            return Err(format!("tetrahedron {k} {:?} is inverted or flat (volume {:e})", self.tets[k], signed_volume(&self.nodes, self.tets[k])));
        }
        let position = self.wall_position();
        if self.wall_nodes.iter().enumerate().any(|(k, &i)| position[i] != k) {
            return Err("a node is listed twice among the wall nodes".into());
        }
        if let Some(t) = self.wall.iter().position(|t| t.iter().any(|&i| position[i] == usize::MAX)) {
            return Err(format!("wall triangle {t} has a node that is not a wall node"));
        }
        let mut on_triangle = vec![false; self.wall_nodes.len()];
        self.wall.iter().flatten().for_each(|&i| on_triangle[position[i]] = true);
        if let Some(k) = on_triangle.iter().position(|&on| !on) {
            let x = self.nodes[self.wall_nodes[k]];
            return Err(format!("wall node {k} at ({:.4}, {:.4}, {:.4}) is on no wall triangle", x[0], x[1], x[2]));
        }
        // Each tetrahedron face seen once is boundary; its outward orientation is the one
        // the tetrahedron gives it.
        let mut outward = boundary_faces(&self.tets);
        let parts = [("inlet", &self.inlet[..]), ("outlet", &self.outlet[..]), ("wall", &self.wall[..])];
        let named = parts.into_iter().map(|(p, f)| (p.to_string(), f)).chain(ends.iter().enumerate().map(|(k, f)| (format!("end {}", k + 1), *f)));
        for (part, triangles) in named {
            for (k, f) in triangles.iter().enumerate() {
                let Some(o) = outward.remove(&sorted(*f)) else {
                    return Err(format!("{part} triangle {k} {f:?} is not on the boundary of the tetrahedra, or is in two parts"));
                };
                if dot(triangle_normal(&self.nodes, *f), triangle_normal(&self.nodes, o)) < 0.0 {
                    return Err(format!("{part} triangle {k} {f:?} faces into the blood"));
                }
            }
        }
        // The example is the smallest, so that the same mesh always names the same face.
        if let Some(key) = outward.keys().min() {
            let at = self.centroid(&[*key]);
            return Err(format!("{} boundary faces belong to no part (inlet, outlet, wall or an outlet port), for example the face {:?} at ({:.4}, {:.4}, {:.4})", outward.len(), outward[key], at[0], at[1], at[2]));
        }
        // The wall's rings, which the wall's supports stand on: a manifold with one on the
        // inlet.
        self.wall_rings().map(|_| ())
    }
}

/// Of some stations, the one whose centre is nearest to `x` (the first of equals).
pub fn nearest_centre(stations: &[Station], x: Point) -> Option<usize> {
    (0..stations.len()).min_by(|&a, &b| norm(sub(x, stations[a].centre)).total_cmp(&norm(sub(x, stations[b].centre))))
}

pub(crate) fn sorted(mut f: [usize; 3]) -> [usize; 3] {
    f.sort_unstable();
    f
}

/// The boundary faces of positively oriented tetrahedra (a face that only one of them has),
/// by their sorted nodes, each as its tetrahedron orients it: facing out.
pub fn boundary_faces(tets: &[[usize; 4]]) -> HashMap<[usize; 3], [usize; 3]> {
    let mut outward = HashMap::with_capacity(tets.len());
    for t in tets {
        for f in [[t[1], t[2], t[3]], [t[0], t[3], t[2]], [t[0], t[1], t[3]], [t[0], t[2], t[1]]] {
            let key = sorted(f);
            if outward.remove(&key).is_none() {
                outward.insert(key, f);
            }
        }
    }
    outward
}

/// The boundary loops of a triangulated surface: its edges used by one triangle, in the
/// direction the triangles give them, joined node to node. An error where the surface is
/// not a manifold with boundary (a node where two loops touch, an edge in three triangles).
pub fn boundary_loops(triangles: &[[usize; 3]]) -> Result<Vec<Vec<usize>>, String> {
    let mut uses: HashMap<(usize, usize), (usize, usize)> = HashMap::new();
    for t in triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let e = uses.entry((a.min(b), a.max(b))).or_insert((0, 0));
            if a < b {
                e.0 += 1
            } else {
                e.1 += 1
            }
        }
    }
    // In a fixed order, so that the same surface always gets the same error.
    let mut edges: Vec<((usize, usize), (usize, usize))> = uses.into_iter().collect();
    edges.sort_unstable();
    let mut next: HashMap<usize, usize> = HashMap::new();
    for ((a, b), (forward, backward)) in edges {
        if forward + backward > 2 || forward > 1 || backward > 1 {
            return Err(format!("the wall is not a manifold: its edge between nodes {a} and {b} is in {} triangles, or two of them disagree on orientation", forward + backward));
        }
        if forward + backward == 1 {
            let (from, to) = if forward == 1 { (a, b) } else { (b, a) };
            if next.insert(from, to).is_some() {
                return Err(format!("the wall is not a manifold at node {from}: two boundary rings touch there"));
            }
        }
    }
    let mut starts: Vec<usize> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut seen = std::collections::HashSet::new();
    let mut loops = Vec::new();
    for start in starts {
        if seen.contains(&start) {
            continue;
        }
        let mut ring = vec![start];
        seen.insert(start);
        let mut at = next[&start];
        while at != start {
            if !seen.insert(at) {
                return Err(format!("the wall's boundary does not close into rings at node {at}"));
            }
            ring.push(at);
            at = *next.get(&at).ok_or_else(|| format!("the wall's boundary ends at node {at} instead of closing into a ring"))?;
        }
        loops.push(ring);
    }
    Ok(loops)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::section::Section;
    use crate::tube::{Centreline, TubeMesh, TubeSpec};

    fn bend() -> TubeMesh {
        TubeMesh::sweep(&Centreline::arc(3.0, 1.2, 48), &TubeSpec::uniform(0.5, 12, 3, 24)).unwrap()
    }

    /// A reproducible field: node values that no symmetry makes agree by chance.
    fn field(n: usize, k: u64) -> Vec<f64> {
        (0..n as u64).map(|i| ((i * 2654435761 + k * 40503) % 1000) as f64 / 1000.0 - 0.5).collect()
    }

    #[test]
    fn a_cut_through_a_slice_integrates_as_the_slices_own_faces() {
        let tube = bend();
        let m = tube.vessel();
        m.check(&[]).unwrap();
        let (p, ux, uy, uz) = (field(m.nodes.len(), 1), field(m.nodes.len(), 2), field(m.nodes.len(), 3), field(m.nodes.len(), 4));
        let u: Vec<Point> = (0..m.nodes.len()).map(|i| [ux[i], uy[i], uz[i]]).collect();
        for k in [0, 5, 12, 24] {
            let cut = Section::at_station(&m, k).unwrap();
            let faces = Section::of_faces(&m.nodes, &tube.section(k), m.stations[k].tangent);
            let area = std::f64::consts::PI * 0.25 * (12.0 / (2.0 * std::f64::consts::PI) * (2.0 * std::f64::consts::PI / 12.0).sin());
            assert!((cut.area() - area).abs() < 1e-12, "slice {k}: area {} against {area}", cut.area());
            assert!((cut.mean(&p) - faces.mean(&p)).abs() < 1e-12, "slice {k}: {} against {}", cut.mean(&p), faces.mean(&p));
            assert!((cut.flux(&u) - faces.flux(&u)).abs() < 1e-12, "slice {k}: {} against {}", cut.flux(&u), faces.flux(&u));
        }
    }

    #[test]
    fn a_cut_between_slices_is_exact_for_a_linear_field_and_keeps_its_own_piece() {
        // A plane between slices, tilted: a linear field's mean is its value at the centre
        // (the section is symmetric about it), its area the polygon's over the tilt's cosine.
        let m = TubeMesh::sweep(&Centreline::straight(4.0), &TubeSpec::uniform(0.5, 12, 2, 16)).unwrap().vessel();
        let tangent = crate::tube::unit([0.05, 0.0, 1.0]);
        let cut = Section::cut(&m, &Station { s: 1.37, centre: [0.0, 0.0, 1.37], tangent, ..m.stations[1] }).unwrap();
        let p: Vec<f64> = m.nodes.iter().map(|x| 2.0 + x[0] - 3.0 * x[1] + 0.5 * x[2]).collect();
        assert!((cut.mean(&p) - (2.0 + 0.5 * 1.37)).abs() < 1e-12, "{}", cut.mean(&p));
        let polygon = 0.5 * 12.0 * 0.25 * (2.0 * std::f64::consts::PI / 12.0).sin();
        assert!((cut.area() - polygon / tangent[2]).abs() < 1e-12, "{} against {}", cut.area(), polygon / tangent[2]);
        let u = vec![[0.0, 0.0, 1.0]; m.nodes.len()];
        assert!((cut.flux(&u) - polygon).abs() < 1e-12);
        // Three quarters of a circle: the plane normal to it at 45° crosses it again at 225°;
        // the section keeps only the piece around its station.
        let arc = TubeMesh::sweep(&Centreline::arc(2.0, 1.5 * std::f64::consts::PI, 96), &TubeSpec::uniform(0.5, 12, 2, 48)).unwrap().vessel();
        let cut = Section::cut(&arc, &arc.stations[8]).unwrap();
        assert!((cut.area() - polygon).abs() < 1e-12, "{} against {polygon}", cut.area());
    }

    #[test]
    fn the_wall_knows_its_rings_normals_and_nearest_nodes_without_the_sweeps_numbering() {
        let tube = bend();
        let m = tube.vessel();
        let (inlet, others) = m.wall_rings().unwrap();
        let (a, b) = tube.end_rings();
        let sorted = |mut v: Vec<usize>| {
            v.sort();
            v
        };
        assert_eq!(sorted(inlet.clone()), a);
        assert_eq!(others.len(), 1);
        assert_eq!(sorted(others[0].clone()), b);
        // In order around the ring: consecutive nodes are neighbours.
        assert!(inlet.windows(2).all(|w| (w[0] + 1) % 12 == w[1] || (w[1] + 1) % 12 == w[0]), "{inlet:?}");
        // Normals: radial within the polygon's facets' tilt.
        let normals = m.wall_normals();
        for (k, &i) in m.wall_nodes.iter().enumerate() {
            let c = m.stations[k / 12].centre;
            let r = sub(m.nodes[i], c);
            assert!(dot(normals[k], r) / norm(r) > 0.99, "node {k}: {:?} against {r:?}", normals[k]);
        }
        let st = &m.stations[7];
        assert_eq!(m.nearest_wall_node(st.wall_point(3.0 * std::f64::consts::PI / 6.0)), 7 * 12 + 3);
        let (s, angle) = m.coordinates(m.nodes[m.wall_nodes[7 * 12 + 3]]).unwrap();
        assert!((s - st.s).abs() < 1e-12 && (angle - std::f64::consts::PI / 2.0).abs() < 1e-12, "{s} {angle}");
        let (t, w) = m.locate(st.centre).unwrap();
        assert!(w.iter().all(|&x| x > -1e-9) && m.tets[t].contains(&(7 * (1 + 3 * 12))), "{t} {w:?}");
        assert!(m.locate([10.0, 10.0, 10.0]).is_none());
    }

    #[test]
    fn a_surface_that_is_not_a_manifold_is_refused() {
        // Two triangles meeting at one node: two rings would touch there.
        let e = boundary_loops(&[[0, 1, 2], [0, 3, 4]]).unwrap_err();
        assert!(e.contains("not a manifold at node 0"), "{e}");
        let e = boundary_loops(&[[0, 1, 2], [0, 1, 3]]).unwrap_err();
        assert!(e.contains("edge between nodes 0 and 1"), "{e}");
        assert_eq!(boundary_loops(&[[0, 1, 2], [0, 2, 3]]).unwrap(), vec![vec![0, 1, 2, 3]]);
    }
}
