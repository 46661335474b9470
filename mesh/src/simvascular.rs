//! SimVascular's `mesh-complete` folder: the volume `mesh-complete.mesh.vtu` (tetrahedra, with
//! the point array `GlobalNodeID`) and one face file per model face in `mesh-surfaces/`
//! (`<face>.vtp`: triangles whose points carry the volume's `GlobalNodeID`). Each face is a
//! named surface, by its file's stem ("cap_aorta", "wall_aorta").

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use crate::imported::TaggedMesh;
use crate::vtk_xml;

/// VTK's cell types: the tetrahedron and the triangle.
const VTK_TETRA: f64 = 10.0;
const VTK_TRIANGLE: f64 = 5.0;

fn read(path: &Path) -> Result<vtk_xml::XmlPiece, String> {
    let what = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {what}: {e}"))?;
    vtk_xml::read(&bytes, &what)
}

/// Read a `mesh-complete` folder: its volume `volume` (`mesh-complete.mesh.vtu` there unless
/// named), its faces from `mesh-surfaces/` beside it.
pub fn read_mesh_complete(volume_path: &Path) -> Result<TaggedMesh, String> {
    let dir = volume_path.parent().unwrap_or(Path::new("."));
    let volume_what = volume_path.display().to_string();
    let volume = read(&volume_path)?;
    let cells = volume.cells().map_err(|e| format!("{volume_what}: {e}"))?;
    if let Some(k) = (0..cells.len()).find(|&k| cells[k].len() != 4 || volume.types.get(k).is_some_and(|&t| t != VTK_TETRA)) {
        return Err(format!("{volume_what}: cell {k} is not a linear tetrahedron (VTK type {}); the project takes linear tetrahedra only", volume.types.get(k).copied().unwrap_or(f64::NAN)));
    }
    if cells.is_empty() {
        return Err(format!("{volume_what}: it has no cells"));
    }
    let n = volume.points.len();
    if let Some(k) = cells.iter().flatten().find(|&&i| i >= n) {
        return Err(format!("{volume_what}: a cell names point {k}, but there are {n}"));
    }
    let ids = volume.point_data.get("GlobalNodeID").ok_or_else(|| format!("{volume_what}: no GlobalNodeID point array (not a SimVascular mesh-complete volume)"))?;
    let position: HashMap<u64, usize> = ids.iter().enumerate().map(|(i, &id)| (id as u64, i)).collect();
    if position.len() != n {
        return Err(format!("{volume_what}: its GlobalNodeIDs are not all different"));
    }
    let faces_dir = dir.join("mesh-surfaces");
    let entries = std::fs::read_dir(&faces_dir).map_err(|e| format!("cannot read the face folder {}: {e}", faces_dir.display()))?;
    let mut files: Vec<std::path::PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().and_then(|e| e.to_str()) == Some("vtp")).collect();
    files.sort();
    let mut surfaces = BTreeMap::new();
    for file in files {
        let what = file.display().to_string();
        let face = read(&file)?;
        let ids = face.point_data.get("GlobalNodeID").ok_or_else(|| format!("{what}: no GlobalNodeID point array (not a SimVascular mesh-surfaces face)"))?;
        if ids.len() != face.points.len() {
            return Err(format!("{what}: {} GlobalNodeIDs for {} points", ids.len(), face.points.len()));
        }
        let mut triangles = Vec::new();
        for (k, cell) in face.cells().map_err(|e| format!("{what}: {e}"))?.iter().enumerate() {
            if cell.len() != 3 || face.types.get(k).is_some_and(|&t| t != VTK_TRIANGLE) {
                return Err(format!("{what}: face cell {k} has {} nodes; the project takes triangles only", cell.len()));
            }
            let mut t = [0; 3];
            for (j, &local) in cell.iter().enumerate() {
                let id = *ids.get(local).ok_or_else(|| format!("{what}: cell {k} names point {local}, but there are {}", ids.len()))? as u64;
                t[j] = *position.get(&id).ok_or_else(|| format!("{what}: GlobalNodeID {id} is not a node of {volume_what}"))?;
            }
            triangles.push(t);
        }
        let name = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        surfaces.insert(name, triangles);
    }
    if surfaces.is_empty() {
        return Err(format!("{}: no face files (<face>.vtp)", faces_dir.display()));
    }
    let tets = cells.into_iter().map(|c| [c[0], c[1], c[2], c[3]]).collect();
    TaggedMesh { nodes: volume.points, tets, surfaces, volumes: BTreeMap::new() }.oriented(&volume_what)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data")
    }

    fn build(text: &str, dir: &Path) -> Result<crate::shared::SharedMesh, String> {
        crate::shared::build_geometry("tube", &toml::from_str(text).unwrap(), dir)
    }

    #[test]
    fn a_mesh_complete_folder_reads_as_the_gmsh_file_it_was_made_from() {
        let sv = build("file = \"simvascular-tube/mesh-complete\"\nunits = \"cm\"", &data()).unwrap();
        let msh = build("file = \"gmsh-tube.msh\"\nunits = \"cm\"", &data()).unwrap();
        assert_eq!(sv.mesh, msh.mesh);
        // Named by the volume file as well.
        let by_file = build("file = \"simvascular-tube/mesh-complete/mesh-complete.mesh.vtu\"\nunits = \"cm\"", &data()).unwrap();
        assert_eq!(by_file.mesh, msh.mesh);
    }

    #[test]
    fn a_damaged_mesh_complete_folder_says_which_file_and_what() {
        let good = data().join("simvascular-tube/mesh-complete");
        let dir = std::env::temp_dir().join(format!("fsi-simvascular-{}", std::process::id()));
        let fresh = || {
            std::fs::remove_dir_all(&dir).ok();
            std::fs::create_dir_all(dir.join("mesh-surfaces")).unwrap();
            for f in ["mesh-complete.mesh.vtu", "mesh-surfaces/inlet.vtp", "mesh-surfaces/outlet.vtp", "mesh-surfaces/wall.vtp"] {
                std::fs::copy(good.join(f), dir.join(f)).unwrap();
            }
        };
        let table = format!("file = \"{}\"\nunits = \"cm\"", dir.display());
        let error = || build(&table, Path::new(".")).unwrap_err();
        fresh();
        std::fs::remove_file(dir.join("mesh-surfaces/outlet.vtp")).unwrap();
        let e = error();
        assert!(e.contains("no surface 'outlet' (its named surfaces: inlet, wall)"), "{e}");
        fresh();
        let text = std::fs::read(dir.join("mesh-surfaces/wall.vtp")).unwrap();
        let renamed = String::from_utf8_lossy(&text[..400]).replace("GlobalNodeID", "GlobalNodeIX");
        std::fs::write(dir.join("mesh-surfaces/wall.vtp"), [renamed.as_bytes(), &text[400..]].concat()).unwrap();
        let e = error();
        assert!(e.contains("wall.vtp: no GlobalNodeID point array"), "{e}");
        fresh();
        let volume = std::fs::read(dir.join("mesh-complete.mesh.vtu")).unwrap();
        std::fs::write(dir.join("mesh-complete.mesh.vtu"), &volume[..volume.len() * 2 / 3]).unwrap();
        let e = error();
        assert!(e.contains("mesh-complete.mesh.vtu: data array"), "{e}");
        fresh();
        std::fs::remove_file(dir.join("mesh-complete.mesh.vtu")).unwrap();
        let e = error();
        assert!(e.contains("cannot read") && e.contains("mesh-complete.mesh.vtu"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
