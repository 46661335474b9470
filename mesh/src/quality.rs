//! Mesh quality: inverted elements and the smallest and largest dihedral angles.

use crate::tube::{cross, dot, norm, signed_volume, Point};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quality {
    pub elements: usize,
    /// Elements with a non-positive volume.
    pub inverted: usize,
    /// Smallest and largest dihedral angle over all elements (degrees).
    pub min_dihedral_deg: f64,
    pub max_dihedral_deg: f64,
    pub min_volume: f64,
}

/// The dihedral angles of a tetrahedron at its six edges (radians).
pub fn dihedral_angles(nodes: &[Point], t: [usize; 4]) -> [f64; 6] {
    let p = t.map(|i| nodes[i]);
    let edges = [(0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2), (1, 2, 0, 3), (1, 3, 0, 2), (2, 3, 0, 1)];
    edges.map(|(i, j, k, l)| {
        let e = [p[j][0] - p[i][0], p[j][1] - p[i][1], p[j][2] - p[i][2]];
        let to = |m: usize| [p[m][0] - p[i][0], p[m][1] - p[i][1], p[m][2] - p[i][2]];
        // The components of the other two vertices normal to the edge, in the edge's plane.
        let (a, b) = (cross(e, to(k)), cross(e, to(l)));
        (dot(a, b) / (norm(a) * norm(b))).clamp(-1.0, 1.0).acos()
    })
}

pub fn quality(nodes: &[Point], tets: &[[usize; 4]]) -> Quality {
    let mut q = Quality { elements: tets.len(), inverted: 0, min_dihedral_deg: 180.0, max_dihedral_deg: 0.0, min_volume: f64::MAX };
    for t in tets {
        let v = signed_volume(nodes, *t);
        q.min_volume = q.min_volume.min(v);
        if v <= 0.0 {
            q.inverted += 1;
        }
        for a in dihedral_angles(nodes, *t) {
            q.min_dihedral_deg = q.min_dihedral_deg.min(a.to_degrees());
            q.max_dihedral_deg = q.max_dihedral_deg.max(a.to_degrees());
        }
    }
    q
}

impl std::fmt::Display for Quality {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} tetrahedra, {} inverted, dihedral angles {:.1}° to {:.1}°, smallest volume {:.3e}",
            self.elements, self.inverted, self.min_dihedral_deg, self.max_dihedral_deg, self.min_volume
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_regular_tetrahedron_has_arccos_one_third_everywhere() {
        let nodes = [[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]];
        for a in dihedral_angles(&nodes, [0, 1, 2, 3]) {
            assert!((a - (1.0f64 / 3.0).acos()).abs() < 1e-12);
        }
        // The corner of a cube: right angles at the three edges through the corner.
        let corner = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let a = dihedral_angles(&corner, [0, 1, 2, 3]);
        assert!((a[0] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
