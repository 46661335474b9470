//! Cost of the 3D fluid's projection kernel on the pressure-wave tube (L = 5 cm, R = 0.5 cm,
//! ρ = 1, μ = 0.03, Δt = 1e-4, the inlet at 1.3332e4 dyn/cm², the outlet at 0, the wall at
//! rest) refined in all three directions: time per step by part, a step repeated from the
//! same state (what a coupling subiteration costs), solver iterations, memory the kernel holds
//! and the process's peak, and the cost exponent (log–log fit of step time against nodes).
//! The pressure solve is compared with the time its memory traffic would take at the
//! machine's bandwidth.
//!
//! Run: cargo bench -p fluid-fmu --bench projection [-- --quick | --levels 11,14]

mod common;

use common::{bandwidth, Counting, ALLOCATIONS, LIVE};
use std::sync::atomic::Ordering;
use std::time::Instant;

use fluid_fmu::projection::Projection;
use fluid_fmu::three_d::{Boundaries, NsParams, Point};
use linalg::solve::SpdBackend;
use mesh::tube::{Centreline, TubeMesh, TubeSpec};

#[global_allocator]
static A: Counting = Counting;

const P_IN: f64 = 1.3332e4;
const DT: f64 = 1e-4;


/// The process's peak resident set (VmHWM), bytes.
fn peak_rss() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)).and_then(|k| k.parse::<f64>().ok()).unwrap_or(0.0) * 1024.0
}

fn tube(rings: usize) -> (TubeMesh, Boundaries) {
    let m = TubeMesh::sweep(&Centreline::straight(5.0), &TubeSpec::uniform(0.5, 4 * rings, rings, 10 * rings)).unwrap();
    let b = Boundaries { dirichlet: m.wall_nodes.clone(), traction: vec![m.outlet.clone(), m.inlet.clone()], inflow: vec![1] };
    (m, b)
}

fn params() -> NsParams {
    NsParams { rho: 1.0, mu: 0.03, backflow: 0.2 }
}

struct Row {
    nodes: usize,
    setup: f64,
    step: f64,
    parts: [f64; 3],
    repeated: f64,
    velocity_iterations: usize,
    pressure_iterations: usize,
    repeated_iterations: usize,
    held: f64,
    peak: f64,
    bound: f64,
    allocations: usize,
}

fn projection(rings: usize, steps: usize, bw: f64) -> Row {
    let (m, b) = tube(rings);
    let live = LIVE.load(Ordering::Relaxed);
    let t = Instant::now();
    let mut ns = Projection::new(params(), SpdBackend::AmgCg, m.nodes.clone(), m.tets.clone(), b).unwrap();
    let wall = vec![[0.0; 3]; m.wall_nodes.len()];
    ns.step(DT, &wall, &wall, &[0.0, P_IN]).unwrap();
    let setup = t.elapsed().as_secs_f64();
    let held = (LIVE.load(Ordering::Relaxed) - live) as f64;
    let (mut total, mut parts, mut vi, mut pi) = (0.0, [0.0; 3], 0, 0);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..steps {
        let t = Instant::now();
        ns.step(DT, &wall, &wall, &[0.0, P_IN]).unwrap();
        total += t.elapsed().as_secs_f64();
        let s = ns.times;
        parts[0] += s.velocity_assembly;
        parts[1] += s.velocity_solve;
        parts[2] += s.pressure_solve;
        vi += s.velocity_iterations;
        pi += s.pressure_iterations;
    }
    let allocations = (ALLOCATIONS.load(Ordering::Relaxed) - before) / steps;
    // A subiteration: the same state and explicit inputs, the wall's end velocity changed.
    let saved = ns.state.clone();
    ns.step(DT, &wall, &wall, &[0.0, P_IN]).unwrap();
    ns.state.clone_from(&saved);
    let moved: Vec<Point> = m.wall_nodes.iter().map(|&i| { let p = m.nodes[i]; [1e-3 * p[0], 1e-3 * p[1], 0.0] }).collect();
    let t = Instant::now();
    ns.step(DT, &wall, &moved, &[0.0, P_IN]).unwrap();
    let repeated = t.elapsed().as_secs_f64();
    assert!(ns.times.reused);
    let repeated_iterations = ns.times.pressure_iterations;
    let s = steps as f64;
    // One CG iteration reads the matrix (value and index, 16 B per entry) and one V-cycle
    // reads each level's matrix about four times (two Gauss–Seidel sweeps, the residual, the
    // transfers): a lower bound on its memory traffic.
    let nnz = ns.pattern_nnz() as f64;
    let per_iteration = 16.0 * nnz + 4.0 * ns.solver_memory() as f64;
    let bound = (pi as f64 / s) * per_iteration / bw;
    Row { nodes: m.nodes.len(), setup, step: total / s, parts: parts.map(|x| x / s), repeated, velocity_iterations: vi / steps, pressure_iterations: pi / steps, repeated_iterations, held, peak: peak_rss(), bound, allocations }
}

fn fit(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = (points.iter().map(|p| p.0.ln()).sum::<f64>() / n, points.iter().map(|p| p.1.ln()).sum::<f64>() / n);
    let sxy: f64 = points.iter().map(|p| (p.0.ln() - mx) * (p.1.ln() - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0.ln() - mx).powi(2)).sum();
    sxy / sxx
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    // Measured last so that its 512 MB of buffers do not count in the peaks; the bound
    // column is filled in with it.
    let bw = 1.0;
    println!("The tube refined as (around, rings, along) = (4r, r, 10r); Δt = 1e-4; times per step, mean of 5 steps after the first.\n");
    println!("| r | nodes | set-up and first step (s) | step (s) | velocity assembly (s) | velocity solve (s) | pressure solve (s) | repeated step (s) | BiCGSTAB iterations | CG iterations | CG iterations, repeated | pressure solve at bandwidth (s) | kernel memory (MB) | peak RSS (MB) | allocations per step |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let args: Vec<String> = std::env::args().collect();
    let chosen: Option<Vec<usize>> = args.iter().position(|a| a == "--levels").map(|k| {
        let list = args.get(k + 1).map(String::as_str).unwrap_or("");
        list.split(',').map(|r| r.trim().parse().unwrap_or_else(|_| panic!("--levels takes refinements such as 11,14, got {list:?}"))).collect()
    });
    let levels: &[usize] = match &chosen {
        Some(levels) => levels,
        None if quick => &[3, 5],
        None => &[5, 7, 9, 11, 14, 17],
    };
    let mut points = Vec::new();
    let mut repeated = Vec::new();
    let rows: Vec<(usize, Row)> = levels.iter().map(|&r| (r, projection(r, 5, bw))).collect();
    let bw = bandwidth();
    for (r, mut row) in rows {
        row.bound /= bw;
        println!(
            "| {r} | {} | {:.3} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {} | {} | {:.4} | {:.0} | {:.0} | {} |",
            row.nodes, row.setup, row.step, row.parts[0], row.parts[1], row.parts[2], row.repeated, row.velocity_iterations, row.pressure_iterations, row.repeated_iterations, row.bound, row.held / 1e6, row.peak / 1e6, row.allocations
        );
        if row.nodes >= 4000 && row.nodes <= 120_000 {
            points.push((row.nodes as f64, row.step));
            repeated.push((row.nodes as f64, row.repeated));
        }
    }
    if points.len() >= 2 {
        println!("\ncost exponent, 5k to 100k nodes (log–log least squares): step {:.2}, repeated step {:.2}", fit(&points), fit(&repeated));
    }
    println!("\nmemory bandwidth (copy of 256 MiB, best of 5): {:.2} GB/s", bw / 1e9);
}
