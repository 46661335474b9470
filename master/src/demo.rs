//! `master demo`: the `inflow` component feeding the `rcr` outlet, coupled through their FMI
//! interfaces. The source is stepped first, so the outlet gets the flow at both ends of each
//! step (value and derivative) and the coupling is exact for this one-way link.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{anyhow, bail, Context, Result};
use fmi::import::{Fmu, Slave};

/// dyn/cm² per mmHg.
const MMHG: f64 = 1333.22;

#[derive(clap::Args)]
pub struct Args {
    /// The inflow .fmu.
    #[arg(long, default_value = "target/fmu/inflow.fmu")]
    inflow: PathBuf,
    /// The outlet .fmu (any FMU with input `flow` and output `pressure`).
    #[arg(long, default_value = "target/fmu/rcr.fmu")]
    outlet: PathBuf,
    /// Cardiac cycles to run; the pressures are those of the last.
    #[arg(long, default_value_t = 10)]
    cycles: u32,
    /// Communication step (s).
    #[arg(long, default_value_t = 1e-3)]
    step: f64,
    /// Parameter values, `inflow.NAME=VALUE` or `outlet.NAME=VALUE`. The defaults make the
    /// outlet the seed's four Table 1 outlets in parallel (Rp = 95, C = 5.01e-4, Rd = 1591),
    /// starting at 80 mmHg.
    #[arg(long = "set", value_name = "COMPONENT.NAME=VALUE")]
    set: Vec<String>,
}

fn start(fmu: &Fmu, name: &str, params: &[(String, f64)]) -> Result<Slave> {
    let s = fmu.instantiate(name, false, true).map_err(|e| anyhow!("{name}: {e}"))?;
    s.setup_experiment(0.0, None)?;
    s.enter_initialization_mode()?;
    for (p, x) in params {
        s.set_real(&[fmu.real_vr(p).map_err(|e| anyhow!("{name}: {e}"))?], &[*x])?;
    }
    s.exit_initialization_mode().with_context(|| format!("initializing {name}"))?;
    Ok(s)
}

pub fn run(args: &Args) -> Result<()> {
    if !(args.step > 0.0) {
        bail!("--step must be positive, got {}", args.step);
    }
    let mut inflow_params = Vec::new();
    let mut outlet_params = vec![("Rp".to_string(), 95.0), ("C".to_string(), 5.01e-4), ("Rd".to_string(), 1591.0), ("P0".to_string(), 80.0 * MMHG)];
    for s in &args.set {
        let (key, value) = s.split_once('=').ok_or_else(|| anyhow!("--set '{s}': expected COMPONENT.NAME=VALUE"))?;
        let value: f64 = value.parse().map_err(|_| anyhow!("--set '{s}': '{value}' is not a number"))?;
        match key.split_once('.') {
            Some(("inflow", name)) => inflow_params.push((name.to_string(), value)),
            Some(("outlet", name)) => {
                outlet_params.retain(|(n, _)| n != name);
                outlet_params.push((name.to_string(), value));
            }
            _ => bail!("--set '{s}': the component must be 'inflow' or 'outlet'"),
        }
    }
    let load = |p: &PathBuf| {
        Fmu::unpack(p, &crate::unpack_dir(p)).map_err(|e| anyhow!("{e} (run `cargo xtask fmu` to build the components)"))
    };
    let (inflow_fmu, outlet_fmu) = (load(&args.inflow)?, load(&args.outlet)?);
    let inflow = start(&inflow_fmu, "inflow", &inflow_params)?;
    let outlet = start(&outlet_fmu, "outlet", &outlet_params)?;
    let (q_vr, rate_vr) = (inflow_fmu.real_vr("flow").map_err(|e| anyhow!(e))?, inflow_fmu.real_vr("heart_rate").map_err(|e| anyhow!(e))?);
    let (in_vr, p_vr) = (outlet_fmu.real_vr("flow").map_err(|e| anyhow!(e))?, outlet_fmu.real_vr("pressure").map_err(|e| anyhow!(e))?);

    let mut rate = [0.0];
    inflow.get_real(&[rate_vr], &mut rate)?;
    let period = 60.0 / rate[0];
    let steps_per_cycle = (period / args.step).round() as u64;
    let h = period / steps_per_cycle as f64;
    let (mut q0, mut q1, mut p) = ([0.0], [0.0], [0.0]);
    inflow.get_real(&[q_vr], &mut q0)?;
    let (mut p_max, mut p_min, mut volume) = (f64::MIN, f64::MAX, 0.0);
    for k in 0..steps_per_cycle * args.cycles as u64 {
        let t = k as f64 * h;
        inflow.do_step(t, h)?;
        inflow.get_real(&[q_vr], &mut q1)?;
        outlet.set_real(&[in_vr], &q0)?;
        outlet.set_input_derivatives(&[in_vr], &[(q1[0] - q0[0]) / h])?;
        outlet.do_step(t, h).with_context(|| format!("outlet step at t = {t}"))?;
        outlet.get_real(&[p_vr], &mut p)?;
        if k >= steps_per_cycle * (args.cycles as u64 - 1) {
            p_max = p_max.max(p[0]);
            p_min = p_min.min(p[0]);
            volume += 0.5 * (q0[0] + q1[0]) * h;
        }
        q0 = q1;
    }
    let mut out = std::io::stdout().lock();
    writeln!(out, "inflow -> outlet, {} cycles of {:.4} s, step {:.3e} s", args.cycles, period, h)?;
    writeln!(out, "last cycle: systolic {:.1} mmHg, diastolic {:.1} mmHg, stroke volume {:.1} mL", p_max / MMHG, p_min / MMHG, volume)?;
    Ok(())
}
