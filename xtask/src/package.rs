//! Packaging: release cdylib + generated modelDescription + resources + documentation → .fmu.

use std::collections::HashMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{anyhow, Context, Result};
use fmi::describe::Component;
use zip::write::SimpleFileOptions;

use crate::{root, run, target_dir};

fn reference_path(c: &Component) -> PathBuf {
    root().join("lumped-fmu/reference").join(c.name).join("modelDescription.xml")
}

fn model_description_xml(c: &Component) -> Result<String> {
    Ok((c.model_description)("", None).map_err(|e| anyhow!("{}: {e}", c.name))?.to_xml())
}

/// The project's components, and the test components of `tests/` (packaged alike, so that
/// the master's tests can load them).
fn all_components() -> Vec<Component> {
    let mut all = lumped_fmu::components();
    all.extend(fluid_fmu::components());
    all.extend(solid_fmu::components());
    all.extend(tests::components());
    all
}

/// Build every component library in release mode, write target/fmu/<name>.fmu, and package
/// every scene's configured components.
pub fn package_all() -> Result<Vec<PathBuf>> {
    let mut written = package_components()?;
    // Components that scenes configure (mesh size, probes) are packaged per scene.
    let mut scenes: Vec<PathBuf> = fs::read_dir(root().join("scenes"))?.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "toml")).collect();
    scenes.sort();
    for scene in scenes {
        written.extend(package_scene(&scene, &[])?);
    }
    Ok(written)
}

/// Build every component library in release mode, then write target/fmu/<name>.fmu.
pub fn package_components() -> Result<Vec<PathBuf>> {
    let components = all_components();
    // Every library of the workspace, not `-p` per component: features are resolved over the
    // packages selected, so this is the feature set the tests and the master are built with,
    // and neither compiles the components, fmi or faer a second time.
    run(Command::new(env!("CARGO")).args(["build", "--release", "--workspace", "--lib"]))?;
    let out_dir = target_dir().join("fmu");
    fs::create_dir_all(&out_dir)?;
    components.iter().map(|c| package(c, "", None, &out_dir.join(format!("{}.fmu", c.name)))).collect()
}

/// Package the components a scene configures into target/fmu/scenes/<scene>/<component>.fmu,
/// after applying the `--set` overrides that touch a config or a geometry.
///
/// A config that names a scene geometry (`geometry = "<name>"`, a `[geometry.<name>]` table of
/// the scene) is packaged with that geometry's mesh, made here once for every component that
/// names it: written to target/fmu/scenes/<scene>/geometry/<name>.mesh, shipped in each FMU's
/// resources under that path, and named in its config as `mesh = "geometry/<name>.mesh"`
/// (with the geometry's table in place of its name).
pub fn package_scene(scene: &Path, overrides: &[String]) -> Result<Vec<PathBuf>> {
    let text = fs::read_to_string(scene).with_context(|| format!("reading {}", scene.display()))?;
    let mut doc: toml::Table = toml::from_str(&text).with_context(|| format!("{} is not valid TOML (`master check` says where)", scene.display()))?;
    for o in overrides {
        apply_override(&mut doc, o).with_context(|| scene.display().to_string())?;
    }
    let stem = scene.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let scene_dir = scene.parent().unwrap_or(Path::new("."));
    let dir = target_dir().join("fmu/scenes").join(&stem);
    let components = all_components();
    let geometries = doc.get("geometry").and_then(|g| g.as_table()).cloned().unwrap_or_default();
    let mut meshes: HashMap<String, String> = HashMap::new();
    let mut written = Vec::new();
    let Some(table) = doc.get("components").and_then(|c| c.as_table()) else { return Ok(written) };
    for (name, spec) in table {
        let Some(config) = spec.get("config") else { continue };
        let fmu = spec.get("fmu").and_then(|f| f.as_str()).ok_or_else(|| anyhow!("{}: component '{name}' has a config but no fmu = \"<project component>\"", scene.display()))?;
        let c = components.iter().find(|c| c.name == fmu).ok_or_else(|| {
            anyhow!("{}: component '{name}': no project component '{fmu}' (components: {})", scene.display(), components.iter().map(|c| c.name).collect::<Vec<_>>().join(", "))
        })?;
        let mut config = config.as_table().cloned().ok_or_else(|| anyhow!("{}: components.{name}.config must be a table", scene.display()))?;
        // Files a config names are below the scene's folder; a generated mesh is below the
        // scene's package folder, so a config that names a geometry names no other file.
        let mut files = scene_dir.to_path_buf();
        if let Some(geometry) = config.get("geometry").cloned() {
            let geometry = geometry.as_str().ok_or_else(|| anyhow!("{}: components.{name}.config.geometry must name a [geometry.<name>] table of the scene", scene.display()))?;
            let file = match meshes.get(geometry) {
                Some(file) => file.clone(),
                None => {
                    let file = write_mesh(&geometries, geometry, scene_dir, &dir).with_context(|| format!("{}: components.{name}.config", scene.display()))?;
                    meshes.insert(geometry.to_string(), file.clone());
                    file
                }
            };
            // The geometry's table stays in the config, named, beside the mesh made from it:
            // the master compares it with the scene's to tell a stale package (`packaged_form`
            // in master/src/bind.rs).
            let mut table = geometries.get(geometry).and_then(|g| g.as_table()).cloned().unwrap_or_default();
            table.insert("name".into(), toml::Value::String(geometry.to_string()));
            config.insert("geometry".into(), toml::Value::Table(table));
            config.insert("mesh".into(), toml::Value::String(file));
            files = dir.clone();
        }
        fs::create_dir_all(&dir)?;
        written.push(package(c, &toml::to_string(&config)?, Some(&files), &dir.join(format!("{name}.fmu"))).with_context(|| format!("{}: component '{name}'", scene.display()))?);
    }
    Ok(written)
}

