//! Robin–Neumann coupling in 1D (coupling.interface = "robin-neumann"): the wall's area goes
//! to the fluid with its Robin data, and the fluid takes it as A = A_w + C (p − p_w). On the
//! preCICE elastic tube and the pressure-wave tube, against the Dirichlet–Neumann solution
//! converged tightly; iteration counts pinned; explicit Robin–Neumann stable where the
//! explicit Dirichlet–Neumann pass is not.

mod common;

use common::*;

/// Largest relative L2 difference over the probe pressures of two runs.
fn pressure_difference(a: &std::path::Path, b: &std::path::Path, probes: usize) -> f64 {
    let ((ha, ra), (hb, rb)) = (csv(&a.join("series.csv")), csv(&b.join("series.csv")));
    assert_eq!(ra.len(), rb.len());
    (1..=probes)
        .map(|k| {
            let name = format!("fluid.probe[{k}].pressure");
            let (ia, ib) = (column(&ha, &name), column(&hb, &name));
            let diff: f64 = ra.iter().zip(&rb).map(|(x, y)| (x[ia] - y[ib]).powi(2)).sum();
            let norm: f64 = ra.iter().map(|x| x[ia].powi(2)).sum();
            (diff / norm).sqrt()
        })
        .fold(0.0, f64::max)
}

fn iterations(dir: &std::path::Path) -> u64 {
    summary(dir)["iterations_total"].as_u64().unwrap()
}

#[test]
fn the_elastic_tube_converges_in_three_iterations_to_the_dirichlet_neumann_answer() {
    // The reference: Dirichlet–Neumann with IQN-ILS, converged to 1e-10 on the area.
    let reference = scratch("robin-1d-reference");
    let out = run(&root().join("scenes/elastic-tube-1d.toml"), &reference, &["--set", "coupling.convergence=[{ field = \"wall.wall.area\", relative = 1e-10 }]"]);
    assert!(out.status.success(), "{}", stderr(&out));

    // Robin–Neumann with the plain fixed point (constant relaxation 1), the scene's default.
    let robin = scratch("robin-1d-elastic");
    let out = run(&root().join("scenes/elastic-tube-1d-robin.toml"), &robin, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let d = pressure_difference(&robin, &reference, 3);
    eprintln!("elastic-tube-1d-robin: {} iterations, pressure {d:.2e} from the tight Dirichlet-Neumann run", iterations(&robin));
    // At 1e-5 on the area the Robin iterate lands within 1e-7 (measured 6e-9); the
    // Dirichlet–Neumann run at the same tolerance lands 5.3e-4 away (docs/tube-1d.md).
    assert!(d < 1e-7, "{d}");
    // Pinned: 2.96 per step, against 5.44 for IQN-ILS on the area alone (elastic_tube_1d).
    assert_eq!(iterations(&robin), 296);

    // Explicit: one pass a step, stable, within 2% (measured 1.46e-2). The explicit
    // Dirichlet–Neumann pass is refused at step 0 (its residual, 6.9e-2, is above the limit)
    // and, let run, ends 155% away.
    let explicit = scratch("robin-1d-explicit");
    let out = run(&root().join("scenes/elastic-tube-1d-robin.toml"), &explicit, &["--set", "coupling.scheme=explicit"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let d = pressure_difference(&explicit, &reference, 3);
    eprintln!("explicit Robin-Neumann: pressure {d:.2e} from the implicit answer");
    assert!(d < 2e-2, "{d}");
    let dn = scratch("robin-1d-explicit-dn");
    let out = run(&root().join("scenes/elastic-tube-1d.toml"), &dn, &["--set", "coupling.scheme=explicit"]);
    assert!(!out.status.success() && stderr(&out).contains("explicit coupling left a relative residual"), "{}", stderr(&out));
    let out = run(&root().join("scenes/elastic-tube-1d.toml"), &dn, &["--set", "coupling.scheme=explicit", "--set", "coupling.explicit_max_residual=inf", "--overwrite"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let d = pressure_difference(&dn, &reference, 3);
    eprintln!("explicit Dirichlet-Neumann: pressure {d:.2e} from the implicit answer");
    assert!(d > 1.0, "{d}");
}

#[test]
fn the_pressure_wave_tube_with_a_ring_that_has_inertia_takes_fewer_iterations() {
    // tube-1d: the ring with inertia, whose Robin data is its step's own response (exact
    // but for the area's curvature in η). Plain fixed point against IQN-ILS on the area (1980).
    let robin = scratch("robin-1d-tube");
    let out = run(&root().join("scenes/tube-1d.toml"), &robin, &["--set", "coupling.interface=robin-neumann", "--set", "coupling.acceleration=constant", "--set", "coupling.omega=1"]);
    assert!(out.status.success(), "{}", stderr(&out));
    // The reference: Dirichlet–Neumann converged to 1e-12 on the area.
    let reference = scratch("robin-1d-tube-reference");
    let out = run(&root().join("scenes/tube-1d.toml"), &reference, &["--set", "coupling.convergence=[{ field = \"wall.wall.area\", relative = 1e-12 }]", "--set", "coupling.max_iterations=400"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let d = pressure_difference(&robin, &reference, 5);
    eprintln!("tube-1d, Robin-Neumann: {} iterations, pressure {d:.2e} from Dirichlet-Neumann at 1e-12", iterations(&robin));
    // Measured 1.1e-7; the scene's own Dirichlet–Neumann run at the same 1e-9 is 8.2e-5 away.
    assert!(d < 1e-6, "{d}");
    // 1201 (3.00 per step) since each step starts from the ring's area ahead; 1600 before.
    assert_eq!(iterations(&robin), 1201);
}

#[test]
fn robin_neumann_without_robin_data_is_refused_by_name() {
    // The rigid aorta's group is the fluid and its RCR outlets, which offer no Robin data:
    // the option says so instead of running Dirichlet–Neumann.
    let dir = scratch("robin-1d-refused");
    let out = run(&root().join("scenes/aorta-rigid.toml"), &dir, &["--set", "coupling.interface=robin-neumann"]);
    let e = stderr(&out);
    assert!(!out.status.success(), "{e}");
    assert!(e.contains("coupling.interface = \"robin-neumann\"") && e.contains("Robin data") && e.contains("robin.*"), "{e}");
}

#[test]
fn a_predictor_that_robin_neumann_overrides_is_warned_about() {
    // Each Robin–Neumann step of tube-1d starts from the ring's area ahead: a predictor set on
    // the scene does not reach that field, and `check` says so.
    let scene = root().join("scenes/tube-1d.toml");
    let out = master(&["check", scene.to_str().unwrap(), "--set", "coupling.interface=robin-neumann", "--set", "coupling.predictor=2"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("warning: coupling.predictor = 2 does not act on wall.wall.area or its Robin data"), "{}", stderr(&out));
    let out = master(&["check", scene.to_str().unwrap(), "--set", "coupling.interface=robin-neumann"]);
    assert!(out.status.success() && !stderr(&out).contains("predictor"), "{}", stderr(&out));
}
