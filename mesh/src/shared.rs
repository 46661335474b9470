//! A scene's geometry, meshed once when the scene is packaged and shipped as one file to every
//! component that names it (`resources/geometry/<name>.mesh`). Fluid and wall then stand on
//! the same nodes because they read the same bytes, not because two configs agree.
//!
//! The file is one header line, `fsi-mesh 1 <hash>`, then the mesh, its outlet ports (as wall
//! triangles) and its wall regions in bincode (variable-length integers). The hash is FNV-1a
//! (64 bits) of the bytes after the header, as 16 hex digits. It is an identity, not a
//! signature: it tells two meshes apart, and a truncated or altered file from the one packaged.
//! A component publishes it as its string constant `mesh.hash`; the master refuses an
//! interface vector between two components whose hashes differ.

use std::path::Path;
use std::sync::Arc;

use bincode::Options;
use serde::{Deserialize, Serialize};

use crate::geometry::TubeGeometry;
use crate::tube::TubeMesh;

/// The header's first word and the layout's version: change the version with the layout.
const MAGIC: &str = "fsi-mesh 1";

/// The String constant under which a component publishes its mesh's hash, and what it says.
pub const HASH_VARIABLE: &str = "mesh.hash";
pub const HASH_DESCRIPTION: &str = "Hash of the mesh this FMU was packaged with (resources/geometry/); the master couples vectors on it only between FMUs of one mesh";

/// Keys of a scene's geometry table: in a component's config they are a mistake to explain.
const GEOMETRY_KEYS: [&str; 11] = ["radius", "length", "bend_radius", "centreline", "spline", "around", "rings", "along", "wall_layer", "ports", "regions"];

/// A named set of wall triangles (indices into `mesh.wall`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedFaces {
    pub name: String,
    pub triangles: Vec<usize>,
}

/// Where the outlet ports are on the wall, worked out once for a component.
#[derive(Debug, Clone, PartialEq)]
pub struct PortLayout {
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

/// One geometry of a scene, meshed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SharedMesh {
    /// The geometry's name in the scene (`[geometry.<name>]`).
    pub name: String,
    /// The geometry table it was made from, as TOML: where the mesh came from.
    pub source: String,
    pub mesh: TubeMesh,
    /// The outlet ports, in the geometry's order.
    pub ports: Vec<NamedFaces>,
    /// The wall regions, in the geometry's order: disjoint, and none holds a port triangle.
    pub regions: Vec<NamedFaces>,
    /// FNV-1a of the file's body, 16 hex digits (not part of the body).
    #[serde(skip)]
    pub hash: String,
}

/// FNV-1a, 64 bits: a fixed, documented function, so that a hash is the same from every build.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

impl SharedMesh {
    /// Mesh `geometry` (the table `source` of the scene's `[geometry.<name>]`).
    pub fn build(name: &str, source: &str, geometry: &TubeGeometry) -> Result<SharedMesh, String> {
        let mesh = geometry.mesh()?;
        let mut ports = Vec::new();
        for (p, triangles) in geometry.ports.iter().zip(geometry.port_triangles(&mesh)) {
            if triangles.is_empty() {
                return Err(format!("port '{}' holds no wall triangle: make its radius larger than the wall's cells", p.name));
            }
            ports.push(NamedFaces { name: p.name.clone(), triangles });
        }
        // Each wall triangle outside the ports goes to the last region that holds its centroid
        // (arc length, and angle as the mean direction of its nodes').
        let in_port: std::collections::HashSet<usize> = ports.iter().flat_map(|p| p.triangles.iter().copied()).collect();
        let mut regions: Vec<NamedFaces> = geometry.regions.iter().map(|r| NamedFaces { name: r.name.clone(), triangles: Vec::new() }).collect();
        for (t, tri) in mesh.wall_surface().iter().enumerate().filter(|(t, _)| !in_port.contains(t)) {
            let coordinates = tri.map(|i| mesh.wall_coordinates[i]);
            let s = coordinates.iter().map(|c| c.0).sum::<f64>() / 3.0;
            let (cos, sin) = coordinates.iter().fold((0.0, 0.0), |(c, s), x| (c + x.1.cos(), s + x.1.sin()));
            let angle = sin.atan2(cos).rem_euclid(2.0 * std::f64::consts::PI).to_degrees();
            if let Some(k) = geometry.regions.iter().rposition(|r| r.holds(s, angle)) {
                regions[k].triangles.push(t);
            }
        }
        if let Some(r) = regions.iter().find(|r| r.triangles.is_empty()) {
            return Err(format!("region '{}' holds no wall triangle (later regions take precedence, ports are not wall)", r.name));
        }
        let mut shared = SharedMesh { name: name.to_string(), source: source.to_string(), mesh, ports, regions, hash: String::new() };
        shared.check()?;
        shared.hash = format!("{:016x}", fnv1a(&shared.body()));
        Ok(shared)
    }

