use super::*;
use crate::inlet_profile::{InletProfile, Profile};
use crate::three_d::womersley::Womersley;
use mesh::tube::{Centreline, TubeMesh, TubeSpec};
use std::f64::consts::PI;

use crate::three_d::test_support::{params, radius_of, MU, RHO};

/// A straight tube, the wall at rest and the inlet a Dirichlet profile, the outlet at p = 0.
fn flow_driven(m: &TubeMesh, inlet: &InletProfile, backend: SpdBackend, params: NsParams) -> Projection {
    let mut dirichlet = m.wall_nodes.clone();
    dirichlet.extend(&inlet.nodes);
    Projection::new(params, backend, m.nodes.clone(), m.tets.clone(), Boundaries { dirichlet, traction: vec![m.outlet.clone()], ..Default::default() }).unwrap()
}

/// Steady Poiseuille flow, the exact parabola at the inlet's nodes: relative errors of the
/// pressure gradient between L/4 and 3L/4, of the centreline velocity at mid-length, and of
/// the mid-section's flow, against 8πμQ/A², 2Q/A and Q, with Q the flow the inlet's nodal
/// profile carries and A the area of the mesh's polygonal section.
fn poiseuille(spec: &TubeSpec, backend: SpdBackend) -> (f64, f64, f64) {
    let r = spec.radius;
    let m = TubeMesh::sweep(&Centreline::straight(2.0), spec).unwrap();
    let inner = m.per_slice() - spec.around;
    let mut dirichlet = m.wall_nodes.clone();
    dirichlet.extend(0..inner);
    let given: Vec<Point> = dirichlet.iter().map(|&i| if i < inner { let rr = radius_of(&m, i) / r; [0.0, 0.0, 2.0 * (1.0 - rr * rr)] } else { [0.0; 3] }).collect();
    let mut ns = Projection::new(params(), backend, m.nodes.clone(), m.tets.clone(), Boundaries { dirichlet, traction: vec![m.outlet.clone()], ..Default::default() }).unwrap();
    // The incremental scheme reaches the steady state geometrically: at Δt = 0.1 the
    // pressure changes by 1e-9 per step after 200 steps (16x4x16).
    for _ in 0..120 {
        ns.step(0.1, &given, &given, &[0.0]).unwrap();
    }
    let q = -ns.flux(&m.inlet);
    let (ka, kb, mid) = (spec.along / 4, 3 * spec.along / 4, spec.along / 2);
    let gradient = (ns.mean_pressure(&m.section(ka)) - ns.mean_pressure(&m.section(kb))) / (m.slices[kb].s - m.slices[ka].s);
    // The mesh's section is the inscribed polygon of `around` sides, whose area (the mesh's
    // volume over its length) is 1.6e-3 short of the circle's at 64 sides: the closed form is
    // taken for a circle of that area.
    // The polygon's own shape changes it by far less: centreline 1.00004 × 2Q/A, flow at a
    // given gradient 0.99996 × A²G/(8πμ) at 64 sides (`tests/python/polygon_poiseuille.py`,
    // a 2D P1 solve on the polygon; for a square it gives 1.0496 and 0.8815, where the
    // series solution gives 1.048 and 0.883).
    let area = m.volume() / m.slices[spec.along].s;
    let (g, c) = (8.0 * PI * MU * q / (area * area), 2.0 * q / area);
    let centre = ns.state.u[m.centre_node(mid)][2];
    let flow = ns.flux(&m.section(mid));
    ((gradient - g) / g, (centre - c) / c, (flow - q) / q)
}

#[test]
fn poiseuille_gradient_centreline_and_mass_on_refined_meshes() {
    let levels: Vec<(f64, f64, f64)> = [(16, 4, 8), (32, 8, 16), (64, 16, 32)]
        .iter()
        .map(|&(around, rings, along)| {
            let e = poiseuille(&TubeSpec::uniform(0.5, around, rings, along), SpdBackend::AmgCg);
            eprintln!("projection Poiseuille {around}x{rings}x{along}: gradient {:+.3e}, centreline {:+.3e}, mid-section flow {:+.3e}", e.0, e.1, e.2);
            e
        })
        .collect();
    // Against the circle of the section's area the finest mesh is within the target of 0.5%
    // (against the circle of radius R it was +4.84e-3 and +5.26e-3, the area deficit
    // included), and the flow is exact to 5e-8.
    let fine = levels[2];
    assert!(fine.0.abs() < 5e-3 && fine.1.abs() < 5e-3 && fine.2.abs() < 1e-5, "{fine:?}");
    let order = (levels[1].1 / levels[2].1).abs().log2();
    eprintln!("centreline error order {order:.2}");
    assert!(order > 1.5, "{order}");
}

