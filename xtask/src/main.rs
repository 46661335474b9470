//! `cargo xtask <task>`: the project's tasks, in Rust so that they run the same everywhere.

mod gmsh;
mod package;
mod test;

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "cargo xtask", about = "Project tasks for the arterial FSI components")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Build the release libraries and package every component into target/fmu/<name>.fmu.
    Fmu,
    /// Rewrite the checked-in modelDescription.xml files from the variable tables
    /// (lumped-fmu/reference/<name>/modelDescription.xml); review the diff before committing.
    Bless,
    /// Run every test: package the FMUs, cargo test, then the Python tests with fmpy in .venv.
    Test {
        /// Skip the Python tests.
        #[arg(long)]
        no_python: bool,
    },
    /// Create or update the Python virtual environment (.venv) the Python tests use.
    Venv,
    /// Benchmarks: the master against a Python master loop over fmpy (docs/master.md); with
    /// --fsi-3d instead the 3D tube's time per step by component, mesh and scheme (docs/fsi-3d.md);
    /// --fsi-scaling the coupled 3D tube's step time and memory from 5k to 110k fluid nodes
    /// (docs/fluid-3d.md).
    Bench {
        #[arg(long)]
        fsi_3d: bool,
        #[arg(long)]
        fsi_scaling: bool,
        /// The coupling's iterations as the wall's density falls (docs/fsi-3d.md).
        #[arg(long)]
        added_mass: bool,
        /// The QR filters of IQN-ILS and IQN-IMVJ on the 1D and 3D tubes (docs/master.md).
        #[arg(long)]
        qr_filters: bool,
        /// The mesh studies (docs/mesh-study.md): the coupled 3D tube, 5k to 198k fluid nodes,
        /// the same tube under a smooth pulse, and the aorta, 1.8k to 111k; about an hour.
        /// One study or one mesh: python tests/python/mesh_study.py aorta --levels 12.
        #[arg(long)]
        mesh_study: bool,
    },
    /// The stability map of the 1D tube: docs/stability-1d.{csv,md,png}.
    Stability {
        /// The 3D tube's map instead (coarse mesh, Dirichlet- and Robin-Neumann):
        /// docs/stability-3d.{csv,md,png}, about 20 minutes on one core.
        #[arg(long)]
        three_d: bool,
    },
    /// The speed-versus-accuracy chart of the pressure-wave tube and the aorta (1D, 3D coarse
    /// to fine, each coupling scheme) against the mesh study's finest runs:
    /// docs/speed-accuracy.{md,png,json}, about 12 minutes.
    Chart,
    /// Run scenes/aorta.toml and scenes/aorta-nosupport.toml (the branched aorta, 3 cycles each,
    /// about 4 minutes each on 2 cores) into runs/, then write docs/aorta-results.md and its plots.
    Aorta {
        /// Only write the report, from the runs already in runs/.
        #[arg(long)]
        report_only: bool,
    },
    /// Package the FMUs, then run a scene through the master:
    /// cargo xtask run scenes/<name>.toml [--out DIR] [--set key=value ...]; without --out the
    /// run replaces runs/<name>/.
    Run {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, required = true)]
        args: Vec<String>,
    },
    /// Estimate a scene's parameters from observations (python -m calibration calibrate SPEC
    /// [--method esmda|lm] [--scheduler tcp://host:8786] ...), after packaging the spec's scene:
    /// docs/calibration.md. The report goes to runs/calibrate-<spec>/.
    Calibrate {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, required = true)]
        args: Vec<String>,
    },
    /// Run a spec's scene over a grid or prior samples of its parameters and write percentile
    /// bands of every output column (python -m calibration sweep SPEC ...): docs/calibration.md.
    Sweep {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, required = true)]
        args: Vec<String>,
    },
    /// Package the FMUs and drive the rcr outlet with the inflow waveform through the master
    /// (arguments go to `master demo`).
    Demo {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
}

