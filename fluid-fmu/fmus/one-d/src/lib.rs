//! The 1D fluid FMU binary.
fmi::export_fmu!(fluid_fmu::fmu::Fluid1dFmu);
