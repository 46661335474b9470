//! FMUs this project did not build, written in C by hand (`tests/third_party/`), and what the
//! master makes of their ways (issue 18, third-party points).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;

/// Compile `third_party/<name>.c` with the system C compiler and package it with
/// `third_party/<name>.xml` as `<dir>/<name>.fmu`.
fn c_fmu(name: &str, dir: &Path) -> PathBuf {
    c_fmu_as(name, dir, name, &[])
}

/// The same, with extra compiler flags, as `<dir>/<fmu_name>.fmu`.
fn c_fmu_as(name: &str, dir: &Path, fmu_name: &str, flags: &[&str]) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/third_party");
    let so = dir.join(format!("{fmu_name}.so"));
    let out = Command::new("cc").args(["-shared", "-fPIC", "-O2", "-Wall", "-Werror", "-fvisibility=hidden"]).args(flags).arg(src.join(format!("{name}.c"))).arg("-o").arg(&so).output().expect("a C compiler (cc)");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fmu = dir.join(format!("{fmu_name}.fmu"));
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

/// An FMI 3.0 FMU was refused with "missing field `@guid`"; the master says it is FMI 3.0
/// and that it supports FMI 2.0 only, in `info` as in a scene.
#[test]
fn an_fmi_3_fmu_is_refused_as_one() {
    let dir = scratch("third-party-fmi3");
    let fmu = dir.join("fmi3.fmu");
    copy_fmu(&fmu_dir().join("rcr.fmu"), &fmu, |md| md.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"").replace(" guid=", " instantiationToken="));
    let out = Command::new(env!("CARGO_BIN_EXE_master")).arg("info").arg(&fmu).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("fmiVersion=\"3.0\": this is an FMI 3 FMU, and the master supports FMI 2.0 only"), "{}", stderr(&out));
    let text = std::fs::read_to_string(root().join("scenes/windkessel-0d.toml")).unwrap().replace("[components.outlet4]\nfmu = \"rcr\"", "[components.outlet4]\npath = \"fmi3.fmu\"");
    std::fs::write(dir.join("wk.toml"), text).unwrap();
    let out = master(&["check", dir.join("wk.toml").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("component 'outlet4'") && err.contains("fmi3.fmu") && err.contains("supports FMI 2.0 only"), "{err}");
}

