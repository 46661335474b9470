//! Meshes from Gmsh: `.msh` version 4.1, ASCII or binary, read by the `mshio` crate. The
//! physical groups' names, which mshio skips, are read here from `$PhysicalNames` (an ASCII
//! section in both forms). Only linear elements are taken: tetrahedra, and the triangles of
//! named physical surfaces; lines and points are skipped, anything else is an error.

use std::collections::{BTreeMap, HashMap};

use crate::imported::TaggedMesh;

/// `(dimension, tag) → name` from the `$PhysicalNames` section.
fn physical_names(bytes: &[u8], what: &str) -> Result<HashMap<(i32, i32), String>, String> {
    let Some(start) = find(bytes, b"$PhysicalNames") else {
        return Err(format!("{what}: it has no named physical groups ($PhysicalNames); name the surfaces, e.g. Physical Surface(\"wall\") = {{...}} in Gmsh"));
    };
    let end = find(&bytes[start..], b"$EndPhysicalNames").ok_or_else(|| format!("{what}: $PhysicalNames has no $EndPhysicalNames"))? + start;
    let text = std::str::from_utf8(&bytes[start..end]).map_err(|_| format!("{what}: $PhysicalNames is not text"))?;
    let mut names = HashMap::new();
    for line in text.lines().skip(2) {
        let mut words = line.splitn(3, ' ');
        let (Some(dim), Some(tag), Some(name)) = (words.next(), words.next(), words.next()) else { continue };
        let (Ok(dim), Ok(tag)) = (dim.trim().parse(), tag.trim().parse()) else {
            return Err(format!("{what}: $PhysicalNames line '{line}' is not 'dimension tag \"name\"'"));
        };
        names.insert((dim, tag), name.trim().trim_matches('"').to_string());
    }
    Ok(names)
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

/// Read a `.msh` file's bytes (a triangle is in every named group its surface is in); `what`
/// names it in errors.
pub fn read_msh(bytes: &[u8], what: &str) -> Result<TaggedMesh, String> {
    if !bytes.starts_with(b"$MeshFormat") {
        return Err(format!("{what}: not a Gmsh .msh file (it does not start with $MeshFormat)"));
    }
    let version = bytes.split(|&b| b == b'\n').nth(1).and_then(|l| std::str::from_utf8(l).ok()).and_then(|l| l.split_whitespace().next()).unwrap_or("");
    if version != "4.1" {
        return Err(format!("{what}: .msh version {version}; save it as version 4.1 (gmsh -format msh41, or Mesh.MshFileVersion = 4.1)"));
    }
    let names = physical_names(bytes, what)?;
    let msh = mshio::parse_msh_bytes(bytes).map_err(|e| {
        let kinds: Vec<String> = e.filter_msh_errors().map(|(_, k)| k.to_string()).collect();
        format!("{what}: cannot read it as .msh 4.1: {}", if kinds.is_empty() { "malformed".to_string() } else { kinds.join("; ") })
    })?;
    let (Some(entities), Some(node_section), Some(elements)) = (&msh.data.entities, &msh.data.nodes, &msh.data.elements) else {
        return Err(format!("{what}: it lacks one of the $Entities, $Nodes and $Elements sections"));
    };
    // Physical groups of each surface entity, by name.
    let mut groups: HashMap<i32, Vec<String>> = HashMap::new();
    for s in &entities.surfaces {
        let named = s.physical_tags.iter().filter_map(|t| names.get(&(2, t.abs())).cloned());
        groups.entry(s.tag).or_default().extend(named);
    }
    let mut volume_groups: HashMap<i32, Vec<String>> = HashMap::new();
    for v in &entities.volumes {
        let named = v.physical_tags.iter().filter_map(|t| names.get(&(3, t.abs())).cloned());
        volume_groups.entry(v.tag).or_default().extend(named);
    }
    // Node tags to positions. mshio keeps a block's tags only when the section's tags are
    // sparse; dense tags run from the smallest in file order, as Gmsh writes them (a file
    // numbered otherwise shows up as inverted or flat elements in the checks below).
    let mut position: HashMap<u64, usize> = HashMap::new();
    let mut nodes = Vec::new();
    let mut next_tag = node_section.min_node_tag;
    for block in &node_section.node_blocks {
        let mut tags: Vec<(u64, usize)> = match &block.node_tags {
            Some(map) => map.iter().map(|(&t, &i)| (t, i)).collect(),
            None => (0..block.nodes.len()).map(|i| (next_tag + i as u64, i)).collect(),
        };
        tags.sort_unstable_by_key(|&(_, i)| i);
        next_tag += block.nodes.len() as u64;
        for (tag, i) in tags {
            let n = &block.nodes[i];
            if position.insert(tag, nodes.len()).is_some() {
                return Err(format!("{what}: node tag {tag} appears twice"));
            }
            nodes.push([n.x, n.y, n.z]);
        }
    }
    let index = |tag: u64| position.get(&tag).copied().ok_or_else(|| format!("{what}: an element names node {tag}, which $Nodes does not have"));
    let mut tets = Vec::new();
    let mut surfaces: BTreeMap<String, Vec<[usize; 3]>> = BTreeMap::new();
    let mut volumes: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for block in &elements.element_blocks {
        use mshio::ElementType as E;
        match (block.entity_dim, block.element_type) {
            (3, E::Tet4) => {
                for name in volume_groups.get(&block.entity_tag).into_iter().flatten() {
                    volumes.entry(name.clone()).or_default().extend(tets.len()..tets.len() + block.elements.len());
                }
                for e in &block.elements {
                    tets.push([index(e.nodes[0])?, index(e.nodes[1])?, index(e.nodes[2])?, index(e.nodes[3])?]);
                }
            }
            (2, E::Tri3) => {
                for name in groups.get(&block.entity_tag).into_iter().flatten() {
                    let faces = surfaces.entry(name.clone()).or_default();
                    for e in &block.elements {
                        faces.push([index(e.nodes[0])?, index(e.nodes[1])?, index(e.nodes[2])?]);
                    }
                }
            }
            (0 | 1, _) => {}
            (dim, kind) => {
                return Err(format!(
                    "{what}: elements of type {kind:?} on entity ({dim}, {}); the project takes linear tetrahedra and triangles only (Gmsh: Mesh.ElementOrder = 1, no recombination)",
                    block.entity_tag
                ))
            }
        }
    }
    if tets.is_empty() {
        return Err(format!("{what}: it has no tetrahedra (mesh the volume, gmsh -3; with physical groups Gmsh saves only their elements, so add a Physical Volume or set Mesh.SaveAll = 1)"));
    }
    TaggedMesh { nodes, tets, surfaces, volumes }.oriented(what)
}
