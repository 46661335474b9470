//! A scene geometry read from a mesh file (`file = "..."` in `[geometry.<name>]`): a Gmsh
//! `.msh` whose named physical surfaces, or a SimVascular `mesh-complete` folder whose face
//! files (`mesh-surfaces/<face>.vtp`), are the inlet, the outlet, the wall, the end faces of
//! branch outlets (ports) and, optionally, the wall's regions. An optional centreline gives
//! probes their sections and regions their arc-length and angle selectors.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use serde::Deserialize;

use crate::geometry::WallRegion;
use crate::shared::{NamedFaces, Port, PortFaces, SharedMesh};
use crate::tube::{norm, signed_volume, sub, Centreline, Point};
use crate::vessel::{boundary_faces, sorted, Station, VesselMesh};

/// The table of an imported geometry.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileGeometry {
    /// The mesh file, relative to the scene's folder.
    pub file: String,
    /// The file's length unit: "cm", "mm" or "m" (the project works in cm).
    pub units: String,
    #[serde(default = "default_inlet")]
    pub inlet: String,
    #[serde(default = "default_outlet")]
    pub outlet: String,
    /// The physical surfaces that make the wall.
    #[serde(default = "default_wall")]
    pub wall: Vec<String>,
    /// Outlets at branch ends: `{ name = "...", face = "<physical surface>" }`.
    #[serde(default)]
    pub ports: Vec<FacePort>,
    #[serde(default)]
    pub regions: Vec<FileRegion>,
    /// Points on the vessel's axis from the inlet's centre to the outlet's, in the file's units
    /// (arc lengths along it, of regions and probes, are in cm like everything else).
    #[serde(default)]
    pub centreline: Option<Vec<Point>>,
    #[serde(default)]
    pub spline: bool,
    /// The blood's volume, when the file has several (a Gmsh physical volume).
    #[serde(default)]
    pub volume: Option<String>,
    /// How the file was made when packaging made it (`cargo xtask` runs the script): kept
    /// in the table, and so in the mesh's source, but not read here.
    #[serde(default)]
    pub gmsh: Option<String>,
    #[serde(default)]
    pub gmsh_args: Vec<String>,
}

fn default_inlet() -> String {
    "inlet".into()
}
fn default_outlet() -> String {
    "outlet".into()
}
fn default_wall() -> Vec<String> {
    vec!["wall".into()]
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FacePort {
    pub name: String,
    pub face: String,
}

/// A wall region: physical surfaces of the file (`faces`, each part of the wall), or arc
/// lengths and angles along the centreline as for a swept tube. Later regions take
/// precedence.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileRegion {
    pub name: String,
    #[serde(default)]
    pub faces: Vec<String>,
    pub from: Option<f64>,
    pub to: Option<f64>,
    pub angle_from: Option<f64>,
    pub angle_to: Option<f64>,
}

/// What a mesh file holds for the project, whichever its format: nodes, tetrahedra, the
/// triangles of each named surface, and the tetrahedra (indices) of each named volume.
#[derive(Debug, Clone, PartialEq)]
pub struct TaggedMesh {
    pub nodes: Vec<Point>,
    pub tets: Vec<[usize; 4]>,
    pub surfaces: BTreeMap<String, Vec<[usize; 3]>>,
    pub volumes: BTreeMap<String, Vec<usize>>,
}

impl TaggedMesh {
    /// Gmsh's and VTK's tetrahedra are positively oriented; a file whose are all negative
    /// follows the other convention and is turned, a file with some of each is tangled.
    pub fn oriented(mut self, what: &str) -> Result<TaggedMesh, String> {
        let volumes: Vec<f64> = self.tets.iter().map(|t| signed_volume(&self.nodes, *t)).collect();
        if volumes.iter().all(|&v| v < 0.0) {
            self.tets.iter_mut().for_each(|t| t.swap(2, 3));
        } else if let Some(k) = volumes.iter().position(|&v| !(v > 0.0)) {
            return Err(format!("{what}: tetrahedron {k} (of {}) is inverted or flat (volume {:e}) while others are not; the mesh is tangled", self.tets.len(), volumes[k]));
        }
        Ok(self)
    }
}

/// Keys that make a geometry table an imported one.
pub fn is_imported(table: &toml::Table) -> bool {
    table.contains_key("file")
}