    /// The default tube (`TubeGeometry::default()`), for a component packaged without a scene.
    pub fn default_tube() -> SharedMesh {
        SharedMesh::build("tube", "", &TubeGeometry::default()).expect("the default geometry is valid")
    }

    fn body(&self) -> Vec<u8> {
        bincode::DefaultOptions::new().serialize(self).expect("a mesh serializes")
    }

    /// The file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let body = self.body();
        let mut bytes = format!("{MAGIC} {:016x}\n", fnv1a(&body)).into_bytes();
        bytes.extend(body);
        bytes
    }

    /// Read the bytes of a mesh file; `what` names it in errors.
    pub fn from_bytes(bytes: &[u8], what: &str) -> Result<SharedMesh, String> {
        let newline = bytes.iter().take(64).position(|&b| b == b'\n');
        let header = newline.and_then(|n| std::str::from_utf8(&bytes[..n]).ok()).unwrap_or("");
        let Some(hash) = header.strip_prefix(MAGIC).map(str::trim).filter(|h| h.len() == 16) else {
            return Err(format!("{what}: not a mesh file of this version (its first line is not '{MAGIC} <16 hex digits>'); package the scene again with `cargo xtask run`"));
        };
        let body = &bytes[newline.unwrap() + 1..];
        let actual = format!("{:016x}", fnv1a(body));
        if actual != hash {
            return Err(format!("{what}: its contents do not match its hash ({actual} against {hash} in its header): the file is truncated or was altered; package the scene again"));
        }
        let mut shared: SharedMesh =
            bincode::DefaultOptions::new().with_limit(body.len() as u64).deserialize(body).map_err(|e| format!("{what}: cannot read the mesh: {e}"))?;
        shared.check().map_err(|e| format!("{what}: {e}"))?;
        shared.hash = actual;
        Ok(shared)
    }

    /// Read a mesh file.
    pub fn read(path: &Path) -> Result<SharedMesh, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read the mesh file {}: {e}", path.display()))?;
        SharedMesh::from_bytes(&bytes, &path.display().to_string())
    }

    /// Every index in range and the swept tube's numbering (which probes, sections and rings
    /// rely on), so that components may index freely: a file written by hand, or by another
    /// layout under this version, is an error here rather than a panic in a component.
    fn check(&self) -> Result<(), String> {
        let (m, s) = (&self.mesh, &self.mesh.spec);
        if s.around < 3 || s.rings < 1 || s.along < 1 {
            return Err(format!("its tube has around = {}, rings = {}, along = {} (at least 3, 1 and 1)", s.around, s.rings, s.along));
        }
        let per_slice = s.rings.checked_mul(s.around).and_then(|r| r.checked_add(1));
        let count = per_slice.and_then(|p| p.checked_mul(s.along + 1));
        if count != Some(m.nodes.len()) || m.slices.len() != s.along + 1 || Some(m.wall_nodes.len()) != s.around.checked_mul(s.along + 1) || m.wall_coordinates.len() != m.wall_nodes.len() {
            return Err(format!("the mesh's counts disagree with its tube ({} nodes, {} slices, {} wall nodes for {:?})", m.nodes.len(), m.slices.len(), m.wall_nodes.len(), s));
        }
        let (n, per_slice) = (m.nodes.len(), per_slice.expect("checked"));
        if let Some(i) = m.tets.iter().flatten().chain(m.inlet.iter().flatten()).chain(m.outlet.iter().flatten()).chain(m.wall.iter().flatten()).copied().find(|&i| i >= n) {
            return Err(format!("node {i} is referred to, but the mesh has {n} nodes"));
        }
        for (j, &i) in m.wall_nodes.iter().enumerate() {
            let swept = (j / s.around) * per_slice + 1 + (s.rings - 1) * s.around + j % s.around;
            if i != swept {
                return Err(format!("wall node {j} is node {i}, not node {swept} of the swept tube's numbering"));
            }
        }
        let mut on_wall = vec![false; n];
        m.wall_nodes.iter().for_each(|&i| on_wall[i] = true);
        if let Some(t) = m.wall.iter().position(|t| t.iter().any(|&i| !on_wall[i])) {
            return Err(format!("wall triangle {t} has a node that is not a wall node"));
        }
        if m.inlet.iter().flatten().any(|&i| i >= per_slice) || m.outlet.iter().flatten().any(|&i| i < s.along * per_slice) {
            return Err("the inlet and outlet triangles are not on the first and last sections".into());
        }
        let mut owner = vec![None; m.wall.len()];
        for (k, faces) in self.ports.iter().chain(&self.regions).enumerate() {
            if faces.triangles.is_empty() {
                return Err(format!("'{}' holds no wall triangle", faces.name));
            }
            for &t in &faces.triangles {
                match owner.get(t) {
                    None => return Err(format!("'{}' names wall triangle {t}, beyond the {} there are", faces.name, m.wall.len())),
                    Some(Some(other)) => {
                        let other = self.ports.iter().chain(&self.regions).nth(*other).map_or("", |f| f.name.as_str());
                        return Err(format!("wall triangle {t} is in '{}' and in '{other}': ports and regions may not overlap (move or shrink the ports)", faces.name));
                    }
                    _ => owner[t] = Some(k),
                }
            }
        }
        Ok(())
    }

    /// Per wall triangle (index into `mesh.wall`), the region that holds it.
    pub fn region_of_triangles(&self) -> Vec<Option<usize>> {
        let mut owner = vec![None; self.mesh.wall.len()];
        for (k, r) in self.regions.iter().enumerate() {
            r.triangles.iter().for_each(|&t| owner[t] = Some(k));
        }
        owner
    }

    /// The outlet ports on the wall.
    pub fn port_layout(&self) -> PortLayout {
        let mesh = &self.mesh;
        let mut in_port = vec![false; mesh.wall.len()];
        self.ports.iter().flat_map(|p| &p.triangles).for_each(|&t| in_port[t] = true);
        let mut interior = vec![true; mesh.wall_nodes.len()];
        for (t, tri) in mesh.wall_surface().iter().enumerate() {
            if !in_port[t] {
                tri.iter().for_each(|&i| interior[i] = false);
            }
        }
        PortLayout { in_port, interior }
    }

    /// A probe position's error when it is off the centreline.
    pub fn check_probes(&self, probes: &[f64]) -> Result<(), String> {
        let length = self.mesh.length();
        match probes.iter().find(|s| !(0.0..=length + 1e-9).contains(*s)) {
            Some(s) => Err(format!("probe at s = {s} is outside the tube [0, {length}] of geometry '{}'", self.name)),
            None => Ok(()),
        }
    }
}

