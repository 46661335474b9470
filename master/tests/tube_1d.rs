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
    assert_eq!(s["iterations_total"], 1980, "mean {}", s["iterations_mean"]);
}

/// The outlet as an RCR (Rp the characteristic impedance), inside or outside the implicit group.
const RCR_OUTLET: &str = "components.outlet={ fmu = \"rcr\", parameters = { Rp = 731.06, Rd = 7310.6, C = 1e-4, Pd = 0.0, P0 = 0.0 } }";
const OUTLET_COLUMNS: &str = "output.variables=[\"fluid.probe[3].pressure\", \"fluid.outlet.flow\", \"outlet.pressure\"]";

#[test]
fn an_rcr_outlet_inside_the_implicit_group_converges_and_agrees_with_the_staggered_one() {
    // Inside the group the fluid takes the RCR's pressure as given (outlet_robin = 0) and the
    // master iterates it with the wall's area. The outlet pressure starts at 0, so it needs an
    // absolute tolerance; IQN-ILS weighs each field by the residual its tolerance accepts.
    // Before, the weights were 1/‖H(x)‖ of the step's first image, and the run diverged at
    // step 0 (and, with P0 = 1e4, at 9.45 ms, where the first image of the outlet pressure
    // passed near zero).
    let implicit = scratch("tube-1d-rcr-implicit");
    let out = run(&scene(), &implicit, &[
        "--set", RCR_OUTLET, "--set", OUTLET_COLUMNS,
        "--set", "components.fluid.parameters={ rho = 1.0, K_R = 0.7539822368615503, inlet_mode = 1, outlet_robin = 0 }",
        "--set", "coupling.group=[\"fluid\", \"wall\", \"outlet\"]",
        "--set", "coupling.convergence=[{ field = \"wall.wall.area\", relative = 1e-9 }, { field = \"outlet.pressure\", relative = 1e-6, absolute = 1e-3 }]",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let staggered = scratch("tube-1d-rcr-staggered");
    let out = run(&scene(), &staggered, &["--set", RCR_OUTLET, "--set", OUTLET_COLUMNS]);
    assert!(out.status.success(), "{}", stderr(&out));

    // The staggered outlet corrects a held pressure by Rp ΔQ, exact for the resistance but a
    // step behind on the capacitor: the two differ by 1.7e-4 (relative L2) over the run.
    let ((h, a), (_, b)) = (csv(&implicit.join("series.csv")), csv(&staggered.join("series.csv")));
    for name in ["fluid.probe[3].pressure", "fluid.outlet.flow", "outlet.pressure"] {
        let c = column(&h, name);
        let diff: f64 = a.iter().zip(&b).map(|(x, y)| (x[c] - y[c]).powi(2)).sum::<f64>().sqrt();
        let scale: f64 = b.iter().map(|y| y[c] * y[c]).sum::<f64>().sqrt();
        eprintln!("tube-1d, RCR outlet: {name} implicit against staggered {:.2e}", diff / scale);
        assert!(diff < 5e-4 * scale, "{name}: relative L2 difference {}", diff / scale);
    }
    // Pinned: 5.21 iterations per step inside the group (the staggered outlet: 4.96).
    assert_eq!(summary(&implicit)["iterations_total"], 2083, "mean {}", summary(&implicit)["iterations_mean"]);
}

#[test]
fn iqn_imvj_carries_its_jacobian_and_needs_fewer_iterations_than_iqn_ils() {
    // The scene's IQN-ILS reuses 8 steps of columns (1980 iterations); IQN-IMVJ keeps a
    // multi-vector Jacobian, merged every 16 steps by a truncated SVD. Pinned.
    let dir = scratch("tube-1d-imvj");
    let out = run(&scene(), &dir, &["--set", "coupling.acceleration=iqn-imvj"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = summary(&dir);
    assert_eq!(s["iterations_total"], 1743, "mean {}", s["iterations_mean"]);
    // The same answer, to the tolerance: against a run converged to 1e-13 (IQN-ILS, 7.30
    // iterations per step), the mid pressure differs by 1.06e-5 of its peak with IQN-IMVJ and
    // 3.35e-5 with IQN-ILS at the scene's 1e-9. (The pressure is not an interface field: a
    // 1e-9 error in the areas is one in dA/dt, which the incompressible-like fluid of a step
    // turns into a far larger one in the pressure.)
    let tight = scratch("tube-1d-tight");
    let out = run(&scene(), &tight, &["--set", "coupling.convergence=[{ field = \"wall.wall.area\", relative = 1e-13 }]", "--set", "coupling.max_iterations=200"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let ((h, a), (_, b)) = (csv(&dir.join("series.csv")), csv(&tight.join("series.csv")));
    let c = column(&h, "fluid.probe[3].pressure");
    let largest = b.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
    let diff = a.iter().zip(&b).map(|(x, y)| (x[c] - y[c]).abs()).fold(0.0, f64::max);
    eprintln!("tube-1d: IQN-IMVJ against a run converged to 1e-13, mid pressure {:.2e} of its peak", diff / largest);
    assert!(diff < 2e-5 * largest, "{diff} of {largest}");
}

#[test]
fn the_three_qr_filters_converge_and_their_iterations_are_pinned() {
    // IQN-ILS with the scene's 8 reused steps, each filter at its default limit (the scene
    // sets none: 1e-3, and 1e-6 for QR1). QR3 (the default) and QR2 test the same criterion
    // (one updates, one rebuilds): 1980 and 1996 iterations. QR1's test against the whole R
    // keeps more nearly dependent columns: 3257 (docs/master.md#qr-filters).
    let mut totals = Vec::new();
    for kind in ["qr3", "qr2", "qr1"] {
        let dir = scratch(&format!("tube-1d-{kind}"));
        let out = run(&scene(), &dir, &["--set", &format!("coupling.filter_type={kind}")]);
        assert!(out.status.success(), "{kind}: {}", stderr(&out));
        totals.push(summary(&dir)["iterations_total"].as_u64().unwrap());
    }
    assert_eq!(totals, vec![1980, 1996, 3257]);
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

/// Equal up to the last bit, which serde_json's parser (without float_roundtrip) may miss.
fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 4.0 * f64::EPSILON * b.abs()
}

/// The largest relative residual in a run's coupling.csv, and the number of its rows.
fn coupling_residuals(dir: &std::path::Path) -> (f64, usize) {
    let (h, rows) = csv(&dir.join("coupling.csv"));
    let col = column(&h, "wall.wall.area.residual_rel");
    (rows.iter().map(|r| r[col]).fold(0.0, f64::max), rows.len())
}

/// Explicit coupling blows up on the tube (added mass 40 times the wall's): the run ends as
/// diverged at the first step whose pass leaves more than coupling.explicit_max_residual,
/// names the field, the step and the growth, and writes no step after it (with predictor 1
/// the values reached 8.9e15 dyn/cm² before the fluid failed; issue 18, point 5).
#[test]
fn explicit_coupling_ends_as_diverged_before_its_values_leave_physics() {
    for predictor in ["0", "1"] {
        let dir = scratch(&format!("tube-1d-explicit-{predictor}"));
        let out = run(&scene(), &dir, &["--set", "coupling.scheme=explicit", "--set", &format!("coupling.predictor={predictor}")]);
        assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
        let s = summary(&dir);
        assert_eq!(s["status"], "diverged");
        let message = s["message"].as_str().unwrap();
        assert!(message.contains("at step 2 (t = ") && message.contains("field 'wall.wall.area'") && message.contains("coupling.explicit_max_residual = 1e-3"), "{message}");
        // Measured: relative 3.2e-4 -> 9.5e-4 -> 1.6e-3 (predictor 0) or 6.4e-2 (predictor 1).
        assert!(message.contains("3.197e-4 -> 9.510e-4 -> "), "{message}");
        assert_eq!(s["steps"], 2);
        let (max, rows) = coupling_residuals(&dir);
        assert_eq!(rows, 2, "only the accepted steps are in coupling.csv");
        assert!(max <= 1e-3, "{max}");
        assert_eq!(s["residual_max"][0]["field"], "wall.wall.area");
        assert!(same(s["residual_max"][0]["relative"].as_f64().unwrap(), max));
        let (h, series) = csv(&dir.join("series.csv"));
        assert_eq!(series.len(), 3, "the initial row and the two accepted steps");
        let p = column(&h, "fluid.probe[1].pressure");
        assert!(series.iter().all(|r| r[p].abs() < 2.0 * AMPLITUDE), "no non-physical pressure is written");
    }
}

/// Without the limit the explicit run goes to the end (predictor 0) and summary.json says
/// what it left: the largest relative residual of coupling.csv, 7.6e-3 (issue 18: status ok
/// with the peak pressure 44% below the implicit one).
#[test]
fn explicit_coupling_reports_the_largest_residual_it_leaves() {
    let dir = scratch("tube-1d-explicit-nolimit");
    let out = run(&scene(), &dir, &["--set", "coupling.scheme=explicit", "--set", "coupling.explicit_max_residual=inf"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = summary(&dir);
    assert_eq!(s["status"], "ok");
    let (max, rows) = coupling_residuals(&dir);
    assert_eq!(rows, 400);
    let m = &s["residual_max"][0];
    assert!(same(m["relative"].as_f64().unwrap(), max));
    assert!((7.5e-3..7.7e-3).contains(&max), "{max}");
    let (h, rows) = csv(&dir.join("coupling.csv"));
    let at = rows.iter().find(|r| r[column(&h, "wall.wall.area.residual_rel")] == max).unwrap()[0];
    assert!(same(m["time"].as_f64().unwrap(), at));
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
