//! The membrane wall FMU binary.
fmi::export_fmu!(solid_fmu::membrane_fmu::MembraneFmu);