/// Whether `path` is relative and stays below its folder: how a config names a file that its
/// FMU ships under resources/.
pub fn is_below(path: &Path) -> bool {
    !path.is_absolute() && path.components().all(|c| matches!(c, std::path::Component::Normal(_) | std::path::Component::CurDir))
}

/// The mesh a component's config names (`mesh = "<file>"`, a path below `dir`: the FMU's
/// resources/, or the scene's package folder when it is packaged), or the default tube when
/// it names none.
fn read_named(file: Option<&str>, dir: Option<&Path>) -> Result<Arc<SharedMesh>, String> {
    let Some(file) = file else { return Ok(Arc::new(SharedMesh::default_tube())) };
    if !is_below(Path::new(file)) {
        return Err(format!("mesh = '{file}' must be a relative path below the FMU's resources/"));
    }
    let dir = dir.ok_or_else(|| format!("the mesh file '{file}' cannot be found: the FMU was given no resource location"))?;
    SharedMesh::read(&dir.join(file)).map(Arc::new)
}

/// A 3D component's config: `mesh = "<file>"` (the scene geometry's mesh; the default tube
/// without it), `probes` (arc lengths, cm) and the component's own keys `K`.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshConfig<K> {
    pub shared: Arc<SharedMesh>,
    /// The mesh file's path below the resource folder (None: the default tube).
    pub file: Option<String>,
    pub probes: Vec<f64>,
    pub keys: K,
}

