//! The membrane against closed forms: Laplace's law, the damped oscillator, and a ring that
//! follows a rigid motion while it dilates.

use super::*;
use mesh::tube::{Centreline, TubeMesh, TubeSpec};

const R: f64 = 0.5;
const H: f64 = 0.1;

fn tube(around: usize, along: usize) -> TubeMesh {
    TubeMesh::sweep(&Centreline::straight(5.0), &TubeSpec::uniform(R, around, 1, along)).unwrap()
}

/// The consistent nodal force of a uniform pressure p on the wall: p ∫ φ n.
fn pressure_force(nodes: &[Point], triangles: &[[usize; 3]], p: f64) -> Vec<f64> {
    let mut f = vec![0.0; 3 * nodes.len()];
    for t in triangles {
        let av = area_vector(t.map(|i| nodes[i]));
        for &i in t {
            for d in 0..3 {
                f[3 * i + d] += p * av[d] / 3.0;
            }
        }
    }
    f
}

/// Mean radial displacement of the wall nodes of slice k.
fn ring_dilation(m: &TubeMesh, y: &[f64], k: usize) -> f64 {
    let n = m.spec.around;
    let c = m.slices[k].centre;
    (k * n..(k + 1) * n)
        .map(|i| {
            let x = m.nodes[m.wall_nodes[i]];
            let r = [x[0] - c[0], x[1] - c[1], x[2] - c[2]];
            let l = norm(r);
            (0..3).map(|d| y[3 * i + d] * r[d] / l).sum::<f64>()
        })
        .sum::<f64>()
        / n as f64
}

fn uniform(n: usize, patch: Patch) -> Vec<Patch> {
    vec![patch; n]
}

#[test]
fn a_pressurized_tube_dilates_as_laplace_says_with_and_without_support() {
    let m = tube(24, 40);
    let params = MembraneParams::default();
    let (nodes, triangles) = (m.wall_points(), m.wall_surface());
    let (inlet, outlet) = m.end_rings();
    let clamped: Vec<usize> = inlet.into_iter().chain(outlet).collect();
    let p = 1000.0;
    let force = pressure_force(&nodes, &triangles, p);
    for k_s in [0.0, 1e6] {
        let patches = uniform(triangles.len(), Patch { h: H, k_s, c_s: 0.0, p0: 0.0 });
        let mut wall = Membrane::new(params, nodes.clone(), triangles.clone(), &patches, &[], &clamped).unwrap();
        wall.solve_static(&force, &vec![0.0; force.len()]).unwrap();
        let laplace = p / (params.e * H / ((1.0 - params.nu * params.nu) * R * R) + k_s);
        let got = ring_dilation(&m, &wall.state.y, 20);
        let error = got / laplace - 1.0;
        println!("k_s = {k_s:e}: dilation at mid-length {got:.6e}, Laplace {laplace:.6e}, error {error:+.4e}");
        assert!(error.abs() < 0.02, "k_s = {k_s}: {error}");
        // Measured: +1.6e-3 without support, −7.9e-3 with; the facets' discretization, pinned.
        assert!(error.abs() < 1e-2, "{error}");
    }
}

