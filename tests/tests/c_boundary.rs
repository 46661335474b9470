//! The C-boundary findings of outside testing, each pinned through the exported functions of a
//! packaged FMU.

use fmi::import::Slave;
use tests::fmu;

#[test]
fn a_non_ascii_resource_location_is_an_error_through_the_logger() {
    let f = fmu("solid-ring");
    for location in ["ééé/x", "é", "file:ééé"] {
        let e = Slave::instantiate(f.library.clone(), "x", &f.model_description.guid, location, false, false).err().expect("refused");
        assert!(e.messages.iter().any(|m| m.contains(location)), "{location}: {e}");
    }
}
