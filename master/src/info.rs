//! `master info <fmu>`: what an FMU offers, read from its modelDescription and its binary.

use std::io::Write;
use std::path::Path;

use anyhow::{anyhow, Result};
use fmi::import::Fmu;
use fmi::model_description::CoSimulation;

/// Write the description to `out`; an error writing it (a closed pipe) is returned, not a panic.
pub fn run(path: &Path, out: &mut impl Write) -> Result<()> {
    let dir = crate::unpack_dir(path);
    let fmu = Fmu::unpack(path, &dir).map_err(|e| anyhow!(e))?;
    let md = &fmu.model_description;
    writeln!(out, "{} (FMI {}, binary reports {})", md.model_name, md.fmi_version, fmu.library.version())?;
    if let Some(d) = &md.description {
        writeln!(out, "  {d}")?;
    }
    writeln!(out, "  GUID {}", md.guid)?;
    if let Some(cs) = &md.co_simulation {
        let flag = |name: &str, v: Option<bool>| format!("{name}={}", CoSimulation::flag(v));
        writeln!(out, "  modelIdentifier {}", cs.model_identifier)?;
        writeln!(
            out,
            "  {}",
            [
                flag("canHandleVariableCommunicationStepSize", cs.can_handle_variable_communication_step_size),
                flag("canInterpolateInputs", cs.can_interpolate_inputs),
                flag("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state),
                flag("canSerializeFMUstate", cs.can_serialize_fmu_state),
                flag("providesDirectionalDerivative", cs.provides_directional_derivative),
            ]
            .join("\n  ")
        )?;
    }
    writeln!(out, "\n  {:<28} {:<12} {:<8} {:<12} {:>14}  description", "variable", "causality", "type", "unit", "start")?;
    for v in &md.model_variables.variables {
        let start = v
            .real
            .as_ref()
            .and_then(|r| r.start.map(|s| s.to_string()))
            .or_else(|| v.integer.as_ref().and_then(|i| i.start.map(|s| s.to_string())))
            .or_else(|| v.string.as_ref().and_then(|s| s.start.clone()))
            .unwrap_or_default();
        writeln!(
            out,
            "  {:<28} {:<12} {:<8} {:<12} {:>14}  {}",
            v.name,
            format!("{:?}", v.causality()).to_lowercase(),
            format!("{:?}", v.base_type().expect("checked when read")),
            v.unit().unwrap_or(""),
            start,
            v.description.as_deref().unwrap_or("")
        )?;
    }
    Ok(())
}
