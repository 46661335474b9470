//! The master's command line. Until scenes exist it has two commands: `info` describes any
//! FMU, `demo` drives the `rcr` outlet with the `inflow` waveform through their FMI interfaces.

mod demo;
mod info;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "master", version, about = "Couple FMI 2.0 Co-Simulation components (.fmu files)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Show an FMU's variables, units and capabilities.
    Info {
        /// The .fmu file.
        fmu: PathBuf,
    },
    /// Drive the rcr outlet with the inflow waveform and print the systolic and diastolic pressure.
    Demo(demo::Args),
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Info { fmu } => info::run(&fmu),
        Command::Demo(args) => demo::run(&args),
    };
    // The unpacked FMUs are private to this process.
    let _ = std::fs::remove_dir_all(scratch_dir());
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// A private folder to unpack an FMU into.
pub fn unpack_dir(fmu: &std::path::Path) -> PathBuf {
    let stem = fmu.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    scratch_dir().join(stem)
}

fn scratch_dir() -> PathBuf {
    std::env::temp_dir().join(format!("fsi-master-{}", std::process::id()))
}