fn main() -> Result<()> {
    match Cli::parse().task {
        Task::Fmu => {
            for fmu in package::package_all()? {
                println!("{}", fmu.display());
            }
            Ok(())
        }
        Task::Bless => package::bless(),
        Task::Test { no_python } => test::run_all(!no_python),
        Task::Venv => test::venv().map(|_| ()),
        Task::Stability { three_d } => {
            package::package_all()?;
            run(Command::new(env!("CARGO")).args(["build", "--release", "-p", "master"]))?;
            let py = test::venv()?;
            let script = if three_d { "tests/python/stability_map_3d.py" } else { "tests/python/stability_map.py" };
            run(Command::new(py).arg(script).env("FSI_MASTER", target_dir().join("release/master")))
        }
        Task::Bench { fsi_3d, fsi_scaling, added_mass, qr_filters, mesh_study } => {
            package::package_all()?;
            run(Command::new(env!("CARGO")).args(["build", "--release", "-p", "master"]))?;
            let py = test::venv()?;
            if fsi_3d {
                return run(Command::new(&py).arg("tests/python/bench_fsi_3d.py"));
            }
            if fsi_scaling {
                return run(Command::new(&py).arg("tests/python/bench_fsi_scaling.py"));
            }
            if added_mass {
                return run(Command::new(&py).arg("tests/python/bench_added_mass.py"));
            }
            if qr_filters {
                return run(Command::new(&py).arg("tests/python/bench_qr_filters.py"));
            }
            if mesh_study {
                return run(Command::new(&py).arg("tests/python/mesh_study.py"));
            }
            let master = target_dir().join("release/master");
            run(Command::new(&py).arg("tests/python/bench_master_overhead.py").env("FSI_MASTER", &master))?;
            run(Command::new(&py).arg("tests/python/bench_tube_1d.py").env("FSI_MASTER", &master))
        }
        Task::Chart => {
            package::package_all()?;
            let py = test::venv()?;
            run(Command::new(py).arg("tests/python/speed_accuracy.py").arg(root().join("docs")))
        }
        Task::Aorta { report_only } => {
            let runs = [root().join("runs/aorta"), root().join("runs/aorta-nosupport")];
            if !report_only {
                package::package_all()?;
                run(Command::new(env!("CARGO")).args(["build", "--release", "-p", "master"]))?;
                for (scene, out) in ["scenes/aorta.toml", "scenes/aorta-nosupport.toml"].iter().zip(&runs) {
                    // runs/aorta* are this task's own: each run replaces the one before.
                    run(Command::new(target_dir().join("release/master")).args(["run", scene, "--overwrite", "--out"]).arg(out).arg("--fmu-dir").arg(target_dir().join("fmu")))?;
                }
            }
            let py = test::venv()?;
            run(Command::new(py).arg("tests/python/aorta_report.py").args(&runs).arg(root().join("docs")))
        }
        Task::Run { args } => {
            // Only this scene's components: packaging every scene would cost more than a short run.
            package::package_components()?;
            // The scene's own configuration, with its --set overrides.
            let scene = args.iter().find(|a| a.ends_with(".toml")).map(PathBuf::from);
            let overrides: Vec<String> = args.windows(2).filter(|w| w[0] == "--set").map(|w| w[1].clone()).collect();
            if let Some(scene) = scene {
                package::package_scene(&root().join(scene), &overrides)?;
            }
            run(Command::new(env!("CARGO")).args(["run", "--quiet", "--release", "-p", "master", "--", "run"]).args(master_run_args(&args, &target_dir().join("fmu"))))
        }
        Task::Calibrate { args } => calibration("calibrate", &args),
        Task::Sweep { args } => calibration("sweep", &args),
        Task::Demo { args } => {
            package::package_all()?;
            let fmu = target_dir().join("fmu");
            // The demo's defaults are target/fmu/*.fmu, relative; packaging wrote under target_dir().
            let mut extra = Vec::new();
            for (flag, name) in [("--inflow", "inflow.fmu"), ("--outlet", "rcr.fmu")] {
                if !has_flag(&args, flag) {
                    extra.extend([flag.into(), fmu.join(name).into_os_string()]);
                }
            }
            run(Command::new(env!("CARGO")).args(["run", "--quiet", "--release", "-p", "master", "--", "demo"]).args(args).args(extra))
        }
    }
}