#[test]
fn the_cholesky_and_multigrid_backends_agree() {
    let spec = TubeSpec::uniform(0.5, 12, 3, 8);
    let a = poiseuille(&spec, SpdBackend::Cholesky);
    let b = poiseuille(&spec, SpdBackend::AmgCg);
    eprintln!("Cholesky {a:?}, AMG-CG {b:?}");
    assert!((a.0 - b.0).abs() < 1e-8 && (a.1 - b.1).abs() < 1e-8 && (a.2 - b.2).abs() < 1e-8);
}

#[test]
fn a_fluid_at_rest_in_a_bend_pushes_the_wall_with_the_pressure_times_the_end_areas() {
    let spec = TubeSpec::uniform(0.5, 12, 2, 12);
    let m = TubeMesh::sweep(&Centreline::arc(2.0, PI / 2.0, 48), &spec).unwrap();
    let p0 = 1.0e4;
    let mut ns = Projection::new(params(), SpdBackend::AmgCg, m.nodes.clone(), m.tets.clone(), Boundaries { dirichlet: m.wall_nodes.clone(), traction: vec![m.inlet.clone(), m.outlet.clone()], ..Default::default() }).unwrap();
    ns.state.p.iter_mut().for_each(|p| *p = p0);
    let given = vec![[0.0; 3]; m.wall_nodes.len()];
    for _ in 0..2 {
        ns.step(1e-3, &given, &given, &[p0, p0]).unwrap();
    }
    let total: Point = [0, 1, 2].map(|c| -ns.state.reaction.iter().map(|r| r[c]).sum::<f64>());
    let a = 0.5 * 12.0 * 0.25 * (2.0 * PI / 12.0).sin();
    let (t_in, t_out) = (m.slices[0].tangent, m.slices[spec.along].tangent);
    let expected: Point = [0, 1, 2].map(|c| p0 * a * (t_in[c] - t_out[c]));
    let error = (0..3).map(|c| (total[c] - expected[c]).abs()).fold(0.0, f64::max) / (p0 * a);
    eprintln!("projection, bend at rest: wall force {total:?}, expected {expected:?}, relative error {error:.2e}");
    assert!(error < 1e-8, "{error}");
    assert!(ns.state.u.iter().flatten().all(|v| v.abs() < 1e-8));
}

#[test]
fn the_outflow_equals_the_inflow_through_a_moving_wall() {
    // The wall moves outward with a prescribed normal speed, the inlet carries Q: the flow out
    // of the outlet is Q minus the wall's swept-volume rate, to the solvers' tolerance.
    let spec = TubeSpec::uniform(0.5, 12, 3, 10);
    let m = TubeMesh::sweep(&Centreline::straight(2.0), &spec).unwrap();
    let inlet = InletProfile::new(&m.vessel(), Profile::Parabolic);
    let mut ns = flow_driven(&m, &inlet, SpdBackend::AmgCg, NsParams { rho: 1.0, mu: 0.03, ..params() });
    let nw = m.wall_nodes.len();
    let mut given = vec![[0.0; 3]; ns.dirichlet_nodes().len()];
    let q = 2.0;
    inlet.velocities(q, 0.0, &mut given[nw..]);
    for (d, &i) in m.wall_nodes.iter().enumerate() {
        let p = m.nodes[i];
        let z = p[2];
        let speed = 0.3 * (PI * z / 2.0).sin();
        let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
        given[d] = [speed * p[0] / r, speed * p[1] / r, 0.0];
    }
    let swept: f64 = m.wall.iter().map(|t| {
        let mean: Point = [0, 1, 2].map(|c| t.iter().map(|&i| given[m.wall_nodes.iter().position(|&w| w == i).unwrap()][c]).sum::<f64>() / 3.0);
        dot(mean, area_vector(t.map(|i| m.nodes[i])))
    }).sum();
    let explicit = vec![[0.0; 3]; given.len()];
    for _ in 0..3 {
        ns.step(1e-3, &explicit, &given, &[0.0]).unwrap();
    }
    let out = ns.traction_flux(0);
    eprintln!("inflow {q}, wall {swept:.6e}, outflow {out:.12e}: balance {:.2e}", out - (q - swept));
    assert!((out - (q - swept)).abs() < 1e-9 * q);
}

