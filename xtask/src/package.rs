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
    all.extend(solid_fmu::components());
    all.extend(tests::components());
    all
}

/// Build every component library in release mode, then write target/fmu/<name>.fmu.
pub fn package_all() -> Result<Vec<PathBuf>> {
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
