//! Checkpoints: every component's serialized FMU state and the master's own state, in
//! `<run dir>/checkpoint/`, so that `--restart` continues bitwise as the uninterrupted run
//! would have.
//!
//! A kill at any instant must leave a complete checkpoint, the previous or the new one. A new
//! one is written whole into `checkpoint.tmp/` and synced; then the current one is renamed to
//! `checkpoint.old/`, the new one to `checkpoint/`, and the old one removed. Only a complete
//! checkpoint is ever renamed, so `checkpoint/` if it exists, else `checkpoint.old/`, is
//! complete; `checkpoint.tmp/` never is trusted.

use std::fs::{self, File};
use std::io::Write;
use std::path::Path;

use crate::failure::Failure;
use serde::{Deserialize, Serialize};

use crate::coupling::scheme::CouplingState;
use crate::output::FieldMax;
use crate::run::Runner;
use crate::rundir::Identity;

/// What a checkpoint holds of the master, next to each component's serialized FMU state.
#[derive(Serialize, Deserialize)]
pub(crate) struct MasterState {
    pub step: u64,
    pub links_at_tc: Vec<Vec<f64>>,
    /// The coupling scheme's predictor and acceleration (`coupling::scheme`).
    pub coupling: CouplingState,
    pub iterations_total: u64,
    pub unconverged_steps: u64,
    pub series_len: u64,
    pub coupling_len: u64,
    pub residual_max: Vec<FieldMax>,
    /// The scene and FMUs the checkpoint belongs to.
    pub identity: crate::rundir::Identity,
}

const CURRENT: &str = "checkpoint";
/// `master.state` begins with this tag and the layout of what follows. Bump the layout when
/// `MasterState` or anything it holds (the accelerations, the predictor) changes shape, so that
/// a checkpoint of another master is refused by name instead of misread. Layout 3: the IQN
/// filters carry their kind (QR1, QR2, QR3) beside their limit.
const TAG: &[u8; 8] = b"fsi-mstr";
const LAYOUT: u32 = 3;
const NEW: &str = "checkpoint.tmp";
const OLD: &str = "checkpoint.old";

fn failure(message: String) -> Failure {
    Failure { status: crate::output::Status::Error, message }
}

fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    let written = File::create(path).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    written.map_err(|e| failure(format!("cannot write {}: {e}", path.display())))
}

/// Wait until a folder's entries (new files, renames) are on the disk.
fn sync_dir(dir: &Path) -> Result<(), Failure> {
    File::open(dir).and_then(|d| d.sync_all()).map_err(|e| failure(format!("cannot sync {}: {e}", dir.display())))
}

fn rename(from: &Path, to: &Path) -> Result<(), Failure> {
    fs::rename(from, to).map_err(|e| failure(format!("cannot rename {} to {}: {e}", from.display(), to.display())))
}

pub(crate) fn save(runner: &mut Runner, dir: &Path, state: &MasterState) -> Result<(), Failure> {
    let tmp = dir.join(NEW);
    let _ = fs::remove_dir_all(&tmp);
    fs::create_dir_all(&tmp).map_err(|e| failure(format!("cannot create {}: {e}", tmp.display())))?;
    for comp in &mut runner.components {
        let st = match comp.checkpoint.take() {
            None => comp.slave.get_state(),
            Some(mut st) => comp.slave.update_state(&mut st).map(|_| st),
        }
        .map_err(|e| failure(format!("checkpoint of component '{}': {e}", comp.name)))?;
        let bytes = comp.slave.serialize_state(&st).map_err(|e| failure(format!("checkpoint of component '{}': {e}", comp.name)))?;
        comp.checkpoint = Some(st);
        write_synced(&tmp.join(format!("{}.state", comp.name)), &bytes)?;
    }
    let mut master = TAG.to_vec();
    master.extend_from_slice(&LAYOUT.to_le_bytes());
    bincode::serialize_into(&mut master, state).map_err(|e| failure(format!("cannot encode the master state: {e}")))?;
    write_synced(&tmp.join("master.state"), &master)?;
    sync_dir(&tmp)?;

    let (current, old) = (dir.join(CURRENT), dir.join(OLD));
    if current.exists() {
        // With a current checkpoint, an old one is what an earlier save did not finish removing.
        let _ = fs::remove_dir_all(&old);
        rename(&current, &old)?;
    }
    rename(&tmp, &current)?;
    sync_dir(dir)?;
    let _ = fs::remove_dir_all(&old);
    Ok(())
}

