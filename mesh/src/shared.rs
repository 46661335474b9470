//! A scene's geometry, meshed once when the scene is packaged and shipped as one file to every
//! component that names it (`resources/geometry/<name>.mesh`). Fluid and wall then stand on
//! the same nodes because they read the same bytes, not because two configs agree.
//!
//! The file is one header line, `fsi-mesh 2 <hash>`, then the mesh (`VesselMesh`), its outlet
//! ports (wall triangles, or faces of their own at a branch's end) and its wall regions in
//! bincode (variable-length integers). The hash is FNV-1a
//! (64 bits) of the bytes after the header, as 16 hex digits. It is an identity, not a
//! signature: it tells two meshes apart, and a truncated or altered file from the one packaged.
//! A component publishes it as its string constant `mesh.hash`; the master refuses an
//! interface vector between two components whose hashes differ.

use std::path::Path;
use std::sync::Arc;

use bincode::Options;
use serde::{Deserialize, Serialize};

use crate::geometry::TubeGeometry;
use crate::vessel::VesselMesh;

/// The header's first word and the layout's version: change the version with the layout.
const MAGIC: &str = "fsi-mesh 2";

/// The String constant under which a component publishes its mesh's hash, and what it says.
pub const HASH_VARIABLE: &str = "mesh.hash";
pub const HASH_DESCRIPTION: &str = "Hash of the mesh this FMU was packaged with (resources/geometry/); the master couples vectors on it only between FMUs of one mesh";

/// Keys of a scene's geometry table: in a component's config they are a mistake to explain.
const GEOMETRY_KEYS: [&str; 16] = ["radius", "length", "bend_radius", "centreline", "spline", "around", "rings", "along", "wall_layer", "ports", "regions", "file", "units", "volume", "gmsh", "gmsh_args"];

/// A named set of wall triangles (indices into `mesh.wall`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedFaces {
    pub name: String,
    pub triangles: Vec<usize>,
}

/// Where an outlet port is: wall triangles (indices into `mesh.wall`) that are an outlet
/// instead of wall, a hole where a side branch leaves; or the end face of a branch vessel,
/// triangles of its own facing out of the blood.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum PortFaces {
    Wall(Vec<usize>),
    End(Vec<[usize; 3]>),
}

/// An outlet port: a name, and where it is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Port {
    pub name: String,
    pub faces: PortFaces,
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
    pub mesh: VesselMesh,
    /// The outlet ports, in the geometry's order.
    pub ports: Vec<Port>,
    /// The wall regions, in the geometry's order: disjoint, and none holds a port triangle.
    pub regions: Vec<NamedFaces>,
    /// FNV-1a of the file's body, 16 hex digits (not part of the body).
    #[serde(skip)]
    pub hash: String,
}

