use super::womersley::Womersley;
use super::*;
use crate::inlet_profile::{InletProfile, Profile};
use mesh::tube::{Centreline, TubeMesh, TubeSpec};
use std::f64::consts::PI;

use super::test_support::{params, radius_of, MU, RHO};

/// The Poiseuille velocity error (nodal RMS at mid-length, polygon section included) falls at
/// orders 1.58 and 1.63 over three levels of refinement (measured); pinned in this band.
const ORDER_LOW: f64 = 1.4;
const ORDER_HIGH: f64 = 1.9;

/// Inlet nodes that are not wall nodes.
fn inlet_interior(m: &TubeMesh) -> Vec<usize> {
    (0..m.per_slice() - m.spec.around).collect()
}

/// A straight tube with the wall at rest, the inlet given by `profile(node)` (velocity along
/// +z) and the outlet at pressure 0.
fn flow_driven(m: &TubeMesh) -> NavierStokes {
    let mut dirichlet = m.wall_nodes.clone();
    dirichlet.extend(inlet_interior(m));
    NavierStokes::new(params(), m.nodes.clone(), m.tets.clone(), Boundaries { dirichlet, traction: vec![m.outlet.clone()], ..Default::default() }).unwrap()
}

/// Steady Poiseuille flow with the exact parabolic profile at the inlet: relative errors of
/// the pressure gradient and the centreline velocity against 8μQ/(πR⁴) and 2Q/(πR²), and the
/// RMS error of the axial velocity at the mid-section's nodes against the parabola, relative
/// to the centreline velocity.
fn poiseuille(around: usize, rings: usize, along: usize) -> (f64, f64, f64) {
    let (r, l, u_mean) = (0.5, 2.0, 1.0);
    let m = TubeMesh::sweep(&Centreline::straight(l), &TubeSpec { radius: r, around, rings, along }).unwrap();
    let mut ns = flow_driven(&m);
    let mut given = vec![[0.0; 3]; ns.dirichlet_nodes().len()];
    for (d, &i) in ns.dirichlet_nodes().to_vec().iter().enumerate() {
        if i < m.per_slice() - m.spec.around {
            let rr = radius_of(&m, i) / r;
            given[d] = [0.0, 0.0, 2.0 * u_mean * (1.0 - rr * rr)];
        }
    }
    for _ in 0..4 {
        ns.step(10.0, &given, &[0.0]).unwrap();
    }
    let q = -ns.flux(&m.inlet);
    let (ka, kb) = (along / 4, 3 * along / 4);
    let gradient = (ns.mean_pressure(&m.section(ka)) - ns.mean_pressure(&m.section(kb))) / (m.slices[kb].s - m.slices[ka].s);
    let expected_gradient = 8.0 * MU * q / (PI * r.powi(4));
    let expected_centre = 2.0 * q / (PI * r * r);
    let mid = m.centre_node(along / 2);
    let u_centre = ns.state.u[mid][2];
    let rms = ((0..m.per_slice()).map(|j| {
        let i = mid + j;
        let rr = radius_of(&m, i) / r;
        (ns.state.u[i][2] - expected_centre * (1.0 - rr * rr)).powi(2)
    }).sum::<f64>() / m.per_slice() as f64).sqrt();
    ((gradient - expected_gradient) / expected_gradient, (u_centre - expected_centre) / expected_centre, rms / expected_centre)
}

#[test]
fn poiseuille_pressure_gradient_and_centreline_velocity() {
    // The scene's mesh (scenes/poiseuille.toml) is 32x8x16. Measured (release): gradient
    // -7.8e-3, centreline +1.6e-3.
    let levels = [poiseuille(8, 2, 4), poiseuille(16, 4, 8), poiseuille(32, 8, 16)];
    for (k, e) in levels.iter().enumerate() {
        eprintln!("Poiseuille level {k}: gradient {:+.3e}, centreline {:+.3e}, section velocity RMS {:.3e}", e.0, e.1, e.2);
    }
    let fine = levels[2];
    assert!(fine.0.abs() < 0.01, "pressure gradient error {}", fine.0);
    assert!(fine.1.abs() < 0.01, "centreline velocity error {}", fine.1);
    let orders = [(levels[0].2 / levels[1].2).log2(), (levels[1].2 / levels[2].2).log2()];
    eprintln!("Poiseuille: velocity error order under refinement {orders:.2?}");
    assert!(orders.iter().all(|&p| p > ORDER_LOW && p < ORDER_HIGH), "{orders:?}");
}

