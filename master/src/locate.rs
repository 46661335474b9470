//! Where a scene's project components are looked for, and what to do when one is not there.
//! Packaged components live in the folder of packaged FMUs (`--fmu-dir`, else `target/fmu` of
//! the workspace the current directory is in): `<name>.fmu` for `fmu = "<name>"`, and
//! `scenes/<scene file stem>/<component>.fmu` for a component with a config. So a scene that
//! is renamed or copied, or run from outside the workspace, finds nothing until it is packaged
//! under its own name or pointed at the folder; the message says which, with the commands.

use std::path::Path;

use crate::scene::{ComponentSpec, LoadedScene};

/// The `.fmu` names (without extension) in `dir`.
fn fmus_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok()).filter_map(|e| e.file_name().to_str().and_then(|n| n.strip_suffix(".fmu")).map(String::from)).collect())
        .unwrap_or_default();
    names.sort();
    names
}

/// Why `component`'s FMU is missing from `fmu_dir`, and the fix, appended to "does not exist".
pub fn missing_hint(loaded: &LoadedScene, spec: &ComponentSpec, component: &str, fmu_dir: &Path) -> String {
    let fix_dir = "or pass --fmu-dir with the folder that holds the packaged components (<workspace>/target/fmu, or fmu/ under CARGO_TARGET_DIR)";
    if !fmu_dir.is_dir() {
        let cwd = std::env::current_dir().map(|d| d.display().to_string()).unwrap_or_default();
        return format!(
            "; there is no folder of packaged components at {}: without --fmu-dir the master uses target/fmu of the workspace the current directory ({cwd}) is in, and finds none. Run from the workspace (`cargo xtask run {}` packages the scene and runs it), {fix_dir}",
            fmu_dir.display(),
            loaded.origin.display()
        );
    }
    if spec.config.is_some() {
        let stem = loaded.stem();
        // The same component packaged for other scene files: a renamed or copied scene.
        let scenes = fmu_dir.join("scenes");
        let mut others: Vec<String> = std::fs::read_dir(&scenes)
            .map(|d| d.filter_map(|e| e.ok()).filter(|e| e.path().join(format!("{component}.fmu")).is_file()).filter_map(|e| e.file_name().into_string().ok()).collect())
            .unwrap_or_default();
        others.sort();
        let renamed = match others.len() {
            0 => String::new(),
            n => format!(
                "; '{component}' is packaged for {n} other scene file{} ({}{}), and a renamed or copied scene needs its own",
                if n > 1 { "s" } else { "" },
                others[..n.min(4)].join(", "),
                if n > 4 { ", ..." } else { "" }
            ),
        };
        return format!(
            "; a component with a config is packaged per scene file, under the file's name ('{stem}'){renamed}. Package it with `cargo xtask run {}` in the workspace (which also runs it), {fix_dir}",
            loaded.origin.display()
        );
    }
    let known = fmus_in(fmu_dir);
    format!(
        "; packaged components in {}: {}. `cargo xtask fmu` or `cargo xtask run` packages them, {fix_dir}",
        fmu_dir.display(),
        if known.is_empty() { "none".into() } else { known.join(", ") }
    )
}
