//! `master demo` against the closed-form periodic state of the RCR under the half-sine inflow.

use std::process::Command;

use lumped_fmu::closed_form::half_sine_pc;
use lumped_fmu::windkessel::Rcr;

const MMHG: f64 = 1333.22;

fn fmu(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu").join(format!("{name}.fmu"));
    assert!(p.exists(), "{} is missing: run `cargo xtask fmu` first", p.display());
    p.display().to_string()
}

fn numbers(line: &str) -> Vec<f64> {
    line.split(|c: char| !(c.is_ascii_digit() || c == '.')).filter_map(|w| w.parse().ok()).collect()
}

#[test]
fn demo_prints_the_closed_form_systolic_and_diastolic_pressures() {
    let out = Command::new(env!("CARGO_BIN_EXE_master"))
        .args(["demo", "--inflow", &fmu("inflow"), "--outlet", &fmu("rcr"), "--cycles", "12"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    let line = text.lines().find(|l| l.starts_with("last cycle")).expect(&text);
    let got = numbers(line);

    let m = Rcr::new(95.0, 5.01e-4, 1591.0, 0.0, 0.0);
    let (period, systole) = (60.0 / 67.0, 60.0 / 67.0 / 3.0);
    let q_max = 5000.0 / 60.0 * std::f64::consts::PI * 1.5;
    let q = |s: f64| if s < systole { q_max * (std::f64::consts::PI * s / systole).sin() } else { 0.0 };
    let p: Vec<f64> = (0..100_000).map(|k| k as f64 * period / 100_000.0).map(|s| half_sine_pc(&m, q_max, period, systole, s) + m.rp * q(s)).collect();
    let (sys, dia) = (p.iter().cloned().fold(f64::MIN, f64::max) / MMHG, p.iter().cloned().fold(f64::MAX, f64::min) / MMHG);
    // The demo reports the pressure at 1 ms communication points (the peak can fall between
    // two) after 12 cycles from 80 mmHg (a transient of e^{-12 T/τ} ≈ 1e-6 of the offset).
    assert!((got[0] - sys).abs() < 0.05, "systolic {} vs closed form {sys}", got[0]);
    assert!((got[1] - dia).abs() < 0.05, "diastolic {} vs closed form {dia}", got[1]);
    assert!((got[2] - 5000.0 / 67.0).abs() < 0.1, "stroke volume {}", got[2]);
}

#[test]
fn demo_errors_name_the_problem() {
    let out = Command::new(env!("CARGO_BIN_EXE_master")).args(["demo", "--inflow", "/nonexistent.fmu"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/nonexistent.fmu") && err.contains("cargo xtask fmu"), "{err}");

    let out = Command::new(env!("CARGO_BIN_EXE_master"))
        .args(["demo", "--inflow", &fmu("inflow"), "--outlet", &fmu("rcr"), "--set", "outlet.C=-1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("parameter 'C' = -1"), "{err}");
}

#[test]
fn info_lists_variables_and_capabilities() {
    let out = Command::new(env!("CARGO_BIN_EXE_master")).args(["info", &fmu("heart-motion")]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(text.contains("root.translation[3]") && text.contains("canGetAndSetFMUstate=true"), "{text}");
}
