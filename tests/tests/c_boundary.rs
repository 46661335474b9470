//! The C-boundary findings of outside testing, each pinned through the exported functions of a
//! packaged FMU.

use fmi::ffi::*;
use fmi::import::{Fmu, Slave};
use tests::fmu;

fn ready(f: &Fmu, name: &str) -> Slave {
    let s = f.instantiate(name, false, false).unwrap();
    s.setup_experiment(0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    s.exit_initialization_mode().unwrap();
    s
}

#[test]
fn a_non_ascii_resource_location_is_an_error_through_the_logger() {
    let f = fmu("solid-ring");
    for location in ["ééé/x", "é", "file:ééé"] {
        let e = Slave::instantiate(f.library.clone(), "x", &f.model_description.guid, location, false, false).err().expect("refused");
        assert!(e.messages.iter().any(|m| m.contains(location)), "{location}: {e}");
    }
}

#[test]
fn solid_ring_takes_a_tiny_step_and_refuses_one_out_of_range_by_name() {
    let f = fmu("solid-ring");
    let pressure = f.real_vr("wall.pressure[1]").unwrap();
    let s = ready(&f, "tiny");
    s.set_real(&[pressure], &[1e4]).unwrap();
    // Once fmi2Fatal: the step matrix overflowed at 2 m/Δt² and the factorization panicked.
    s.do_step(0.0, 1e-160).unwrap();
    let area = f.real_vr("wall.area[1]").unwrap();
    let mut a = [0.0];
    s.get_real(&[area], &mut a).unwrap();
    assert!(a[0].is_finite());
    s.do_step(1e-160, 1e-3).unwrap();
    let s = ready(&f, "below-range");
    let e = s.do_step(0.0, 1e-320).unwrap_err();
    assert_eq!(e.status, fmi2Status::ERROR);
    assert!(e.messages.iter().any(|m| m.contains("step size 1e-320 s is outside the range [")), "{e}");
}
