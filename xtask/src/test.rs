//! `cargo xtask test`: everything CI runs.

use std::path::PathBuf;
use std::process::Command;

use anyhow::{Context, Result};

use crate::{package, root, run};

/// The Python virtual environment with the packages of tests/python/requirements.txt.
pub fn venv() -> Result<PathBuf> {
    let dir = root().join(".venv");
    let python = dir.join("bin/python");
    if !python.exists() {
        run(Command::new("python3").args(["-m", "venv"]).arg(&dir)).context("creating the Python virtual environment (is python3-venv installed?)")?;
    }
    run(Command::new(&python).args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "-r", "tests/python/requirements.txt"]))?;
    Ok(python)
}

pub fn run_all(python: bool) -> Result<()> {
    package::package_all()?;
    // In release, the tests link the very libraries package_all has just built (the bench
    // profile is the release one), so nothing is compiled twice, and they test what ships.
    run(Command::new(env!("CARGO")).args(["test", "--release", "--workspace"]))?;
    if python {
        // The Python tests drive the master and mesher binaries too, built with the
        // workspace's feature set like everything above (xtask/Cargo.toml says why).
        run(Command::new(env!("CARGO")).args(["build", "--release", "--workspace", "--bins"]))?;
        let py = venv()?;
        let release = crate::target_dir().join("release");
        run(Command::new(py)
            .args(["-m", "pytest", "-q", "--durations=10", "tests/python"])
            .env("FSI_MASTER", release.join("master"))
            .env("FSI_TUBE_MESH", release.join("tube-mesh")))?;
    }
    Ok(())
}
