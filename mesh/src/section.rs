//! Cross-sections through a tetrahedral mesh, on which the fluid reports a probe's mean
//! pressure and flow: the plane normal to the centreline at a station, cut through the
//! tetrahedra, or at the ends the inlet's or outlet's own faces.
//!
//! A cut is a set of planar triangles whose corners lie on tetrahedron edges, so a P1 field
//! is linear on each and its integral is exact: area times the mean of the corner values,
//! each corner the edge's interpolant. A node counts as in front of the plane when its
//! distance is ≥ 0, so a plane through a layer of nodes (the swept tube's slices) gives back
//! that layer's faces. Only the connected piece of the cut nearest the station is kept:
//! a plane across the arch would cross the descending aorta as well.

use std::collections::HashMap;

use crate::tube::{cross, dot, norm, sub, Point};
use crate::vessel::{Station, VesselMesh};

/// A corner: on the edge from node a to node b, at fraction t from a.
type Corner = (usize, usize, f64);

#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Per piece: its area vector (facing the direction of positive flow) and its corners.
    pub pieces: Vec<(Point, [Corner; 3])>,
    /// The unit normal: the direction of positive flow.
    pub normal: Point,
}

impl Section {
    /// The section a probe at `station` reports on: the inlet's faces at the first station,
    /// the outlet's at the last, a cut of the tetrahedra between.
    pub fn at_station(mesh: &VesselMesh, k: usize) -> Result<Section, String> {
        let st = &mesh.stations[k];
        if k == 0 {
            Ok(Section::of_faces(&mesh.nodes, &mesh.inlet, st.tangent))
        } else if k + 1 == mesh.stations.len() {
            Ok(Section::of_faces(&mesh.nodes, &mesh.outlet, st.tangent))
        } else {
            Section::cut(mesh, st)
        }
    }

    /// Boundary faces as a section, turned to face along `direction`.
    pub fn of_faces(nodes: &[Point], faces: &[[usize; 3]], direction: Point) -> Section {
        let pieces = faces
            .iter()
            .map(|f| {
                let a = area_vector(f.map(|i| nodes[i]));
                let sign = if dot(a, direction) < 0.0 { -1.0 } else { 1.0 };
                (a.map(|x| sign * x), f.map(|i| (i, i, 0.0)))
            })
            .collect();
        Section { pieces, normal: direction }
    }

    /// The plane through the station's centre normal to its tangent, cut through the
    /// tetrahedra; the connected piece nearest the centre.
    pub fn cut(mesh: &VesselMesh, station: &Station) -> Result<Section, String> {
        let (c, n) = (station.centre, station.tangent);
        let d: Vec<f64> = mesh.nodes.iter().map(|&x| dot(sub(x, c), n)).collect();
        let mut polygons: Vec<(usize, Vec<Corner>)> = Vec::new();
        for (k, t) in mesh.tets.iter().enumerate() {
            let behind: Vec<usize> = t.iter().copied().filter(|&i| d[i] < 0.0).collect();
            if behind.is_empty() || behind.len() == 4 {
                continue;
            }
            let front: Vec<usize> = t.iter().copied().filter(|&i| d[i] >= 0.0).collect();
            let corner = |a: usize, b: usize| (a, b, d[a] / (d[a] - d[b]));
            let corners = match (behind.len(), front.len()) {
                (1, 3) => front.iter().map(|&b| corner(behind[0], b)).collect(),
                (3, 1) => behind.iter().map(|&a| corner(a, front[0])).collect(),
                // Two and two: a quadrilateral, its corners in order around it.
                _ => {
                    let (a0, a1, b0, b1) = (behind[0], behind[1], front[0], front[1]);
                    vec![corner(a0, b0), corner(a0, b1), corner(a1, b1), corner(a1, b0)]
                }
            };
            polygons.push((k, corners));
        }
        // Connected pieces: cut tetrahedra that share a face.
        let mut parent: Vec<usize> = (0..polygons.len()).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        let mut faces: HashMap<[usize; 3], usize> = HashMap::new();
        for (p, (k, _)) in polygons.iter().enumerate() {
            let t = mesh.tets[*k];
            for skip in 0..4 {
                let mut f = [0; 3];
                let mut j = 0;
                for (m, &i) in t.iter().enumerate() {
                    if m != skip {
                        f[j] = i;
                        j += 1;
                    }
                }
                f.sort_unstable();
                if let Some(&q) = faces.get(&f) {
                    let (a, b) = (root(&mut parent, p), root(&mut parent, q));
                    parent[a] = b;
                } else {
                    faces.insert(f, p);
                }
            }
        }
        let point = |(a, b, t): Corner| [0, 1, 2].map(|j| mesh.nodes[a][j] + t * (mesh.nodes[b][j] - mesh.nodes[a][j]));
        let centroid = |corners: &[Corner]| {
            let s = corners.iter().fold([0.0; 3], |s, &q| {
                let x = point(q);
                [s[0] + x[0], s[1] + x[1], s[2] + x[2]]
            });
            s.map(|x| x / corners.len() as f64)
        };
        let nearest = (0..polygons.len())
            .min_by(|&a, &b| norm(sub(centroid(&polygons[a].1), c)).total_cmp(&norm(sub(centroid(&polygons[b].1), c))))
            .ok_or_else(|| format!("the plane at s = {} (centre {c:?}) does not cut the mesh", station.s))?;
        let keep = root(&mut parent, nearest);
        // Near a junction the piece runs on into the branch: keep what is within 1.5 radii.
        let reach = if station.radius > 0.0 { 1.5 * station.radius } else { f64::INFINITY };
        let mut pieces = Vec::new();
        for p in 0..polygons.len() {
            if root(&mut parent, p) != keep || norm(sub(centroid(&polygons[p].1), c)) > reach {
                continue;
            }
            let corners = &polygons[p].1;
            // A fan from the first corner; each triangle turned to face along n (a corner
            // order that runs the other way gives the opposite area vector).
            for j in 1..corners.len() - 1 {
                let tri = [corners[0], corners[j], corners[j + 1]];
                let a = area_vector(tri.map(point));
                let sign = if dot(a, n) < 0.0 { -1.0 } else { 1.0 };
                pieces.push((a.map(|x| sign * x), tri));
            }
        }
        Ok(Section { pieces, normal: n })
    }

    /// The section's area (projected on its normal).
    pub fn area(&self) -> f64 {
        self.pieces.iter().map(|(a, _)| dot(*a, self.normal)).sum()
    }

    /// The flux of a P1 vector field through the section, along its normal.
    pub fn flux(&self, u: &[Point]) -> f64 {
        self.pieces.iter().map(|(a, corners)| dot(*a, mean(corners, |i| u[i]))).sum()
    }

    /// The area-weighted mean of a P1 scalar field over the section.
    pub fn mean(&self, p: &[f64]) -> f64 {
        let sum: f64 = self.pieces.iter().map(|(a, corners)| dot(*a, self.normal) * mean(corners, |i| [p[i], 0.0, 0.0])[0]).sum();
        sum / self.area()
    }
}

/// The mean of a P1 field's values at a triangle's corners.
fn mean(corners: &[Corner; 3], value: impl Fn(usize) -> Point) -> Point {
    let mut m = [0.0; 3];
    for &(a, b, t) in corners {
        let (va, vb) = (value(a), value(b));
        (0..3).for_each(|d| m[d] += ((1.0 - t) * va[d] + t * vb[d]) / 3.0);
    }
    m
}

fn area_vector(p: [Point; 3]) -> Point {
    cross(sub(p[1], p[0]), sub(p[2], p[0])).map(|x| 0.5 * x)
}
