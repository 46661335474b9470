//! A scene's geometry table (`[geometry.<name>]`): the tube's shape, size and resolution,
//! its outlet ports and its wall regions. It is meshed once, when the scene is packaged
//! (`crate::shared`), and every component that names it reads that one mesh.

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
    ports: Vec<Port>,
    #[serde(default)]
    regions: Vec<WallRegion>,
}

/// An outlet port on the wall, where a side branch leaves: the wall triangles whose centroid
/// is within `radius` (cm) of the wall point at arc length `s` (cm) and `angle` (degrees from
/// the frame's first normal) are an outlet instead of wall.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Port {
    pub name: String,
    pub s: f64,
    pub angle: f64,
    pub radius: f64,
}

/// A part of the wall with its own thickness and support: arc lengths [from, to] (cm) and,
/// optionally, angles [angle_from, angle_to] (degrees from the frame's first normal; from >
/// to wraps through 0). A triangle belongs to the last region that holds its centroid.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct WallRegion {
    pub name: String,
    pub from: f64,
    pub to: f64,
    #[serde(default)]
    pub angle_from: Option<f64>,
    #[serde(default)]
    pub angle_to: Option<f64>,
}

impl WallRegion {
    /// Whether the point at arc length s (cm) and angle (degrees in [0, 360)) is in the region.
    pub fn holds(&self, s: f64, angle_deg: f64) -> bool {
        let along = self.from - 1e-9 <= s && s <= self.to + 1e-9;
        let around = match (self.angle_from, self.angle_to) {
            (Some(a0), Some(a1)) if a0 <= a1 => a0 <= angle_deg && angle_deg <= a1,
            (Some(a0), Some(a1)) => angle_deg >= a0 || angle_deg <= a1,
            _ => true,
        };
        along && around
    }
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
/// `wall_layer` (1 by default) as in [`TubeSpec`]; outlet `ports` on the wall; wall
/// `regions` for the wall's support.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "RawGeometry")]
pub struct TubeGeometry {
    pub line: Centreline,
    pub spec: TubeSpec,
    pub ports: Vec<Port>,
    pub regions: Vec<WallRegion>,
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
        let spec = TubeSpec { radius: r.radius, around: r.around, rings: r.rings, along: r.along, wall_layer: r.wall_layer };
        spec.ring_fractions()?;
        for p in &r.ports {
            if !(0.0..=length).contains(&p.s) || !(p.radius > 0.0) || !p.angle.is_finite() {
                return Err(format!("port '{}': needs s within [0, {length}], a finite angle and a positive radius (got s = {}, angle = {}, radius = {})", p.name, p.s, p.angle, p.radius));
            }
        }
        for r in &r.regions {
            if !(r.from <= r.to) || r.from < 0.0 || r.to > length + 1e-9 {
                return Err(format!("region '{}' = [{}, {}] is not an interval within [0, {length}]", r.name, r.from, r.to));
            }
            if r.angle_from.is_some() != r.angle_to.is_some() {
                return Err(format!("region '{}': give both angle_from and angle_to, or neither", r.name));
            }
        }
        Ok(TubeGeometry { line, spec, ports: r.ports, regions: r.regions })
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
            ports: Vec::new(),
            regions: Vec::new(),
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
        let bad: Result<TubeGeometry, _> = toml::from_str("regions = [{ name = \"spine\", from = 1.0, to = 6.0 }]");
        assert!(bad.unwrap_err().to_string().contains("region 'spine' = [1, 6] is not an interval within [0, 5]"));
        let bad: Result<TubeGeometry, _> = toml::from_str("regions = [{ name = \"spine\", from = 1.0, to = 2.0, angle_from = 150.0 }]");
        assert!(bad.unwrap_err().to_string().contains("give both angle_from and angle_to"));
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
        let arch: TubeGeometry = toml::from_str("centreline = [[0, 0, 0], [0, 0, 4.0], [3.0, 0, 6.0], [6.0, 0, 4.0], [6.0, 0, 0]]\nspline = true\nalong = 60").unwrap();
        assert_eq!(arch.line.points.len(), 4 * 8 + 1);
        let m = arch.mesh().unwrap();
        assert!(m.tets.iter().all(|t| crate::tube::signed_volume(&m.nodes, *t) > 0.0));
    }
}
