//! Blood flow. The 1D model (`one_d`) pairs with the ring wall for straight vessels; its FMI
//! adapter is in `fmu`; with the wall's
//! Robin data instead of its area it is `one_d_robin`. The 3D model is Navier–Stokes on a tube mesh: the kernel `projection`,
//! what its parts share in `three_d`, the inlet profiles in `inlet_profile`; its adapter is
//! `fmu_3d`. A whole 1D network (`network`, read from openBF's YAML) is one model, whose
//! adapter is `fmu_network`.

pub mod fmu;
pub mod fmu_3d;
pub mod fmu_network;
pub mod inlet_profile;
pub mod network;
pub mod one_d;
pub mod one_d_robin;
pub mod projection;
pub mod three_d;

/// The fluid components, for packaging.
pub fn components() -> Vec<fmi::describe::Component> {
    vec![fmi::component!("fluid-1d", "fluid-1d", fmu::Fluid1dFmu, "", &[]), fmi::component!("fluid-3d", "fluid-3d", fmu_3d::Fluid3dFmu, "", &[]), fmi::component!("fluid-network", "fluid-network", fmu_network::NetworkFmu, "", &[])]
}
