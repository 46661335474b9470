//! Blood flow. The 1D model (`one_d`) pairs with the ring wall for straight vessels; its FMI
//! adapter is in `fmu`.

pub mod fmu;
pub mod one_d;
pub mod three_d;

/// The fluid components, for packaging.
pub fn components() -> Vec<fmi::describe::Component> {
    vec![fmi::component!("fluid-1d", "fluid-1d", fmu::Fluid1dFmu, "", &[])]
}