/// Read the geometry `g` (the table `source` of `[geometry.<name>]`), its file relative to
/// `base`, the scene's folder.
pub fn import(name: &str, source: &str, g: &FileGeometry, base: &Path) -> Result<SharedMesh, String> {
    let scale = match g.units.as_str() {
        "cm" => 1.0,
        "mm" => 0.1,
        "m" => 100.0,
        other => return Err(format!("units = '{other}': give the file's length unit, one of cm, mm, m")),
    };
    let path = base.join(&g.file);
    let what = path.display().to_string();
    if !path.exists() {
        return Err(format!("file = '{}': {what} does not exist", g.file));
    }
    let msh = if path.is_dir() || g.file.ends_with(".vtu") {
        crate::simvascular::read_mesh_complete(&if path.is_dir() { path.join("mesh-complete.mesh.vtu") } else { path.clone() })?
    } else if path.extension().and_then(|e| e.to_str()) == Some("msh") {
        let bytes = std::fs::read(&path).map_err(|e| format!("cannot read the mesh file {what}: {e}"))?;
        crate::gmsh::read_msh(&bytes, &what)?
    } else {
        return Err(format!("file = '{}': the project reads Gmsh .msh files (version 4.1) and SimVascular mesh-complete folders (or their mesh-complete.mesh.vtu)", g.file));
    };
    // The blood's tetrahedra: the named volume's, or all when the file has one volume.
    let tets: Vec<[usize; 4]> = match (&g.volume, msh.volumes.len()) {
        (Some(v), _) => {
            let known = msh.volumes.keys().cloned().collect::<Vec<_>>().join(", ");
            let chosen = msh.volumes.get(v).ok_or_else(|| format!("{what}: no volume '{v}' (its named volumes: {})", if known.is_empty() { "none".into() } else { known }))?;
            chosen.iter().map(|&k| msh.tets[k]).collect()
        }
        (None, 0 | 1) => msh.tets.clone(),
        (None, _) => return Err(format!("{what}: it has several volumes ({}); name the blood's, volume = \"<name>\"", msh.volumes.keys().cloned().collect::<Vec<_>>().join(", "))),
    };
    // Only the nodes of those tetrahedra, in their order.
    let mut renumber = vec![usize::MAX; msh.nodes.len()];
    let mut nodes = Vec::new();
    for i in tets.iter().flatten().copied().collect::<std::collections::BTreeSet<_>>() {
        renumber[i] = nodes.len();
        nodes.push(msh.nodes[i].map(|x| x * scale));
    }
    let tets: Vec<[usize; 4]> = tets.iter().map(|t| t.map(|i| renumber[i])).collect();
    // Each boundary face as its tetrahedron orients it: out of the blood.
    let outward = boundary_faces(&tets);
    let known = || msh.surfaces.keys().cloned().collect::<Vec<_>>().join(", ");
    let group = |surface: &str| -> Result<Vec<[usize; 3]>, String> {
        let faces = msh.surfaces.get(surface).ok_or_else(|| format!("{what}: no surface '{surface}' (its named surfaces: {})", known()))?;
        faces
            .iter()
            .map(|f| {
                let f = f.map(|i| renumber.get(i).copied().unwrap_or(usize::MAX));
                outward.get(&sorted(f)).copied().ok_or_else(|| format!("{what}: surface '{surface}' has a triangle that is not a boundary face of the tetrahedra"))
            })
            .collect()
    };
    let mut wall = Vec::new();
    let mut on_wall: HashMap<[usize; 3], usize> = HashMap::new();
    for surface in &g.wall {
        for f in group(surface)? {
            on_wall.entry(sorted(f)).or_insert_with(|| {
                wall.push(f);
                wall.len() - 1
            });
        }
    }
    let mut wall_nodes: Vec<usize> = wall.iter().flatten().copied().collect();
    wall_nodes.sort_unstable();
    wall_nodes.dedup();
    let mut mesh = VesselMesh { nodes, tets, inlet: group(&g.inlet)?, outlet: group(&g.outlet)?, wall, wall_nodes, stations: Vec::new() };
    if let Some(points) = &g.centreline {
        let points: Vec<Point> = points.iter().map(|p| p.map(|x| x * scale)).collect();
        if points.len() < 2 || points.windows(2).any(|w| w[0] == w[1]) {
            return Err("centreline: needs at least two points, no two consecutive ones equal".into());
        }
        let line = if g.spline { Centreline::spline(&points, 8) } else { Centreline { points } };
        mesh.stations = stations(&mesh, &line);
        // The centreline runs from the inlet to the outlet: probes at its ends report on
        // those faces.
        for (end, faces, st) in [("starts", &mesh.inlet, mesh.stations[0]), ("ends", &mesh.outlet, *mesh.stations.last().expect("two stations at least"))] {
            let c = mesh.centroid(faces);
            if norm(sub(c, st.centre)) > st.radius.max(1e-12) {
                let name = if end == "starts" { &g.inlet } else { &g.outlet };
                return Err(format!(
                    "centreline: it {end} at ({:.4}, {:.4}, {:.4}) cm, {:.4} cm from the centre of '{name}' ({:.4}, {:.4}, {:.4}); give it from the inlet to the outlet, in the file's units",
                    st.centre[0], st.centre[1], st.centre[2], norm(sub(c, st.centre)), c[0], c[1], c[2]
                ));
            }
        }
    }
    let ports = g.ports.iter().map(|p| Ok(Port { name: p.name.clone(), faces: PortFaces::End(group(&p.face)?) })).collect::<Result<Vec<_>, String>>()?;
    // Regions: each wall triangle to the last region that holds it.
    let mut owner: Vec<Option<usize>> = vec![None; mesh.wall.len()];
    for (k, r) in g.regions.iter().enumerate() {
        for surface in &r.faces {
            for f in group(surface)? {
                let t = on_wall.get(&sorted(f)).ok_or_else(|| format!("{what}: region '{}': surface '{surface}' is not part of the wall ({})", r.name, g.wall.join(", ")))?;
                owner[*t] = Some(k);
            }
        }
        match (r.from, r.to) {
            (Some(from), Some(to)) => {
                if mesh.stations.is_empty() {
                    return Err(format!("region '{}': from and to are arc lengths along a centreline, and the geometry has none (give centreline = [[x, y, z], ...])", r.name));
                }
                let selector = WallRegion { name: r.name.clone(), from, to, angle_from: r.angle_from, angle_to: r.angle_to };
                for (t, f) in mesh.wall.iter().enumerate() {
                    let c = mesh.centroid(&[*f]);
                    let (s, angle) = mesh.coordinates(c).expect("the mesh has stations");
                    if selector.holds(s, angle.to_degrees()) {
                        owner[t] = Some(k);
                    }
                }
            }
            (None, None) if r.faces.is_empty() => return Err(format!("region '{}': give faces = [\"<physical surface>\", ...], or from and to", r.name)),
            (None, None) => {}
            _ => return Err(format!("region '{}': give both from and to, or neither", r.name)),
        }
    }
    let mut regions: Vec<NamedFaces> = g.regions.iter().map(|r| NamedFaces { name: r.name.clone(), triangles: Vec::new() }).collect();
    owner.iter().enumerate().for_each(|(t, o)| o.iter().for_each(|&k| regions[k].triangles.push(t)));
    if let Some(r) = regions.iter().find(|r| r.triangles.is_empty()) {
        return Err(format!("region '{}' holds no wall triangle (later regions take precedence)", r.name));
    }
    SharedMesh::new(name, source, mesh, ports, regions).map_err(|e| format!("{what}: {e}"))
}