#[test]
fn a_repeated_step_reuses_the_velocity_step_and_matches_a_fresh_one() {
    let spec = TubeSpec::uniform(0.5, 12, 3, 8);
    let m = TubeMesh::sweep(&Centreline::straight(2.0), &spec).unwrap();
    let inlet = InletProfile::new(&m.vessel(), Profile::Parabolic);
    let mut ns = flow_driven(&m, &inlet, SpdBackend::AmgCg, params());
    let nw = m.wall_nodes.len();
    let mut given = vec![[0.0; 3]; ns.dirichlet_nodes().len()];
    inlet.velocities(1.0, 0.0, &mut given[nw..]);
    ns.step(1e-3, &given, &given, &[0.0]).unwrap();
    let saved = ns.state.clone();
    let mut moved = given.clone();
    moved[3] = [0.1, 0.0, 0.0];
    ns.step(1e-3, &given, &moved, &[0.0]).unwrap();
    assert!(!ns.times.reused);
    let moved_p = ns.state.p.clone();
    ns.state = saved.clone();
    ns.step(1e-3, &given, &given, &[0.0]).unwrap();
    assert!(ns.times.reused, "same state and explicit inputs: only the pressure step");
    let repeated = ns.state.clone();
    let mut fresh = flow_driven(&m, &inlet, SpdBackend::AmgCg, params());
    fresh.step(1e-3, &given, &given, &[0.0]).unwrap();
    fresh.step(1e-3, &given, &given, &[0.0]).unwrap();
    let max_diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let diff = max_diff(&repeated.p, &fresh.state.p);
    let change = max_diff(&moved_p, &fresh.state.p);
    let scale = fresh.state.p.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    eprintln!("repeated step against a fresh one: pressure differs by {diff:.2e}, after a change of {change:.3e} (scale {scale:.3e})");
    // The repeated solve reduces its residual by 1e-3 (SUBITERATION_REDUCTION): it resolves
    // the change from the last iterate to that order, not to the fresh step's tolerance.
    assert!(diff < 1e-2 * change, "{diff:e} {change:e}");
    // Repeated once more with the same inputs, it starts on its own solution and closes the
    // rest of the gap: subiterations that converge reach the fresh step's accuracy.
    ns.state = saved.clone();
    ns.step(1e-3, &given, &given, &[0.0]).unwrap();
    let again = max_diff(&ns.state.p, &fresh.state.p);
    eprintln!("repeated again: {again:.2e}");
    assert!(ns.times.reused && again < 1e-2 * diff + 1e-8 * scale, "{again:e} {diff:e}");
}