impl<K: serde::de::DeserializeOwned + Default> MeshConfig<K> {
    /// Read a config's text, and the mesh file it names from `dir`.
    pub fn load(text: &str, dir: Option<&Path>) -> Result<MeshConfig<K>, String> {
        let table: toml::Table = toml::from_str(text).map_err(|e| format!("config.toml: {}", e.to_string().trim()))?;
        MeshConfig::from_table(table, dir)
    }

    fn from_table(mut table: toml::Table, dir: Option<&Path>) -> Result<MeshConfig<K>, String> {
        let (file, probes) = take_mesh_keys(&mut table).map_err(|e| format!("config.toml: {e}"))?;
        let keys = K::deserialize(table).map_err(|e| format!("config.toml: {} (or geometry, mesh, probes)", e.to_string().trim()))?;
        let shared = read_named(file.as_deref(), dir)?;
        shared.check_probes(&probes)?;
        Ok(MeshConfig { shared, file, probes, keys })
    }

    /// What packaging puts into resources/: the mesh file under the path the config names, and
    /// `wall-mesh.vtu`, the wall in its node order for tools outside the project (ParaView, a
    /// Python script driving the FMU); the components read only the mesh file.
    pub fn resources(&self) -> Vec<(String, Vec<u8>)> {
        let mut files: Vec<(String, Vec<u8>)> = self.file.iter().map(|f| (f.clone(), self.shared.to_bytes())).collect();
        files.push(("wall-mesh.vtu".into(), crate::vtu::wall_mesh(&self.shared.mesh).into_bytes()));
        files
    }
}

fn take_mesh_keys(table: &mut toml::Table) -> Result<(Option<String>, Vec<f64>), String> {
    if let Some(key) = GEOMETRY_KEYS.iter().find(|k| table.contains_key(**k)) {
        return Err(format!("{key} is a key of the scene's [geometry.<name>] table, which the config names (geometry = \"<name>\"; --set geometry.<name>.{key}=...)"));
    }
    // What the scene's geometry was when the mesh was made, kept by packaging for the
    // master's check that a package is current; the mesh file is what counts.
    match table.remove("geometry") {
        None | Some(toml::Value::Table(_)) => {}
        Some(v) => return Err(format!("geometry = {v}: a packaged config holds the geometry's table (package the scene with `cargo xtask run`)")),
    }
    let file = match table.remove("mesh") {
        Some(toml::Value::String(f)) => Some(f),
        Some(v) => return Err(format!("mesh = {v}: must be the mesh file's path (a string)")),
        None => None,
    };
    let probes = match table.remove("probes") {
        Some(v) => Vec::<f64>::deserialize(v).map_err(|e| format!("probes: {} (arc lengths in cm)", e.to_string().trim()))?,
        None => Vec::new(),
    };
    Ok((file, probes))
}

