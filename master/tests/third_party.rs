//! FMUs this project did not build, written in C by hand (`tests/third_party/`), and what the
//! master makes of their ways (issue 18, third-party points).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;

/// Compile `third_party/<name>.c` with the system C compiler and package it with
/// `third_party/<name>.xml` as `<dir>/<name>.fmu`.
fn c_fmu(name: &str, dir: &Path) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/third_party");
    let so = dir.join(format!("{name}.so"));
    let out = Command::new("cc").args(["-shared", "-fPIC", "-O2", "-Wall", "-Werror", "-fvisibility=hidden"]).arg(src.join(format!("{name}.c"))).arg("-o").arg(&so).output().expect("a C compiler (cc)");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fmu = dir.join(format!("{name}.fmu"));
    let mut z = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    z.start_file("modelDescription.xml", options).unwrap();
    std::io::Write::write_all(&mut z, &std::fs::read(src.join(format!("{name}.xml"))).unwrap()).unwrap();
    z.start_file(format!("binaries/linux64/{name}.so"), options).unwrap();
    std::io::Write::write_all(&mut z, &std::fs::read(&so).unwrap()).unwrap();
    z.finish().unwrap();
    fmu
}

/// The Reference-FMUs' Stair asks to stop (fmi2Discard, then fmi2Terminated) when its counter
/// is done; it was reported as an error. The run now ends there as `stopped`, exit code 0,
/// with the results of every step all components completed.
#[test]
fn a_component_that_asks_to_stop_ends_the_run_cleanly_where_it_asked() {
    let dir = scratch("third-party-stair");
    c_fmu("stair", &dir);
    let scene = dir.join("stair.toml");
    std::fs::write(
        &scene,
        r#"[time]
stop = 20.0
step = 0.5

[components.stair]
path = "stair.fmu"
parameters = { stop_at = 4.0 }

[components.inflow]
fmu = "inflow"

[output]
variables = ["stair.level", "inflow.flow"]
"#,
    )
    .unwrap();
    let out = run(&scene, &dir.join("run"), &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let s = summary(&dir.join("run"));
    assert_eq!(s["status"], "stopped");
    let message = s["message"].as_str().unwrap();
    assert!(message.starts_with("stopped by component 'stair' at t = 3.5: it asked to terminate in the step to t = 4"), "{message}");
    assert!(message.contains("its last successful time 4") && message.contains("counter reached stop_at"), "{message}");
    assert!(stderr(&out).contains("stopped by component 'stair' at t = 3.5"), "{}", stderr(&out));
    assert_eq!(s["steps"], 7);
    let (h, rows) = csv(&dir.join("run/series.csv"));
    assert_eq!(rows.len(), 8, "the initial row and the 7 steps to t = 3.5");
    assert_eq!(rows.last().unwrap()[0], 3.5);
    assert_eq!(rows.last().unwrap()[column(&h, "stair.level")], 3.0);
    assert!(dir.join("run/series.svg").exists(), "a stopped run is drawn like a finished one");
}