/// Womersley flow with Womersley's profile at the inlet, started from the closed form: per
/// step of the last period, the mid-section flow, the centreline velocity and the pressure
/// gradient, as computed and in closed form.
fn womersley_series(spec: &TubeSpec, steps_per_period: usize, periods: usize, mean: f64) -> Vec<([f64; 3], [f64; 3])> {
    let length = 1.0;
    let m = TubeMesh::sweep(&Centreline::straight(length), spec).unwrap();
    let r = spec.radius;
    let alpha = 5.0;
    let omega = alpha * alpha * MU / (RHO * r * r);
    let w = Womersley::new(r, omega, RHO, MU);
    let steady = Womersley::new(r, 1e-9, RHO, MU);
    let q_hat = num_complex::Complex64::new(0.0, -2.0);
    let inlet = InletProfile::new(&m.vessel(), Profile::Womersley { omega, mean, rho: RHO, mu: MU });
    let mut ns = flow_driven(&m, &inlet, SpdBackend::AmgCg, NsParams { backflow: 0.0, ..params() });
    let period = 2.0 * PI / omega;
    let dt = period / steps_per_period as f64;
    let at = |t: f64| q_hat * num_complex::Complex64::from_polar(1.0, omega * t);
    for i in 0..m.nodes.len() {
        let rr = radius_of(&m, i).min(r);
        let ps = mean * steady.unit_profile(rr).re;
        ns.state.u[i] = [0.0, 0.0, (at(0.0) * w.unit_profile(rr)).re + ps];
        ns.state.u_old[i] = [0.0, 0.0, (at(-dt) * w.unit_profile(rr)).re + ps];
    }
    // The exact pressure at t = 0: p = −G(t) (z − L).
    let g0 = (at(0.0) * w.unit_gradient()).re + mean * 8.0 * MU / (PI * r.powi(4));
    for (i, p) in m.nodes.iter().enumerate() {
        ns.state.p[i] = g0 * (length - p[2]);
    }
    ns.state.dt_old = Some(dt);
    let nw = m.wall_nodes.len();
    let mut given = vec![[0.0; 3]; nw + inlet.nodes.len()];
    let (mid, ka, kb) = (spec.along / 2, spec.along / 4, 3 * spec.along / 4);
    let mut rows = Vec::new();
    for n in 1..=steps_per_period * periods {
        let t = n as f64 * dt;
        let (q, q_rate) = (mean + at(t).re, (num_complex::Complex64::new(0.0, omega) * at(t)).re);
        inlet.velocities(q, q_rate, &mut given[nw..]);
        ns.step(dt, &given, &given, &[0.0]).unwrap();
        if n <= steps_per_period * (periods - 1) {
            continue;
        }
        let flow = ns.flux(&m.section(mid));
        let centre = ns.state.u[m.centre_node(mid)][2];
        let gradient = (ns.mean_pressure(&m.section(ka)) - ns.mean_pressure(&m.section(kb))) / (m.slices[kb].s - m.slices[ka].s);
        let exact = [at(t).re + mean, (at(t) * w.unit_profile(0.0)).re + mean * steady.unit_profile(0.0).re, (at(t) * w.unit_gradient()).re + mean * 8.0 * MU / (PI * r.powi(4))];
        rows.push(([flow, centre, gradient], exact));
    }
    rows
}

/// Relative L2 errors over the last period of the mid-section flow, the centreline velocity
/// and the pressure gradient against Womersley's closed form.
fn womersley(spec: &TubeSpec, steps_per_period: usize, periods: usize, mean: f64) -> (f64, f64, f64) {
    let rows = womersley_series(spec, steps_per_period, periods, mean);
    let l2 = |k: usize| (rows.iter().map(|(x, y)| (x[k] - y[k]).powi(2)).sum::<f64>() / rows.iter().map(|(_, y)| y[k] * y[k]).sum::<f64>()).sqrt();
    (l2(0), l2(1), l2(2))
}

