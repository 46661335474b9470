//! Scenes end to end: windkessel-0d against the closed form, swapping an outlet, and the
//! messages bad scenes give.

mod common;

use common::*;
use lumped_fmu::closed_form::half_sine_pc;
use lumped_fmu::windkessel::Rcr;

const PERIOD: f64 = 60.0 / 67.0;
const OUTLETS: [(f64, f64, f64, f64); 4] = [
    // Rp, C, Rd, fraction of the inflow (scenes/windkessel-0d.toml)
    (500.0, 0.95e-4, 8500.0, 0.187),
    (1900.0, 0.25e-4, 32200.0, 0.049),
    (750.0, 0.64e-4, 12500.0, 0.128),
    (150.0, 3.17e-4, 2500.0, 0.636),
];

fn q_max() -> f64 {
    5000.0 / 60.0 * std::f64::consts::PI / (2.0 / 3.0)
}

fn inflow(t: f64) -> f64 {
    let s = t.rem_euclid(PERIOD);
    if s < PERIOD / 3.0 {
        q_max() * (std::f64::consts::PI * s / (PERIOD / 3.0)).sin()
    } else {
        0.0
    }
}

fn windkessel_scene() -> std::path::PathBuf {
    root().join("scenes/windkessel-0d.toml")
}

#[test]
fn windkessel_0d_matches_the_closed_form_periodic_state() {
    let dir = scratch("windkessel-0d");
    let out = run(&windkessel_scene(), &dir, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = csv(&dir.join("series.csv"));
    let last_cycle: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] >= 9.0 * PERIOD - 1e-9).collect();
    assert!(last_cycle.len() > 900);
    for (i, &(rp, c, rd, f)) in OUTLETS.iter().enumerate() {
        let m = Rcr::new(rp, c, rd, 0.0, 0.0);
        let col = column(&header, &format!("outlet{}.pressure", i + 1));
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for r in &last_cycle {
            let t = r[0];
            let exact = half_sine_pc(&m, f * q_max(), PERIOD, PERIOD / 3.0, t) + rp * f * inflow(t);
            worst = worst.max((r[col] - exact).abs());
            scale = scale.max(exact.abs());
        }
        eprintln!("outlet{}: max relative error over the last cycle {:.2e}", i + 1, worst / scale);
        assert!(worst / scale < 1e-4, "outlet{}: relative error {}", i + 1, worst / scale);
    }
    let s = summary(&dir);
    assert_eq!(s["status"], "ok");
    assert_eq!(s["steps"], 10000);
}

