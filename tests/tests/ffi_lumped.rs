//! The lumped components' binaries, called through their exported C functions: symbols, GUID,
//! NULL pointers, value references, the state machine, FMU states and serialization.

use std::ffi::CString;
use std::process::Command;
use std::ptr::{null, null_mut};

use fmi::ffi::*;
use fmi::import::{Fmu, Slave};
use tests::{fmu, COMPONENTS, EVERY_COMPONENT};

fn ready(f: &Fmu, name: &str, params: &[(&str, f64)]) -> Slave {
    let s = f.instantiate(name, false, false).unwrap();
    s.setup_experiment(0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    for (p, x) in params {
        s.set_real(&[f.real_vr(p).unwrap()], &[*x]).unwrap();
    }
    s.exit_initialization_mode().unwrap();
    s
}

fn messages(s: &Slave) -> String {
    s.take_messages().into_iter().map(|m| m.message).collect::<Vec<_>>().join("\n")
}

#[test]
fn every_library_exports_exactly_the_fmi2_common_and_co_simulation_functions() {
    let mut expected: Vec<&str> = EXPORTED_FUNCTIONS.to_vec();
    expected.sort();
    for name in EVERY_COMPONENT {
        let f = fmu(name);
        let out = Command::new("nm").args(["-D", "--defined-only"]).arg(&f.library.path).output().expect("nm (binutils) is installed");
        let text = String::from_utf8_lossy(&out.stdout);
        let mut symbols: Vec<&str> = text.lines().filter_map(|l| l.split_whitespace().last()).filter(|s| s.starts_with("fmi2")).collect();
        symbols.sort();
        assert_eq!(symbols, expected, "{name}");
        assert_eq!(expected.len(), 34);
        let flags = Command::new("readelf").arg("-d").arg(&f.library.path).output().unwrap();
        assert!(String::from_utf8_lossy(&flags.stdout).contains("NODELETE"), "{name} is not linked with -z nodelete");
    }
}

#[test]
fn a_wrong_guid_gives_null_and_says_why() {
    let f = fmu("rcr");
    let e = fmi::import::Slave::instantiate(f.library.clone(), "x", "{not-the-guid}", &f.resource_uri(), false, false).err().unwrap();
    assert_eq!(e.function, "fmi2Instantiate");
    assert!(e.messages.iter().any(|m| m.contains("GUID mismatch") && m.contains("{not-the-guid}")), "{e}");
}

#[test]
fn model_exchange_and_null_arguments_are_refused_at_instantiation() {
    let f = fmu("rcr");
    let fns = f.library.functions;
    let guid = CString::new(f.model_description.guid.clone()).unwrap();
    let name = CString::new("x").unwrap();
    // SAFETY: valid strings; NULL callbacks are what is tested.
    let c = unsafe { (fns.fmi2Instantiate)(name.as_ptr(), fmi2CoSimulation, guid.as_ptr(), null(), null(), 0, 0) };
    assert!(c.is_null());
    let e = Slave::instantiate(f.library.clone(), "", &f.model_description.guid, "", false, false).err().unwrap();
    assert!(e.messages.iter().any(|m| m.contains("instanceName")), "{e}");
}

#[test]
fn null_pointers_and_empty_arrays() {
    let f = fmu("rcr");
    let s = ready(&f, "nulls", &[]);
    let fns = f.library.functions;
    let mut x = [0.0];
    // SAFETY: the calls pass NULL on purpose; the FMU must check before dereferencing.
    unsafe {
        assert_eq!((fns.fmi2GetReal)(null_mut(), [0u32].as_ptr(), 1, x.as_mut_ptr()), fmi2Status::ERROR);
        assert_eq!((fns.fmi2DoStep)(null_mut(), 0.0, 1e-3, 1), fmi2Status::ERROR);
        // n == 0: the pointers are never looked at.
        assert_eq!((fns.fmi2GetReal)(s.component, null(), 0, null_mut()), fmi2Status::OK);
        assert_eq!((fns.fmi2SetReal)(s.component, null(), 0, null()), fmi2Status::OK);
        assert_eq!((fns.fmi2GetReal)(s.component, null(), 1, x.as_mut_ptr()), fmi2Status::ERROR);
    }
    assert!(messages(&s).contains("argument vr[] is NULL"));
    // SAFETY: freeing NULL is a no-op.
    unsafe { (fns.fmi2FreeInstance)(null_mut()) };
}

#[test]
fn an_unknown_value_reference_is_an_error_that_names_it() {
    let f = fmu("rcr");
    let s = ready(&f, "vr", &[]);
    let e = s.get_real(&[1, 999], &mut [0.0, 0.0]).unwrap_err();
    assert!(e.messages.iter().any(|m| m.contains("unknown value reference 999")), "{e}");
    assert!(s.get_integer(&[0], &mut [0]).is_err(), "rcr has no Integer variables");
}

#[test]
fn illegal_call_sequences_are_refused_and_after_an_error_only_what_the_standard_allows_works() {
    let f = fmu("rcr");
    let s = f.instantiate("seq", false, false).unwrap();
    let flow = f.real_vr("flow").unwrap();
    let pressure = f.real_vr("pressure").unwrap();
    // doStep before initialization.
    let e = s.do_step(0.0, 1e-3).unwrap_err();
    assert!(e.messages.iter().any(|m| m.contains("illegal call sequence") && m.contains("instantiated")), "{e}");
    // Now in the error state: no stepping, no initialization, but values can be read, and reset works.
    assert!(s.enter_initialization_mode().is_err());
    assert!(s.get_real(&[pressure], &mut [0.0]).is_ok());
    s.reset().unwrap();
    s.setup_experiment(0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    assert!(s.do_step(0.0, 1e-3).is_err(), "doStep in initialization mode");
    s.reset().unwrap();
    s.setup_experiment(0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    s.exit_initialization_mode().unwrap();
    assert!(s.setup_experiment(0.0, None).is_err(), "setupExperiment after initialization");
    s.reset().unwrap();
    s.setup_experiment(0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    s.exit_initialization_mode().unwrap();
    s.set_real(&[flow], &[10.0]).unwrap();
    s.do_step(0.0, 1e-3).unwrap();
    // A step from the wrong time.
    let e = s.do_step(0.5, 1e-3).unwrap_err();
    assert!(e.messages.iter().any(|m| m.contains("currentCommunicationPoint = 0.5")), "{e}");
    s.terminate().err().expect("terminate in the error state is illegal");
}

#[test]
fn fixed_parameters_cannot_change_after_initialization_and_outputs_cannot_be_set() {
    let f = fmu("rcr");
    let s = ready(&f, "fixed", &[]);
    let e = s.set_real(&[f.real_vr("Rp").unwrap()], &[1.0]).unwrap_err();
    assert!(e.messages.iter().any(|m| m.contains("'Rp' is fixed")), "{e}");
    let s = ready(&f, "out", &[]);
    let e = s.set_real(&[f.real_vr("pressure").unwrap()], &[1.0]).unwrap_err();
    assert!(e.messages.iter().any(|m| m.contains("'pressure'") && m.contains("Output")), "{e}");
}

#[test]
fn invalid_parameters_are_rejected_at_exit_initialization_with_their_range() {
    for (name, param, value, needle) in [
        ("rcr", "C", -1.0, "parameter 'C' = -1 cm5/dyn is invalid: valid range is (0, inf)"),
        ("rcr", "Rp", -5.0, "parameter 'Rp'"),
        ("resistance", "R", -1.0, "parameter 'R'"),
        ("rc", "C", 0.0, "parameter 'C'"),
        ("wk4", "L", 0.0, "parameter 'L'"),
        ("inflow", "heart_rate", 0.0, "parameter 'heart_rate'"),
        ("inflow", "systolic_fraction", 1.5, "parameter 'systolic_fraction'"),
        ("heart-motion", "period", -1.0, "parameter 'period'"),
        ("pressure-pulse", "duration", 0.0, "parameter 'duration'"),
    ] {
        let f = fmu(name);
        let s = f.instantiate("bad", false, false).unwrap();
        s.setup_experiment(0.0, None).unwrap();
        s.enter_initialization_mode().unwrap();
        s.set_real(&[f.real_vr(param).unwrap()], &[value]).unwrap();
        let e = s.exit_initialization_mode().unwrap_err();
        assert!(e.messages.iter().any(|m| m.contains(needle)), "{name}.{param}: {e}");
    }
}

#[test]
fn a_non_finite_input_is_an_error_and_never_a_nan_output() {
    let f = fmu("rcr");
    let s = ready(&f, "nan", &[]);
    let (flow, pressure) = (f.real_vr("flow").unwrap(), f.real_vr("pressure").unwrap());
    s.set_real(&[flow], &[5.0]).unwrap();
    s.do_step(0.0, 1e-3).unwrap();
    for bad in [f64::NAN, f64::INFINITY] {
        let s = ready(&f, "nan", &[]);
        let e = s.set_real(&[flow], &[bad]).unwrap_err();
        assert!(e.messages.iter().any(|m| m.contains("must be finite")), "{e}");
        let mut p = [0.0];
        s.get_real(&[pressure], &mut p).unwrap();
        assert!(p[0].is_finite());
    }
    let s = ready(&f, "nan-derivative", &[]);
    assert!(s.set_input_derivatives(&[flow], &[f64::NAN]).is_err());
}

/// Run `rcr` with Q = 50 + 40 sin(2πt) from `from` to `to` steps of h, with input derivatives.
fn drive(s: &Slave, f: &Fmu, from: usize, to: usize, h: f64) -> Vec<u64> {
    let (flow, pressure, dpdq) = (f.real_vr("flow").unwrap(), f.real_vr("pressure").unwrap(), f.real_vr("dP_dQ").unwrap());
    let q = |t: f64| 50.0 + 40.0 * (2.0 * std::f64::consts::PI * t).sin();
    let mut bits = Vec::new();
    for k in from..to {
        let t = k as f64 * h;
        s.set_real(&[flow], &[q(t)]).unwrap();
        s.set_input_derivatives(&[flow], &[(q(t + h) - q(t)) / h]).unwrap();
        s.do_step(t, h).unwrap();
        let mut out = [0.0; 2];
        s.get_real(&[pressure, dpdq], &mut out).unwrap();
        bits.extend(out.iter().map(|x| x.to_bits()));
    }
    bits
}

#[test]
fn get_and_set_state_continues_bitwise_identically() {
    let f = fmu("rcr");
    let mut s = ready(&f, "state", &[("P0", 8e4)]);
    let h = 1e-3;
    drive(&s, &f, 0, 50, h);
    let state = s.get_state().unwrap();
    let first = drive(&s, &f, 50, 100, h);
    s.set_state(&state).unwrap();
    let again = drive(&s, &f, 50, 100, h);
    assert_eq!(first, again);
}

#[test]
fn a_serialized_state_continues_bitwise_identically_in_a_fresh_instance() {
    let f = fmu("rcr");
    let mut s = ready(&f, "a", &[("P0", 8e4)]);
    let h = 1e-3;
    drive(&s, &f, 0, 50, h);
    let state = s.get_state().unwrap();
    let bytes = s.serialize_state(&state).unwrap();
    let first = drive(&s, &f, 50, 100, h);

    // A fresh instance, never initialized, takes the state and continues.
    let mut fresh = f.instantiate("b", false, false).unwrap();
    let restored = fresh.deserialize_state(&bytes).unwrap();
    fresh.set_state(&restored).unwrap();
    let again = drive(&fresh, &f, 50, 100, h);
    assert_eq!(first, again);

    // A state of another model is refused.
    let other = fmu("rc");
    let mut o = other.instantiate("c", false, false).unwrap();
    let e = o.deserialize_state(&bytes).err().unwrap();
    assert!(e.messages.iter().any(|m| m.contains("GUID")), "{e}");
}

#[test]
fn the_state_of_every_component_round_trips() {
    for name in COMPONENTS {
        let f = fmu(name);
        let mut s = ready(&f, "rt", &[]);
        let outputs: Vec<u32> = f
            .model_description
            .model_variables
            .variables
            .iter()
            .filter(|v| v.causality() == fmi::model_description::Causality::Output)
            .map(|v| v.value_reference)
            .collect();
        let run = |s: &Slave, from: usize| {
            let mut all = Vec::new();
            for k in from..from + 20 {
                s.do_step(k as f64 * 0.01, 0.01).unwrap();
                let mut out = vec![0.0; outputs.len()];
                s.get_real(&outputs, &mut out).unwrap();
                all.extend(out.iter().map(|x| x.to_bits()));
            }
            all
        };
        run(&s, 0);
        let st = s.get_state().unwrap();
        let bytes = s.serialize_state(&st).unwrap();
        let a = run(&s, 20);
        let mut fresh = f.instantiate("fresh", false, false).unwrap();
        let st2 = fresh.deserialize_state(&bytes).unwrap();
        fresh.set_state(&st2).unwrap();
        assert_eq!(a, run(&fresh, 20), "{name}");
    }
}

#[test]
fn directional_derivative_of_the_rcr_is_rp_and_dp_dq_is_the_step_derivative() {
    let f = fmu("rcr");
    let s = ready(&f, "dd", &[("Rp", 700.0)]);
    let (flow, pressure, dpdq) = (f.real_vr("flow").unwrap(), f.real_vr("pressure").unwrap(), f.real_vr("dP_dQ").unwrap());
    let mut d = [0.0];
    s.directional_derivative(&[pressure], &[flow], &[2.0], &mut d).unwrap();
    assert_eq!(d[0], 1400.0);
    // dP_dQ against a finite difference of the step map through the binary.
    let h = 2e-3;
    let mut s2 = ready(&f, "fd", &[("Rp", 700.0), ("P0", 5e4)]);
    let st = s2.get_state().unwrap();
    let p_end = |s: &Slave, q1: f64| {
        s.set_real(&[flow], &[3.0]).unwrap();
        s.set_input_derivatives(&[flow], &[(q1 - 3.0) / h]).unwrap();
        s.do_step(0.0, h).unwrap();
        let mut p = [0.0; 2];
        s.get_real(&[pressure, dpdq], &mut p).unwrap();
        p
    };
    let plus = p_end(&s2, 10.0 + 1e-3);
    s2.set_state(&st).unwrap();
    let minus = p_end(&s2, 10.0 - 1e-3);
    let fd = (plus[0] - minus[0]) / 2e-3;
    assert!((fd - plus[1]).abs() < 1e-6 * fd, "{fd} vs {}", plus[1]);
}

#[test]
fn instances_on_their_own_threads_do_not_share_anything() {
    let f = fmu("rcr");
    let alone: Vec<Vec<u64>> = (0..4)
        .map(|i| {
            let s = ready(&f, "t", &[("Rd", 1000.0 * (i + 1) as f64)]);
            drive(&s, &f, 0, 200, 1e-3)
        })
        .collect();
    let together: Vec<Vec<u64>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..4)
            .map(|i| {
                let f = f.clone();
                scope.spawn(move || {
                    let s = ready(&f, "t", &[("Rd", 1000.0 * (i + 1) as f64)]);
                    drive(&s, &f, 0, 200, 1e-3)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(alone, together);
}

#[test]
fn debug_logging_is_honoured_and_unknown_categories_are_refused() {
    let f = fmu("rcr");
    let s = f.instantiate("log", true, false).unwrap();
    s.setup_experiment(0.0, None).unwrap();
    assert!(s.take_messages().iter().any(|m| m.category == "logCalls"), "logging on: calls are logged");
    let fns = f.library.functions;
    let cats = [CString::new("logCalls").unwrap()];
    let ptrs: Vec<_> = cats.iter().map(|c| c.as_ptr()).collect();
    // SAFETY: live instance, one valid category string.
    assert_eq!(unsafe { (fns.fmi2SetDebugLogging)(s.component, 0, 1, ptrs.as_ptr()) }, fmi2Status::OK);
    s.take_messages();
    s.enter_initialization_mode().unwrap();
    assert!(!s.take_messages().iter().any(|m| m.category == "logCalls"), "logCalls switched off");
    let bad = [CString::new("logNonsense").unwrap()];
    let ptrs: Vec<_> = bad.iter().map(|c| c.as_ptr()).collect();
    // SAFETY: as above.
    assert_eq!(unsafe { (fns.fmi2SetDebugLogging)(s.component, 1, 1, ptrs.as_ptr()) }, fmi2Status::ERROR);
    assert!(messages(&s).contains("unknown log category 'logNonsense'"));
    // Switching everything off silences errors too.
    let quiet = ready(&f, "quiet", &[]);
    // SAFETY: live instance, no categories.
    unsafe { (fns.fmi2SetDebugLogging)(quiet.component, 0, 0, null()) };
    assert!(quiet.get_real(&[999], &mut [0.0]).is_err());
    assert!(quiet.take_messages().is_empty());
}

#[test]
fn table_components_report_missing_and_malformed_tables() {
    let f = fmu("inflow");
    let s = f.instantiate("t", false, false).unwrap();
    s.setup_experiment(0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    let fns = f.library.functions;
    let vr_mode = [f.model_description.variable("mode").unwrap().1.value_reference];
    let vr_table = [f.model_description.variable("table").unwrap().1.value_reference];
    // Write a malformed table next to the good one.
    std::fs::write(f.dir.join("resources/broken.csv"), "phase,flow\n0,1\n0.5,oops\n").unwrap();
    let name = CString::new("broken.csv").unwrap();
    // SAFETY: live instance, valid arrays of one element.
    unsafe {
        assert_eq!((fns.fmi2SetInteger)(s.component, vr_mode.as_ptr(), 1, [1].as_ptr()), fmi2Status::OK);
        assert_eq!((fns.fmi2SetString)(s.component, vr_table.as_ptr(), 1, [name.as_ptr()].as_ptr()), fmi2Status::OK);
    }
    let e = s.exit_initialization_mode().unwrap_err();
    assert!(e.messages.iter().any(|m| m.contains("broken.csv") && m.contains("line 3") && m.contains("'oops'")), "{e}");

    let s = f.instantiate("t", false, false).unwrap();
    s.setup_experiment(0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    let missing = CString::new("missing.csv").unwrap();
    // SAFETY: as above.
    unsafe {
        (fns.fmi2SetInteger)(s.component, vr_mode.as_ptr(), 1, [1].as_ptr());
        (fns.fmi2SetString)(s.component, vr_table.as_ptr(), 1, [missing.as_ptr()].as_ptr());
    }
    let e = s.exit_initialization_mode().unwrap_err();
    assert!(e.messages.iter().any(|m| m.contains("missing.csv") && m.contains("no such file")), "{e}");
}

#[test]
fn inflow_table_mode_reproduces_the_half_sine() {
    let f = fmu("inflow");
    let fns = f.library.functions;
    let flow = f.real_vr("flow").unwrap();
    let run = |mode: i32, interpolation: i32| {
        let s = f.instantiate("q", false, false).unwrap();
        s.setup_experiment(0.0, None).unwrap();
        s.enter_initialization_mode().unwrap();
        let vrs = [
            f.model_description.variable("mode").unwrap().1.value_reference,
            f.model_description.variable("interpolation").unwrap().1.value_reference,
        ];
        // SAFETY: live instance, arrays of two.
        unsafe { (fns.fmi2SetInteger)(s.component, vrs.as_ptr(), 2, [mode, interpolation].as_ptr()) };
        s.exit_initialization_mode().unwrap();
        let h = 60.0 / 67.0 / 640.0;
        (0..640)
            .map(|k| {
                s.do_step(k as f64 * h, h).unwrap();
                let mut q = [0.0];
                s.get_real(&[flow], &mut q).unwrap();
                q[0]
            })
            .collect::<Vec<f64>>()
    };
    let exact = run(0, 0);
    let q_max = exact.iter().cloned().fold(0.0, f64::max);
    let (period, systole) = (60.0 / 67.0, 60.0 / 67.0 / 3.0);
    let (h, delta) = (period / 640.0, period / 64.0);
    let linear = run(1, 0);
    let fourier = run(1, 1);
    for (k, ((e, l), fo)) in exact.iter().zip(&linear).zip(&fourier).enumerate() {
        let t = (k + 1) as f64 * h;
        if (k + 1) % 10 == 0 {
            // On a sample both interpolations give the table value.
            assert!((e - l).abs() < 1e-6 * q_max && (e - fo).abs() < 1e-6 * q_max, "at t = {t}: {e} {l} {fo}");
        }
        // Away from the kinks at s = 0 and s = systole, linear interpolation of a smooth
        // function errs by at most (Δ²/8) max|Q''|.
        let s = t % period;
        let segment = (s / delta).floor() * delta;
        let has_kink = |x: f64| segment <= x && x <= segment + delta;
        if !has_kink(systole) && !has_kink(0.0) && !has_kink(period) {
            let bound = delta * delta / 8.0 * q_max * (std::f64::consts::PI / systole).powi(2);
            assert!((e - l).abs() <= bound * 1.001, "at t = {t}: error {} above the bound {bound}", (e - l).abs());
        }
    }
}

#[test]
fn a_malformed_packaging_config_gives_null_and_says_what_is_wrong() {
    // A private copy: other tests of this binary use the shared unpacked fluid-1d.
    let file = tests::target_dir().join("fmu/fluid-1d.fmu");
    let f = Fmu::unpack(&file, &tests::unpack_dir("fluid-1d-bad-config")).unwrap();
    for (config, needle) in [("nodes = 1\n", "nodes = 1"), ("nodez = 10\n", "unknown field `nodez`"), ("probes = [99.0]\n", "outside the tube")] {
        std::fs::write(f.dir.join("resources/config.toml"), config).unwrap();
        let e = f.instantiate("bad-config", false, false).err().expect("refused");
        assert!(e.messages.iter().any(|m| m.contains("config.toml") && m.contains(needle)), "{config}: {e}");
    }
    std::fs::remove_file(f.dir.join("resources/config.toml")).unwrap();
    assert!(f.instantiate("default-config", false, false).is_ok());
}

#[test]
fn heart_motion_passes_through_its_table_with_consistent_rates() {
    let f = fmu("heart-motion");
    let table = std::fs::read_to_string(f.dir.join("resources/heart-motion.csv")).unwrap();
    let rows: Vec<Vec<f64>> = table
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("phase"))
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 10, "ten phases");
    let period = 60.0 / 67.0;
    let names: Vec<String> = (1..=3).map(|i| format!("root.translation[{i}]")).chain((1..=3).map(|i| format!("root.rotation[{i}]"))).collect();
    let rates: Vec<String> = (1..=3).map(|i| format!("root.translation_rate[{i}]")).chain((1..=3).map(|i| format!("root.rotation_rate[{i}]"))).collect();
    let vr = |n: &String| f.real_vr(n).unwrap();
    let (vrs, rate_vrs): (Vec<u32>, Vec<u32>) = (names.iter().map(vr).collect(), rates.iter().map(vr).collect());
    // Step to each phase of the second cycle (periodicity) and read the motion there.
    let s = ready(&f, "heart", &[]);
    let h = period / 1000.0;
    let mut values = Vec::new();
    for k in 0..2000 {
        s.do_step(k as f64 * h, h).unwrap();
        let (mut v, mut r) = (vec![0.0; 6], vec![0.0; 6]);
        s.get_real(&vrs, &mut v).unwrap();
        s.get_real(&rate_vrs, &mut r).unwrap();
        values.push((v, r));
    }
    for (j, row) in rows.iter().enumerate() {
        let k = 1000 + (row[0] * 1000.0).round() as usize - 1; // after step k the time is (k+1) h
        for c in 0..6 {
            assert!((values[k].0[c] - row[c + 1]).abs() < 1e-9, "phase {j}, {}: {} vs {}", names[c], values[k].0[c], row[c + 1]);
        }
    }
    // Rates: the derivative of the (Fourier) interpolant, against central differences.
    for k in [1100, 1333, 1777] {
        for c in 0..6 {
            let fd = (values[k + 1].0[c] - values[k - 1].0[c]) / (2.0 * h);
            assert!((values[k].1[c] - fd).abs() < 1e-3 * (1.0 + fd.abs()), "{}: {} vs {fd}", rates[c], values[k].1[c]);
        }
    }
}
