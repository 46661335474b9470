//! The tube part of a 3D component's config: shape, size, resolution and probe positions.
//! Fluid and wall are packaged with the same geometry, so they mesh the same wall.

use serde::Deserialize;

use crate::tube::{Centreline, TubeMesh, TubeSpec};

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeometry {
    #[serde(default = "default_radius")]
    radius: f64,
    #[serde(default)]
    length: Option<f64>,
    #[serde(default)]
    bend_radius: Option<f64>,
    #[serde(default)]
    centreline: Option<Vec<[f64; 3]>>,
    #[serde(default)]
    spline: bool,
    #[serde(default = "default_around")]
    around: usize,
    #[serde(default = "default_rings")]
    rings: usize,
    #[serde(default = "default_along")]
    along: usize,
    #[serde(default = "default_wall_layer")]
    wall_layer: f64,
    #[serde(default)]
    probes: Vec<f64>,
    #[serde(default)]
    ports: Vec<Port>,
}

/// An outlet port on the wall, where a side branch leaves: the wall triangles whose centroid
/// is within `radius` (cm) of the wall point at arc length `s` (cm) and `angle` (degrees from
/// the frame's first normal) are an outlet instead of wall.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Port {
    pub name: String,
    pub s: f64,
    pub angle: f64,
    pub radius: f64,
}

fn default_radius() -> f64 {
    0.5
}
fn default_length() -> f64 {
    5.0
}
fn default_around() -> usize {
    16
}
fn default_rings() -> usize {
    4
}
fn default_along() -> usize {
    40
}
fn default_wall_layer() -> f64 {
    1.0
}

/// The tube's centreline is one of: a straight tube of `length`; a bend of that arc length on
/// a circle of `bend_radius` (cm); or `centreline = [[x, y, z], ...]`, a polyline, or with
/// `spline = true` a Catmull–Rom spline through those points. `around`, `rings`, `along` and
/// `wall_layer` (1 by default) as in [`TubeSpec`]; probes at arc lengths (cm); outlet `ports`
/// on the wall.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "RawGeometry")]
pub struct TubeGeometry {
    pub line: Centreline,
    pub spec: TubeSpec,
    pub probes: Vec<f64>,
    pub ports: Vec<Port>,
}

/// The outlet ports on a tube mesh's wall.
#[derive(Debug, Clone, PartialEq)]
pub struct PortLayout {
    /// Per port, the indices (into `mesh.wall`) of its triangles.
    pub triangles: Vec<Vec<usize>>,
    /// Per wall triangle: whether a port holds it.
    pub in_port: Vec<bool>,
    /// Per wall node (position in `wall_nodes`): whether only port triangles touch it, so that
    /// there is no wall there.
    pub interior: Vec<bool>,
}

impl PortLayout {
    /// The wall nodes inside the ports (positions in `wall_nodes`).
    pub fn interior_nodes(&self) -> Vec<usize> {
        (0..self.interior.len()).filter(|&i| self.interior[i]).collect()
    }
}