#[test]
fn swapping_one_outlet_changes_only_that_outlet_as_the_closed_form_says() {
    let base = scratch("swap-base");
    assert!(run(&windkessel_scene(), &base, &[]).status.success());
    let swapped = scratch("swap-resistance");
    let out = run(
        &windkessel_scene(),
        &swapped,
        &["--set", "components.outlet4.fmu=resistance", "--set", "components.outlet4.parameters={ R = 2650.0 }"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let (h, a) = csv(&base.join("series.csv"));
    let (_, b) = csv(&swapped.join("series.csv"));
    let p4 = column(&h, "outlet4.pressure");
    let q = column(&h, "inflow.flow");
    for (ra, rb) in a.iter().zip(&b) {
        for i in 1..4 {
            let col = column(&h, &format!("outlet{i}.pressure"));
            assert_eq!(ra[col].to_bits(), rb[col].to_bits(), "outlet{i} must not change");
        }
        // A resistance: P = R Q with Q = 0.636 × inflow.
        assert!((rb[p4] - 2650.0 * 0.636 * rb[q]).abs() <= 1e-9 * (1.0 + rb[p4].abs()));
    }
}

fn bad(name: &str, text: &str) -> String {
    let dir = scratch(&format!("bad-{name}"));
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    let out = master(&["check", p.to_str().unwrap()]);
    assert!(!out.status.success(), "{name} was accepted");
    stderr(&out)
}

const GOOD: &str = r#"[time]
stop = 0.01
step = 0.001

[components.inflow]
fmu = "inflow"

[components.out]
fmu = "rcr"

[components.pair]
fmu = "affine"

[[connections]]
from = "inflow.flow"
to = "out.flow"
"#;

#[test]
fn bad_scenes_say_what_is_wrong_where() {
    let cases: &[(&str, String, &[&str])] = &[
        ("unknown-component", GOOD.replace("to = \"out.flow\"", "to = \"outlet.flow\""), &[":16:", "unknown component 'outlet'", "components: inflow, out, pair"]),
        ("unknown-variable", GOOD.replace("to = \"out.flow\"", "to = \"out.flw\""), &[":16:", "no variable 'flw'", "Input variables: flow"]),
        ("causality", GOOD.replace("to = \"out.flow\"", "to = \"out.pressure\""), &[":16:", "'pressure' has causality Output", "Input variables"]),
        ("size", GOOD.replace("to = \"out.flow\"", "to = \"pair.u\""), &[":16:", "size mismatch: 'inflow.flow' has 1 elements, 'pair.u' has 4"]),
        ("missing-file", GOOD.replace("fmu = \"rcr\"", "path = \"no/such.fmu\""), &[":9:", "no/such.fmu does not exist"]),
        ("unknown-project-component", GOOD.replace("fmu = \"rcr\"", "fmu = \"rcrr\""), &[":9:", "rcrr.fmu does not exist", "packaged components in", "rcr"]),
        ("malformed-toml", GOOD.replace("step = 0.001", "step = = 0.001"), &[":3:"]),
        ("unknown-field", GOOD.replace("step = 0.001", "step = 0.001\nstpo = 1"), &[":4:", "unknown field `stpo`", "`stop`"]),
        ("unknown-parameter", GOOD.replace("fmu = \"rcr\"", "fmu = \"rcr\"\nparameters = { Rq = 1.0 }"), &[":10:", "no parameter 'Rq'", "Rp, C, Rd, Pd, P0"]),
        ("parameter-type", GOOD.replace("fmu = \"rcr\"", "fmu = \"rcr\"\nparameters = { Rp = \"big\" }"), &[":10:", "parameter 'Rp' of 'out' is a Real"]),
        ("unknown-group-member", format!("{GOOD}\n[coupling]\nscheme = \"implicit\"\ngroup = [\"out\", \"fluid\"]\n"), &[":20:", "unknown component 'fluid' in coupling.group"]),
        ("bad-step", GOOD.replace("step = 0.001", "step = -0.001"), &[":3:", "time.step = -0.001 must be positive"]),
        ("twice-fed", format!("{GOOD}\n[[connections]]\nfrom = \"inflow.flow\"\nto = \"out.flow\"\n"), &[":20:", "already fed by 'inflow.flow'"]),
        ("unknown-output", format!("{GOOD}\n[output]\nvariables = [\"out.presure\"]\n"), &[":19:", "no variable 'presure'", "Output variables: pressure, dP_dQ"]),
    ];
    for (name, text, needles) in cases {
        let err = bad(name, text);
        for n in *needles {
            assert!(err.contains(n), "{name}: expected '{n}' in: {err}");
        }
    }
}

#[test]
fn unit_mismatch_is_named() {
    // pressure-pulse.pressure (dyn/cm2) into rcr.flow (cm3/s).
    let text = GOOD.replace("[components.inflow]\nfmu = \"inflow\"", "[components.inflow]\nfmu = \"pressure-pulse\"").replace("from = \"inflow.flow\"", "from = \"inflow.pressure\"");
    let err = bad("unit", &text);
    assert!(err.contains("unit mismatch: 'inflow.pressure' is in dyn/cm2, 'out.flow' in cm3/s"), "{err}");
}

#[test]
fn a_failing_component_stops_the_run_with_its_message_and_the_files_flushed() {
    // A negative compliance passes the scene check but the FMU refuses it at initialization.
    let dir = scratch("failing-component");
    let out = run(&windkessel_scene(), &dir, &["--set", "components.outlet2.parameters={ C = -1.0 }"]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("component 'outlet2' failed") && err.contains("parameter 'C' = -1"), "{err}");
    assert_eq!(summary(&dir)["status"], "error");
}