impl<K: Default> Default for MeshConfig<K> {
    fn default() -> Self {
        MeshConfig { shared: Arc::new(SharedMesh::default_tube()), file: None, probes: Vec::new(), keys: K::default() }
    }
}

/// Configs are read by [`MeshConfig::load`], with the folder of the mesh file; through serde
/// there is none, so only a config that names no mesh file reads (on the default tube).
impl<'de, K: serde::de::DeserializeOwned + Default> Deserialize<'de> for MeshConfig<K> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        MeshConfig::from_table(toml::Table::deserialize(d)?, None).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mesh_file_reads_back_the_same_and_refuses_a_changed_one() {
        let text = "radius = 1.25\nlength = 10.0\naround = 12\nrings = 2\nalong = 20\nports = [{ name = \"branch\", s = 5.0, angle = 180.0, radius = 0.6 }]";
        let g: TubeGeometry = toml::from_str(text).unwrap();
        let shared = SharedMesh::build("vessel", text, &g).unwrap();
        let bytes = shared.to_bytes();
        let back = SharedMesh::from_bytes(&bytes, "vessel.mesh").unwrap();
        assert_eq!(back, shared);
        assert_eq!(back.hash.len(), 16);
        // FNV-1a's published test vectors: the empty string and "a".
        assert_eq!((fnv1a(b""), fnv1a(b"a")), (0xcbf29ce484222325, 0xaf63dc4c8601ec8c));
        // Another radius, the same node count: another hash.
        let wider: TubeGeometry = toml::from_str(&text.replace("radius = 1.25", "radius = 1.3")).unwrap();
        let other = SharedMesh::build("vessel", text, &wider).unwrap();
        assert_eq!(other.mesh.nodes.len(), shared.mesh.nodes.len());
        assert_ne!(other.hash, shared.hash);
        // One byte changed, cut short, or not a mesh file at all.
        let mut changed = bytes.clone();
        let last = changed.len() - 1;
        changed[last] ^= 1;
        let e = SharedMesh::from_bytes(&changed, "vessel.mesh").unwrap_err();
        assert!(e.contains("vessel.mesh: its contents do not match its hash"), "{e}");
        let e = SharedMesh::from_bytes(&bytes[..bytes.len() / 2], "vessel.mesh").unwrap_err();
        assert!(e.contains("truncated"), "{e}");
        let e = SharedMesh::from_bytes(b"solid cube\nfacet normal", "cube.stl").unwrap_err();
        assert!(e.contains("cube.stl: not a mesh file of this version"), "{e}");
        let e = read_named(Some("vessel.mesh"), Some(Path::new("/nonexistent"))).unwrap_err();
        assert!(e.contains("cannot read the mesh file /nonexistent/vessel.mesh"), "{e}");
        assert!(read_named(Some("../vessel.mesh"), Some(Path::new("/tmp"))).unwrap_err().contains("must be a relative path below"));
        assert!(read_named(Some("vessel.mesh"), None).unwrap_err().contains("no resource location"));
        assert_eq!(read_named(None, None).unwrap().mesh.nodes.len(), 41 * 65);
        // A body whose hash is right but whose indices are not (a file written by hand).
        let mut broken = shared.clone();
        broken.mesh.tets[0][0] = broken.mesh.nodes.len();
        let e = SharedMesh::from_bytes(&broken.to_bytes(), "hand.mesh").unwrap_err();
        assert!(e.contains("hand.mesh: node") && e.contains("is referred to"), "{e}");
        let mut renumbered = shared.clone();
        renumbered.mesh.wall_nodes.swap(0, 1);
        let e = SharedMesh::from_bytes(&renumbered.to_bytes(), "hand.mesh").unwrap_err();
        assert!(e.contains("wall node 0 is node 14, not node 13 of the swept tube's numbering"), "{e}");
        let mut overlapping = shared.clone();
        overlapping.regions.push(NamedFaces { name: "back".into(), triangles: vec![shared.ports[0].triangles[0]] });
        let e = SharedMesh::from_bytes(&overlapping.to_bytes(), "hand.mesh").unwrap_err();
        assert!(e.contains("is in 'back' and in 'branch': ports and regions may not overlap"), "{e}");
        // A geometry key in a component's config says where it belongs now.
        let e = MeshConfig::<()>::load("around = 24", None).unwrap_err();
        assert!(e.contains("around is a key of the scene's [geometry.<name>] table"), "{e}");
    }

    #[test]
    fn a_port_takes_the_wall_triangles_around_its_centre_and_frees_the_nodes_inside() {
        let text = "radius = 1.25\nlength = 10.0\naround = 12\nrings = 2\nalong = 20\nports = [{ name = \"branch\", s = 5.0, angle = 180.0, radius = 0.6 }]";
        let g: TubeGeometry = toml::from_str(text).unwrap();
        let shared = SharedMesh::build("vessel", text, &g).unwrap();
        let (m, layout) = (&shared.mesh, shared.port_layout());
        let ports: Vec<&Vec<usize>> = shared.ports.iter().map(|p| &p.triangles).collect();
        // The triangles that meet at the wall node (slice 10, angle 180°) have their centroids
        // within 0.6 cm of it; those of the next ring out do not (measured: 8 triangles).
        let centre = 10 * 12 + 6;
        let touching: Vec<usize> = m.wall_surface().iter().enumerate().filter(|(_, t)| t.contains(&centre)).map(|(i, _)| i).collect();
        assert!(touching.iter().all(|t| ports[0].contains(t)), "{:?} against {touching:?}", ports[0]);
        assert_eq!(ports[0].len(), 8, "{:?}", ports[0]);
        assert_eq!(layout.interior_nodes(), vec![centre]);
        let small: TubeGeometry = toml::from_str(&text.replace("radius = 0.6", "radius = 0.01")).unwrap();
        let e = SharedMesh::build("vessel", text, &small).unwrap_err();
        assert!(e.contains("holds no wall triangle"), "{e}");
        assert!(shared.check_probes(&[0.0, 10.0]).is_ok());
        // Regions: the later takes its triangles from the earlier; the port's are neither's.
        let regions = "\nregions = [{ name = \"all\", from = 0.0, to = 10.0 }, { name = \"back\", from = 2.5, to = 7.5, angle_from = 150.0, angle_to = 210.0 }]";
        let g: TubeGeometry = toml::from_str(&format!("{text}{regions}")).unwrap();
        let with = SharedMesh::build("vessel", text, &g).unwrap();
        let owner = with.region_of_triangles();
        assert!(ports[0].iter().all(|&t| owner[t].is_none()));
        assert_eq!(with.regions[0].triangles.len() + with.regions[1].triangles.len() + ports[0].len(), m.wall.len());
        // 10 of the 20 cells along and 2 of the 12 around (centroid angles 165° and 195°), two
        // triangles each, less the port's 8.
        assert_eq!(with.regions[1].triangles.len(), 10 * 2 * 2 - 8);
        let g: TubeGeometry = toml::from_str(&format!("{text}{}", regions.replace("from = 0.0, to = 10.0", "from = 4.9, to = 5.1"))).unwrap();
        let e = SharedMesh::build("vessel", text, &g).unwrap_err();
        assert!(e.contains("region 'all' holds no wall triangle"), "{e}");
        let e = shared.check_probes(&[10.5]).unwrap_err();
        assert!(e.contains("probe at s = 10.5 is outside the tube [0, 10] of geometry 'vessel'"), "{e}");
    }
}