/// Stations along `line`, about one per wall node spacing, in rotation-minimizing frames;
/// each radius the median distance from the axis of the wall nodes nearest that station
/// (a median, so that a branch leaving near it does not widen it).
fn stations(mesh: &VesselMesh, line: &Centreline) -> Vec<Station> {
    let length = line.length();
    let spacing = (mesh.area(&mesh.wall) / mesh.wall_nodes.len() as f64).sqrt();
    let count = ((length / spacing).ceil() as usize).clamp(2, 4096);
    let mut stations: Vec<Station> = line.frames(count).into_iter().map(|(s, centre, tangent, normal)| Station { centre, tangent, normal, s, radius: 0.0 }).collect();
    let mut distances: Vec<Vec<f64>> = vec![Vec::new(); stations.len()];
    for x in mesh.wall_points() {
        let k = crate::vessel::nearest_centre(&stations, x).expect("stations");
        let r = sub(x, stations[k].centre);
        let along = crate::tube::dot(r, stations[k].tangent);
        distances[k].push((norm(r).powi(2) - along * along).max(0.0).sqrt());
    }
    for (st, d) in stations.iter_mut().zip(&mut distances) {
        if !d.is_empty() {
            d.sort_by(f64::total_cmp);
            st.radius = d[d.len() / 2];
        }
    }
    // A station with no wall node of its own takes its neighbour's radius.
    for k in 1..stations.len() {
        if stations[k].radius == 0.0 {
            stations[k].radius = stations[k - 1].radius;
        }
    }
    for k in (0..stations.len() - 1).rev() {
        if stations[k].radius == 0.0 {
            stations[k].radius = stations[k + 1].radius;
        }
    }
    stations
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data")
    }

    const TUBE: &str = "file = \"gmsh-tube.msh\"\nunits = \"cm\"\ncentreline = [[0.0, 0.0, 0.0], [0.0, 0.0, 5.0]]\n";

    fn import_text(text: &str, dir: &Path) -> Result<SharedMesh, String> {
        let table: toml::Table = toml::from_str(text).unwrap();
        crate::shared::build_geometry("tube", &table, dir)
    }

    #[test]
    fn a_gmsh_tube_reads_with_its_groups_rings_and_centreline() {
        let shared = import_text(TUBE, &data()).unwrap();
        let m = &shared.mesh;
        assert_eq!(m.nodes.len(), 709);
        // The faceted cylinder (about 16 facets around): volume and wall area just under π R² L
        // and 2π R L.
        let (volume, area) = (std::f64::consts::PI * 0.25 * 5.0, 2.0 * std::f64::consts::PI * 0.5 * 5.0);
        assert!(m.volume() < volume && m.volume() > 0.97 * volume, "{}", m.volume());
        assert!(m.area(&m.wall) < area && m.area(&m.wall) > 0.97 * area, "{}", m.area(&m.wall));
        let (inlet, others) = m.wall_rings().unwrap();
        assert_eq!(others.len(), 1);
        assert!(inlet.iter().all(|&i| m.nodes[m.wall_nodes[i]][2].abs() < 1e-12));
        // Stations about a wall spacing apart, each radius the tube's to the facets' depth.
        assert!(m.stations.len() > 20 && m.stations.iter().all(|s| (s.radius - 0.5).abs() < 0.01), "{:?}", m.stations.iter().map(|s| s.radius).collect::<Vec<_>>());
        let q = crate::quality::quality(&m.nodes, &m.tets);
        eprintln!("gmsh tube: {} nodes, {} tetrahedra, {} wall nodes, {} stations, {q:?}", m.nodes.len(), m.tets.len(), m.wall_nodes.len(), m.stations.len());
        assert!(q.min_dihedral_deg > 10.0, "{q:?}");
        // The same file in mm is a tube a tenth the size.
        let mm = import_text(&TUBE.replace("\"cm\"", "\"mm\""), &data()).unwrap();
        assert!((mm.mesh.volume() / m.volume() - 1e-3).abs() < 1e-12);
        // Regions from the centreline's arc length and angle.
        let regions = format!("{TUBE}regions = [{{ name = \"middle\", from = 1.0, to = 4.0 }}, {{ name = \"back\", from = 2.0, to = 3.0, angle_from = 150.0, angle_to = 210.0 }}]");
        let with = import_text(&regions, &data()).unwrap();
        let (middle, back) = (&with.regions[0].triangles, &with.regions[1].triangles);
        let share = |t: &[usize]| m.area(&t.iter().map(|&k| m.wall[k]).collect::<Vec<_>>()) / m.area(&m.wall);
        assert!((share(middle) + share(back) - 0.6).abs() < 0.03 && (share(back) - 0.2 / 6.0).abs() < 0.01, "{} {}", share(middle), share(back));
    }

    #[test]
    fn a_file_with_blood_and_tissue_takes_the_named_volume_and_quadratic_elements_are_refused() {
        // tests/data/gmsh-tube-tissue.msh: the tube in a 0.2 cm shell of tissue that shares its
        // wall (mesh/gmsh/tube.py --size 0.3 --tissue 0.2).
        let blood = import_text("file = \"gmsh-tube-tissue.msh\"\nunits = \"cm\"\nvolume = \"blood\"", &data()).unwrap();
        let m = &blood.mesh;
        assert_eq!((m.nodes.len(), m.tets.len(), m.wall_nodes.len()), (279, 823, 227));
        assert!((m.volume() / (std::f64::consts::PI * 0.25 * 5.0) - 1.0).abs() < 0.05, "{}", m.volume());
        let e = import_text("file = \"gmsh-tube-tissue.msh\"\nunits = \"cm\"", &data()).unwrap_err();
        assert!(e.contains("it has several volumes (blood, tissue); name the blood's, volume = \"<name>\""), "{e}");
        let e = import_text("file = \"gmsh-tube-tissue.msh\"\nunits = \"cm\"\nvolume = \"bone\"", &data()).unwrap_err();
        assert!(e.contains("no volume 'bone' (its named volumes: blood, tissue)"), "{e}");
        // tests/data/gmsh-tube-order2.msh (tube.py --size 0.6 --order 2).
        let e = import_text("file = \"gmsh-tube-order2.msh\"\nunits = \"cm\"", &data()).unwrap_err();
        assert!(e.contains("elements of type Tri6") && e.contains("the project takes linear tetrahedra and triangles only"), "{e}");
    }

    #[test]
    fn a_bad_mesh_file_or_table_says_what_and_where() {
        let good = std::fs::read_to_string(data().join("gmsh-tube.msh")).unwrap();
        let dir = std::env::temp_dir().join(format!("fsi-import-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let with = |text: &str, table: &str| {
            std::fs::write(dir.join("gmsh-tube.msh"), text).unwrap();
            import_text(table, &dir).unwrap_err()
        };
        let cases: Vec<(String, String, &str)> = vec![
            (good.replacen("4.1 0 8", "2.2 0 8", 1), TUBE.into(), ".msh version 2.2; save it as version 4.1"),
            (good.replacen("$PhysicalNames", "$Comments", 1).replacen("$EndPhysicalNames", "$EndComments", 1), TUBE.into(), "it has no named physical groups"),
            (good.replacen("\"wall\"", "\"walls\"", 1), TUBE.into(), "no surface 'wall' (its named surfaces: inlet, outlet, walls)"),
            (good[..good.len() / 2].to_string(), TUBE.into(), "cannot read it as .msh 4.1"),
            ("solid cube\n".into(), TUBE.into(), "not a Gmsh .msh file"),
            (good.clone(), TUBE.replace("\"cm\"", "\"inch\""), "units = 'inch': give the file's length unit, one of cm, mm, m"),
            (good.clone(), format!("{}outlet = \"inlet\"", TUBE.replace("centreline = [[0.0, 0.0, 0.0], [0.0, 0.0, 5.0]]\n", "")), "is in two parts"),
            (good.clone(), TUBE.replace("[[0.0, 0.0, 0.0], [0.0, 0.0, 5.0]]", "[[0.0, 0.0, 5.0], [0.0, 0.0, 0.0]]"), "centreline: it starts at (0.0000, 0.0000, 5.0000) cm, 5.0000 cm from the centre of 'inlet'"),
            (good.clone(), TUBE.replace("gmsh-tube.msh", "no-such.msh"), "no-such.msh does not exist"),
            (good.clone(), format!("{TUBE}regions = [{{ name = \"spine\", faces = [\"inlet\"] }}]"), "region 'spine': surface 'inlet' is not part of the wall (wall)"),
            (good.clone(), TUBE.replace("centreline = [[0.0, 0.0, 0.0], [0.0, 0.0, 5.0]]\n", "regions = [{ name = \"spine\", from = 1.0, to = 2.0 }]"), "the geometry has none"),
            (good.clone(), TUBE.replace("gmsh-tube.msh", &data().join("README.md").display().to_string()), "the project reads Gmsh .msh files"),
        ];
        // One tetrahedron's last two nodes swapped: the mesh is tangled.
        let lines: Vec<&str> = good.lines().collect();
        let block = lines.iter().position(|l| l.starts_with("3 1 4 ")).unwrap();
        let mut words: Vec<&str> = lines[block + 1].split_whitespace().collect();
        words.swap(3, 4);
        let tangled = [&lines[..=block], &[words.join(" ").as_str()], &lines[block + 2..]].concat().join("\n");
        let mut cases = cases;
        cases.push((tangled, TUBE.into(), "is inverted or flat (volume"));
        for (text, table, expected) in cases {
            let e = with(&text, &table);
            assert!(e.contains(expected), "expected '{expected}' in: {e}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