#[test]
fn a_supported_patch_under_a_step_load_is_the_damped_oscillator() {
    // A flat 1 cm × 1 cm patch, 4 × 4 squares: under a uniform normal load the membrane does
    // not strain, so every node obeys ρs h ÿ + c_s ẏ + k_s y = p.
    let cells = 4;
    let nodes: Vec<Point> = (0..=cells).flat_map(|j| (0..=cells).map(move |i| [i as f64 / cells as f64, j as f64 / cells as f64, 0.0])).collect();
    let id = |i: usize, j: usize| j * (cells + 1) + i;
    let mut triangles = Vec::new();
    for j in 0..cells {
        for i in 0..cells {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let (k_s, c_s, p) = (1e4, 10.0, 500.0);
    let params = MembraneParams::default();
    let patches = uniform(triangles.len(), Patch { h: H, k_s, c_s, p0: -p });
    let mut wall = Membrane::new(params, nodes.clone(), triangles, &patches, &[], &[]).unwrap();
    let mass = params.rho_s * H;
    let omega = (k_s / mass).sqrt();
    let zeta = c_s / (2.0 * (k_s * mass).sqrt());
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega;
    let dt = period / 100.0;
    let zero = vec![0.0; 3 * nodes.len()];
    let y_static = p / k_s;
    let mut worst: f64 = 0.0;
    for n in 1..=300 {
        wall.step(dt, &zero, &zero, &zero, &zero).unwrap();
        let t = n as f64 * dt;
        let exact = y_static * (1.0 - (-zeta * omega * t).exp() * ((omega_d * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (omega_d * t).sin()));
        for i in 0..nodes.len() {
            worst = worst.max((wall.state.y[3 * i + 2] - exact).abs() / y_static);
            assert!(wall.state.y[3 * i].abs() + wall.state.y[3 * i + 1].abs() < 1e-12 * y_static);
        }
    }
    println!("damped oscillator, 3 periods at 100 steps per period: max error {worst:.3e} of the static displacement");
    assert!(worst < 0.02, "{worst}");
    // Second order: the error is the mid-point rule's phase error, (ω Δt)²/12 per radian.
    assert!(worst > 1e-4 && worst < 5e-3, "{worst}");
}

#[test]
fn the_undamped_wall_conserves_energy() {
    let m = tube(12, 10);
    let (nodes, triangles) = (m.wall_points(), m.wall_surface());
    let patches = uniform(triangles.len(), Patch { h: H, k_s: 1e5, c_s: 0.0, p0: 0.0 });
    let mut wall = Membrane::new(MembraneParams::default(), nodes.clone(), triangles.clone(), &patches, &[], &[]).unwrap();
    let force = pressure_force(&nodes, &triangles, 1000.0);
    let zero = vec![0.0; force.len()];
    wall.step(1e-4, &force, &zero, &zero, &zero).unwrap();
    let e0 = wall.energy();
    for _ in 0..200 {
        wall.step(1e-4, &zero, &zero, &zero, &zero).unwrap();
    }
    let drift = wall.energy() / e0 - 1.0;
    assert!(drift.abs() < 1e-10, "{drift}");
}

/// The inlet ring pulled towards a rigid motion y_b = T + θ × (X − c) by h k_s per unit length
/// (seed, equation (10)), the rest of the wall free, blood pressure 1000 inside, over a heart
/// cycle of 0.9 s from rest: translation up to 0.3 cm, rotation up to 0.05 rad if `rotation`.
/// Returns the ring's dilation as a fraction of Laplace's, the largest distance of a ring node
/// from the rigid motion plus that dilation (cm), and the compliance estimate (cm).
fn ring_under_heart_motion(shear_factor: f64, rotation: bool) -> (f64, f64, f64) {
    let m = tube(16, 20);
    let (nodes, triangles) = (m.wall_points(), m.wall_surface());
    let params = MembraneParams { shear_factor, ..Default::default() };
    let patches = uniform(triangles.len(), Patch { h: H, k_s: 0.0, c_s: 0.0, p0: 0.0 });
    let (inlet, _) = m.end_rings();
    let k_ring = 1e7;
    let edges = [EdgeSupport { nodes: inlet.clone(), h: H, k_s: k_ring, c_s: 0.0 }];
    let mut wall = Membrane::new(params, nodes.clone(), triangles.clone(), &patches, &edges, &[]).unwrap();
    let p = 1000.0;
    let force = pressure_force(&nodes, &triangles, p);
    let zero = vec![0.0; force.len()];
    // Pressure alone: the dilation of the inlet ring.
    wall.solve_static(&force, &zero).unwrap();
    let alone = wall.state.clone();
    let laplace = p * (1.0 - params.nu * params.nu) * R * R / (params.e * H);
    let dilation = ring_dilation(&m, &alone.y, 0) / laplace;
    let c = m.slices[0].centre;
    let angle = if rotation { 0.05 } else { 0.0 };
    let target = |t: f64| -> Vec<f64> {
        // Smooth from rest: (1 − cos)/2, so that the target starts with no velocity.
        let s = 0.5 * (1.0 - (2.0 * std::f64::consts::PI * t / 0.9).cos());
        let (tr, th) = ([0.3 * s, 0.1 * s, -0.2 * s], [0.0, angle * s, 0.4 * angle * s]);
        nodes.iter().flat_map(|x| {
            let q = cross(th, sub(*x, c));
            [0, 1, 2].map(|d| tr[d] + q[d])
        }).collect()
    };
    let dt = 1e-3;
    let mut worst: f64 = 0.0;
    for n in 0..900 {
        let (t0, t1) = (n as f64 * dt, (n + 1) as f64 * dt);
        wall.step(dt, &force, &force, &target(t0), &target(t1)).unwrap();
        let yb = target(t1);
        for &i in &inlet {
            let e: f64 = (0..3).map(|d| (wall.state.y[3 * i + d] - yb[3 * i + d] - alone.y[3 * i + d]).powi(2)).sum::<f64>().sqrt();
            worst = worst.max(e);
        }
    }
    // The wall's inertia carried by the ring springs: m a / (h k_s 2πR), a the translation's
    // peak acceleration.
    let wall_mass = params.rho_s * H * 2.0 * std::f64::consts::PI * R * 5.0;
    let acceleration = 0.15 * (2.0 * std::f64::consts::PI / 0.9_f64).powi(2);
    (dilation, worst, wall_mass * acceleration / (H * k_ring * 2.0 * std::f64::consts::PI * R))
}

#[test]
fn the_inlet_ring_follows_the_heart_and_still_dilates() {
    let k = MembraneParams::default().shear_factor;
    let (dilation, worst, compliance) = ring_under_heart_motion(k, false);
    println!("translation: ring dilation {dilation:.3} of Laplace; off the motion by {worst:.3e} cm (compliance {compliance:.3e} cm)");
    // The ring is not clamped: it dilates, by less than a free tube (the ring springs resist).
    assert!(dilation > 0.2 && dilation < 1.0, "{dilation}");
    // Measured 5.0× the estimate: the start (acceleration from 0 to its peak) rings the springs.
    assert!(worst < 10.0 * compliance, "{worst} vs {compliance}");
    // A rotation too: the pure membrane (k = 0) follows it within its inertia's compliance.
    let (_, worst, _) = ring_under_heart_motion(0.0, true);
    println!("translation and rotation, k = 0: off the motion by {worst:.3e} cm");
    assert!(worst < 1e-3 * 0.3, "{worst}");
    // Figueroa's transverse shear (u3,1, u3,2 without rotation dofs) is not invariant under a
    // rigid rotation: the wall resists the heart's rotation and the ring lags. Pinned, so that
    // a change to it shows.
    let (_, worst, _) = ring_under_heart_motion(k, true);
    println!("translation and rotation, k = 5/6: off the motion by {worst:.3e} cm");
    assert!(worst > 2e-3 && worst < 1e-2, "{worst}");
}

#[test]
fn the_normal_compliance_is_the_response_to_a_pressure_over_a_step() {
    // A uniform pressure step from rest on the tube of the pressure-wave scenes, with
    // support: at mid-length every node's normal velocity after one step is C p, up to the
    // hoop stiffness that the local compliance leaves out (Δt E h/(4 (1 − ν²) R²) next to
    // ρs h/Δt + c_s/2 + Δt k_s/4: 2.4%).
    let m = tube(16, 40);
    let (nodes, triangles) = (m.wall_points(), m.wall_surface());
    let (k_s, c_s, dt, p) = (1e5, 300.0, 1e-4, 1000.0);
    let patches = uniform(triangles.len(), Patch { h: H, k_s, c_s, p0: 0.0 });
    let params = MembraneParams::default();
    let mut wall = Membrane::new(params, nodes.clone(), triangles.clone(), &patches, &[], &[]).unwrap();
    let force = pressure_force(&nodes, &triangles, p);
    let zero = vec![0.0; force.len()];
    wall.step(dt, &zero, &force, &zero, &zero).unwrap();
    let mut compliance = vec![0.0; nodes.len()];
    wall.normal_compliance(dt, &mut compliance);
    let n = m.spec.around;
    let row = params.rho_s * H / dt + c_s / 2.0 + dt * k_s / 4.0;
    let hoop = dt * params.e * H / (4.0 * (1.0 - params.nu * params.nu) * R * R);
    let mut worst: f64 = 0.0;
    for i in 20 * n..21 * n {
        let c = m.slices[20].centre;
        let r: Point = [0, 1, 2].map(|d| nodes[i][d] - c[d]);
        let un: f64 = (0..3).map(|d| wall.state.u[3 * i + d] * r[d] / norm(r)).sum();
        // C is ½ over the row, times |N| over the node's lumped area (which holds its mass
        // and supports): on a ring of 16 facets, cos(π/16).
        let expected = 0.5 / row * (std::f64::consts::PI / n as f64).cos();
        assert!((compliance[i] / expected - 1.0).abs() < 1e-9, "node {i}: {} against {expected}", compliance[i]);
        worst = worst.max((un / (compliance[i] * p) * (row + hoop) / row - 1.0).abs());
    }
    eprintln!("normal velocity against C p (row + hoop)/row at mid-length: largest relative difference {worst:.2e}; the hoop term {:.2e} of the row", hoop / row);
    assert!(worst < 1e-9, "{worst}");
}

/// Two like walls on a small supported tube, a step's start and end loads (the end one
/// uneven), no edge targets, and a fluid inertia β per node.
struct RobinCase {
    plain: Membrane,
    robin: Membrane,
    dt: f64,
    start: Vec<f64>,
    end: Vec<f64>,
    zero: Vec<f64>,
    beta: Vec<f64>,
}

fn robin_case() -> RobinCase {
    let m = tube(12, 10);
    let (nodes, triangles) = (m.wall_points(), m.wall_surface());
    let patches = uniform(triangles.len(), Patch { h: H, k_s: 1e5, c_s: 300.0, p0: 0.0 });
    let make = || Membrane::new(MembraneParams::default(), nodes.clone(), triangles.clone(), &patches, &[], &[]).unwrap();
    let start = pressure_force(&nodes, &triangles, 500.0);
    let end: Vec<f64> = pressure_force(&nodes, &triangles, 1000.0).iter().enumerate().map(|(i, f)| f * (1.0 + 0.1 * (i as f64).sin())).collect();
    let zero = vec![0.0; end.len()];
    let beta = (0..nodes.len()).map(|i| 50.0 + i as f64).collect();
    RobinCase { plain: make(), robin: make(), dt: 1e-4, start, end, zero, beta }
}

#[test]
fn the_fluid_inertia_taken_into_the_step_gives_the_step_with_the_whole_load() {
    // A step under f_end, and from the same state a step under f_end + β u (u that step's end
    // velocity) with β taken implicitly: the same step, the β term being the identity
    // f_end − β u + β u. This is why Robin–Neumann's wall converges to Dirichlet–Neumann's.
    let RobinCase { mut plain, mut robin, dt, start, end, zero, beta } = robin_case();
    plain.step(dt, &start, &end, &zero, &zero).unwrap();
    let with_inertia: Vec<f64> = (0..end.len()).map(|j| end[j] + beta[j / 3] * plain.state.u[j]).collect();
    robin.set_fluid_inertia(&beta);
    robin.step(dt, &start, &with_inertia, &zero, &zero).unwrap();
    let scale = plain.state.u.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let diff = plain.state.u.iter().zip(&robin.state.u).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("with the fluid's inertia in the step: velocity {diff:.2e} from the plain step (scale {scale:.3e})");
    assert!(scale > 0.0 && diff < 1e-10 * scale, "{diff:e}");
}

#[test]
fn the_velocity_ahead_is_the_next_step_under_the_held_load_and_leaves_the_state() {
    // Robin–Neumann hands the fluid the wall's velocity at the end of the step ahead
    // under the load it holds. From one step under the fluid's inertia β, it must be what a
    // second step would give when its load starts where the first ended (f_end − β u) and
    // stays there.
    let RobinCase { plain: mut wall, robin: mut twin, dt, start, end, zero, beta } = robin_case();
    for w in [&mut wall, &mut twin] {
        w.set_fluid_inertia(&beta);
        w.step(dt, &start, &end, &zero, &zero).unwrap();
    }
    let before = wall.state.clone();
    let mut ahead = vec![0.0; end.len()];
    wall.velocity_ahead(dt, &end, &zero, &mut ahead).unwrap();
    assert_eq!(wall.state, before, "the state is not changed");
    let held: Vec<f64> = (0..end.len()).map(|j| end[j] - beta[j / 3] * twin.state.u[j]).collect();
    twin.step(dt, &held, &end, &zero, &zero).unwrap();
    let scale = twin.state.u.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let diff = twin.state.u.iter().zip(&ahead).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let moved = before.u.iter().zip(&ahead).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("the velocity ahead: {diff:.2e} from the step taken (scale {scale:.3e}; it moved {moved:.3e} from the step's end velocity)");
    assert!(scale > 0.0 && diff <= 1e-12 * scale, "{diff:e}");
    assert!(moved > 1e-3 * scale, "the wall keeps moving under the held load");
}
