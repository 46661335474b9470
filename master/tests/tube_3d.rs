//! The pressure-wave tube in 3D (scenes/tube-3d.toml): fluid-3d and solid-membrane through the
//! master. The wave speed against the band 548–574 cm/s and the 1D model on the same tube (and
//! on a Gmsh mesh of it, scenes/tube-3d-gmsh.toml, also read from SimVascular's layout), the
//! fluid's volume change against the wall's swept volume, the supported variant, and the
//! coupling: IQN-ILS against Aitken at Δt = 1e-4 (iterations pinned), explicit coupling
//! diverging, Robin–Neumann converging without acceleration, and explicit Robin–Neumann with
//! the wall's velocity ahead staying stable (and restarting to the same bits).

mod common;

use common::*;

fn scene(name: &str) -> std::path::PathBuf {
    root().join("scenes").join(format!("{name}.toml"))
}

/// The largest |V_f − V_s| over the run against the largest |V_s|: V_f the fluid's volume
/// change, ∫ (inflow − outflow) dt by the trapezoidal rule (the wall's mid-point rule), V_s
/// the wall's swept volume ∫ y·n dS.
fn volume_mismatch(dir: &std::path::Path) -> f64 {
    let (h, rows) = csv(&dir.join("series.csv"));
    let (qi, qo, swept) = (column(&h, "fluid.inlet.flow"), column(&h, "fluid.outlet.flow"), column(&h, "wall.wall.swept_volume"));
    let (mut fluid, mut worst, mut largest) = (0.0, 0.0_f64, 0.0_f64);
    for w in rows.windows(2) {
        fluid += 0.5 * (w[1][0] - w[0][0]) * (w[0][qi] - w[0][qo] + w[1][qi] - w[1][qo]);
        worst = worst.max((fluid - w[1][swept]).abs());
        largest = largest.max(w[1][swept].abs());
    }
    worst / largest
}

