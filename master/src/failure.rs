//! Why a run stops early, and where in the run a call failed, for messages.

use fmi::import::CallError;

use crate::output::Status;

/// Why a run stopped early.
#[derive(Debug)]
pub struct Failure {
    pub status: Status,
    pub message: String,
}

impl Failure {
    pub(crate) fn error(message: String) -> Self {
        Failure { status: Status::Error, message }
    }
    pub(crate) fn diverged(message: String) -> Self {
        Failure { status: Status::Diverged, message }
    }
}

/// Where in the run a call failed, for messages.
#[derive(Clone, Copy)]
pub(crate) struct At {
    pub step: u64,
    pub t: f64,
    pub iteration: usize,
    /// Before the first step: instantiation, parameters, initialization mode.
    pub init: bool,
}

impl std::fmt::Display for At {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.init {
            return write!(f, "initialization (t = {})", self.t);
        }
        write!(f, "step {} (t = {}), iteration {}", self.step, self.t, self.iteration)
    }
}

pub(crate) fn call_failed(c: &str, at: At, e: CallError) -> Failure {
    Failure::error(format!("component '{c}' failed at {at}: {e}"))
}
