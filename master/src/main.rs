//! The master's command line: `run` a scene, `check` it without running, `info` on any FMU,
//! and `demo` (the inflow feeding one outlet, without a scene).

mod bind;
mod checkpoint;
mod clock;
mod coupling;
mod demo;
mod driver;
mod failure;
mod info;
mod locate;
mod output;
mod plot;
mod run;
mod rundir;
mod scene;
mod series;
mod stop;
mod timegrid;
mod values;
mod warnings;
mod workers;

use std::io::{IsTerminal, Write};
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
        /// Run directory; default runs/<scene>/. It must be new or empty (one run per directory).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Replace what the run directory holds (an earlier run) instead of refusing it.
        #[arg(long, conflicts_with = "restart")]
        overwrite: bool,
        /// Serialize every component's state and the master's into DIR/checkpoint every N steps.
        #[arg(long, value_name = "N")]
        checkpoint_every: Option<u64>,
        /// Continue the run in DIR from its last checkpoint, with the scene and FMUs it started with.
        #[arg(long, value_name = "DIR", conflicts_with = "out")]
        restart: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        args: SceneArgs,
    },
    /// Validate a scene (names, connections, units, time grid), then instantiate and initialize
    /// its FMUs (GUIDs, parameter values) without taking a step.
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

fn places(fmu_dir: PathBuf) -> bind::Places {
    bind::Places { fmu_dir, unpack_dir: scratch_dir().join("scene") }
}

fn load_and_bind(scene: &Path, args: &SceneArgs) -> Result<(scene::LoadedScene, bind::Bound), String> {
    let loaded = scene::load(scene, &args.set).map_err(|e| e.to_string())?;
    let fmu_dir = args.fmu_dir.clone().unwrap_or_else(bind::default_fmu_dir);
    let bound = bind::bind(&loaded, &places(fmu_dir)).map_err(|e| e.to_string())?;
    Ok((loaded, bound))
}

struct RunArgs {
    scene: Option<PathBuf>,
    out: Option<PathBuf>,
    checkpoint_every: Option<u64>,
    restart: Option<PathBuf>,
    overwrite: bool,
    quiet: bool,
}

fn run_command(run: RunArgs, args: SceneArgs) -> Result<ExitCode, String> {
    let restart = run.restart.is_some();
    let (loaded, mut bound, out_dir) = match (run.restart, &run.scene) {
        (Some(dir), _) => {
            if !args.set.is_empty() {
                return Err("--set cannot be combined with --restart: the run continues with the scene it started with".into());
            }
            if !checkpoint::exists(&dir) {
                return Err(format!("{} holds no checkpoint; --restart needs a run directory written with --checkpoint-every", dir.display()));
            }
            // The run's copy of its scene, bound as the original was: relative paths and
            // per-scene packages from the original scene's place, the same packaged components.
            let origin = rundir::Origin::read(&dir)?;
            let loaded = scene::load_copy(&dir.join("scene.toml"), &origin.scene).map_err(|e| e.to_string())?;
            let bound = bind::bind(&loaded, &places(args.fmu_dir.clone().unwrap_or(origin.fmu_dir))).map_err(|e| e.to_string())?;
            (loaded, bound, dir)
        }
        (None, Some(s)) => {
            let (loaded, bound) = load_and_bind(s, &args)?;
            let out_dir = run.out.clone().unwrap_or_else(|| Path::new("runs").join(loaded.stem()));
            (loaded, bound, out_dir)
        }
        (None, None) => return Err("give a scene file (master run scenes/<name>.toml) or --restart DIR".into()),
    };
    if run.checkpoint_every.is_some() {
        if let Some(c) = bound.components.iter().find(|c| !c.can_serialize_state()) {
            return Err(format!("--checkpoint-every: component '{}' cannot serialize its state (canSerializeFMUstate is false)", c.name));
        }
    }
    if let (false, Some(scene)) = (restart, &run.scene) {
        rundir::prepare(&out_dir, run.overwrite)?;
        rundir::Origin::new(scene, &args.fmu_dir.clone().unwrap_or_else(bind::default_fmu_dir)).write(&out_dir)?;
    }
    bind::set_output_dirs(&mut bound, &out_dir);
    let warnings = warnings::of(&loaded, &bound);
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let opts = driver::Options { out_dir: out_dir.clone(), checkpoint_every: run.checkpoint_every, restart, progress: !run.quiet && std::io::stderr().is_terminal(), warnings };
    let summary = driver::run(&loaded, bound, &opts)?;
    match summary.status {
        // driver::run ends every status it returns; Running only stays in a killed run's summary.
        output::Status::Ok | output::Status::Running | output::Status::Stopped => {
            if summary.status == output::Status::Stopped {
                eprintln!("{}", summary.message.as_deref().unwrap_or("stopped by a component"));
            }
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

/// What goes to stdout: a reader that closed its end (`master info x.fmu | head`) is not an
/// error, the process ends quietly and still removes its scratch folder.
fn printed(result: anyhow::Result<()>) -> Result<ExitCode, String> {
    match result {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(e) if e.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe) => Ok(ExitCode::SUCCESS),
        Err(e) => Err(format!("{e:#}")),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    rundir::remove_stale_scratch();
    let result = match cli.command {
        Command::Run { scene, out, checkpoint_every, restart, overwrite, quiet, args } => {
            run_command(RunArgs { scene, out, checkpoint_every, restart, overwrite, quiet }, args)
        }
        Command::Check { scene, args } => load_and_bind(&scene, &args).and_then(|(loaded, bound)| {
            let description = loaded.scene.scene.description.trim();
            let mut text = if description.is_empty() { String::new() } else { format!("{description}\n") };
            for w in warnings::of(&loaded, &bound) {
                eprintln!("warning: {w}");
            }
            text += &format!("{}: {} components, {} connections, {} outputs, {} steps; ok\n", loaded.name, bound.components.len(), bound.links.len(), bound.outputs.len(), bound.grid.steps);
            // What only the FMUs can say (a GUID that does not match, a parameter out of its
            // range or NaN): instantiate and initialize every component, without a step.
            let mut runner = run::Runner::new(&loaded, bound).map_err(|f| f.message)?;
            driver::terminate(&mut runner);
            printed(std::io::stdout().write_all(text.as_bytes()).map_err(Into::into))
        }),
        Command::Plot { dir } => plot::plot_series(&dir, &dir.join("series.svg")).and_then(|_| printed(writeln!(std::io::stdout(), "{}", dir.join("series.svg").display()).map_err(Into::into))),
        Command::Info { fmu } => printed(info::run(&fmu, &mut std::io::stdout().lock())),
        Command::Demo(args) => printed(demo::run(&args)),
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
