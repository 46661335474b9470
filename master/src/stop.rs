//! A component's own end to a run. In FMI 2.0 Co-Simulation a step that returns fmi2Discard
//! was not completed; if the component then reports fmi2Terminated (fmi2GetBooleanStatus) it
//! asks the master to stop, as the Reference-FMUs' Stair does when its counter is done. The
//! master ends the run there, cleanly: status `stopped`, the results up to the last step every
//! component completed, and a message naming the component and the time. It does not retry
//! the step with a smaller one, inside an implicit group or out: a component that asks to
//! terminate means it, and the master's steps have one length. A discard without the request
//! is an error, as any other failed step.

use fmi::ffi::{fmi2LastSuccessfulTime, fmi2Status, fmi2Terminated};
use fmi::import::{CallError, Slave};

use crate::output::Status;
use crate::failure::{At, Failure};

/// What a failed `fmi2DoStep(at.t, h)` of component `name` means for the run.
pub(crate) fn step_failed(slave: &Slave, name: &str, at: At, h: f64, e: CallError) -> Failure {
    if e.status != fmi2Status::DISCARD {
        return crate::failure::call_failed(name, at, e);
    }
    let said = if e.messages.is_empty() { String::new() } else { format!(" ({})", e.messages.join("; ")) };
    match slave.get_boolean_status(fmi2Terminated) {
        Ok(true) => {
            let reached = slave.get_real_status(fmi2LastSuccessfulTime).map(|t| format!(", its last successful time {t}")).unwrap_or_default();
            Failure {
                status: Status::Stopped,
                message: format!(
                    "stopped by component '{name}' at t = {}: it asked to terminate in the step to t = {} (fmi2DoStep returned fmi2Discard and fmi2Terminated is true{reached}){said}; the results end at t = {}, the last step every component completed",
                    at.t,
                    at.t + h,
                    at.t
                ),
            }
        }
        Ok(false) => Failure::error(format!(
            "component '{name}' discarded the step at {at}{said} without asking to terminate (fmi2Terminated is false); the master does not retry steps with another length"
        )),
        Err(status) => Failure::error(format!("component '{name}' discarded the step at {at}{said}, and fmi2GetBooleanStatus(fmi2Terminated) failed: {status}")),
    }
}
