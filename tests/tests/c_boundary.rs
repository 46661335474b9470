//! The C-boundary findings of outside testing, each pinned through the exported functions of a
//! packaged FMU: a wrong communication point with a large step, a non-ASCII resource
//! location, a tiny step of the ring wall, corrupted serialized states, stray pointers.

use std::ptr::null_mut;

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
fn a_wrong_communication_point_is_refused_however_large_the_step() {
    let f = fmu("rcr");
    let s = ready(&f, "tc");
    s.do_step(0.0, 1e-3).unwrap();
    // The tolerance once grew with h: 1e-6 h = 1e4 s let this through.
    let e = s.do_step(1000.001, 1e10).unwrap_err();
    assert!(e.messages.iter().any(|m| m.contains("currentCommunicationPoint = 1000.001") && m.contains("t = 0.001")), "{e}");
    // The master's own round-off is still accepted: t0 + k h against the FMU's running sum.
    let s = ready(&f, "round-off");
    for k in 0..1000 {
        s.do_step(k as f64 * 0.1, 0.1).unwrap();
    }
    // A step too small to move the time is refused rather than taken at a standstill.
    let e = s.do_step(1000.0 * 0.1, 1e-20).unwrap_err();
    assert!(e.messages.iter().any(|m| m.contains("must move time")), "{e}");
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
fn solid_ring_refuses_a_tiny_step_by_name_and_range() {
    let f = fmu("solid-ring");
    let s = ready(&f, "tiny");
    // Once fmi2Fatal: 2 m/Δt² overflowed and the factorization panicked.
    let e = s.do_step(0.0, 1e-160).unwrap_err();
    assert_eq!(e.status, fmi2Status::ERROR);
    assert!(e.messages.iter().any(|m| m.contains("step size 1e-160 s is outside the range [") && m.contains(", inf) s")), "{e}");
    // The instance is in the error state, and usable again after a reset.
    s.reset().unwrap();
    let s = ready(&f, "normal");
    s.do_step(0.0, 1e-4).unwrap();
}

/// Byte offsets in a serialized state (bincode, fixed-width integers, little-endian): the
/// layout of `fmi::snapshot::Snapshot`.
struct Layout {
    version: usize,
    fsm: usize,
    time: usize,
    reals: usize,
    model: usize,
}

fn u64_at(b: &[u8], i: usize) -> usize {
    u64::from_le_bytes(b[i..i + 8].try_into().unwrap()) as usize
}

fn layout(b: &[u8]) -> Layout {
    let version = 8 + u64_at(b, 0);
    let (fsm, time) = (version + 4, version + 8);
    let reals = time + 16;
    let mut i = reals;
    for width in [8, 8, 4, 1] {
        i += 8 + width * u64_at(b, i);
    }
    let strings = u64_at(b, i);
    i += 8;
    for _ in 0..strings {
        i += 8 + u64_at(b, i);
    }
    Layout { version, fsm, time, reals, model: i + 1 }
}

/// `b` with the vector whose length is at `at` one element of `width` bytes shorter.
fn shorter(b: &[u8], at: usize, width: usize) -> Vec<u8> {
    let mut out = b.to_vec();
    let n = u64_at(b, at) as u64 - 1;
    out[at..at + 8].copy_from_slice(&n.to_le_bytes());
    out.drain(at + 8..at + 8 + width);
    out
}

#[test]
fn corrupted_serialized_states_are_refused_and_change_nothing() {
    let f = fmu("solid-ring");
    let mut s = ready(&f, "corrupt");
    let pressure = f.real_vr("wall.pressure[1]").unwrap();
    s.set_real(&[pressure], &[1e4]).unwrap();
    s.do_step(0.0, 1e-3).unwrap();
    let good = s.get_state().unwrap();
    let bytes = s.serialize_state(&good).unwrap();
    let l = layout(&bytes);
    assert_eq!(bytes[l.model - 1..=l.model], [0, 1], "dirty = false, then Some(model state)");
    let with = |at: usize, value: &[u8]| {
        let mut b = bytes.clone();
        b[at..at + value.len()].copy_from_slice(value);
        b
    };
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("fatal", with(l.fsm, &8u32.to_le_bytes()), "state machine state 'fatal'"),
        ("step in progress", with(l.fsm, &3u32.to_le_bytes()), "state machine state 'stepInProgress'"),
        ("NaN time", with(l.time, &f64::NAN.to_le_bytes()), "must be finite"),
        ("old version", with(l.version, &1u32.to_le_bytes()), "layout version 1"),
        ("trailing byte", [bytes.as_slice(), &[0]].concat(), "bytes remaining"),
        ("one Real short", shorter(&bytes, l.reals, 8), "the model description has"),
        ("NaN Real", with(l.reals + 8, &f64::NAN.to_le_bytes()), "non-finite value"),
    ];
    let mut expected = [0.0];
    s.get_real(&[pressure], &mut expected).unwrap();
    for (what, corrupted, needle) in cases {
        let e = s.deserialize_state(&corrupted).err().unwrap_or_else(|| panic!("{what}: accepted"));
        assert!(e.messages.iter().any(|m| m.contains(needle)), "{what}: {e}");
        // The refusal puts the instance in the error state; the good state brings it back.
        s.set_state(&good).unwrap();
        let mut x = [0.0];
        s.get_real(&[pressure], &mut x).unwrap();
        assert_eq!(x, expected, "{what}");
    }

    // The model's part: valid for the glue, but the ring has a node less than this model.
    let short_eta = shorter(&bytes, l.model + 1, 8);
    for fresh in [false, true] {
        let mut t = if fresh { f.instantiate("fresh", false, false).unwrap() } else { ready(&f, "stepped") };
        let st = t.deserialize_state(&short_eta).unwrap();
        let e = t.set_state(&st).unwrap_err();
        assert!(e.messages.iter().any(|m| m.contains("invalid FMU state: 'eta' has")), "{e}");
        // Nothing was taken: the good state still continues (once a panic in the next step).
        let st = t.deserialize_state(&bytes).unwrap();
        t.set_state(&st).unwrap();
        t.do_step(1e-3, 1e-3).unwrap();
    }
}