/// Integer, Boolean and String parameters, Integer and Boolean outputs as series.csv columns,
/// and Integer and Boolean connections: "'counter' is not a Real variable; only Real
/// variables can be connected" appeared even for an output column (issue 18, point 14).
#[test]
fn integer_boolean_and_string_variables_are_set_recorded_and_connected() {
    let dir = scratch("third-party-types");
    c_fmu("stair", &dir);
    let scene = dir.join("types.toml");
    let text = r#"[time]
stop = 4.0
step = 0.5

[components.a]
path = "stair.fmu"
parameters = { stop_at = 100.0, step_by = 1, label = "first" }

[components.b]
path = "stair.fmu"
parameters = { stop_at = 100, step_by = 3, label = "second" }

[[connections]]
from = "a.odd"
to = "b.pause"

[[connections]]
from = "a.counter"
to = "b.offset"

[output]
variables = ["a.counter", "a.odd", "b.counter", "b.shifted", "b.level"]
"#;
    std::fs::write(&scene, text).unwrap();
    let out = run(&scene, &dir.join("run"), &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (h, rows) = csv(&dir.join("run/series.csv"));
    let col = |name: &str| rows.iter().map(|r| r[column(&h, name)]).collect::<Vec<f64>>();
    assert_eq!(col("a.counter"), [0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0, 4.0]);
    assert_eq!(col("a.odd"), [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
    // b counts by 3 at each whole second, except in the steps that start with a.odd true
    // (its pause input holds the value at the start of the step).
    assert_eq!(col("b.counter"), [0.0, 0.0, 3.0, 3.0, 3.0, 3.0, 6.0, 6.0, 6.0]);
    assert_eq!(col("b.level"), col("b.counter"));
    let (a, b, shifted) = (col("a.counter"), col("b.counter"), col("b.shifted"));
    for k in 0..rows.len() - 1 {
        assert_eq!(shifted[k + 1], b[k + 1] + a[k], "b.offset is a.counter at the start of the step");
    }

    // A String output is a column of quoted text (RFC 4180), commas and quotes kept.
    let with_text = text.replace("\"b.level\"]", "\"b.level\", \"a.parity\"]");
    std::fs::write(&scene, &with_text).unwrap();
    let out = run(&scene, &dir.join("text"), &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let series = std::fs::read_to_string(dir.join("text/series.csv")).unwrap();
    let lines: Vec<&str> = series.lines().collect();
    assert!(lines[0].ends_with(",b.level,a.parity"), "{}", lines[0]);
    assert_eq!(lines[1], r#"0.0,0.0,0.0,0.0,0.0,0.0,"even, ""so far""""#);
    assert_eq!(lines[3], r#"1.0,1.0,1.0,3.0,3.0,3.0,"odd""#);
    assert!(dir.join("text/series.svg").exists(), "the numeric columns are drawn");
    let out = master(&["check", scene.to_str().unwrap()]);
    assert!(out.status.success());

    // Types are checked like units: an Integer output feeds an Integer input only.
    let cases = [
        (("from = \"a.counter\"\nto = \"b.offset\"", "from = \"a.level\"\nto = \"b.offset\""), "type mismatch: 'a.level' is Real, 'b.offset' is Integer"),
        (("from = \"a.odd\"\nto = \"b.pause\"", "from = \"a.parity\"\nto = \"b.pause\""), "'parity' is a String variable; connections join Real, Integer or Boolean variables"),
        (("\"b.level\"]", "\"b.label\"]"), "has causality Parameter"),
        (("label = \"second\"", "label = 2"), "parameter 'label' of 'b' is a String; 2 is not one"),
    ];
    for ((from, to), expected) in cases {
        std::fs::write(&scene, text.replace(from, to)).unwrap();
        let out = master(&["check", scene.to_str().unwrap()]);
        assert!(stderr(&out).contains(expected), "{}", stderr(&out));
    }
}

/// A pythonfmu FMU's binary uses the Python runtime without linking libpython, and failed to
/// load with "undefined symbol: _Py_NoneStruct". The importer loads libpython (RTLD_GLOBAL)
/// and tries again; where none can be loaded, the error says why and how to fix it (issue
/// 18, point 13). The Stair built with a reference to `_Py_NoneStruct` stands in for one.
#[test]
fn an_fmu_that_needs_libpython_gets_it_or_says_how() {
    let dir = scratch("third-party-python");
    let fmu = c_fmu_as("stair", &dir, "stair-py", &["-DNEEDS_PYTHON"]);
    let info = |libpython: &str| Command::new(env!("CARGO_BIN_EXE_master")).arg("info").arg(&fmu).env("FSI_LIBPYTHON", libpython).output().unwrap();
    let out = info("libpython-that-is-not-there.so");
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("undefined symbol: _Py_NoneStruct") && err.contains("as FMUs built with pythonfmu do"), "{err}");
    assert!(err.contains("libpython-that-is-not-there.so") && err.contains("Set FSI_LIBPYTHON to the libpython") && err.contains("LD_PRELOAD"), "{err}");

    // With the libpython of this machine's python3, it loads.
    let found = Command::new("python3")
        .args(["-c", "import sysconfig, os; print(os.path.join(sysconfig.get_config_var('LIBDIR'), sysconfig.get_config_var('INSTSONAME')))"])
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .filter(|p| Path::new(p).is_file());
    match found {
        Some(libpython) => {
            let out = info(&libpython);
            assert!(out.status.success(), "{}", stderr(&out));
            assert!(String::from_utf8_lossy(&out.stdout).contains("counter"));
        }
        None => eprintln!("no shared libpython on this machine: the loading half is not tested"),
    }
}
