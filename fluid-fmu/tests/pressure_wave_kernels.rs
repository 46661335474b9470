//! The 1D fluid and the ring wall, coupled here directly (no FMI), on the pressure-wave tube of
//! DESIGN.md: the wave speed must be that of the tube law, √(E h/(2 ρ R (1 − ν²))) = 574 cm/s.

use fluid_fmu::one_d::{Fluid1d, FluidParams, Inlet, Outlet};
use solid_fmu::ring::{RingParams, RingWall, Support};

fn wave_speed(nodes: usize, dt: f64, g: f64) -> (f64, usize) {
    let length = 5.0;
    let wall_params = RingParams { g, ..RingParams::default() };
    let mut wall = RingWall::new(wall_params, &mesh::axial::AxialGrid::new(nodes, length, vec![]).unwrap(), Support { k_s: vec![0.0; nodes], c_s: vec![0.0; nodes], p0: vec![0.0; nodes] });
    let mut fluid = Fluid1d::new(FluidParams { k_r: 0.0, ..FluidParams::default() }, &mesh::axial::AxialGrid::new(nodes, length, vec![]).unwrap());
    let c = (wall_params.e * wall_params.h / (2.0 * 1.0 * wall_params.r0 * (1.0 - wall_params.nu.powi(2)))).sqrt();
    let r_out = 1.0 * c / (std::f64::consts::PI * 0.25);
    let pulse = |t: f64| if t < 3e-3 { 1.3332e4 } else { 0.0 };
    let mut a0: Vec<f64> = (0..nodes).map(|i| wall.area(i)).collect();
    let mut p0 = vec![0.0; nodes];
    let probes = [length / 4.0, 3.0 * length / 4.0];
    let mut arrival = [f64::NAN; 2];
    let mut iterations = 0;
    let mut p_out = 0.0;
    for k in 0..(0.012 / dt) as usize {
        let t = k as f64 * dt;
        let saved = (wall.state.clone(), fluid.state.clone());
        // Aitken-relaxed fixed point on the end-of-step area.
        let mut x = a0.clone();
        let (mut omega, mut r_prev): (f64, Option<Vec<f64>>) = (0.01, None);
        for it in 0.. {
            wall.state = saved.0.clone();
            fluid.state = saved.1.clone();
            fluid.step(&a0, &x, Inlet::Pressure { start: pulse(t), end: pulse(t + dt) }, Outlet { start: p_out, end: p_out, dp_dq: r_out }, dt).unwrap();
            wall.step(&p0, &fluid.state.p, dt).unwrap();
            let xt: Vec<f64> = (0..nodes).map(|i| wall.area(i)).collect();
            let r: Vec<f64> = xt.iter().zip(&x).map(|(a, b)| a - b).collect();
            let norm = r.iter().map(|v| v * v).sum::<f64>().sqrt() / xt.iter().map(|v| v * v).sum::<f64>().sqrt();
            iterations += 1;
            if norm < 1e-10 {
                break;
            }
            assert!(it < 500, "no convergence at step {k}");
            if let Some(rp) = &r_prev {
                let dr: Vec<f64> = r.iter().zip(rp).map(|(a, b)| a - b).collect();
                omega = -omega * rp.iter().zip(&dr).map(|(a, b)| a * b).sum::<f64>() / dr.iter().map(|v| v * v).sum::<f64>();
            }
            for (xi, ri) in x.iter_mut().zip(&r) {
                *xi += omega * ri;
            }
            r_prev = Some(r);
        }
        // Staggered resistance outlet: its pressure follows the outflow with the Robin term.
        p_out = r_out * fluid.state.q[nodes];
        a0 = (0..nodes).map(|i| wall.area(i)).collect();
        p0 = fluid.state.p.clone();
        for (j, &z) in probes.iter().enumerate() {
            if arrival[j].is_nan() && fluid.pressure_at(z) > 0.5 * 1.3332e4 {
                arrival[j] = t + dt;
            }
        }
    }
    let speed = (probes[1] - probes[0]) / (arrival[1] - arrival[0]);
    (speed, iterations)
}

#[test]
fn the_coupled_kernels_carry_the_pulse_at_the_tube_law_wave_speed() {
    let (c, iterations) = wave_speed(101, 5e-5, 0.0);
    eprintln!("independent rings: wave speed {c:.1} cm/s, {iterations} Aitken iterations in 240 steps");
    assert!(c > 548.0 * 0.97 && c < 574.0 * 1.03, "wave speed {c} cm/s");
    // Tension (the string term with G = E/(2(1+ν))) makes the short pulse faster.
    let (c_string, _) = wave_speed(101, 5e-5, 3e6 / 2.6);
    eprintln!("with the string term: wave speed {c_string:.1} cm/s");
    assert!(c_string > c * 1.05);
}
