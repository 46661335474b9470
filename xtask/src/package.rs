//! Packaging: release cdylib + generated modelDescription + resources + documentation → .fmu.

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
    Ok((c.model_description)("").map_err(|e| anyhow!("{}: {e}", c.name))?.to_xml())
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
    let mut cargo = Command::new(env!("CARGO"));
    cargo.args(["build", "--release"]);
    for c in &components {
        cargo.args(["-p", c.package]);
    }
    run(&mut cargo)?;
    let out_dir = target_dir().join("fmu");
    fs::create_dir_all(&out_dir)?;
    components.iter().map(|c| package(c, "", &out_dir.join(format!("{}.fmu", c.name)))).collect()
}

/// Package the components a scene configures into target/fmu/scenes/<scene>/<component>.fmu,
/// after applying the `--set` overrides that touch a config.
pub fn package_scene(scene: &Path, overrides: &[String]) -> Result<Vec<PathBuf>> {
    let text = fs::read_to_string(scene).with_context(|| format!("reading {}", scene.display()))?;
    let mut doc: toml::Table = toml::from_str(&text).with_context(|| format!("{} is not valid TOML (`master check` says where)", scene.display()))?;
    for o in overrides {
        let Some((key, value)) = o.split_once('=') else { continue };
        let parts: Vec<&str> = key.trim().split('.').collect();
        if parts.len() < 4 || parts[0] != "components" || parts[2] != "config" {
            continue;
        }
        let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {}", value.trim()))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(value.trim().to_string()));
        let mut table = doc.get_mut("components").and_then(|c| c.get_mut(parts[1])).and_then(|c| c.get_mut("config")).and_then(|c| c.as_table_mut());
        for p in &parts[3..parts.len() - 1] {
            table = table.and_then(|t| t.get_mut(*p)).and_then(|t| t.as_table_mut());
        }
        if let Some(t) = table {
            t.insert(parts[parts.len() - 1].to_string(), value);
        }
    }
    let stem = scene.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let dir = target_dir().join("fmu/scenes").join(&stem);
    let components = all_components();
    let mut written = Vec::new();
    let Some(table) = doc.get("components").and_then(|c| c.as_table()) else { return Ok(written) };
    for (name, spec) in table {
        let Some(config) = spec.get("config") else { continue };
        let fmu = spec.get("fmu").and_then(|f| f.as_str()).ok_or_else(|| anyhow!("{}: component '{name}' has a config but no fmu = \"<project component>\"", scene.display()))?;
        let c = components.iter().find(|c| c.name == fmu).ok_or_else(|| {
            anyhow!("{}: component '{name}': no project component '{fmu}' (components: {})", scene.display(), components.iter().map(|c| c.name).collect::<Vec<_>>().join(", "))
        })?;
        let config_text = toml::to_string(config.as_table().ok_or_else(|| anyhow!("{}: components.{name}.config must be a table", scene.display()))?)?;
        fs::create_dir_all(&dir)?;
        written.push(package(c, &config_text, &dir.join(format!("{name}.fmu"))).with_context(|| format!("{}: component '{name}'", scene.display()))?);
    }
    Ok(written)
}

/// Write one `.fmu` of component `c` packaged with the config text `config`.
pub fn package(c: &Component, config: &str, path: &Path) -> Result<PathBuf> {
    let md = (c.model_description)(config).map_err(|e| anyhow!("{}: {e}", c.name))?;
    let identifier = &md.co_simulation.as_ref().expect("our FMUs are Co-Simulation").model_identifier;
    let library = target_dir().join("release").join(format!("lib{}.so", c.package.replace('-', "_")));
    let binary = fs::read(&library).with_context(|| format!("reading {}", library.display()))?;

    let path = path.to_path_buf();
    let file = fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let deflate = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let executable = deflate.unix_permissions(0o755);
    zip.start_file("modelDescription.xml", deflate)?;
    zip.write_all(md.to_xml().as_bytes())?;
    zip.add_directory("binaries/linux64/", deflate)?;
    zip.start_file(format!("binaries/linux64/{identifier}.so"), executable)?;
    zip.write_all(&binary)?;
    zip.add_directory("resources/", deflate)?;
    for r in c.resources {
        let src = Path::new(c.resources_dir).join(r);
        zip.start_file(format!("resources/{r}"), deflate)?;
        zip.write_all(&fs::read(&src).with_context(|| format!("reading {}", src.display()))?)?;
    }
    for (name, bytes) in (c.generated_resources)(config).map_err(|e| anyhow!("{}: {e}", c.name))? {
        zip.start_file(format!("resources/{name}"), deflate)?;
        zip.write_all(&bytes)?;
    }
    if !config.trim().is_empty() {
        zip.start_file("resources/config.toml", deflate)?;
        zip.write_all(config.as_bytes())?;
    }
    zip.add_directory("documentation/", deflate)?;
    zip.start_file("documentation/index.html", deflate)?;
    zip.write_all((c.documentation)(config).map_err(|e| anyhow!("{}: {e}", c.name))?.as_bytes())?;
    zip.finish()?;
    Ok(path)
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