impl TryFrom<RawGeometry> for TubeGeometry {
    type Error = String;
    fn try_from(r: RawGeometry) -> Result<Self, String> {
        if !(r.radius > 0.0 && r.radius.is_finite()) {
            return Err(format!("radius = {}: must be positive", r.radius));
        }
        if r.around < 3 || r.rings < 1 || r.along < 1 {
            return Err(format!("around = {}, rings = {}, along = {}: need around ≥ 3, rings ≥ 1, along ≥ 1", r.around, r.rings, r.along));
        }
        let line = match r.centreline {
            Some(points) => {
                if r.length.is_some() || r.bend_radius.is_some() {
                    return Err("give either centreline = [[x, y, z], ...] or length (and bend_radius), not both".into());
                }
                if points.len() < 2 || points.iter().flatten().any(|x| !x.is_finite()) {
                    return Err(format!("centreline: needs at least two finite points (got {})", points.len()));
                }
                if points.windows(2).any(|w| w[0] == w[1]) {
                    return Err("centreline: two consecutive points coincide".into());
                }
                if r.spline {
                    Centreline::spline(&points, 8)
                } else {
                    Centreline { points }
                }
            }
            None => {
                if r.spline {
                    return Err("spline = true needs centreline = [[x, y, z], ...]".into());
                }
                let length = r.length.unwrap_or_else(default_length);
                if !(length > 0.0 && length.is_finite()) {
                    return Err(format!("length = {length}: must be positive"));
                }
                match r.bend_radius {
                    Some(b) if !(b > r.radius && b.is_finite()) => return Err(format!("bend_radius = {b}: must exceed the tube radius {}", r.radius)),
                    Some(b) => Centreline::arc(b, length / b, 4 * r.along),
                    None => Centreline::straight(length),
                }
            }
        };
        let length = line.length();
        if let Some(s) = r.probes.iter().find(|s| !(0.0..=length).contains(*s)) {
            return Err(format!("probe at s = {s} is outside the tube [0, {length}]"));
        }
        let spec = TubeSpec { radius: r.radius, around: r.around, rings: r.rings, along: r.along, wall_layer: r.wall_layer };
        spec.ring_fractions()?;
        for p in &r.ports {
            if !(0.0..=length).contains(&p.s) || !(p.radius > 0.0) || !p.angle.is_finite() {
                return Err(format!("port '{}': needs s within [0, {length}], a finite angle and a positive radius (got s = {}, angle = {}, radius = {})", p.name, p.s, p.angle, p.radius));
            }
        }
        let geometry = TubeGeometry { line, spec, probes: r.probes, ports: r.ports };
        if !geometry.ports.is_empty() {
            let mesh = geometry.mesh()?;
            for (p, triangles) in geometry.ports.iter().zip(geometry.port_triangles(&mesh)) {
                if triangles.is_empty() {
                    return Err(format!("port '{}' holds no wall triangle: make its radius larger than the wall's cells", p.name));
                }
            }
        }
        Ok(geometry)
    }
}

impl Default for TubeGeometry {
    fn default() -> Self {
        let raw = RawGeometry {
            radius: default_radius(),
            length: None,
            bend_radius: None,
            centreline: None,
            spline: false,
            around: default_around(),
            rings: default_rings(),
            along: default_along(),
            wall_layer: default_wall_layer(),
            probes: Vec::new(),
            ports: Vec::new(),
        };
        TubeGeometry::try_from(raw).expect("valid defaults")
    }
}

impl TubeGeometry {
    pub fn mesh(&self) -> Result<TubeMesh, String> {
        TubeMesh::sweep(&self.line, &self.spec)
    }

    /// For each port, the indices (into `mesh.wall`) of its wall triangles.
    pub fn port_triangles(&self, mesh: &TubeMesh) -> Vec<Vec<usize>> {
        self.ports
            .iter()
            .map(|p| {
                let k = mesh.nearest_slice(p.s);
                let around = mesh.spec.around;
                // The wall point at (s, angle): between the two wall nodes of slice k around it.
                let a = p.angle.to_radians().rem_euclid(2.0 * std::f64::consts::PI) / (2.0 * std::f64::consts::PI) * around as f64;
                let (j, f) = (a.floor() as usize % around, a.fract());
                let (x0, x1) = (mesh.nodes[mesh.wall_nodes[k * around + j]], mesh.nodes[mesh.wall_nodes[k * around + (j + 1) % around]]);
                let centre = [0, 1, 2].map(|d| x0[d] + f * (x1[d] - x0[d]));
                mesh.wall
                    .iter()
                    .enumerate()
                    .filter(|(_, t)| {
                        let c = [0, 1, 2].map(|d| t.iter().map(|&i| mesh.nodes[i][d]).sum::<f64>() / 3.0);
                        (0..3).map(|d| (c[d] - centre[d]).powi(2)).sum::<f64>().sqrt() <= p.radius
                    })
                    .map(|(i, _)| i)
                    .collect()
            })
            .collect()
    }

    /// Where the ports are on the mesh's wall, worked out once for a component.
    pub fn port_layout(&self, mesh: &TubeMesh) -> PortLayout {
        let triangles = self.port_triangles(mesh);
        let mut in_port = vec![false; mesh.wall.len()];
        triangles.iter().flatten().for_each(|&t| in_port[t] = true);
        let mut interior = vec![true; mesh.wall_nodes.len()];
        for (t, tri) in mesh.wall_surface().iter().enumerate() {
            if !in_port[t] {
                tri.iter().for_each(|&i| interior[i] = false);
            }
        }
        PortLayout { triangles, in_port, interior }
    }

