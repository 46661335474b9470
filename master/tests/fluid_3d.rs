//! The 3D fluid through the master: steady Poiseuille flow with an RCR outlet
//! (scenes/poiseuille.toml) and Womersley flow (scenes/womersley.toml), against their closed
//! forms; VTU snapshots into the run directory.

mod common;

use common::*;
use fluid_fmu::three_d::womersley::Womersley;
use num_complex::Complex64 as C;
use std::f64::consts::PI;

const MU: f64 = 0.04;
const RHO: f64 = 1.06;
const R: f64 = 0.5;

#[test]
fn poiseuille_pressure_drop_centreline_velocity_and_rcr_pressure() {
    let dir = scratch("poiseuille");
    let out = run(&root().join("scenes/poiseuille.toml"), &dir, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (h, rows) = csv(&dir.join("series.csv"));
    let last = rows.last().unwrap();
    let q = 1.0;
    let drop = last[column(&h, "fluid.probe[1].pressure")] - last[column(&h, "fluid.probe[3].pressure")];
    let expected_drop = 8.0 * MU * 1.0 * q / (PI * R.powi(4));
    let centre = last[column(&h, "fluid.probe[2].velocity")];
    let expected_centre = 2.0 * q / (PI * R * R);
    let outlet = last[column(&h, "outlet.pressure")];
    let expected_outlet = (100.0 + 900.0) * q + 1000.0;
    let e = [(drop - expected_drop) / expected_drop, (centre - expected_centre) / expected_centre, (outlet - expected_outlet) / expected_outlet];
    eprintln!("poiseuille: drop {drop:.4} ({:+.2e}), centreline {centre:.4} ({:+.2e}), outlet pressure {outlet:.2} ({:+.2e})", e[0], e[1], e[2]);
    // Measured with the projection fluid: +1.97e-2, +1.91e-2, 0 (to round-off): the P1–P1
    // discretization error of this 32×8×16 mesh, as in the kernel's own test on it
    // (fluid-fmu/src/projection/tests.rs, which refines to 64×16×32 for 0.5% at order 1.9).
    assert!(e[..2].iter().all(|x| x.abs() < 0.025), "{e:?}");
    assert!(e[2].abs() < 1e-6, "{e:?}");
    assert_eq!(rows.len(), 51, "50 steps of 0.1 s after t = 0");
}

const F: f64 = 0.6005846909128125;
/// The zero-mean run's centreline error (measured 8.8e-2, against 2.2e-2 with a mean flow) is
/// pinned in this band.
const LOW: f64 = 0.075;
const HIGH: f64 = 0.1;

/// L2 errors over the second period of flow at mid-length, centreline velocity and pressure
/// gradient of a womersley.toml run with Q = mean + 2 sin ωt, against the closed form.
fn womersley_errors(dir: &std::path::Path, mean: f64) -> Vec<f64> {
    let (h, rows) = csv(&dir.join("series.csv"));
    let w = Womersley::new(R, 2.0 * PI * F, RHO, MU);
    assert!((w.alpha() - 5.0).abs() < 1e-6);
    // Q = mean + 2 sin ωt = mean + Re(−2i e^{iωt}); the mean part is Poiseuille's.
    let closed = |t: f64| {
        let z = C::new(0.0, -2.0) * C::from_polar(1.0, 2.0 * PI * F * t);
        let flow = mean + z.re;
        let centre = (z * w.unit_profile(0.0)).re + 2.0 * mean / (PI * R * R);
        let gradient = (z * w.unit_gradient()).re + 8.0 * MU * mean / (PI * R.powi(4));
        (flow, centre, gradient)
    };
    let (p1, p3, uc, q2) = (column(&h, "fluid.probe[1].pressure"), column(&h, "fluid.probe[3].pressure"), column(&h, "fluid.probe[2].velocity"), column(&h, "fluid.probe[2].flow"));
    let mut sums = [0.0; 6];
    for r in rows.iter().filter(|r| r[0] > 1.0 / F + 1e-9) {
        let (flow, centre, gradient) = closed(r[0]);
        let got = [r[q2], r[uc], (r[p1] - r[p3]) / 0.5];
        for (k, want) in [flow, centre, gradient].iter().enumerate() {
            sums[2 * k] += (got[k] - want).powi(2);
            sums[2 * k + 1] += want * want;
        }
    }
    (0..3).map(|k| (sums[2 * k] / sums[2 * k + 1]).sqrt()).collect()
}

#[test]
fn womersley_centreline_velocity_pressure_gradient_and_flow_over_a_period() {
    let dir = scratch("womersley");
    let out = run(&root().join("scenes/womersley.toml"), &dir, &["--set", "components.fluid.parameters.snapshot_interval=0.8"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let e = womersley_errors(&dir, 2.0);
    eprintln!("womersley (α = 5): L2 errors over the second period: flow {:.3e}, centreline velocity {:.3e}, pressure gradient {:.3e}", e[0], e[1], e[2]);
    assert!(e.iter().all(|&x| x < 0.03), "{e:?}");
    // Snapshots at t = 0, 0.8, 1.6, 2.4, 3.2 into <run>/fluid.
    let snapshots = std::fs::read_dir(dir.join("fluid")).unwrap().filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "vtu")).count();
    assert_eq!(snapshots, 5);
    let series = std::fs::read_to_string(dir.join("fluid/fluid-3d.pvd")).unwrap();
    assert_eq!(series.matches("<DataSet").count(), 5, "{series}");
    assert!(series.contains("timestep=\"3.2\" group=\"\" part=\"0\" file=\"fluid-3d-00004.vtu\""), "{series}");
}

#[test]
fn zero_mean_womersley_flow_enters_through_the_outlet_and_loses_accuracy() {
    // Without a mean flow, blood enters through the do-nothing outlet for half of each period,
    // a poor inflow boundary: the centreline error is several times the mean-flow case's.
    // Pinned so that a better outlet condition shows.
    let dir = scratch("womersley-zero-mean");
    let out = run(&root().join("scenes/womersley.toml"), &dir, &["--set", "components.inflow.parameters.mean=0.0", "--set", "components.fluid.parameters.womersley_mean=0.0"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let e = womersley_errors(&dir, 0.0);
    eprintln!("womersley (α = 5), zero mean: L2 errors over the second period: flow {:.3e}, centreline velocity {:.3e}, pressure gradient {:.3e}", e[0], e[1], e[2]);
    assert!(e[1] > LOW && e[1] < HIGH, "centreline error {}", e[1]);
}