#[test]
fn a_fluid_at_rest_in_a_bend_pushes_the_wall_with_the_pressure_times_the_end_areas() {
    // 90° bend: the closed surface has ∫ n = 0, so the wall takes p0 A (t_in − t_out), with A
    // the section's (polygon) area and t the end sections' normals (the polyline's end
    // chords, within a degree of +z and +x).
    let spec = TubeSpec { radius: 0.5, around: 12, rings: 2, along: 12 };
    let m = TubeMesh::sweep(&Centreline::arc(2.0, PI / 2.0, 48), &spec).unwrap();
    let p0 = 1.0e4;
    let mut ns = NavierStokes::new(params(), m.nodes.clone(), m.tets.clone(), Boundaries { dirichlet: m.wall_nodes.clone(), traction: vec![m.inlet.clone(), m.outlet.clone()], ..Default::default() }).unwrap();
    let given = vec![[0.0; 3]; m.wall_nodes.len()];
    for _ in 0..2 {
        ns.step(1e-3, &given, &[p0, p0]).unwrap();
    }
    let total: Point = [0, 1, 2].map(|c| -ns.state.reaction.iter().map(|r| r[c]).sum::<f64>());
    let a = 0.5 * 12.0 * 0.25 * (2.0 * PI / 12.0).sin();
    let (t_in, t_out) = (m.slices[0].tangent, m.slices[spec.along].tangent);
    let expected: Point = [0, 1, 2].map(|c| p0 * a * (t_in[c] - t_out[c]));
    let error = (0..3).map(|c| (total[c] - expected[c]).abs()).fold(0.0, f64::max) / (p0 * a);
    eprintln!("bend at rest: wall force {total:?}, expected {expected:?}, relative error {error:.2e}");
    assert!(error < 1e-8, "{error}");
    assert!(ns.state.u.iter().flatten().all(|v| v.abs() < 1e-8), "the fluid stays at rest");
}

#[test]
fn the_nodal_wall_force_of_a_shear_flow_is_its_traction_integrated_against_each_basis_function() {
    // u = (0, 0, γx), p = p0 solves Navier–Stokes exactly and is linear, so P1 holds it
    // exactly: each wall node's force is ∫ (p0 n − μ ∇u n) φ_a over the wall, by triangle.
    // Flow enters through parts of both ends, where backflow stabilization would change the
    // traction; it is off here.
    let spec = TubeSpec { radius: 0.5, around: 12, rings: 3, along: 8 };
    let m = TubeMesh::sweep(&Centreline::straight(2.0), &spec).unwrap();
    let (gamma, p0) = (50.0, 2.0e3);
    let field = |p: Point| [0.0, 0.0, gamma * p[0]];
    let no_backflow = NsParams { backflow: 0.0, ..params() };
    let mut ns = NavierStokes::new(no_backflow, m.nodes.clone(), m.tets.clone(), Boundaries { dirichlet: m.wall_nodes.clone(), traction: vec![m.inlet.clone(), m.outlet.clone()], ..Default::default() }).unwrap();
    for (i, p) in m.nodes.iter().enumerate() {
        ns.state.u[i] = field(*p);
        ns.state.u_old[i] = field(*p);
    }
    ns.state.dt_old = Some(1e-3);
    let given: Vec<Point> = m.wall_nodes.iter().map(|&i| field(m.nodes[i])).collect();
    ns.step(1e-3, &given, &[p0, p0]).unwrap();
    let mut expected = vec![[0.0; 3]; m.nodes.len()];
    for t in &m.wall {
        let av = element::area_vector(t.map(|i| m.nodes[i]));
        // (p0 n − μ (∇u) n) A = p0 av − μ γ av_x e_z.
        let force = [p0 * av[0], p0 * av[1], p0 * av[2] - MU * gamma * av[0]];
        for &i in t {
            for c in 0..3 {
                expected[i][c] += force[c] / 3.0;
            }
        }
    }
    let scale = expected.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs()));
    let error = m.wall_nodes.iter().enumerate().map(|(d, &i)| (0..3).map(|c| (-ns.state.reaction[d][c] - expected[i][c]).abs()).fold(0.0, f64::max)).fold(0.0, f64::max) / scale;
    let shear: f64 = m.wall_nodes.iter().enumerate().filter(|(_, &i)| m.nodes[i][0] > 0.0).map(|(d, _)| -ns.state.reaction[d][2]).sum();
    eprintln!("shear flow: max nodal wall-force error {error:.2e} of the largest; axial force on the x > 0 half {shear:.6e}");
    assert!(error < 1e-8, "{error}");
}

