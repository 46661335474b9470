//! The 3D fluid FMU binary.
fmi::export_fmu!(fluid_fmu::fmu_3d::Fluid3dFmu);
