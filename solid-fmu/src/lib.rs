//! The vessel wall with viscoelastic external tissue support. The ring model (one generalized
//! string per axial node) pairs with the 1D blood flow; the physics is in `ring`, the FMI
//! adapter in `fmu`.

pub mod fmu;
pub mod membrane;
pub mod membrane_fmu;
pub mod ring;
pub mod tridiagonal;

/// The wall components, for packaging.
pub fn components() -> Vec<fmi::describe::Component> {
    vec![fmi::component!("solid-ring", "solid-ring", fmu::RingFmu, "", &[]), fmi::component!("solid-membrane", "solid-membrane", membrane_fmu::MembraneFmu, "", &[])]
}