#[test]
fn the_3d_wave_travels_at_the_tube_speed_and_the_wall_sweeps_the_fluid_volume() {
    let dir = scratch("tube-3d");
    let out = run(&scene("tube-3d"), &dir, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let c3 = wave_speed(&dir);
    let dir1 = scratch("tube-3d-vs-1d");
    let out = run(&scene("tube-1d"), &dir1, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let c1 = wave_speed(&dir1);
    eprintln!("tube-3d: wave speed {c3:.1} cm/s; the 1D model on the same tube {c1:.1} cm/s ({:+.2}%)", 100.0 * (c3 / c1 - 1.0));
    assert!(c3 > 548.0 * 0.95 && c3 < 574.0 * 1.05, "wave speed {c3} cm/s outside 5% of 548-574");
    assert!((c3 / c1 - 1.0).abs() < 0.05, "3D {c3} against 1D {c1}");
    // Measured 565.5: pinned to 1%, so that a change to the fluid or the wall shows.
    assert!((c3 / 565.5 - 1.0).abs() < 0.01, "{c3}");

    let mismatch = volume_mismatch(&dir);
    eprintln!("tube-3d: fluid volume change against the wall's swept volume: {mismatch:.2e}");
    // Measured 2.22e-7.
    assert!(mismatch < 1e-6, "{mismatch}");

    // IQN-ILS, 8 steps reused: measured 890 iterations over 100 steps.
    let s = summary(&dir);
    assert_eq!(s["steps"], 100);
    let total = s["iterations_total"].as_u64().unwrap();
    assert!((850..=940).contains(&total), "IQN-ILS: {total} iterations");
}

/// The same tube on a mesh Gmsh made (scenes/tube-3d-gmsh.toml, tests/data/gmsh-tube.msh: 709
/// unstructured nodes against the swept tube's 2665): the wave in the band and near the swept
/// tube's speed, the volumes agreeing as closely, the coupling as hard.
#[test]
fn the_wave_on_a_gmsh_mesh_travels_as_on_the_swept_tube() {
    let dir = scratch("tube-3d-gmsh");
    let out = run(&scene("tube-3d-gmsh"), &dir, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let c = wave_speed(&dir);
    let mismatch = volume_mismatch(&dir);
    let total = summary(&dir)["iterations_total"].as_u64().unwrap();
    eprintln!("tube-3d-gmsh: wave speed {c:.1} cm/s (swept tube: 565.5), volume mismatch {mismatch:.2e}, {total} iterations");
    assert!(c > 548.0 * 0.95 && c < 574.0 * 1.05, "wave speed {c} cm/s outside 5% of 548-574");
    // Measured 555.5, 1.8% under the swept tube's 565.5 on a quarter of its nodes.
    assert!((c / 565.5 - 1.0).abs() < 0.03, "{c}");
    // Measured 2.60e-7.
    assert!(mismatch < 1e-6, "{mismatch}");
    // Measured 892 over 100 steps (the swept tube: 884).
    assert!((850..=940).contains(&total), "IQN-ILS: {total} iterations");
}

/// The same Gmsh mesh read from SimVascular's mesh-complete layout (scenes/tube-3d-simvascular.toml,
/// tests/data/simvascular-tube/): the same nodes, faces and numbers, so the same series to the
/// last digit.
#[test]
fn a_simvascular_mesh_complete_folder_runs_as_the_gmsh_file_it_holds() {
    let (gmsh, simvascular) = (scratch("tube-3d-gmsh-twin"), scratch("tube-3d-simvascular"));
    for (name, dir) in [("tube-3d-gmsh", &gmsh), ("tube-3d-simvascular", &simvascular)] {
        let out = run(&scene(name), dir, &[]);
        assert!(out.status.success(), "{name}: {}", stderr(&out));
    }
    let (a, b) = (csv(&gmsh.join("series.csv")), csv(&simvascular.join("series.csv")));
    assert_eq!(a.0, b.0);
    assert_eq!(a.1, b.1, "the two runs differ");
}

/// With the wall velocity of the velocity step extrapolated (second order) instead of lagged,
/// the wave stays in the band, the volumes still agree, and the coupling is no harder.
#[test]
fn the_extrapolated_wall_velocity_keeps_the_wave_and_the_volume() {
    let dir = scratch("tube-3d-extrapolated");
    let out = run(&scene("tube-3d"), &dir, &["--set", "components.fluid.parameters.wall_extrapolation=1"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let c = wave_speed(&dir);
    let mismatch = volume_mismatch(&dir);
    let total = summary(&dir)["iterations_total"].as_u64().unwrap();
    eprintln!("tube-3d, extrapolated wall velocity: wave speed {c:.1} cm/s, volume mismatch {mismatch:.2e}, {total} iterations");
    assert!(c > 548.0 && c < 574.0, "wave speed {c} cm/s outside 548-574");
    // Measured 557.0 (565.5 lagged): pinned to 1%.
    assert!((c / 557.0 - 1.0).abs() < 0.01, "{c}");
    // Measured 2.19e-7.
    assert!(mismatch < 1e-6, "{mismatch}");
    // Measured 900 over 100 steps (890 lagged).
    assert!((860..=940).contains(&total), "IQN-ILS: {total} iterations");
}

#[test]
fn tissue_support_speeds_up_the_3d_wave() {
    let dir = scratch("tube-3d-supported");
    let out = run(&scene("tube-3d-supported"), &dir, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let c3 = wave_speed(&dir);
    let dir1 = scratch("tube-3d-supported-1d");
    let out = run(&scene("tube-1d"), &dir1, &["--set", "components.wall.parameters={ R0 = 0.5, h = 0.1, E = 3e6, nu = 0.3, rho_s = 1.2, \"region[1].k_s\" = 1e6 }"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let c1 = wave_speed(&dir1);
    let law = 574.17 * (1.0 + 1e6 * (1.0 - 0.09) * 0.25 / 3e5_f64).sqrt();
    eprintln!("tube-3d-supported: wave speed {c3:.1} cm/s; 1D {c1:.1}; tube law {law:.1} ({:+.2}%, {:+.2}%)", 100.0 * (c3 / c1 - 1.0), 100.0 * (c3 / law - 1.0));
    // Measured 697.8, 6.9% below 1D and 8.4% below the tube law: the short pulse (about 2.7R
    // long) is dispersed by the radial inertia of the blood, which the 1D model has not.
    assert!((c3 / 697.8 - 1.0).abs() < 0.01, "{c3}");
    assert!(c3 < c1 && c3 > 0.9 * law, "{c3} against 1D {c1} and the tube law {law}");
    assert!(volume_mismatch(&dir) < 1e-6);
}

#[test]
fn iqn_ils_needs_fewer_iterations_than_aitken_and_explicit_coupling_diverges() {
    // The first 3 ms at Δt = 1e-4: the pulse enters; ρf μ_max/(ρs h) ≈ 42 here.
    let mut mean = Vec::new();
    for acceleration in ["iqn-ils", "aitken", "iqn-imvj"] {
        let dir = scratch(&format!("tube-3d-{acceleration}"));
        let set = format!("coupling.acceleration={acceleration}");
        let out = run(&scene("tube-3d"), &dir, &["--set", "time.stop=0.003", "--set", &set]);
        assert!(out.status.success(), "{acceleration}: {}", stderr(&out));
        let s = summary(&dir);
        assert_eq!(s["steps"], 30);
        let m = s["iterations_mean"].as_f64().unwrap();
        eprintln!("tube-3d, {acceleration}: {m:.2} iterations per step");
        mean.push(m);
    }
    assert!(mean[0] < mean[1], "IQN-ILS {} against Aitken {}", mean[0], mean[1]);
    // Measured: IQN-ILS 9.50 (9.73 before the fields were weighed by their tolerances),
    // Aitken 49.70 (first ω = 0.05), IQN-IMVJ 8.93 (its Jacobian carried from step to step
    // instead of IQN-ILS's 8 reused steps of columns).
    assert!((9.0..10.5).contains(&mean[0]), "IQN-ILS {}", mean[0]);
    assert!((45.0..55.0).contains(&mean[1]), "Aitken {}", mean[1]);
    assert!((8.0..9.4).contains(&mean[2]) && mean[2] < mean[0], "IQN-IMVJ {} against IQN-ILS {}", mean[2], mean[0]);

    let dir = scratch("tube-3d-explicit");
    let out = run(&scene("tube-3d"), &dir, &["--set", "time.stop=0.003", "--set", "coupling.scheme=explicit"]);
    // The oscillation grows by orders of magnitude per step (without the limit: wall velocity
    // residual 79, 3.6e3, 2.1e5, ... 9.4e16 until BiCGSTAB fails at step 7). The first step
    // starts at rest (relative residual 1 by construction, passed); the second leaves 1.018
    // against coupling.explicit_max_residual = 1e-3, and the run ends there as diverged with
    // the growth in the message and the steps before on disk.
    assert_eq!(out.status.code(), Some(3), "explicit coupling should diverge: {}", stderr(&out));
    let s = summary(&dir);
    let message = s["message"].as_str().unwrap();
    assert_eq!(s["status"], "diverged");
    assert!(message.starts_with("at step 1 (t = 0.0001): explicit coupling left a relative residual of 1.018e0 on field 'wall.wall.velocity'"), "{message}");
    assert!(message.contains("absolute: 7.885e1 -> 3.587e3, 4.549e1 times in 1 step."), "{message}");
    let (_, rows) = csv(&dir.join("series.csv"));
    assert_eq!(rows.len(), 2, "the initial row and the accepted first step");
    eprintln!("tube-3d, explicit: {message}");
}

#[test]
fn robin_neumann_converges_with_the_plain_fixed_point_where_dirichlet_neumann_diverges() {
    // coupling.interface = "robin-neumann": the membrane's normal compliance goes to the
    // fluid with its velocity, and the fluid's pressure step takes the wall's flux in Robin
    // form; the fluid's boundary inertia goes to the wall with its force, and the wall takes
    // it into its step. The first 3 ms at Δt = 1e-4, tolerance 1e-6, no acceleration (ω = 1).
    let plain = ["--set", "time.stop=0.003", "--set", "coupling.acceleration=constant", "--set", "coupling.omega=1"];
    let dn = scratch("tube-3d-dn-plain");
    let out = run(&scene("tube-3d"), &dn, &plain);
    assert_eq!(out.status.code(), Some(3), "Dirichlet-Neumann without acceleration should diverge: {}", stderr(&out));
    assert!(stderr(&out).contains("diverges at step 0"), "{}", stderr(&out));

    let robin = scratch("tube-3d-robin");
    let out = run(&scene("tube-3d"), &robin, &[&plain[..], &["--set", "coupling.interface=robin-neumann"]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let iterations = summary(&robin)["iterations_total"].as_u64().unwrap();
    let reference = scratch("tube-3d-robin-reference");
    let out = run(&scene("tube-3d"), &reference, &["--set", "time.stop=0.003"]);
    assert!(out.status.success(), "{}", stderr(&out));
    // Against Dirichlet–Neumann with IQN-ILS at the same tolerance, where the pulse is
    // (probes 2 and 3; further on the pressure is still near 0): measured 2.2e-6 and 9.3e-5.
    let ((h, a), (_, b)) = (csv(&robin.join("series.csv")), csv(&reference.join("series.csv")));
    for k in [2, 3] {
        let i = column(&h, &format!("fluid.probe[{k}].pressure"));
        let diff: f64 = a.iter().zip(&b).map(|(x, y)| (x[i] - y[i]).powi(2)).sum();
        let norm: f64 = b.iter().map(|y| y[i].powi(2)).sum();
        let d = (diff / norm).sqrt();
        eprintln!("tube-3d, Robin-Neumann: {iterations} iterations in 30 steps; probe {k} pressure {d:.2e} from Dirichlet-Neumann");
        assert!(d < 5e-4, "probe {k}: {d}");
    }
    // Pinned: 7.97 per step, against 9.50 for Dirichlet–Neumann with IQN-ILS (above); 8.13
    // before each step started from the wall's velocity ahead; 9.00 with the wall's
    // compliance alone, without the fluid's inertia in the wall's step.
    assert_eq!(iterations, 239);

    // With IQN-ILS on top, starting from the wall's velocity ahead (the explicit
    // Robin–Neumann step as the first pass): 6.20 per step, against 9.50 for
    // Dirichlet–Neumann with IQN-ILS (183 before the Robin diagonal went into the pressure
    // preconditioner: its solves stop at other iterates within their tolerance).
    let accelerated = scratch("tube-3d-robin-iqn-ils");
    let out = run(&scene("tube-3d"), &accelerated, &["--set", "time.stop=0.003", "--set", "coupling.interface=robin-neumann"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(summary(&accelerated)["iterations_total"], 186);
}

#[test]
fn explicit_robin_neumann_with_the_wall_s_velocity_ahead_stays_stable() {
    // Explicit Dirichlet–Neumann diverges at step 1 (above). Under explicit Robin–Neumann the
    // master hands the fluid the membrane's `wall.robin.ahead.velocity`, its velocity at the
    // end of the step under the load it holds, with the compliance for the pressure's change:
    // one pass per step, stable over the whole 10 ms (without the velocity ahead it blew up at
    // step 46). Its splitting error is large: the outlet pressure against the implicit run.
    let dir = scratch("tube-3d-robin-explicit");
    let out = run(&scene("tube-3d"), &dir, &["--set", "coupling.scheme=explicit", "--set", "coupling.interface=robin-neumann"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = summary(&dir);
    assert_eq!((s["steps"].as_u64(), s["iterations_total"].as_u64()), (Some(100), Some(100)));
    let reference = scratch("tube-3d-robin-explicit-reference");
    let out = run(&scene("tube-3d"), &reference, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let ((h, a), (_, b)) = (csv(&dir.join("series.csv")), csv(&reference.join("series.csv")));
    let distance = |name: &str| {
        let i = column(&h, name);
        let diff: f64 = a.iter().zip(&b).map(|(x, y)| (x[i] - y[i]).powi(2)).sum();
        let norm: f64 = b.iter().map(|y| y[i].powi(2)).sum();
        (diff / norm).sqrt()
    };
    let (pressure, displacement) = (distance("fluid.probe[5].pressure"), distance("wall.probe[3].displacement"));
    let peak = a.iter().map(|r| r[column(&h, "fluid.probe[3].pressure")].abs()).fold(0.0, f64::max);
    eprintln!("tube-3d, explicit Robin-Neumann: outlet pressure {pressure:.3e}, mid-length displacement {displacement:.3e} from the implicit run; peak mid-length pressure {peak:.4e}");
    // Measured: 0.366 and 0.102, peak 1.39e4 (the implicit run: 1.50e4).
    assert!(pressure < 0.45 && displacement < 0.15, "{pressure} {displacement}");
    assert!(peak < 2e4, "bounded: {peak}");
}

#[test]
fn an_explicit_robin_neumann_run_restarts_to_the_same_bits() {
    // The velocity ahead is the wall's output, held in its FMU state and not in the master's:
    // a restart reads it again from the restored wall before its first step.
    let dir = scratch("tube-3d-robin-explicit-restart");
    let short = ["--set", "time.stop=0.002", "--set", "coupling.scheme=explicit", "--set", "coupling.interface=robin-neumann"];
    let plain = dir.join("plain");
    let out = run(&scene("tube-3d"), &plain, &short);
    assert!(out.status.success(), "{}", stderr(&out));
    let resumed = dir.join("resumed");
    let out = run(&scene("tube-3d"), &resumed, &[&short[..], &["--checkpoint-every", "10"]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let out = master(&["run", "--restart", resumed.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(summary(&resumed)["restarted_from_step"], 10);
    for f in ["series.csv", "coupling.csv"] {
        let read = |d: &std::path::Path| std::fs::read(d.join(f)).unwrap();
        assert!(read(&plain) == read(&resumed), "{f} differs after the restart");
    }
}