#[test]
fn the_womersley_time_error_falls_at_second_order() {
    // The time error alone: one period at 10 to 80 steps against 320 steps on the same
    // 24x8x8 mesh, at the ten instants all runs share. Relative to each quantity's largest
    // value over the period.
    let spec = TubeSpec::uniform(0.5, 24, 8, 8);
    let counts = [10, 20, 40, 80, 320];
    let runs: Vec<Vec<[f64; 3]>> = counts.iter().map(|&n| womersley_series(&spec, n, 1, 2.0).into_iter().map(|(x, _)| x).collect()).collect();
    let reference = &runs[counts.len() - 1];
    let at_tenths = |run: &[[f64; 3]]| -> Vec<[f64; 3]> { let per = run.len() / 10; (1..=10).map(|i| run[i * per - 1]).collect() };
    let fine = at_tenths(reference);
    let scale: Vec<f64> = (0..3).map(|k| fine.iter().map(|x| x[k].abs()).fold(0.0, f64::max)).collect();
    let errors: Vec<[f64; 3]> = runs[..counts.len() - 1]
        .iter()
        .map(|run| {
            let coarse = at_tenths(run);
            [0, 1, 2].map(|k| coarse.iter().zip(&fine).map(|(a, b)| (a[k] - b[k]).abs()).fold(0.0, f64::max) / scale[k])
        })
        .collect();
    for (n, e) in counts.iter().zip(&errors) {
        eprintln!("projection Womersley time error, {n} steps per period: flow {:.3e}, centreline {:.3e}, gradient {:.3e}", e[0], e[1], e[2]);
    }
    // Measured: flow 2.53e-2, 6.32e-3, 1.42e-3, 2.64e-4 (orders 2.00, 2.15, 2.43, the last
    // raised by the reference's own error); centreline orders 1.81, 2.45, 2.20; the
    // gradient, less regular, 4.79e-1 to 1.91e-3 (2.42, 3.62, 1.93). BDF2 with the
    // incremental pressure correction: second order.
    for w in errors.windows(2) {
        let orders = [0, 1, 2].map(|k| (w[0][k] / w[1][k]).log2());
        eprintln!("orders {orders:.2?}");
        assert!(orders[0] > 1.7 && orders[1] > 1.7, "{orders:?}");
    }
    let gradient_order = (errors[1][2] / errors[3][2]).log2() / 2.0;
    assert!(gradient_order > 1.7, "gradient order {gradient_order} from 20 to 80 steps");
    assert!(errors[2][0] < 2e-3, "{:?}", errors[2]);
}

#[test]
fn womersley_flow_within_one_and_a_half_percent() {
    let spec = TubeSpec::uniform(0.5, 48, 16, 8);
    let (flow, centre, gradient) = womersley(&spec, 40, 2, 2.0);
    eprintln!("projection Womersley α = 5, Q = 2 + 2 sin ωt, 48x16x8, 40 steps per period: L2 errors flow {flow:.3e}, centreline {centre:.3e}, pressure gradient {gradient:.3e}");
    assert!(flow < 0.015 && centre < 0.015 && gradient < 0.015, "{flow} {centre} {gradient}");
}

#[test]
fn a_flow_started_at_large_steps_settles_to_poiseuille() {
    // Q = 1.5 imposed from rest with Δt = 0.01 s (the womersley scene's mesh), the outlet at
    // 100 dyn/cm²: with the stabilization's ξ extrapolated instead of implicit, the inlet
    // pressure oscillated with a period of six steps and grew (232, 260, 118, −41, …, 315
    // after 30 steps). Measured now: settled to 102.3 by step 20, a drop within 6% of
    // Poiseuille's 8μLQ/(πR⁴) = 2.44 on this coarse section, drifting by 0.08 over the last ten
    // steps as the boundary layer develops.
    let spec = TubeSpec::uniform(0.5, 24, 8, 8);
    let m = TubeMesh::sweep(&Centreline::straight(1.0), &spec).unwrap();
    let inlet = InletProfile::new(&m.vessel(), Profile::Parabolic);
    let mut ns = flow_driven(&m, &inlet, SpdBackend::AmgCg, params());
    let nw = m.wall_nodes.len();
    let mut given = vec![[0.0; 3]; ns.dirichlet_nodes().len()];
    inlet.velocities(1.5, 0.0, &mut given[nw..]);
    let mut drop = Vec::new();
    for _ in 0..30 {
        ns.step(0.01, &given, &given, &[100.0]).unwrap();
        drop.push(ns.mean_pressure(&m.inlet) - 100.0);
    }
    let last = &drop[20..];
    let spread = last.iter().fold(f64::MIN, |a, &b| a.max(b)) - last.iter().fold(f64::MAX, |a, &b| a.min(b));
    let poiseuille = 8.0 * MU * 1.5 / (PI * 0.5f64.powi(4));
    eprintln!("flow-driven start: inlet pressure drop {:.3} at the end (Poiseuille {poiseuille:.3}), spread over the last 10 steps {spread:.2e}", drop[29]);
    assert!(spread < 0.05 * poiseuille, "{drop:?}");
    assert!((drop[29] / poiseuille - 1.0).abs() < 0.1, "{drop:?}");
}

