//! The tube part of a 3D component's config: shape, size, resolution and probe positions.
//! Fluid and wall are packaged with the same geometry, so they mesh the same wall.

use serde::Deserialize;

use crate::tube::{Centreline, TubeMesh, TubeSpec};

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeometry {
    #[serde(default = "default_radius")]
    radius: f64,
    #[serde(default = "default_length")]
    length: f64,
    #[serde(default)]
    bend_radius: Option<f64>,
    #[serde(default = "default_around")]
    around: usize,
    #[serde(default = "default_rings")]
    rings: usize,
    #[serde(default = "default_along")]
    along: usize,
    #[serde(default)]
    probes: Vec<f64>,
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

/// A straight tube of `length`, or a bend of that arc length on a circle of `bend_radius`
/// (cm); `around`, `rings`, `along` as in [`TubeSpec`]; probes at arc lengths (cm).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "RawGeometry")]
pub struct TubeGeometry {
    pub length: f64,
    pub bend_radius: Option<f64>,
    pub spec: TubeSpec,
    pub probes: Vec<f64>,
}

impl TryFrom<RawGeometry> for TubeGeometry {
    type Error = String;
    fn try_from(r: RawGeometry) -> Result<Self, String> {
        if !(r.radius > 0.0 && r.radius.is_finite()) {
            return Err(format!("radius = {}: must be positive", r.radius));
        }
        if !(r.length > 0.0 && r.length.is_finite()) {
            return Err(format!("length = {}: must be positive", r.length));
        }
        if let Some(b) = r.bend_radius {
            if !(b > r.radius && b.is_finite()) {
                return Err(format!("bend_radius = {b}: must exceed the tube radius {}", r.radius));
            }
        }
        if r.around < 3 || r.rings < 1 || r.along < 1 {
            return Err(format!("around = {}, rings = {}, along = {}: need around ≥ 3, rings ≥ 1, along ≥ 1", r.around, r.rings, r.along));
        }
        if let Some(s) = r.probes.iter().find(|s| !(0.0..=r.length).contains(*s)) {
            return Err(format!("probe at s = {s} is outside the tube [0, {}]", r.length));
        }
        let spec = TubeSpec { radius: r.radius, around: r.around, rings: r.rings, along: r.along };
        Ok(TubeGeometry { length: r.length, bend_radius: r.bend_radius, spec, probes: r.probes })
    }
}

impl Default for TubeGeometry {
    fn default() -> Self {
        let raw = RawGeometry {
            radius: default_radius(),
            length: default_length(),
            bend_radius: None,
            around: default_around(),
            rings: default_rings(),
            along: default_along(),
            probes: Vec::new(),
        };
        TubeGeometry::try_from(raw).expect("valid defaults")
    }
}

impl TubeGeometry {
    pub fn centreline(&self) -> Centreline {
        match self.bend_radius {
            Some(b) => Centreline::arc(b, self.length / b, 4 * self.spec.along),
            None => Centreline::straight(self.length),
        }
    }

    pub fn mesh(&self) -> Result<TubeMesh, String> {
        TubeMesh::sweep(&self.centreline(), &self.spec)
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
        let bad: Result<TubeGeometry, _> = toml::from_str("radius = 0.5\nbend_radius = 0.4");
        assert!(bad.unwrap_err().to_string().contains("bend_radius"));
        let bad: Result<TubeGeometry, _> = toml::from_str("arround = 3");
        assert!(bad.unwrap_err().to_string().contains("arround"));
    }
}
