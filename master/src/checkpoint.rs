//! Checkpoints: every component's serialized FMU state and the master's own state, written
//! into `<run dir>/checkpoint/` (replaced atomically), so that `--restart` continues bitwise
//! as the uninterrupted run would have.

use std::fs;
use std::path::Path;

use crate::run::{Failure, MasterState, Runner};

fn failure(message: String) -> Failure {
    Failure { status: crate::output::Status::Error, message }
}

pub(crate) fn save(runner: &mut Runner, dir: &Path, state: &MasterState) -> Result<(), Failure> {
    let tmp = dir.join("checkpoint.tmp");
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
        let path = tmp.join(format!("{}.state", comp.name));
        fs::write(&path, bytes).map_err(|e| failure(format!("cannot write {}: {e}", path.display())))?;
    }
    let master = bincode::serialize(state).map_err(|e| failure(format!("cannot encode the master state: {e}")))?;
    fs::write(tmp.join("master.state"), master).map_err(|e| failure(format!("cannot write the master state: {e}")))?;
    let done = dir.join("checkpoint");
    let _ = fs::remove_dir_all(&done);
    fs::rename(&tmp, &done).map_err(|e| failure(format!("cannot move the checkpoint into {}: {e}", done.display())))
}

pub(crate) fn restore(runner: &mut Runner, dir: &Path) -> Result<MasterState, Failure> {
    let cp = dir.join("checkpoint");
    let read = |name: &str| {
        let path = cp.join(name);
        fs::read(&path).map_err(|e| failure(format!("cannot read {} ({e}); --restart needs a run directory written with --checkpoint-every", path.display())))
    };
    let state: MasterState = bincode::deserialize(&read("master.state")?).map_err(|e| failure(format!("the checkpoint's master state is unreadable: {e}")))?;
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
    runner.predictor = state.predictor.clone();
    runner.acceleration = state.acceleration.clone();
    Ok(state)
}