/// Whether `dir` holds a checkpoint to restart from (a complete one, by the order of `save`).
pub(crate) fn exists(dir: &Path) -> bool {
    dir.join(CURRENT).join("master.state").is_file() || dir.join(OLD).join("master.state").is_file()
}

/// Bring the run directory back to one complete `checkpoint/` after a kill during a save:
/// the new one if its rename happened, else the previous one; half-written ones go.
fn recover(dir: &Path) -> Result<(), Failure> {
    let (current, old) = (dir.join(CURRENT), dir.join(OLD));
    if !current.exists() && old.exists() {
        rename(&old, &current)?;
    }
    let _ = fs::remove_dir_all(dir.join(NEW));
    let _ = fs::remove_dir_all(&old);
    Ok(())
}

pub(crate) fn restore(runner: &mut Runner, dir: &Path, identity: &Identity) -> Result<MasterState, Failure> {
    recover(dir)?;
    let cp = dir.join(CURRENT);
    let read = |name: &str| {
        let path = cp.join(name);
        fs::read(&path).map_err(|e| failure(format!("cannot read {} ({e}); --restart needs a run directory written with --checkpoint-every", path.display())))
    };
    let state = decode(&read("master.state")?)?;
    if let Some(why) = identity.mismatch(&state.identity) {
        return Err(failure(format!("the checkpoint in {} does not belong to this run: {why}; a restart continues the run with its own scene and FMUs", cp.display())));
    }
    if state.links_at_tc.len() != runner.links.len() {
        return Err(failure("the checkpoint was written for a scene with other connections".into()));
    }
    for comp in &mut runner.components {
        let bytes = read(&format!("{}.state", comp.name))?;
        let st = comp.slave.deserialize_state(&bytes).map_err(|e| failure(format!("restoring component '{}': {e}", comp.name)))?;
        comp.slave.set_state(&st).map_err(|e| failure(format!("restoring component '{}': {e}", comp.name)))?;
    }
    for (l, v) in runner.links.iter_mut().zip(&state.links_at_tc) {
        l.at_tc = v.clone();
        l.has_end = false;
    }
    let at = crate::failure::At { step: state.step, t: runner.time_of_step(state.step), iteration: 0, init: false };
    runner.read_ahead(at)?;
    runner.coupling.restore(&state.coupling);
    Ok(state)
}

/// The master state after its tag and layout; another layout is refused with what to do.
fn decode(bytes: &[u8]) -> Result<MasterState, Failure> {
    let layout = (bytes.len() >= 12 && &bytes[..8] == TAG).then(|| u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes")));
    if layout != Some(LAYOUT) {
        let found = layout.map_or("an untagged layout (an older master)".to_string(), |l| format!("layout {l}"));
        return Err(failure(format!(
            "the checkpoint's master state has {found}, and this master reads layout {LAYOUT}: it was written by another version of the master; restart it with that version, or run the scene again"
        )));
    }
    bincode::deserialize(&bytes[12..]).map_err(|e| failure(format!("the checkpoint's master state is unreadable: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_master_state_of_another_layout_is_refused_by_name() {
        for bytes in [&b"plain bincode from an older master"[..], &[&TAG[..], &(LAYOUT + 1).to_le_bytes()[..], &[0; 16][..]].concat()[..]] {
            let message = decode(bytes).err().expect("refused").message;
            assert!(message.contains("another version of the master") && message.contains(&format!("reads layout {LAYOUT}")), "{message}");
        }
    }

    #[test]
    fn a_kill_between_the_renames_restarts_from_the_previous_checkpoint_never_a_half_one() {
        let dir = std::env::temp_dir().join(format!("checkpoint-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        // Killed after `checkpoint` became `checkpoint.old`, before `checkpoint.tmp` became `checkpoint`.
        fs::create_dir_all(dir.join(OLD)).unwrap();
        fs::write(dir.join(OLD).join("master.state"), b"previous").unwrap();
        fs::create_dir_all(dir.join(NEW)).unwrap();
        fs::write(dir.join(NEW).join("master.state"), b"new").unwrap();
        assert!(exists(&dir));
        recover(&dir).unwrap();
        assert_eq!(fs::read(dir.join(CURRENT).join("master.state")).unwrap(), b"previous");
        assert!(!dir.join(NEW).exists() && !dir.join(OLD).exists());
        // Killed while writing the first one: nothing to restart from.
        fs::remove_dir_all(dir.join(CURRENT)).unwrap();
        fs::create_dir_all(dir.join(NEW)).unwrap();
        fs::write(dir.join(NEW).join("master.state"), b"half").unwrap();
        assert!(!exists(&dir));
        fs::remove_dir_all(&dir).unwrap();
    }
}
