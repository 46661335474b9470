//! FMU states: what an `fmi2FMUstate` holds, its serialized form, and the checks a state
//! passes before an instance takes it.
//!
//! A state from `fmi2DeSerializeFMUstate` is bytes from anywhere: an old checkpoint, a file
//! cut short, a state of another build. Valid bincode is not a valid state, so every part is
//! checked against this instance before anything of it is used: the format version, the GUID,
//! the state machine state, finite times, the length of every variable vector against the
//! model description, no trailing bytes, and the model's own part (`Model::check_state`).

use bincode::Options;
use model_description::BaseType;
use serde::{Deserialize, Serialize};

use crate::instance::{Failure, Instance};
use crate::model::{Io, Model};
use crate::state::{FsmState, Func};

pub(crate) const SNAPSHOT_MAGIC: u64 = 0x4653_495f_5354_4154; // "FSI_STAT"

/// The layout version of [`Snapshot`]; raise it when the layout changes, so that an old
/// serialized state is refused by name rather than misread.
pub(crate) const SNAPSHOT_VERSION: u32 = 2;

/// The saved state behind an `fmi2FMUstate` pointer. The GUID and the version come first, so
/// that a state of another model or layout is named as such.
#[derive(Serialize, Deserialize)]
#[serde(bound = "")]
pub(crate) struct Snapshot<M: Model> {
    pub(crate) guid: String,
    pub(crate) version: u32,
    pub(crate) fsm: FsmState,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) io: Io,
    pub(crate) dirty: bool,
    pub(crate) model: Option<M::State>,
}

/// A boxed snapshot, tagged so that a pointer of the wrong kind is recognised.
pub(crate) struct SnapshotBox<M: Model> {
    pub(crate) magic: u64,
    pub(crate) snapshot: Snapshot<M>,
}

/// The states after initialization, in which a model exists.
const INITIALIZED: [FsmState; 4] = [FsmState::StepComplete, FsmState::StepFailed, FsmState::StepCanceled, FsmState::Terminated];

pub(crate) fn encode<M: Model>(s: &Snapshot<M>) -> Result<Vec<u8>, Failure> {
    bincode::serialize(s).map_err(|e| Failure::error(format!("cannot serialize the FMU state: {e}")))
}

/// The snapshot in `data`, checked for this instance (all but the model's part, which needs
/// the model: `Instance::restore` checks it).
pub(crate) fn decode<M: Model>(inst: &Instance<M>, data: &[u8]) -> Result<Snapshot<M>, Failure> {
    // The header first, so that a state of another model or layout is named as such.
    let (guid, version): (String, u32) = bincode::deserialize(data)
        .map_err(|e| Failure::error(format!("the serialized FMU state is not one of this project's models ({e})")))?;
    if guid != inst.guid {
        return Err(Failure::error(format!("the serialized FMU state belongs to GUID {guid}, not {}", inst.guid)));
    }
    if version != SNAPSHOT_VERSION {
        return Err(Failure::error(format!(
            "the serialized FMU state has layout version {version}; this binary reads version {SNAPSHOT_VERSION} only"
        )));
    }
    // `bincode::serialize`'s encoding, but the whole buffer must be the state.
    let s: Snapshot<M> = bincode::DefaultOptions::new()
        .with_fixint_encoding()
        .reject_trailing_bytes()
        .deserialize(data)
        .map_err(|e| Failure::error(format!("the serialized FMU state is not one of this model ({e})")))?;
    inst.check_snapshot(&s)?;
    Ok(s)
}

fn invalid(what: String) -> Failure {
    Failure::error(format!("invalid FMU state: {what}; the state was not taken"))
}

impl<M: Model> Instance<M> {
    pub(crate) fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            guid: self.guid.clone(),
            version: SNAPSHOT_VERSION,
            fsm: self.state,
            time: self.time,
            start_time: self.start_time,
            io: self.io.clone(),
            dirty: self.dirty,
            model: self.model.as_ref().map(Model::save),
        }
    }

    /// Everything of a snapshot that the glue knows how to check.
    pub(crate) fn check_snapshot(&self, s: &Snapshot<M>) -> Result<(), Failure> {
        if s.guid != self.guid {
            return Err(Failure::error(format!(
                "the FMU state belongs to a model with GUID {}, this instance has GUID {}",
                s.guid, self.guid
            )));
        }
        if s.version != SNAPSHOT_VERSION {
            return Err(invalid(format!("layout version {} (this binary has {SNAPSHOT_VERSION})", s.version)));
        }
        // A state can only have been taken where fmi2GetFMUstate is allowed.
        if !Func::GetFMUstate.allowed_in(s.fsm) {
            let allowed = Func::GetFMUstate.allowed_states().join(", ");
            return Err(invalid(format!("state machine state '{}' (an FMU state is taken in: {allowed})", s.fsm.name())));
        }
        if INITIALIZED.contains(&s.fsm) && s.model.is_none() {
            return Err(invalid(format!("state '{}' without the model's state", s.fsm.name())));
        }
        if !s.time.is_finite() || !s.start_time.is_finite() {
            return Err(invalid(format!("time {} and start time {} must be finite", s.time, s.start_time)));
        }
        let io = &s.io;
        let lengths = [
            ("Real values", io.reals.len(), BaseType::Real),
            ("Real input derivatives", io.real_slopes.len(), BaseType::Real),
            ("Integer values", io.integers.len(), BaseType::Integer),
            ("Boolean values", io.booleans.len(), BaseType::Boolean),
            ("String values", io.strings.len(), BaseType::String),
        ];
        for (what, got, t) in lengths {
            let expected = self.table.count(t);
            if got != expected {
                return Err(invalid(format!("{got} {what}; the model description has {expected} {t:?} variables")));
            }
        }
        if let Some(k) = io.reals.iter().chain(&io.real_slopes).position(|x| !x.is_finite()) {
            let vr = k % io.reals.len().max(1);
            let name = self.table.get(BaseType::Real, vr as u32).map_or("?", |v| v.name.as_str());
            return Err(invalid(format!("a non-finite value or derivative of '{name}'")));
        }
        Ok(())
    }

    /// Take the snapshot, or change nothing: every check (the model's included) and the
    /// building of a model that is missing come before the first change.
    pub(crate) fn restore(&mut self, s: &Snapshot<M>) -> Result<(), Failure> {
        self.check_snapshot(s)?;
        let mut built = None;
        if let Some(state) = &s.model {
            if self.model.is_none() {
                // The parameters come from the state; they pass the same range checks as at
                // fmi2ExitInitializationMode.
                built = Some(self.build_model(&s.io, s.start_time)?);
            }
            let model = built.as_ref().or(self.model.as_ref()).expect("present or just built");
            model.check_state(state).map_err(|e| invalid(e.to_string()))?;
        }
        if built.is_some() {
            self.model = built;
        }
        match &s.model {
            None => self.model = None,
            Some(state) => self.model.as_mut().expect("present or just built").restore(state),
        }
        self.io = s.io.clone();
        self.time = s.time;
        self.start_time = s.start_time;
        self.dirty = s.dirty;
        self.state = s.fsm;
        Ok(())
    }
}