/// An override `components.<c>.config.<key...>=v` or `geometry.<g>[.<key...>]=v` set in `doc`,
/// creating tables on the way as the master's `--set` does (others are the master's alone).
/// A geometry the scene does not have is an error: a misspelt name would leave the mesh as it
/// was.
fn apply_override(doc: &mut toml::Table, o: &str) -> Result<()> {
    let Some((key, value)) = o.split_once('=') else { return Ok(()) };
    // A dotted TOML key, as the master reads it (a quoted part may hold dots).
    let keys = toml_edit::Key::parse(key.trim()).map_err(|_| anyhow!("--set {o}: '{}' is not a dotted key; quote a part that holds dots or brackets", key.trim()))?;
    let parts: Vec<&str> = keys.iter().map(|k| k.get()).collect();
    let geometry = parts.len() >= 2 && parts[0] == "geometry";
    if !(geometry || (parts.len() >= 4 && parts[0] == "components" && parts[2] == "config")) {
        return Ok(());
    }
    if geometry && doc.get("geometry").and_then(|g| g.get(parts[1])).is_none() {
        let known: Vec<String> = doc.get("geometry").and_then(|g| g.as_table()).map(|g| g.keys().cloned().collect()).unwrap_or_default();
        return Err(anyhow!("--set {o}: the scene has no [geometry.{}] (its geometries: {})", parts[1], if known.is_empty() { "none".into() } else { known.join(", ") }));
    }
    let value: toml::Value =
        toml::from_str::<toml::Table>(&format!("v = {}", value.trim())).ok().and_then(|mut t| t.remove("v")).unwrap_or_else(|| toml::Value::String(value.trim().to_string()));
    let mut table = doc;
    for p in &parts[..parts.len() - 1] {
        table = table.entry(p.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new())).as_table_mut().ok_or_else(|| anyhow!("--set {o}: '{p}' is not a table"))?;
    }
    table.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

/// Mesh the scene's `[geometry.<name>]` (a swept tube, or a mesh file below `scene_dir`) into
/// `dir`/geometry/<name>.mesh (left as it is when it holds these bytes already); the file's
/// path below `dir`.
fn write_mesh(geometries: &toml::Table, name: &str, scene_dir: &Path, dir: &Path) -> Result<String> {
    let table = geometries.get(name).and_then(|g| g.as_table()).ok_or_else(|| {
        let known: Vec<&str> = geometries.keys().map(|k| k.as_str()).collect();
        anyhow!("geometry = '{name}': the scene has no [geometry.{name}] (its geometries: {})", if known.is_empty() { "none".to_string() } else { known.join(", ") })
    })?;
    // A mesh Gmsh makes here goes beside the mesh file, and the geometry reads it from there.
    let (table, base) = if crate::gmsh::wanted(table) {
        let mut table = table.clone();
        let file = crate::gmsh::generate(&table, name, scene_dir, &dir.join("geometry")).with_context(|| format!("[geometry.{name}]"))?;
        table.insert("file".into(), toml::Value::String(file));
        (table, dir.join("geometry"))
    } else {
        (table.clone(), scene_dir.to_path_buf())
    };
    let shared = mesh::shared::build_geometry(name, &table, &base).map_err(|e| anyhow!("[geometry.{name}]: {e}"))?;
    let file = format!("geometry/{name}.mesh");
    let path = dir.join(&file);
    let bytes = shared.to_bytes();
    if fs::read(&path).ok().as_deref() != Some(&bytes[..]) {
        fs::create_dir_all(path.parent().expect("has a parent"))?;
        // Written beside it and renamed over it, as the archives are.
        let partial = path.with_extension("mesh.partial");
        fs::write(&partial, &bytes).with_context(|| format!("writing {}", partial.display()))?;
        fs::rename(&partial, &path).with_context(|| format!("renaming {} to {}", partial.display(), path.display()))?;
        eprintln!("[geometry.{name}] meshed into {}: {}", path.display(), shared.summary());
    }
    Ok(file)
}

