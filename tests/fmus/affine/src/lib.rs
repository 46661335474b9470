//! The affine test FMU binary.
fmi::export_fmu!(tests::affine::Affine);
