//! The run directory as the record of one run (DESIGN.md): created empty or refused when it
//! holds something else, where the scene came from (so that a restart binds the same FMUs),
//! and the identity of the scene and FMUs that a checkpoint belongs to.

use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::bind::Bound;
use crate::scene::LoadedScene;

/// `origin.json`: the scene file a run started from and the folder of packaged components it
/// used. The run's `scene.toml` is the scene as run; this says where it was, so that a restart
/// resolves `path =` and per-scene packages (`target/fmu/scenes/<stem>/`) as the run did.
#[derive(Debug, Serialize, Deserialize)]
pub struct Origin {
    pub scene: PathBuf,
    pub fmu_dir: PathBuf,
}

const ORIGIN: &str = "origin.json";

/// An absolute path without resolving symbolic links in its last part, for the record.
fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

impl Origin {
    pub fn new(scene: &Path, fmu_dir: &Path) -> Origin {
        Origin { scene: absolute(scene), fmu_dir: absolute(fmu_dir) }
    }

    pub fn write(&self, dir: &Path) -> Result<(), String> {
        let path = dir.join(ORIGIN);
        let text = serde_json::to_string_pretty(self).expect("paths serialize");
        fs::write(&path, text + "\n").map_err(|e| format!("cannot write {}: {e}", path.display()))
    }

    pub fn read(dir: &Path) -> Result<Origin, String> {
        let path = dir.join(ORIGIN);
        let text = fs::read_to_string(&path).map_err(|e| format!("cannot read {} ({e}); a restart needs this record of where the run's scene came from, which runs write since it was introduced", path.display()))?;
        serde_json::from_str(&text).map_err(|e| format!("{} is unreadable: {e}", path.display()))
    }
}

/// Make `dir` ready for a new run: created if missing; an existing one must be empty, or is
/// cleared with `overwrite` if it is a run directory (one run per directory: files of an
/// older run beside a new summary, or its checkpoint under a new scene, would mislead).
pub fn prepare(dir: &Path, overwrite: bool) -> Result<(), String> {
    // Not a folder (missing, or under a file): creating it below says why it cannot be.
    let entries: Vec<PathBuf> = if dir.is_dir() {
        fs::read_dir(dir).map_err(|e| format!("cannot read the run directory {}: {e}", dir.display()))?.filter_map(|e| e.ok().map(|e| e.path())).collect()
    } else {
        Vec::new()
    };
    if !entries.is_empty() {
        let names: Vec<String> = entries.iter().take(5).filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned())).collect();
        let more = if entries.len() > 5 { ", ..." } else { "" };
        if !overwrite {
            return Err(format!(
                "the run directory {} is not empty (it holds {}{more}); a run directory holds one run: pass --overwrite to replace what it holds, --restart {} to continue the run in it, or choose another --out",
                dir.display(),
                names.join(", "),
                dir.display()
            ));
        }
        // Clear only what a run wrote: --overwrite with a wrong --out must not empty a home folder.
        if !dir.join("summary.json").exists() && !dir.join(ORIGIN).exists() {
            return Err(format!("--overwrite: {} holds {}{more} but no summary.json or origin.json, so it is not a run directory; not clearing it", dir.display(), names.join(", ")));
        }
        for p in &entries {
            let removed = if p.is_dir() && !p.is_symlink() { fs::remove_dir_all(p) } else { fs::remove_file(p) };
            removed.map_err(|e| format!("--overwrite: cannot remove {}: {e}", p.display()))?;
        }
    }
    fs::create_dir_all(dir).map_err(|e| format!("cannot create the run directory {}: {e}", dir.display()))
}

/// What a checkpoint belongs to: the scene as run (its text after `--set`, hashed) and each
/// component's FMU by its GUID. A restart with anything else would continue another run's state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Identity {
    /// FNV-1a (64 bit) of the scene text, in hex: enough to tell scenes apart, not a seal.
    pub scene_hash: String,
    /// (component, GUID) in the scene's order.
    pub guids: Vec<(String, String)>,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

impl Identity {
    pub fn of(loaded: &LoadedScene, bound: &Bound) -> Identity {
        Identity {
            scene_hash: format!("{:016x}", fnv1a(loaded.text.as_bytes())),
            guids: bound.components.iter().map(|c| (c.name.clone(), c.fmu.model_description.guid.clone())).collect(),
        }
    }

    /// Why a checkpoint written under `saved` cannot continue under `self`, if it cannot.
    pub fn mismatch(&self, saved: &Identity) -> Option<String> {
        if self.scene_hash != saved.scene_hash {
            return Some(format!("it was written for another scene (scene hash {}; the run directory's scene.toml hashes to {})", saved.scene_hash, self.scene_hash));
        }
        if self.guids == saved.guids {
            return None;
        }
        let changed: Vec<String> = self
            .guids
            .iter()
            .filter(|now| !saved.guids.contains(now))
            .map(|(name, guid)| {
                let was = saved.guids.iter().find(|(n, _)| n == name).map_or("none", |(_, g)| g.as_str());
                format!("'{name}' (GUID {was} then, {guid} now)")
            })
            .collect();
        let names = |g: &[(String, String)]| g.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", ");
        let what = if changed.is_empty() { format!("components {} then, {} now", names(&saved.guids), names(&self.guids)) } else { changed.join(", ") };
        Some(format!("it was written with other FMUs: {what}"))
    }
}

/// Remove the FMU scratch folders (`<temp>/fsi-master-<pid>`) of master processes that no
/// longer run: a process killed with SIGKILL cannot remove its own.
pub fn remove_stale_scratch() {
    // Liveness by /proc; without it (not Linux) nothing is removed.
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = fs::read_dir(std::env::temp_dir()) else { return };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = name.to_str().and_then(|n| n.strip_prefix("fsi-master-")).and_then(|p| p.parse::<u32>().ok()) else { continue };
        if pid != std::process::id() && !Path::new("/proc").join(pid.to_string()).exists() {
            let _ = fs::remove_dir_all(e.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity(scene: &str, guids: &[(&str, &str)]) -> Identity {
        Identity { scene_hash: format!("{:016x}", fnv1a(scene.as_bytes())), guids: guids.iter().map(|(n, g)| (n.to_string(), g.to_string())).collect() }
    }

    #[test]
    fn a_checkpoint_of_another_scene_or_other_fmus_is_named() {
        let saved = identity("[time]\nstop = 1.0", &[("fluid", "{1}"), ("wall", "{2}")]);
        assert_eq!(saved.mismatch(&saved.clone()), None);
        let scene = identity("[time]\nstop = 2.0", &[("fluid", "{1}"), ("wall", "{2}")]).mismatch(&saved).unwrap();
        assert!(scene.contains("another scene"), "{scene}");
        let fmus = identity("[time]\nstop = 1.0", &[("fluid", "{1}"), ("wall", "{3}")]).mismatch(&saved).unwrap();
        assert!(fmus.contains("'wall' (GUID {2} then, {3} now)"), "{fmus}");
        let fewer = identity("[time]\nstop = 1.0", &[("fluid", "{1}")]).mismatch(&saved).unwrap();
        assert!(fewer.contains("components fluid, wall then, fluid now"), "{fewer}");
    }
}