/// Womersley flow driven by Womersley's profile at the inlet of a straight tube (the FMU's
/// inlet profile, scaled to carry the flow exactly): errors, L2 over
/// the last period, of the flow at mid-length, of the centreline velocity there and of the
/// pressure gradient between L/4 and 3L/4, against the closed form.
/// The flow is Q = mean + 2 sin ωt at α = 5 (Re about 100). Also returns the axial velocity
/// field at the end.
fn womersley(spec: &TubeSpec, length: f64, steps_per_period: usize, periods: usize, mean: f64) -> ((f64, f64, f64), Vec<f64>) {
    let m = TubeMesh::sweep(&Centreline::straight(length), spec).unwrap();
    let r = spec.radius;
    let alpha = 5.0;
    let omega = alpha * alpha * MU / (RHO * r * r);
    let w = Womersley::new(r, omega, RHO, MU);
    let q_hat = num_complex::Complex64::new(0.0, -2.0); // Q = 2 sin ωt
    // The flow reverses, and backflow stabilization would change the traction where it
    // enters through the outlet: off here.
    let inlet = InletProfile::new(&m, Profile::Womersley { omega, mean, rho: RHO, mu: MU });
    let mut dirichlet = m.wall_nodes.clone();
    dirichlet.extend(&inlet.nodes);
    let no_backflow = NsParams { backflow: 0.0, ..params() };
    let mut ns = NavierStokes::new(no_backflow, m.nodes.clone(), m.tets.clone(), Boundaries { dirichlet: dirichlet.clone(), traction: vec![m.outlet.clone()], ..Default::default() }).unwrap();
    let steady = Womersley::new(r, 1e-9, RHO, MU);
    // Start from the exact field everywhere, at t = 0 and t = −Δt.
    let period = 2.0 * PI / omega;
    let dt = period / steps_per_period as f64;
    let at = |t: f64| q_hat * num_complex::Complex64::from_polar(1.0, omega * t);
    for i in 0..m.nodes.len() {
        let shape = w.unit_profile(radius_of(&m, i).min(r));
        let ps = mean * steady.unit_profile(radius_of(&m, i).min(r)).re;
        ns.state.u[i] = [0.0, 0.0, (at(0.0) * shape).re + ps];
        ns.state.u_old[i] = [0.0, 0.0, (at(-dt) * shape).re + ps];
    }
    ns.state.dt_old = Some(dt);
    let mut given = vec![[0.0; 3]; dirichlet.len()];
    let (mid, ka, kb) = (spec.along / 2, spec.along / 4, 3 * spec.along / 4);
    let (mut e_flow, mut e_centre, mut e_grad, mut n_flow, mut n_centre, mut n_grad) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for n in 1..=steps_per_period * periods {
        let t = n as f64 * dt;
        let (q, q_rate) = (mean + at(t).re, (num_complex::Complex64::new(0.0, omega) * at(t)).re);
        inlet.velocities(q, q_rate, &mut given[m.wall_nodes.len()..]);
        ns.step(dt, &given, &[0.0]).unwrap();
        if n <= steps_per_period * (periods - 1) {
            continue;
        }
        let flow = ns.flux(&m.section(mid));
        let centre = ns.state.u[m.centre_node(mid)][2];
        let gradient = (ns.mean_pressure(&m.section(ka)) - ns.mean_pressure(&m.section(kb))) / (m.slices[kb].s - m.slices[ka].s);
        let (f, c, g) = (at(t).re + mean, (at(t) * w.unit_profile(0.0)).re + mean * steady.unit_profile(0.0).re, (at(t) * w.unit_gradient()).re + mean * 8.0 * MU / (PI * r.powi(4)));
        e_flow += (flow - f).powi(2);
        n_flow += f * f;
        e_centre += (centre - c).powi(2);
        n_centre += c * c;
        e_grad += (gradient - g).powi(2);
        n_grad += g * g;
    }
    (((e_flow / n_flow).sqrt(), (e_centre / n_centre).sqrt(), (e_grad / n_grad).sqrt()), ns.state.u.iter().map(|u| u[2]).collect())
}

#[test]
fn womersley_flow_centreline_velocity_and_pressure_gradient_over_a_period() {
    // Measured (release): Q = 2 + 2 sin ωt on 24x8x8, 40 steps per period: L2 errors flow
    // 2.23e-2, centreline 1.95e-2, pressure gradient 2.66e-2 (24x6x8: 3.30e-2, 2.79e-2,
    // 3.09e-2; the flow error is PSPG's mass defect). With Q = 2 sin ωt the flow enters
    // through the outlet for half the period (master/tests/fluid_3d.rs pins that case).
    let spec = TubeSpec { radius: 0.5, around: 24, rings: 8, along: 8 };
    let ((flow, centre, gradient), _) = womersley(&spec, 1.0, 40, 2, 2.0);
    eprintln!("Womersley α = 5, Q = 2 + 2 sin ωt, 24x8x8, 40 steps per period: L2 errors flow {flow:.3e}, centreline {centre:.3e}, pressure gradient {gradient:.3e}");
    assert!(flow < 0.03 && centre < 0.03 && gradient < 0.03);
    assert!(centre > 0.01, "the measured error is 1.95e-2; a much smaller one means the test changed");
}

#[test]
fn bdf2_is_second_order_in_time() {
    // The velocity field after one period with 20, 40 and 80 steps, against 320 steps.
    let spec = TubeSpec { radius: 0.5, around: 12, rings: 3, along: 4 };
    let (_, reference) = womersley(&spec, 1.0, 320, 1, 2.0);
    let error = |steps: usize| {
        let (_, u) = womersley(&spec, 1.0, steps, 1, 2.0);
        u.iter().zip(&reference).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt()
    };
    let e = [error(20), error(40), error(80)];
    let orders = [(e[0] / e[1]).log2(), (e[1] / e[2]).log2()];
    eprintln!("BDF2 self-convergence: errors {:.3e} {:.3e} {:.3e}, orders {orders:.2?}", e[0], e[1], e[2]);
    assert!(orders.iter().all(|&p| p > 1.8 && p < 2.4), "{orders:?}");
}