#[test]
fn the_nodal_wall_force_of_a_shear_flow_is_its_traction_integrated_against_each_basis_function() {
    // u = (0, 0, γx), p = p0 solves Navier–Stokes exactly and is linear, so P1 holds it
    // exactly: each wall node's force is ∫ (p0 n − μ ∇u n) φ_a over the wall, by triangle.
    // Flow enters through parts of both ends, where backflow stabilization would change the
    // traction; it is off here.
    let spec = TubeSpec::uniform(0.5, 12, 3, 8);
    let m = TubeMesh::sweep(&Centreline::straight(2.0), &spec).unwrap();
    let (gamma, p0) = (50.0, 2.0e3);
    let field = |p: Point| [0.0, 0.0, gamma * p[0]];
    let no_backflow = NsParams { backflow: 0.0, ..params() };
    let mut ns = Projection::new(no_backflow, SpdBackend::AmgCg, m.nodes.clone(), m.tets.clone(), Boundaries { dirichlet: m.wall_nodes.clone(), traction: vec![m.inlet.clone(), m.outlet.clone()], ..Default::default() }).unwrap();
    for (i, p) in m.nodes.iter().enumerate() {
        ns.state.u[i] = field(*p);
        ns.state.u_old[i] = field(*p);
        ns.state.p[i] = p0;
    }
    ns.state.dt_old = Some(1e-3);
    let given: Vec<Point> = m.wall_nodes.iter().map(|&i| field(m.nodes[i])).collect();
    ns.step(1e-3, &given, &given, &[p0, p0]).unwrap();
    let mut expected = vec![[0.0; 3]; m.nodes.len()];
    for t in &m.wall {
        let av = area_vector(t.map(|i| m.nodes[i]));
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
    eprintln!("projection, shear flow: max nodal wall-force error {error:.2e} of the largest");
    assert!(error < 1e-8, "{error}");
}

#[test]
fn a_robin_wall_at_its_fixed_point_is_the_dirichlet_wall_and_off_it_moves_by_its_compliance() {
    // The wall moves outward with a prescribed speed, as in the outflow test above.
    let spec = TubeSpec::uniform(0.5, 12, 3, 10);
    let m = TubeMesh::sweep(&Centreline::straight(2.0), &spec).unwrap();
    let inlet = InletProfile::new(&m.vessel(), Profile::Parabolic);
    let fluid = || flow_driven(&m, &inlet, SpdBackend::AmgCg, NsParams { rho: 1.0, mu: 0.03, ..params() });
    let mut dirichlet = fluid();
    let (nw, nd) = (m.wall_nodes.len(), dirichlet.dirichlet_nodes().len());
    let mut given = vec![[0.0; 3]; nd];
    inlet.velocities(2.0, 0.0, &mut given[nw..]);
    for (d, &i) in m.wall_nodes.iter().enumerate() {
        let p = m.nodes[i];
        let (speed, r) = (0.3 * (PI * p[2] / 2.0).sin(), (p[0] * p[0] + p[1] * p[1]).sqrt());
        given[d] = [speed * p[0] / r, speed * p[1] / r, 0.0];
    }
    let explicit = vec![[0.0; 3]; nd];
    let tight = Tolerance { relative: 1e-12, absolute: 0.0, max_iterations: 1000 };
    dirichlet.pressure_tolerance = tight;
    dirichlet.step(1e-3, &explicit, &given, &[0.0]).unwrap();
    // The wall's compliance: about its own step's, Δt/(2 ρs h) with ρs h = 0.12.
    let compliance: Vec<f64> = (0..nd).map(|d| if d < nw { 4e-4 } else { 0.0 }).collect();
    let wall_pressure: Vec<f64> = (0..nd).map(|d| dirichlet.state.p[dirichlet.dirichlet_nodes()[d]]).collect();

    // At the fixed point (the wall answered this very pressure) Robin is the Dirichlet step.
    let mut robin = fluid();
    robin.pressure_tolerance = tight;
    robin.set_robin(&compliance, &wall_pressure).unwrap();
    robin.step(1e-3, &explicit, &given, &[0.0]).unwrap();
    let max_diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let scale = dirichlet.state.p.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let at_fixed_point = max_diff(&robin.state.p, &dirichlet.state.p) / scale;
    eprintln!("Robin at its fixed point against Dirichlet: pressure {at_fixed_point:.2e} relative");
    assert!(at_fixed_point < 1e-8, "{at_fixed_point:e}");

    // Off it (the wall answered 100 dyn/cm² less), each wall node moves out by C (p − p_w)
    // along its normal, and the outflow still balances the inflow and the wall's motion.
    let mut off = fluid();
    off.pressure_tolerance = tight;
    let lower: Vec<f64> = wall_pressure.iter().map(|p| p - 100.0).collect();
    off.set_robin(&compliance, &lower).unwrap();
    off.step(1e-3, &explicit, &given, &[0.0]).unwrap();
    let mut largest: f64 = 0.0;
    for d in 0..nw {
        let i = off.dirichlet_nodes()[d];
        let (normal, _) = off.dirichlet_normal[d];
        let moved = dot([0, 1, 2].map(|c| off.state.u[i][c] - given[d][c]), normal);
        let expected = compliance[d] * (off.state.p[i] - lower[d]);
        assert!((moved - expected).abs() < 1e-12 + 1e-9 * expected.abs(), "node {d}: {moved} against {expected}");
        largest = largest.max(moved.abs());
    }
    assert!(largest > 1e-3, "the Robin correction moved the wall by {largest} cm/s only");
    let swept: f64 = m.wall.iter().map(|t| {
        let mean: Point = [0, 1, 2].map(|c| t.iter().map(|&i| off.state.u[i][c]).sum::<f64>() / 3.0);
        dot(mean, area_vector(t.map(|i| m.nodes[i])))
    }).sum();
    let out = off.traction_flux(0);
    // The Robin part of the wall's flux is lumped in the pressure equation, consistent in
    // the swept volume above: they differ by the lumping, small next to the flows.
    eprintln!("Robin off its fixed point: largest normal correction {largest:.3e} cm/s; outflow {out:.6e} against {:.6e}", 2.0 - swept);
    assert!((out - (2.0 - swept)).abs() < 1e-3 * 2.0, "{out} against {}", 2.0 - swept);
}

#[test]
fn the_velocity_step_assembled_by_row_blocks_is_the_one_block_assembly_to_the_bit() {
    // 17k nodes: a pattern of more than linalg::parallel::PARALLEL_ENTRIES, so it is split.
    let m = TubeMesh::sweep(&Centreline::straight(2.0), &TubeSpec::uniform(0.5, 64, 16, 16)).unwrap();
    let inlet = InletProfile::new(&m.vessel(), Profile::Parabolic);
    let mut ns = flow_driven(&m, &inlet, SpdBackend::AmgCg, params());
    assert!(ns.pattern.blocks().len() > 2, "a split pattern, got blocks {:?}", ns.pattern.blocks());
    let n = ns.nodes.len();
    for i in 0..n {
        let x = i as f64;
        ns.convection[i] = [(0.37 * x).sin(), (0.11 * x).cos(), 1.0 + (0.05 * x).sin()];
        ns.history[i] = [(0.7 * x).cos(), (0.3 * x).sin(), (0.13 * x).cos()];
        ns.state.p[i] = (0.01 * x).sin() * 100.0;
    }
    let explicit = vec![[0.1, -0.2, 0.3]; ns.dirichlet.len()];
    ns.assemble_velocity(1e-3, 1.5, &explicit);
    let split = (ns.velocity_values.clone(), ns.velocity_rhs.clone(), ns.reaction_values.clone(), ns.reaction_rhs.clone());
    ns.assembly_blocks = velocity::AssemblyBlocks::new(&[0, n], &ns.tets, &ns.dirichlet_index);
    ns.assemble_velocity(1e-3, 1.5, &explicit);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert!(bits(&split.0) == bits(&ns.velocity_values), "matrix");
    assert!(bits(&split.1) == bits(&ns.velocity_rhs), "right-hand sides");
    assert!(bits(&split.2) == bits(&ns.reaction_values), "reaction rows");
    assert!(split.3 == ns.reaction_rhs, "reaction loads");
}
