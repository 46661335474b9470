//! The pressure-wave tube in 1D (scenes/tube-1d.toml): fluid-1d and solid-ring through the
//! master, against the tube law, with the volume balance, the supported variant, explicit
//! coupling failing, and the iteration count of IQN-ILS pinned.

mod common;

use common::*;

fn scene() -> std::path::PathBuf {
    root().join("scenes/tube-1d.toml")
}

#[test]
fn the_wave_travels_at_the_tube_law_speed_and_volume_is_conserved() {
    let dir = scratch("tube-1d");
    let out = run(&scene(), &dir, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let c = wave_speed(&dir);
    eprintln!("tube-1d: wave speed {c:.1} cm/s");
    assert!(c > 548.0 * 0.97 && c < 574.0 * 1.03, "wave speed {c} cm/s outside 3% of 548-574");

    // Inflow − outflow − change of volume, over the run, against the inflow volume.
    let (h, rows) = csv(&dir.join("series.csv"));
    let (qi, qo, v) = (column(&h, "fluid.inflow"), column(&h, "fluid.outlet.flow"), column(&h, "fluid.volume"));
    let (mut vin, mut vout) = (0.0, 0.0);
    for w in rows.windows(2) {
        let dt = w[1][0] - w[0][0];
        vin += 0.5 * (w[0][qi] + w[1][qi]) * dt;
        vout += 0.5 * (w[0][qo] + w[1][qo]) * dt;
    }
    let change = rows.last().unwrap()[v] - rows[0][v];
    let imbalance = (vin - vout - change).abs() / vin;
    eprintln!("tube-1d: volume imbalance {imbalance:.2e} of the inflow volume {vin:.5} cm³");
    assert!(imbalance < 1e-6, "volume imbalance {imbalance}");

    // IQN-ILS with reuse of 8 steps: pinned, so that a change that slows convergence shows.
    let s = summary(&dir);
    assert_eq!(s["steps"], 400);
    assert_eq!(s["iterations_total"], 1982, "mean {}", s["iterations_mean"]);
}

#[test]
fn tissue_support_stiffens_the_tube_as_the_tube_law_says() {
    let dir = scratch("tube-1d-supported");
    let out = run(&scene(), &dir, &["--set", "components.wall.parameters={ R0 = 0.5, h = 0.1, E = 3e6, nu = 0.3, rho_s = 1.2, \"region[1].k_s\" = 1e6 }"]);
    assert!(out.status.success(), "{}", stderr(&out));
    // dA/dp = 2πR/(E h/((1−ν²)R²) + k_s): c = c0 √(1 + k_s (1−ν²) R²/(E h)).
    let hoop = 3e6 * 0.1 / (0.91 * 0.25);
    let expected = (3e6f64 * 0.1 / (2.0 * 0.5 * 0.91)).sqrt() * (1.0f64 + 1e6 / hoop).sqrt();
    let c = wave_speed(&dir);
    eprintln!("tube-1d with k_s = 1e6: wave speed {c:.1} cm/s, tube law {expected:.1}");
    assert!((c - expected).abs() / expected < 0.03, "{c} vs {expected}");
}

#[test]
fn explicit_coupling_fails_on_the_tube_and_the_master_says_where() {
    let dir = scratch("tube-1d-explicit");
    let out = run(&scene(), &dir, &["--set", "coupling.scheme=explicit", "--set", "coupling.predictor=1"]);
    assert!(!out.status.success(), "explicit coupling should not survive the added mass");
    let err = stderr(&out);
    assert!(err.contains("component 'fluid' failed at step") && err.contains("results up to step"), "{err}");
    let s = summary(&dir);
    assert_eq!(s["status"], "error");
    assert!(s["steps"].as_u64().unwrap() < 20, "it fails within the first steps");
}

/// A short run of the tube as the stability map makes it (docs/stability-1d.md).
fn sweep_run(name: &str, dt: f64, k_s: f64, coupling: &[&str]) -> (serde_json::Value, std::process::Output) {
    let dir = scratch(name);
    let wall = format!("components.wall.parameters={{ R0 = 0.5, h = 0.1, E = 3e6, nu = 0.3, rho_s = 1.2, \"region[1].k_s\" = {k_s:?} }}");
    let (step, stop) = (format!("time.step={dt:?}"), format!("time.stop={:?}", 40.0 * dt));
    let mut args = vec![
        "--set", &step, "--set", &stop, "--set", &wall, "--set", "coupling.max_iterations=200", "--set", "coupling.reuse=0",
        "--set", "coupling.convergence=[{ relative = 1e-8 }]",
    ];
    for c in coupling {
        args.extend(["--set", c]);
    }
    let out = run(&scene(), &dir, &args);
    (summary(&dir), out)
}

#[test]
fn iqn_ils_converges_at_every_time_step_of_the_sweep() {
    let mut means = Vec::new();
    for dt in [1e-3, 1e-4, 1e-5] {
        let (s, out) = sweep_run(&format!("sweep-iqn-{dt}"), dt, 0.0, &["coupling.acceleration=iqn-ils", "coupling.omega=0.01"]);
        assert!(out.status.success(), "Δt = {dt}: {}", stderr(&out));
        means.push(s["iterations_mean"].as_f64().unwrap());
    }
    // Pinned from the map: more iterations as Δt shrinks from 1e-3 to 1e-4 (the added mass grows).
    assert_eq!(means, vec![13.325, 16.45, 13.775], "{means:?}");
}

#[test]
fn tissue_support_makes_constant_relaxation_converge_where_it_diverged() {
    let constant = ["coupling.acceleration=constant", "coupling.omega=0.1"];
    let (unsupported, out) = sweep_run("sweep-constant-0", 1e-3, 0.0, &constant);
    assert_eq!(out.status.code(), Some(3));
    assert_eq!(unsupported["status"], "diverged");
    assert!(unsupported["message"].as_str().unwrap().contains("the residual grew"), "{}", unsupported["message"]);
    let (supported, out) = sweep_run("sweep-constant-1e7", 1e-3, 1e7, &constant);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(supported["iterations_mean"], 108.575);
}
