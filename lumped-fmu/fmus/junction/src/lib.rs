//! The junction FMU binary: every FMI 2.0 function, exported for one model.
fmi::export_fmu!(lumped_fmu::JunctionFmu);
