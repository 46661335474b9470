//! Cost of a 3D fluid step on three tube meshes: assembly, numeric factorization, triangular
//! solves and the rest; the exponent of cost against node count; the size of the LU factors
//! (the live heap the first factorization adds) and the time the triangular solves would take
//! at the machine's measured memory bandwidth; and the allocations in the time loop.
//!
//! Run: cargo bench -p fluid-fmu --bench three_d

mod common;

use common::{bandwidth, Counting, ALLOCATIONS, LIVE};
use std::sync::atomic::Ordering;
use std::time::Instant;

use fluid_fmu::inlet_profile::{InletProfile, Profile};
use fluid_fmu::three_d::{Boundaries, NavierStokes, NsParams};
use mesh::tube::{Centreline, TubeMesh, TubeSpec};

#[global_allocator]
static A: Counting = Counting;


struct Row {
    nodes: usize,
    assembly: f64,
    factorization: f64,
    solve: f64,
    other: f64,
    resolve: f64,
    factor_bytes: f64,
    loop_allocations: usize,
    resolve_allocations: usize,
}

fn measure(spec: TubeSpec, steps: usize) -> Row {
    let m = TubeMesh::sweep(&Centreline::straight(2.0), &spec).unwrap();
    let inlet = InletProfile::new(&m, Profile::Parabolic);
    let mut dirichlet = m.wall_nodes.clone();
    dirichlet.extend(&inlet.nodes);
    let mut ns = NavierStokes::new(NsParams { rho: 1.06, mu: 0.04, backflow: 0.2, transient_tau: false }, m.nodes.clone(), m.tets.clone(), Boundaries { dirichlet, traction: vec![m.outlet.clone()], ..Default::default() }).unwrap();
    let mut given = vec![[0.0; 3]; ns.dirichlet_nodes().len()];
    let nw = m.wall_nodes.len();
    let dt = 1e-3;
    let live = LIVE.load(Ordering::Relaxed);
    inlet.velocities(1.0, 0.0, &mut given[nw..]);
    ns.step(dt, &given, &[0.0]).unwrap();
    let factor_bytes = (LIVE.load(Ordering::Relaxed) - live) as f64;
    let (mut assembly, mut factorization, mut solve, mut total) = (0.0, 0.0, 0.0, 0.0);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 1..=steps {
        // A flow that changes each step, so each step refactorizes.
        inlet.velocities(1.0 + 0.5 * (k as f64 * 0.3).sin(), 0.0, &mut given[nw..]);
        let t = Instant::now();
        ns.step(dt, &given, &[0.0]).unwrap();
        total += t.elapsed().as_secs_f64();
        assembly += ns.times.assembly;
        factorization += ns.times.factorization;
        solve += ns.times.solve;
    }
    let loop_allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    // A repeated step from the same state (a coupling subiteration): assembly of the right-hand
    // side and the solves only.
    let saved = ns.state.clone();
    ns.step(dt, &given, &[0.0]).unwrap();
    ns.state.clone_from(&saved);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let t = Instant::now();
    ns.step(dt, &given, &[0.0]).unwrap();
    let resolve = t.elapsed().as_secs_f64();
    let resolve_allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert!(ns.times.reused);
    let s = steps as f64;
    Row { resolve_allocations, nodes: m.nodes.len(), assembly: assembly / s, factorization: factorization / s, solve: solve / s, other: (total - assembly - factorization - solve) / s, resolve, factor_bytes, loop_allocations }
}

fn main() {
    let bw = bandwidth();
    println!("memory bandwidth (copy of 256 MiB, best of 5): {:.2} GB/s\n", bw / 1e9);
    println!("| mesh | nodes | unknowns | assembly (s) | factorization (s) | solves (s) | other (s) | step (s) | repeated step (s) | LU factors (MB) | solves at bandwidth (s) | allocations per step | allocations, repeated step |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut points = Vec::new();
    for (around, rings, along, steps) in [(12, 3, 12, 5), (16, 4, 16, 5), (24, 6, 24, 3)] {
        let r = measure(TubeSpec { radius: 0.5, around, rings, along }, steps);
        let step = r.assembly + r.factorization + r.solve + r.other;
        // Forward and backward solves read each factor entry once.
        let bound = r.factor_bytes / bw;
        println!(
            "| {around}x{rings}x{along} | {} | {} | {:.4} | {:.4} | {:.5} | {:.5} | {:.4} | {:.5} | {:.1} | {:.5} | {} | {} |",
            r.nodes,
            4 * r.nodes,
            r.assembly,
            r.factorization,
            r.solve,
            r.other,
            step,
            r.resolve,
            r.factor_bytes / 1e6,
            bound,
            r.loop_allocations / steps,
            r.resolve_allocations
        );
        points.push((r.nodes as f64, step));
    }
    let (n0, t0) = points[0];
    let (n2, t2) = points[points.len() - 1];
    println!("\ncost exponent (step time against nodes, first to last mesh): {:.2}", (t2 / t0).ln() / (n2 / n0).ln());
}
