//! The FMI 2.0 Co-Simulation state machine: which function may be called in which state.
//!
//! The masks follow the state table of the standard (section 4.2.4). A call outside its
//! states returns `fmi2Error` and logs "illegal call sequence".

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FsmState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    /// After `fmi2Error`: only inspection, `fmi2SetFMUstate`, `fmi2Reset` and `fmi2FreeInstance`.
    Error,
    /// After `fmi2Fatal` (a panic): nothing but `fmi2FreeInstance`.
    Fatal,
}

impl FsmState {
    fn bit(self) -> u16 {
        1 << (self as u16)
    }
    pub fn name(self) -> &'static str {
        match self {
            FsmState::Instantiated => "instantiated",
            FsmState::InitializationMode => "initializationMode",
            FsmState::StepComplete => "stepComplete",
            FsmState::StepInProgress => "stepInProgress",
            FsmState::StepFailed => "stepFailed",
            FsmState::StepCanceled => "stepCanceled",
            FsmState::Terminated => "terminated",
            FsmState::Error => "error",
            FsmState::Fatal => "fatal",
        }
    }
    const ALL: [FsmState; 9] = [
        FsmState::Instantiated,
        FsmState::InitializationMode,
        FsmState::StepComplete,
        FsmState::StepInProgress,
        FsmState::StepFailed,
        FsmState::StepCanceled,
        FsmState::Terminated,
        FsmState::Error,
        FsmState::Fatal,
    ];
}

/// The FMI functions that take an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

use FsmState::*;

const fn mask(states: &[FsmState]) -> u16 {
    let mut m = 0;
    let mut i = 0;
    while i < states.len() {
        m |= 1 << (states[i] as u16);
        i += 1;
    }
    m
}

const ANY_LIVE: u16 = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
const FREE: u16 = mask(&[Instantiated, InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error, Fatal]);
const STATE_OPS: u16 = mask(&[Instantiated, InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
const GET: u16 = mask(&[InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
const SET: u16 = mask(&[Instantiated, InitializationMode, StepComplete]);
const STATUS: u16 = mask(&[StepComplete, StepInProgress, StepFailed, Terminated]);

impl Func {
    pub fn name(self) -> &'static str {
        match self {
            Func::SetDebugLogging => "fmi2SetDebugLogging",
            Func::FreeInstance => "fmi2FreeInstance",
            Func::SetupExperiment => "fmi2SetupExperiment",
            Func::EnterInitializationMode => "fmi2EnterInitializationMode",
            Func::ExitInitializationMode => "fmi2ExitInitializationMode",
            Func::Terminate => "fmi2Terminate",
            Func::Reset => "fmi2Reset",
            Func::GetReal => "fmi2GetReal",
            Func::GetInteger => "fmi2GetInteger",
            Func::GetBoolean => "fmi2GetBoolean",
            Func::GetString => "fmi2GetString",
            Func::SetReal => "fmi2SetReal",
            Func::SetInteger => "fmi2SetInteger",
            Func::SetBoolean => "fmi2SetBoolean",
            Func::SetString => "fmi2SetString",
            Func::GetFMUstate => "fmi2GetFMUstate",
            Func::SetFMUstate => "fmi2SetFMUstate",
            Func::FreeFMUstate => "fmi2FreeFMUstate",
            Func::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Func::SerializeFMUstate => "fmi2SerializeFMUstate",
            Func::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Func::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Func::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Func::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Func::DoStep => "fmi2DoStep",
            Func::CancelStep => "fmi2CancelStep",
            Func::GetStatus => "fmi2GetStatus",
            Func::GetRealStatus => "fmi2GetRealStatus",
            Func::GetIntegerStatus => "fmi2GetIntegerStatus",
            Func::GetBooleanStatus => "fmi2GetBooleanStatus",
            Func::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    fn mask(self) -> u16 {
        match self {
            Func::SetDebugLogging => ANY_LIVE,
            Func::FreeInstance => FREE,
            Func::SetupExperiment | Func::EnterInitializationMode => mask(&[Instantiated]),
            Func::ExitInitializationMode => mask(&[InitializationMode]),
            Func::Terminate => mask(&[StepComplete, StepFailed]),
            Func::Reset => STATE_OPS,
            Func::GetReal | Func::GetInteger | Func::GetBoolean | Func::GetString => GET,
            Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString => SET,
            Func::GetFMUstate
            | Func::SetFMUstate
            | Func::FreeFMUstate
            | Func::SerializedFMUstateSize
            | Func::SerializeFMUstate
            | Func::DeSerializeFMUstate => STATE_OPS,
            Func::GetDirectionalDerivative => GET,
            Func::SetRealInputDerivatives => SET,
            Func::GetRealOutputDerivatives => mask(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]),
            Func::DoStep => mask(&[StepComplete]),
            Func::CancelStep => mask(&[StepInProgress]),
            Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => STATUS,
        }
    }

    pub fn allowed_in(self, state: FsmState) -> bool {
        self.mask() & state.bit() != 0
    }

    /// The states in which the function may be called, for the error message.
    pub fn allowed_states(self) -> Vec<&'static str> {
        FsmState::ALL.iter().filter(|s| self.allowed_in(**s)).map(|s| s.name()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_matches_the_standard_on_key_transitions() {
        assert!(Func::DoStep.allowed_in(StepComplete));
        assert!(!Func::DoStep.allowed_in(InitializationMode));
        assert!(!Func::DoStep.allowed_in(Error));
        assert!(Func::GetReal.allowed_in(Error));
        assert!(!Func::GetReal.allowed_in(Instantiated));
        assert!(Func::SetReal.allowed_in(Instantiated));
        assert!(!Func::SetReal.allowed_in(Terminated));
        assert!(Func::SetFMUstate.allowed_in(Error));
        assert!(!Func::SetFMUstate.allowed_in(Fatal));
        assert!(Func::FreeInstance.allowed_in(Fatal));
        assert!(!Func::Terminate.allowed_in(Instantiated));
        assert_eq!(Func::ExitInitializationMode.allowed_states(), vec!["initializationMode"]);
    }
}