/// Write one `.fmu` of component `c` packaged with the config text `config`, whose files are
/// in `dir`.
pub fn package(c: &Component, config: &str, dir: Option<&Path>, path: &Path) -> Result<PathBuf> {
    let md = (c.model_description)(config, dir).map_err(|e| anyhow!("{}: {e}", c.name))?;
    let identifier = &md.co_simulation.as_ref().expect("our FMUs are Co-Simulation").model_identifier;
    let library = target_dir().join("release").join(format!("lib{}.so", c.package.replace('-', "_")));
    let binary = fs::read(&library).with_context(|| format!("reading {}", library.display()))?;
    // Every file of the archive, by name, in the order written.
    let mut files: Vec<(String, Vec<u8>)> = vec![("modelDescription.xml".into(), md.to_xml().into_bytes()), (format!("binaries/linux64/{identifier}.so"), binary)];
    for r in c.resources {
        let src = Path::new(c.resources_dir).join(r);
        files.push((format!("resources/{r}"), fs::read(&src).with_context(|| format!("reading {}", src.display()))?));
    }
    for (name, bytes) in (c.generated_resources)(config, dir).map_err(|e| anyhow!("{}: {e}", c.name))? {
        files.push((format!("resources/{name}"), bytes));
    }
    if !config.trim().is_empty() {
        files.push(("resources/config.toml".into(), config.as_bytes().to_vec()));
    }
    files.push(("documentation/index.html".into(), (c.documentation)(config, dir).map_err(|e| anyhow!("{}: {e}", c.name))?.into_bytes()));

    // Deflating the libraries is most of a short run's cost (about 1 s an FMU, 36 FMUs), so an
    // archive whose comment holds the digest of these very files is left as it is. The
    // version names the archive's layout (directories, permissions, compression): change it
    // with the writing code below, so that archives of the old layout are written again.
    let digest = format!("fsi-fmu-inputs v1 {:016x}", files_digest(&files));
    if fs::File::open(path).ok().and_then(|f| zip::ZipArchive::new(f).ok()).is_some_and(|a| a.comment() == digest.as_bytes()) {
        return Ok(path.to_path_buf());
    }
    // Written beside it and renamed over it: a reader never sees a half-written archive.
    let partial = path.with_extension("fmu.partial");
    let file = fs::File::create(&partial).with_context(|| format!("creating {}", partial.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let deflate = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for dir in ["binaries/linux64/", "resources/", "documentation/"] {
        zip.add_directory(dir, deflate)?;
    }
    for (name, bytes) in &files {
        let options = if name.starts_with("binaries/") { deflate.unix_permissions(0o755) } else { deflate };
        zip.start_file(name.as_str(), options)?;
        zip.write_all(bytes)?;
    }
    zip.set_comment(digest);
    zip.finish()?;
    fs::rename(&partial, path).with_context(|| format!("renaming {} to {}", partial.display(), path.display()))?;
    Ok(path.to_path_buf())
}

/// A 64-bit digest of the files' names and contents; it only has to tell a changed input
/// from an unchanged one.
fn files_digest(files: &[(String, Vec<u8>)]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    files.hash(&mut h);
    h.finish()
}

/// Rewrite the checked-in modelDescription.xml of every component.
pub fn bless() -> Result<()> {
    for c in lumped_fmu::components() {
        let path = reference_path(&c);
        fs::create_dir_all(path.parent().expect("has a parent"))?;
        fs::write(&path, model_description_xml(&c)?)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