/// `python -m calibration <command> ARGS`, once the spec's scene (with its `set` overrides) and
/// the master are built and packaged where the calibration looks for them.
fn calibration(command: &str, args: &[String]) -> Result<()> {
    let spec = args.iter().find(|a| a.ends_with(".toml")).map(PathBuf::from).context("give the spec file (a .toml), for example scenes/calibration/aorta-1d-twin.toml")?;
    let spec = if spec.is_absolute() { spec } else { std::env::current_dir()?.join(spec) };
    let text = std::fs::read_to_string(&spec).with_context(|| format!("cannot read {}", spec.display()))?;
    let table: toml::Table = toml::from_str(&text).with_context(|| format!("{} is not valid TOML", spec.display()))?;
    let scene = table.get("scene").and_then(|s| s.as_str()).with_context(|| format!("{}: give scene = \"<scene file>\" (relative to the spec)", spec.display()))?;
    let sets: Vec<String> = table.get("set").and_then(|s| s.as_array()).map(|a| a.iter().filter_map(|v| v.as_str().map(String::from)).collect()).unwrap_or_default();
    package::package_components()?;
    package::package_scene(&spec.parent().unwrap_or(Path::new(".")).join(scene), &sets)?;
    run(Command::new(env!("CARGO")).args(["build", "--release", "-p", "master"]))?;
    let py = test::venv()?;
    let mut cmd = Command::new(py);
    // The tasks run in the workspace root: the spec by its absolute path.
    cmd.args(["-m", "calibration", command]).args(args.iter().map(|a| if a.ends_with(".toml") { spec.clone().into_os_string() } else { a.into() }));
    run(cmd.env("FSI_MASTER", target_dir().join("release/master")).env("FSI_FMU_DIR", target_dir().join("fmu")))
}

/// Whether `args` give `flag`, as `--flag value` or `--flag=value`.
fn has_flag(args: &[String], flag: &str) -> bool {
    args.iter().any(|a| a == flag || a.strip_prefix(flag).is_some_and(|rest| rest.starts_with('=')))
}

/// The arguments of `master run` for `cargo xtask run ARGS`. Without --out the run goes to
/// runs/<scene>/, this task's own folder, which each run replaces (--overwrite); a folder
/// named with --out is the master's rule: new or empty, or --overwrite. The packaged
/// components are where this task wrote them, `fmu_dir`, which is not the master's default
/// (target/fmu of the workspace) when CARGO_TARGET_DIR is set: so it is passed, unless given
/// or the run is a restart.
fn master_run_args(args: &[String], fmu_dir: &Path) -> Vec<std::ffi::OsString> {
    let mut out: Vec<std::ffi::OsString> = args.iter().map(Into::into).collect();
    if !["--out", "--restart", "--overwrite"].iter().any(|f| has_flag(args, f)) {
        out.push("--overwrite".into());
    }
    // A restart binds the folder its run recorded (origin.json).
    if !has_flag(args, "--fmu-dir") && !has_flag(args, "--restart") {
        out.extend(["--fmu-dir".into(), fmu_dir.as_os_str().to_owned()]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn run_passes_the_folder_it_packaged_into_and_overwrites_only_its_own_folder() {
        let fmu = Path::new("/elsewhere/target/fmu");
        let got = master_run_args(&args(&["scenes/tube-1d.toml", "--set", "time.stop=0.01"]), fmu);
        assert_eq!(got, ["scenes/tube-1d.toml", "--set", "time.stop=0.01", "--overwrite", "--fmu-dir", "/elsewhere/target/fmu"]);
        let got = master_run_args(&args(&["scenes/tube-1d.toml", "--out=x"]), fmu);
        assert_eq!(got, ["scenes/tube-1d.toml", "--out=x", "--fmu-dir", "/elsewhere/target/fmu"]);
        let got = master_run_args(&args(&["scenes/a.toml", "--fmu-dir", "mine"]), fmu);
        assert_eq!(got, ["scenes/a.toml", "--fmu-dir", "mine", "--overwrite"]);
        assert_eq!(master_run_args(&args(&["--restart", "runs/x"]), fmu), ["--restart", "runs/x"]);
        assert!(!has_flag(&args(&["--output"]), "--out"));
    }
}

/// The workspace root (the parent of this crate).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace").to_path_buf()
}

/// Cargo's target directory, honouring CARGO_TARGET_DIR.
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root().join("target"))
}

/// Run a command in the workspace root; fail with the command line if it fails.
pub fn run(cmd: &mut Command) -> Result<()> {
    let line = format!("{cmd:?}");
    eprintln!("+ {line}");
    let status = cmd.current_dir(root()).status().with_context(|| format!("cannot start {line}"))?;
    if !status.success() {
        bail!("{line} failed with {status}");
    }
    Ok(())
}
