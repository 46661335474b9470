//! scenes/elastic-tube-1d.toml, the preCICE tutorial's partitioned 1D elastic tube: it runs
//! to the end with IQN-ILS and the tutorial's settings, with the iteration count pinned (the
//! tutorial reports 390 iterations in 100 windows with its C++ solvers, about 9 per window with
//! its Python fluid; docs/tube-1d.md).

mod common;

use common::*;

#[test]
fn the_elastic_tube_converges_with_iqn_ils_in_a_few_iterations_per_step() {
    let dir = scratch("elastic-tube-1d");
    let out = run(&root().join("scenes/elastic-tube-1d.toml"), &dir, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = summary(&dir);
    assert_eq!(s["steps"], 100);
    assert_eq!(s["iterations_total"], 544, "mean {}", s["iterations_mean"]);
    let (_, rows) = csv(&dir.join("coupling.csv"));
    let most = rows.iter().map(|r| r[1]).fold(0.0, f64::max);
    assert!(most <= 20.0, "at most {most} iterations in a step");
    // The inlet flow follows 10 + 3 sin(10πt).
    let (h, series) = csv(&dir.join("series.csv"));
    let q = column(&h, "fluid.probe[1].flow");
    for r in &series {
        assert!((r[q] - (10.0 + 3.0 * (10.0 * std::f64::consts::PI * r[0]).sin())).abs() < 1e-9);
    }
}

#[test]
fn the_mid_point_fluid_with_the_quasi_static_tube_law_fails_and_says_where() {
    let dir = scratch("elastic-tube-1d-midpoint");
    let out = run(
        &root().join("scenes/elastic-tube-1d.toml"),
        &dir,
        &["--set", "components.fluid.parameters={ rho = 1.0, K_R = 0.0, theta = 0.5, inlet_mode = 0, outlet_robin = 1 }"],
    );
    assert!(!out.status.success());
    assert!(stderr(&out).contains("at step"), "{}", stderr(&out));
}
