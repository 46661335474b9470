//! The ring wall FMU binary.
fmi::export_fmu!(solid_fmu::fmu::RingFmu);
