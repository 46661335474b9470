//! `master check` says what `master run` would refuse, before a run starts (issue 18, point
//! 6): time grids that never end, take no step or miss the stop time, and what only the FMUs
//! can say, a parameter they refuse or a GUID that is not theirs.

mod common;

use common::*;

fn windkessel() -> std::path::PathBuf {
    root().join("scenes/windkessel-0d.toml")
}

fn check(scene: &std::path::Path, set: &[&str]) -> std::process::Output {
    let mut args = vec!["check", scene.to_str().unwrap()];
    for s in set {
        args.extend(["--set", s]);
    }
    master(&args)
}

#[test]
fn grids_that_never_end_take_no_step_or_miss_stop_are_refused_by_check_and_run() {
    let dir = scratch("check-grid");
    let cases = [
        ("time.stop=inf", "windkessel-0d.toml:19: time.stop = inf must be finite"),
        ("time.step=1e-300", "windkessel-0d.toml:20: time.step = 1e-300 gives 8.955e300 steps"),
        ("time.step=inf", "windkessel-0d.toml:20: time.step = inf must be positive and finite"),
        ("time.step=10.0", "the run would take no step"),
        // 29850.75 steps: the last would overshoot stop; the message offers the nearest that divide.
        ("time.step=3e-4", "does not divide time.stop − time.start = 8.955223880597014 (29850.746269 steps)"),
    ];
    for (i, (set, expected)) in cases.iter().enumerate() {
        let out = check(&windkessel(), &[set]);
        assert_eq!(out.status.code(), Some(1), "{set}: {}", stderr(&out));
        assert!(stderr(&out).contains(expected), "{set}: {}", stderr(&out));
        let run_dir = dir.join(format!("run{i}"));
        let out = run(&windkessel(), &run_dir, &["--set", set]);
        assert_eq!(out.status.code(), Some(1), "{set}: {}", stderr(&out));
        assert!(stderr(&out).contains(expected), "{set}: {}", stderr(&out));
        assert!(!run_dir.exists(), "a refused scene starts no run");
    }
    let out = check(&windkessel(), &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("10000 steps; ok"));
}

#[test]
fn check_initializes_the_fmus_so_refused_parameters_and_guids_show_before_a_run() {
    let outlet4 = |rp: &str| format!("components.outlet4.parameters={{ Rp = {rp}, Rd = 2500.0, C = 3.17e-4, Pd = 0.0, P0 = 1.0666e5 }}");
    let out = check(&windkessel(), &[&outlet4("nan")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("component 'outlet4' failed at initialization (t = 0): fmi2SetReal returned fmi2Error") && stderr(&out).contains("NaN for 'Rp'"), "{}", stderr(&out));
    let out = check(&windkessel(), &[&outlet4("-150.0")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("parameter 'Rp' = -150 dyn.s/cm5 is invalid: valid range is [0, inf)"), "{}", stderr(&out));

    // A modelDescription whose GUID is not the binary's: the FMU refuses to instantiate.
    let dir = scratch("check-guid");
    copy_fmu(&fmu_dir().join("rcr.fmu"), &dir.join("other-guid.fmu"), |md| {
        let start = md.find("guid=\"").unwrap() + 6;
        let end = start + md[start..].find('"').unwrap();
        format!("{}{{00000000-0000-0000-0000-000000000000}}{}", &md[..start], &md[end..])
    });
    let text = std::fs::read_to_string(windkessel()).unwrap().replace("[components.outlet4]\nfmu = \"rcr\"", "[components.outlet4]\npath = \"other-guid.fmu\"");
    std::fs::write(dir.join("wk.toml"), text).unwrap();
    let out = check(&dir.join("wk.toml"), &[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("component 'outlet4': fmi2Instantiate returned fmi2Error") && stderr(&out).contains("GUID"), "{}", stderr(&out));
}

/// A renamed or copied scene, or a scene run outside the workspace, finds no packaged
/// components; the message says why and names both fixes (issue 18, point 18).
#[test]
fn missing_packaged_components_name_the_fix() {
    let dir = scratch("check-renamed");
    let copy = dir.join("my-tube.toml");
    std::fs::copy(root().join("scenes/tube-1d.toml"), &copy).unwrap();
    let out = check(&copy, &[]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("scenes/my-tube/fluid.fmu does not exist") && err.contains("under the file's name ('my-tube')"), "{err}");
    assert!(err.contains("'fluid' is packaged for") && err.contains("other scene file"), "{err}");
    assert!(err.contains(&format!("cargo xtask run {}", copy.display())) && err.contains("--fmu-dir"), "{err}");

    // Outside the workspace, without --fmu-dir, there is no target/fmu to find.
    let outside = std::env::temp_dir().join(format!("master-check-outside-{}", std::process::id()));
    std::fs::create_dir_all(&outside).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_master")).arg("check").arg(root().join("scenes/windkessel-0d.toml")).current_dir(&outside).output().unwrap();
    let _ = std::fs::remove_dir_all(&outside);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("there is no folder of packaged components at target/fmu") && err.contains("pass --fmu-dir"), "{err}");
}

/// The 3D tube's fluid and a wall packaged for another scene: as many wall nodes, so the
/// sizes agree, but another mesh file (the supported tube's geometry has its tissue region).
/// The wall vectors are refused, naming both components; scalars between them would pass.
#[test]
fn a_wall_vector_between_fmus_of_different_meshes_is_refused() {
    let dir = scratch("check-mesh");
    let scenes = fmu_dir().join("scenes");
    let text = std::fs::read_to_string(root().join("scenes/tube-3d.toml")).unwrap();
    // FMUs given by path name no geometry of the scene: its table goes too.
    let start = text.find("\n[geometry.tube]\n").unwrap() + 1;
    let text = format!("{}{}", &text[..start], &text[start + text[start..].find("\n\n").unwrap() + 2..]);
    let with = |fluid: &str, wall: &str| {
        let text = text
            .replace("fmu = \"fluid-3d\"\nconfig = { geometry = \"tube\", probes = [0.0, 1.25, 2.5, 3.75, 5.0], inlet = \"pressure\" }", &format!("path = \"{}\"", scenes.join(fluid).display()))
            .replace("fmu = \"solid-membrane\"\nconfig = { geometry = \"tube\", probes = [0.0, 1.25, 2.5, 3.75, 5.0] }", &format!("path = \"{}\"", scenes.join(wall).display()));
        assert_eq!(text.matches("path = ").count(), 2, "scenes/tube-3d.toml's components changed");
        let scene = dir.join(format!("{}.toml", wall.replace('/', "-")));
        std::fs::write(&scene, text).unwrap();
        scene
    };
    let out = check(&with("tube-3d/fluid.fmu", "tube-3d/wall.fmu"), &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = check(&with("tube-3d/fluid.fmu", "tube-3d-supported/wall.fmu"), &[]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let e = stderr(&out);
    assert!(e.contains("mesh mismatch: 'fluid.wall.force' is on the mesh of 'fluid' (mesh.hash ") && e.contains("'wall.wall.force' on that of 'wall'"), "{e}");
    assert!(e.contains("give both components the same geometry"), "{e}");
}