    /// A component's config that is the geometry plus keys of its own: those keys go into the
    /// second table, the rest must be a valid geometry.
    pub fn split(mut table: toml::Table, own: &[&str]) -> Result<(TubeGeometry, toml::Table), String> {
        let mut rest = toml::Table::new();
        for key in own {
            if let Some(v) = table.remove(*key) {
                rest.insert(key.to_string(), v);
            }
        }
        let geometry = TubeGeometry::deserialize(table).map_err(|e| {
            let message = e.to_string().trim().to_string();
            if message.contains("unknown field") {
                format!("{message} (or one of: {})", own.join(", "))
            } else {
                message
            }
        })?;
        Ok((geometry, rest))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_defaults_and_errors() {
        let g = TubeGeometry::default();
        assert_eq!((g.spec.around, g.spec.rings, g.spec.along), (16, 4, 40));
        let m = g.mesh().unwrap();
        assert_eq!(m.nodes.len(), 41 * 65);
        let bad: Result<TubeGeometry, _> = toml::from_str("probes = [6.0]");
        assert!(bad.unwrap_err().to_string().contains("outside the tube"));
        let graded: TubeGeometry = toml::from_str("wall_layer = 0.2").unwrap();
        assert_eq!(graded.spec.wall_layer, 0.2);
        let bad: Result<TubeGeometry, _> = toml::from_str("wall_layer = 1.5");
        assert!(bad.unwrap_err().to_string().contains("wall_layer = 1.5: must be in [0.001, 1]"));
        let bad: Result<TubeGeometry, _> = toml::from_str("radius = 0.5\nbend_radius = 0.4");
        assert!(bad.unwrap_err().to_string().contains("bend_radius"));
        let bad: Result<TubeGeometry, _> = toml::from_str("arround = 3");
        assert!(bad.unwrap_err().to_string().contains("arround"));
        let bad: Result<TubeGeometry, _> = toml::from_str("length = 3.0\ncentreline = [[0, 0, 0], [0, 0, 1.0]]");
        assert!(bad.unwrap_err().to_string().contains("not both"));
        // An arch from four control points, as a spline.
        let arch: TubeGeometry = toml::from_str("centreline = [[0, 0, 0], [0, 0, 4.0], [3.0, 0, 6.0], [6.0, 0, 4.0], [6.0, 0, 0]]\nspline = true\nprobes = [10.0]\nalong = 60").unwrap();
        assert_eq!(arch.line.points.len(), 4 * 8 + 1);
        let m = arch.mesh().unwrap();
        assert!(m.tets.iter().all(|t| crate::tube::signed_volume(&m.nodes, *t) > 0.0));
    }
}

#[cfg(test)]
mod port_tests {
    use super::*;

    #[test]
    fn a_port_takes_the_wall_triangles_around_its_centre_and_frees_the_nodes_inside() {
        let text = "radius = 1.25\nlength = 10.0\naround = 12\nrings = 2\nalong = 20\nports = [{ name = \"branch\", s = 5.0, angle = 180.0, radius = 0.6 }]";
        let g: TubeGeometry = toml::from_str(text).unwrap();
        let m = g.mesh().unwrap();
        let layout = g.port_layout(&m);
        let ports = &layout.triangles;
        // The triangles that meet at the wall node (slice 10, angle 180°) have their centroids
        // within 0.6 cm of it; those of the next ring out do not (measured: 8 triangles).
        let centre = 10 * 12 + 6;
        let touching: Vec<usize> = m.wall_surface().iter().enumerate().filter(|(_, t)| t.contains(&centre)).map(|(i, _)| i).collect();
        assert!(touching.iter().all(|t| ports[0].contains(t)), "{:?} against {touching:?}", ports[0]);
        assert_eq!(ports[0].len(), 8, "{:?}", ports[0]);
        assert_eq!(layout.interior_nodes(), vec![centre]);
        let bad: Result<TubeGeometry, _> = toml::from_str(&text.replace("radius = 0.6", "radius = 0.01"));
        assert!(bad.unwrap_err().to_string().contains("holds no wall triangle"));
    }
}
