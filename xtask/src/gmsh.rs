//! A scene geometry Gmsh makes at packaging: `gmsh = "<script>"` (relative to the scene's
//! folder) and `gmsh_args = [...]` in `[geometry.<name>]`. The script is run with the
//! project's Python (.venv, which has the gmsh wheel) as `script OUT.msh args...`; the file
//! is remade only when the script or its arguments change.

use std::fs;
use std::path::Path;
use std::process::Command;

use anyhow::{anyhow, Context, Result};

/// Whether the geometry table asks for a generated mesh.
pub fn wanted(table: &toml::Table) -> bool {
    table.contains_key("gmsh")
}

/// Make `<dir>/<name>.msh` from the table's script and arguments; its file name.
pub fn generate(table: &toml::Table, name: &str, scene_dir: &Path, dir: &Path) -> Result<String> {
    let script = table.get("gmsh").and_then(|v| v.as_str()).ok_or_else(|| anyhow!("gmsh must be the path of a Gmsh script (relative to the scene's folder)"))?;
    if table.contains_key("file") {
        return Err(anyhow!("give either gmsh = \"<script>\" (the mesh made at packaging) or file = \"<mesh file>\", not both"));
    }
    let args: Vec<String> = match table.get("gmsh_args") {
        None => Vec::new(),
        Some(v) => v.as_array().and_then(|a| a.iter().map(|x| x.as_str().map(String::from)).collect()).ok_or_else(|| anyhow!("gmsh_args must be an array of strings, e.g. [\"--size\", \"0.4\"]"))?,
    };
    let script = scene_dir.join(script);
    let code = fs::read(&script).with_context(|| format!("gmsh = {}: cannot read the script", script.display()))?;
    let file = format!("{name}.msh");
    let (out, stamp) = (dir.join(&file), dir.join(format!("{name}.msh.stamp")));
    let key = format!("{:016x} {}", mesh::shared::fnv1a(&code), args.join(" "));
    if out.exists() && fs::read_to_string(&stamp).ok().as_deref() == Some(key.as_str()) {
        return Ok(file);
    }
    fs::create_dir_all(dir)?;
    let python = crate::test::venv()?;
    let partial = dir.join(format!("{name}.partial.msh"));
    crate::run(Command::new(python).arg(fs::canonicalize(&script)?).arg(&partial).args(&args)).with_context(|| format!("making the mesh of [geometry.{name}] with {}", script.display()))?;
    fs::rename(&partial, &out)?;
    fs::write(&stamp, key)?;
    Ok(file)
}