/// FNV-1a, 64 bits: a fixed, documented function, so that a hash is the same from every build.
pub fn fnv1a(bytes: &[u8]) -> u64 {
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
            ports.push(Port { name: p.name.clone(), faces: PortFaces::Wall(triangles) });
        }
        // Each wall triangle outside the ports goes to the last region that holds its centroid
        // (arc length, and angle as the mean direction of its nodes').
        let in_port: std::collections::HashSet<usize> = ports.iter().flat_map(|p| p.wall_triangles().iter().copied()).collect();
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
        SharedMesh::new(name, source, mesh.vessel(), ports, regions)
    }

    /// The shared mesh of `mesh` with its ports and regions, checked and hashed.
    pub fn new(name: &str, source: &str, mesh: VesselMesh, ports: Vec<Port>, regions: Vec<NamedFaces>) -> Result<SharedMesh, String> {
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

    /// The mesh's own checks (`VesselMesh::check`: indices, orientation, a closed boundary
    /// in parts), and ports and regions that do not overlap, so that components may index
    /// freely: a file written by hand is an error here rather than a panic in a component.
    fn check(&self) -> Result<(), String> {
        let m = &self.mesh;
        let ends: Vec<&[[usize; 3]]> = self.ports.iter().filter_map(|p| if let PortFaces::End(f) = &p.faces { Some(&f[..]) } else { None }).collect();
        m.check(&ends)?;
        let mut owner = vec![None; m.wall.len()];
        let wall_sets = self.ports.iter().map(|p| (&p.name, p.wall_triangles())).chain(self.regions.iter().map(|r| (&r.name, &r.triangles[..])));
        let names: Vec<&String> = wall_sets.clone().map(|(n, _)| n).collect();
        for (k, (name, triangles)) in wall_sets.enumerate() {
            if triangles.is_empty() && !matches!(self.ports.get(k).map(|p| &p.faces), Some(PortFaces::End(_))) {
                return Err(format!("'{name}' holds no wall triangle"));
            }
            for &t in triangles {
                match owner.get(t) {
                    None => return Err(format!("'{name}' names wall triangle {t}, beyond the {} there are", m.wall.len())),
                    Some(Some(other)) => {
                        let other: &String = names[*other];
                        return Err(format!("wall triangle {t} is in '{name}' and in '{other}': ports and regions may not overlap (move or shrink the ports)"));
                    }
                    _ => owner[t] = Some(k),
                }
            }
        }
        if let Some(p) = self.ports.iter().find(|p| matches!(&p.faces, PortFaces::End(f) if f.is_empty())) {
            return Err(format!("port '{}' has no faces", p.name));
        }
        Ok(())
    }

    /// What the mesh is, in a line: node counts, element quality, and the area of each
    /// port and region (cm²).
    pub fn summary(&self) -> String {
        let m = &self.mesh;
        let area = |t: &[usize]| m.area(&t.iter().map(|&k| m.wall[k]).collect::<Vec<_>>());
        let ports: Vec<String> = (0..self.ports.len()).map(|k| format!("{} {:.3}", self.ports[k].name, m.area(&self.port_triangles(k)))).collect();
        let regions: Vec<String> = self.regions.iter().map(|r| format!("{} {:.2}", r.name, area(&r.triangles))).collect();
        format!(
            "{} nodes, {} wall nodes, {} stations; {}; inlet {:.3} cm², outlet {:.3}, ports: {}; wall {:.2} cm², regions: {}",
            m.nodes.len(),
            m.wall_nodes.len(),
            m.stations.len(),
            crate::quality::quality(&m.nodes, &m.tets),
            m.area(&m.inlet),
            m.area(&m.outlet),
            if ports.is_empty() { "none".into() } else { ports.join(", ") },
            m.area(&m.wall),
            if regions.is_empty() { "none".into() } else { regions.join(", ") },
        )
    }

    /// The triangles of port k (mesh numbering, facing out of the blood): its traction
    /// boundary.
    pub fn port_triangles(&self, k: usize) -> Vec<[usize; 3]> {
        match &self.ports[k].faces {
            PortFaces::Wall(t) => t.iter().map(|&t| self.mesh.wall[t]).collect(),
            PortFaces::End(f) => f.clone(),
        }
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
        self.ports.iter().flat_map(|p| p.wall_triangles()).for_each(|&t| in_port[t] = true);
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
        if !probes.is_empty() && self.mesh.stations.is_empty() {
            return Err(format!("probes are arc lengths along a centreline, and geometry '{}' has none (give its centreline)", self.name));
        }
        let length = self.mesh.length();
        match probes.iter().find(|s| !(0.0..=length + 1e-9).contains(*s)) {
            Some(s) => Err(format!("probe at s = {s} is outside the tube [0, {length}] of geometry '{}'", self.name)),
            None => Ok(()),
        }
    }
}

/// Mesh a scene's geometry table (`[geometry.<name>]`): a mesh file (`file = "..."`, relative
/// to `base`, the scene's folder; `crate::imported`) or a swept tube (`TubeGeometry`).
pub fn build_geometry(name: &str, table: &toml::Table, base: &Path) -> Result<SharedMesh, String> {
    let source = toml::to_string(table).map_err(|e| e.to_string())?;
    if crate::imported::is_imported(table) {
        let g = crate::imported::FileGeometry::deserialize(table.clone()).map_err(|e| e.to_string().trim().to_string())?;
        crate::imported::import(name, &source, &g, base)
    } else {
        let g: TubeGeometry = toml::from_str(&source).map_err(|e| e.to_string().trim().to_string())?;
        SharedMesh::build(name, &source, &g)
    }
}

impl Port {
    /// Its wall triangles (none for a branch's end).
    pub fn wall_triangles(&self) -> &[usize] {
        match &self.faces {
            PortFaces::Wall(t) => t,
            PortFaces::End(_) => &[],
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
        // What an imported mesh could get wrong: a wall triangle turned inwards, one missing
        // (a hole in the boundary), an inverted tetrahedron.
        let mut turned = shared.clone();
        turned.mesh.wall[5].swap(1, 2);
        let e = SharedMesh::from_bytes(&turned.to_bytes(), "hand.mesh").unwrap_err();
        assert!(e.contains("hand.mesh: wall triangle 5") && e.contains("faces into the blood"), "{e}");
        let mut holed = shared.clone();
        holed.mesh.wall.pop();
        let e = SharedMesh::from_bytes(&holed.to_bytes(), "hand.mesh").unwrap_err();
        assert!(e.contains("1 boundary faces belong to no part"), "{e}");
        let mut inverted = shared.clone();
        inverted.mesh.tets[7].swap(0, 1);
        let e = SharedMesh::from_bytes(&inverted.to_bytes(), "hand.mesh").unwrap_err();
        assert!(e.contains("tetrahedron 7") && e.contains("is inverted or flat"), "{e}");
        let mut overlapping = shared.clone();
        overlapping.regions.push(NamedFaces { name: "back".into(), triangles: vec![shared.ports[0].wall_triangles()[0]] });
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
        let ports: Vec<&[usize]> = shared.ports.iter().map(|p| p.wall_triangles()).collect();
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
