//! The master's command line: `run` a scene, `check` it without running, `info` on any FMU,
//! and `demo` (the inflow feeding one outlet, without a scene).

mod bind;
mod checkpoint;
mod coupling;
mod demo;
mod info;
mod output;
mod plot;
mod run;
mod scene;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "master", version, about = "Couple FMI 2.0 Co-Simulation components (.fmu files) as a scene describes")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args)]
struct SceneArgs {
    /// Override a scene value, for example --set coupling.acceleration=aitken (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Where the project's packaged components (fmu = "name") are; default: target/fmu of the
    /// workspace the current directory is in.
    #[arg(long, value_name = "DIR")]
    fmu_dir: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene; results go to the run directory (series.csv, coupling.csv, summary.json).
    Run {
        /// The scene file (scenes/<name>.toml); optional with --restart, which reads the run's copy.
        scene: Option<PathBuf>,
        /// Run directory; default runs/<scene>/.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Serialize every component's state and the master's into DIR/checkpoint every N steps.
        #[arg(long, value_name = "N")]
        checkpoint_every: Option<u64>,
        /// Continue the run in DIR from its last checkpoint.
        #[arg(long, value_name = "DIR")]
        restart: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        args: SceneArgs,
    },
    /// Validate a scene (names, connections, units, parameters) without running it.
    Check {
        scene: PathBuf,
        #[command(flatten)]
        args: SceneArgs,
    },
    /// Draw a run's series.csv into DIR/series.svg (runs do it themselves at the end).
    Plot {
        /// The run directory.
        dir: PathBuf,
    },
    /// Show an FMU's variables, units and capabilities.
    Info {
        /// The .fmu file.
        fmu: PathBuf,
    },
    /// Drive the rcr outlet with the inflow waveform and print the systolic and diastolic pressure.
    Demo(demo::Args),
}

/// A private folder to unpack FMUs into, removed when the process ends.
pub fn scratch_dir() -> PathBuf {
    std::env::temp_dir().join(format!("fsi-master-{}", std::process::id()))
}

pub fn unpack_dir(fmu: &Path) -> PathBuf {
    let stem = fmu.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    scratch_dir().join(stem)
}

fn places(args: &SceneArgs) -> bind::Places {
    bind::Places { fmu_dir: args.fmu_dir.clone().unwrap_or_else(bind::default_fmu_dir), unpack_dir: scratch_dir().join("scene") }
}

fn load_and_bind(scene: &Path, args: &SceneArgs) -> Result<(scene::LoadedScene, bind::Bound), String> {
    let loaded = scene::load(scene, &args.set).map_err(|e| e.to_string())?;
    let bound = bind::bind(&loaded, &places(args)).map_err(|e| e.to_string())?;
    Ok((loaded, bound))
}

fn run_command(scene: Option<PathBuf>, out: Option<PathBuf>, checkpoint_every: Option<u64>, restart: Option<PathBuf>, quiet: bool, args: SceneArgs) -> Result<ExitCode, String> {
    let (scene_path, out_dir) = match (&restart, scene) {
        (Some(dir), _) => (dir.join("scene.toml"), dir.clone()),
        (None, Some(s)) => {
            let name = s.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
            (s, out.unwrap_or_else(|| Path::new("runs").join(name)))
        }
        (None, None) => return Err("give a scene file (master run scenes/<name>.toml) or --restart DIR".into()),
    };
    if restart.is_some() && !args.set.is_empty() {
        return Err("--set cannot be combined with --restart: the run continues with the scene it started with".into());
    }
    let (loaded, mut bound) = load_and_bind(&scene_path, &args)?;
    bind::set_output_dirs(&mut bound, &out_dir);
    if checkpoint_every.is_some() {
        if let Some(c) = bound.components.iter().find(|c| !c.can_serialize_state()) {
            return Err(format!("--checkpoint-every: component '{}' cannot serialize its state (canSerializeFMUstate is false)", c.name));
        }
    }
    let opts = run::Options { out_dir: out_dir.clone(), checkpoint_every, restart: restart.is_some(), progress: !quiet && std::io::stderr().is_terminal() };
    let summary = run::run(&loaded, bound, &opts);
    match summary.status {
        output::Status::Ok => {
            eprintln!(
                "{}: {} steps, {} iterations ({:.2} per step), {:.2} s; results in {}",
                loaded.name,
                summary.steps,
                summary.iterations_total,
                summary.iterations_mean,
                summary.wall_time_s,
                out_dir.display()
            );
            if !loaded.scene.output.variables.is_empty() {
                match plot::plot_series(&out_dir, &out_dir.join("series.svg")) {
                    Ok(()) => eprintln!("plot: {}", out_dir.join("series.svg").display()),
                    Err(e) => eprintln!("warning: no plot: {e}"),
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        status => {
            let what = if status == output::Status::Diverged { "diverged" } else { "error" };
            eprintln!("{what}: {}", summary.message.as_deref().unwrap_or("unknown failure"));
            eprintln!("results up to step {} are in {}", summary.steps, out_dir.display());
            Ok(ExitCode::from(if status == output::Status::Diverged { 3 } else { 1 }))
        }
    }
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Run { scene, out, checkpoint_every, restart, quiet, args } => run_command(scene, out, checkpoint_every, restart, quiet, args),
        Command::Check { scene, args } => load_and_bind(&scene, &args).map(|(loaded, bound)| {
            if !loaded.scene.scene.description.is_empty() {
                println!("{}", loaded.scene.scene.description.trim());
            }
            println!(
                "{}: {} components, {} connections, {} outputs; ok",
                loaded.name,
                bound.components.len(),
                bound.links.len(),
                bound.outputs.len()
            );
            ExitCode::SUCCESS
        }),
        Command::Plot { dir } => plot::plot_series(&dir, &dir.join("series.svg")).map(|_| {
            println!("{}", dir.join("series.svg").display());
            ExitCode::SUCCESS
        }),
        Command::Info { fmu } => info::run(&fmu).map(|_| ExitCode::SUCCESS).map_err(|e| format!("{e:#}")),
        Command::Demo(args) => demo::run(&args).map(|_| ExitCode::SUCCESS).map_err(|e| format!("{e:#}")),
    };
    // The unpacked FMUs are private to this process.
    let _ = std::fs::remove_dir_all(scratch_dir());
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