#[test]
fn pointers_that_are_not_instances_or_states_are_refused_before_use() {
    let f = fmu("rcr");
    let fns = f.library.functions;
    // Zeroed memory big enough for an instance: its "magic" is 0.
    let mut junk = vec![0u64; 4096];
    let c = junk.as_mut_ptr() as fmi2Component;
    // SAFETY: the pointers are valid memory, just not instances or states of this library;
    // the entry points read only the magic number before refusing.
    unsafe {
        assert_eq!((fns.fmi2DoStep)(c, 0.0, 1e-3, 1), fmi2Status::ERROR);
        assert_eq!((fns.fmi2GetReal)(c, [0u32].as_ptr(), 1, [0.0].as_mut_ptr()), fmi2Status::ERROR);
        assert_eq!((fns.fmi2SetReal)(c, [0u32].as_ptr(), 1, [0.0].as_ptr()), fmi2Status::ERROR);
        let s = ready(&f, "state");
        assert_eq!((fns.fmi2SetFMUstate)(s.component, junk.as_mut_ptr() as fmi2FMUstate), fmi2Status::ERROR);
        let mut state = junk.as_mut_ptr() as fmi2FMUstate;
        assert_eq!((fns.fmi2FreeFMUstate)(s.component, &mut state), fmi2Status::ERROR);
        assert_eq!(state, junk.as_mut_ptr() as fmi2FMUstate, "not freed, not cleared");
        let mut none: fmi2FMUstate = null_mut();
        assert_eq!((fns.fmi2FreeFMUstate)(s.component, &mut none), fmi2Status::OK, "freeing NULL is a no-op");
    }
}
