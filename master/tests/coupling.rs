//! The master's implicit coupling on the affine pair, a linear fixed-point problem with a
//! known solution (see common::AffinePair): convergence to it, iteration counts of each
//! acceleration, divergence beyond the constant-relaxation bound, restart from a checkpoint.

mod common;

use common::*;

const TOLERANCE: &str = "max_iterations = 300\n[[coupling.convergence]]\nrelative = 1e-12\n";

/// Iterations of the first step, and the final interface, for a coupling body.
fn first_step(name: &str, coupling: &str) -> (usize, Vec<f64>) {
    let pair = AffinePair::new();
    let dir = scratch(name);
    let scene = dir.join("pair.toml");
    std::fs::write(&scene, pair.scene(3, 0.0, &format!("{coupling}\n{TOLERANCE}"))).unwrap();
    let out = run(&scene, &dir.join("run"), &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (_, coupling_rows) = csv(&dir.join("run/coupling.csv"));
    let (header, series) = csv(&dir.join("run/series.csv"));
    let first = column(&header, "b.y[1]");
    (coupling_rows[0][1] as usize, series.last().unwrap()[first..first + 4].to_vec())
}

#[test]
fn every_acceleration_converges_to_the_closed_form_fixed_point() {
    let x_star = AffinePair::new().solution();
    for (name, body) in [
        ("constant", "acceleration = \"constant\"\nomega = 0.4"),
        ("aitken", "acceleration = \"aitken\"\nomega = 0.1"),
        ("iqn", "acceleration = \"iqn-ils\"\nomega = 0.1"),
        ("iqn-parallel", "acceleration = \"iqn-ils\"\nomega = 0.1\nmode = \"parallel\""),
    ] {
        let (_, x) = first_step(&format!("fixed-point-{name}"), body);
        for i in 0..4 {
            assert!((x[i] - x_star[i]).abs() < 1e-9 * (1.0 + x_star[i].abs()), "{name}: x[{i}] = {} vs {}", x[i], x_star[i]);
        }
    }
}

#[test]
fn iqn_ils_needs_at_most_n_plus_one_updates_and_aitken_beats_the_best_constant() {
    let (iqn, _) = first_step("iqn-count", "acceleration = \"iqn-ils\"\nomega = 0.1");
    // n = 4 interface values: n + 1 updates reach the fixed point, the next evaluation shows it.
    assert!(iqn <= 4 + 2, "IQN-ILS took {iqn} iterations");
    let constants: Vec<(f64, usize)> = [0.2, 0.3, 0.4, 0.45]
        .iter()
        .map(|&w| (w, first_step(&format!("constant-{w}"), &format!("acceleration = \"constant\"\nomega = {w}")).0))
        .collect();
    let best = constants.iter().map(|c| c.1).min().unwrap();
    let (aitken, _) = first_step("aitken-count", "acceleration = \"aitken\"\nomega = 0.1");
    assert!(aitken < best, "Aitken {aitken} vs best constant {best} ({constants:?})");
    // Pinned counts: a change that slows convergence fails here.
    assert_eq!((iqn, aitken, best), (6, 35, 111), "constants: {constants:?}");
}

#[test]
fn constant_relaxation_beyond_the_bound_diverges_and_the_master_says_so() {
    let pair = AffinePair::new();
    let dir = scratch("diverging");
    let scene = dir.join("pair.toml");
    std::fs::write(&scene, pair.scene(3, 0.0, "acceleration = \"constant\"\nomega = 0.6\nmax_iterations = 500")).unwrap();
    let out = run(&scene, &dir.join("run"), &[]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("diverges at step 0 (t = 0), iteration") && err.contains("residual per iteration"), "{err}");
    let s = summary(&dir.join("run"));
    assert_eq!(s["status"], "diverged");
    assert!(s["message"].as_str().unwrap().contains("grew"));
    // The files are there and hold what was accepted: the initial row only.
    let (_, rows) = csv(&dir.join("run/series.csv"));
    assert_eq!(rows.len(), 1);
}

#[test]
fn the_iteration_limit_stops_with_an_error_or_accepts_with_a_count() {
    let pair = AffinePair::new();
    let dir = scratch("limit");
    let scene = dir.join("pair.toml");
    std::fs::write(&scene, pair.scene(3, 0.0, "acceleration = \"constant\"\nomega = 0.1\nmax_iterations = 5")).unwrap();
    let out = run(&scene, &dir.join("stop"), &[]);
    assert_eq!(out.status.code(), Some(3));
    assert!(stderr(&out).contains("not converged in 5 iterations"), "{}", stderr(&out));
    let out = run(&scene, &dir.join("accept"), &["--set", "coupling.on_max_iterations=accept"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(summary(&dir.join("accept"))["unconverged_steps"], 3);
}

#[test]
fn explicit_coupling_makes_one_pass_and_reports_its_residual() {
    let pair = AffinePair::new();
    let dir = scratch("explicit");
    let scene = dir.join("pair.toml");
    std::fs::write(&scene, pair.scene(3, 0.0, "explicit_max_residual = inf").replace("scheme = \"implicit\"", "scheme = \"explicit\"")).unwrap();
    let out = run(&scene, &dir.join("run"), &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (_, rows) = csv(&dir.join("run/coupling.csv"));
    assert!(rows.iter().all(|r| r[1] == 1.0));
    assert!(rows[0][2] > 1.0, "a single pass leaves the residual of the fixed point");
    let max = rows.iter().map(|r| r[3]).fold(0.0, f64::max);
    let reported = summary(&dir.join("run"))["residual_max"][0]["relative"].as_f64().unwrap();
    assert!((reported - max).abs() <= 4.0 * f64::EPSILON * max, "{reported} against {max}");
    // With the default limit (a relative 1e-3), the first step's pass is already too far off.
    let out = run(&scene, &dir.join("limited"), &["--set", "coupling.explicit_max_residual=1e-3"]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let s = summary(&dir.join("limited"));
    assert_eq!((s["status"].as_str(), s["steps"].as_u64()), (Some("diverged"), Some(0)));
    assert!(s["message"].as_str().unwrap().contains("at step 0 (t = 0): explicit coupling left a relative residual"), "{s}");
}

#[test]
fn a_component_without_get_and_set_state_is_refused_in_the_implicit_group() {
    // The check reads the capability flag from the modelDescription; a copy of the affine FMU
    // with the flag cleared stands in for a third-party FMU without rollback.
    let dir = scratch("no-state");
    copy_fmu(&fmu_dir().join("affine.fmu"), &dir.join("nostate.fmu"), |md| md.replace("canGetAndSetFMUstate=\"true\"", "canGetAndSetFMUstate=\"false\""));
    let text = AffinePair::new().scene(1, 0.0, "").replace("[components.b]\nfmu = \"affine\"", "[components.b]\npath = \"nostate.fmu\"");
    std::fs::write(dir.join("pair.toml"), text).unwrap();
    let out = master(&["check", dir.join("pair.toml").to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("'b' cannot be in the implicit group: its FMU lacks canGetAndSetFMUstate"), "{}", stderr(&out));
}

#[test]
fn restart_from_a_checkpoint_is_bitwise_identical() {
    let pair = AffinePair::new();
    let dir = scratch("restart");
    let scene = dir.join("pair.toml");
    // g ≠ 0: the fixed point moves every step; IQN-ILS with reuse carries columns across steps,
    // and the predictor carries history: both must come back from the checkpoint.
    std::fs::write(&scene, pair.scene(20, 0.3, "acceleration = \"iqn-ils\"\nomega = 0.1\nreuse = 2\npredictor = 2\n[[coupling.convergence]]\nrelative = 1e-8")).unwrap();
    let plain = dir.join("plain");
    assert!(run(&scene, &plain, &[]).status.success());
    let with_checkpoints = dir.join("checkpointed");
    let out = run(&scene, &with_checkpoints, &["--checkpoint-every", "7"]);
    assert!(out.status.success(), "{}", stderr(&out));
    // Pretend the run died after its last checkpoint (step 14): cut nothing, restart, compare.
    let restarted = dir.join("restarted");
    std::fs::create_dir_all(&restarted).unwrap();
    for f in ["scene.toml", "origin.json", "series.csv", "coupling.csv"] {
        std::fs::copy(with_checkpoints.join(f), restarted.join(f)).unwrap();
    }
    copy_dir(&with_checkpoints.join("checkpoint"), &restarted.join("checkpoint"));
    let out = master(&["run", "--restart", restarted.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(summary(&restarted)["restarted_from_step"], 14);
    let read = |d: &std::path::Path, f: &str| std::fs::read(d.join(f)).unwrap();
    assert_eq!(read(&plain, "series.csv"), read(&with_checkpoints, "series.csv"));
    assert_eq!(read(&plain, "series.csv"), read(&restarted, "series.csv"));
    assert_eq!(read(&plain, "coupling.csv"), read(&restarted, "coupling.csv"));
    let (_, rows) = csv(&plain.join("coupling.csv"));
    assert!(rows.iter().skip(1).all(|r| r[1] >= 2.0), "every step iterates: the test exercises the accelerator state");
}

fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// A group member that cannot interpolate its inputs only ever sees their start-of-step
/// values: its links stay explicit while the iteration looks converged. `check` and the start
/// of a run say so, and summary.json keeps it (issue 18, point 17).
#[test]
fn a_held_input_member_of_the_implicit_group_is_warned_about() {
    let dir = scratch("held-input");
    copy_fmu(&fmu_dir().join("affine.fmu"), &dir.join("held.fmu"), |md| md.replace("canInterpolateInputs=\"true\"", "canInterpolateInputs=\"false\""));
    let text = AffinePair::new().scene(2, 0.0, "").replace("[components.b]\nfmu = \"affine\"", "[components.b]\npath = \"held.fmu\"");
    let scene = dir.join("pair.toml");
    std::fs::write(&scene, text).unwrap();
    let expected = "warning: component 'b' is in the implicit group but its FMU does not declare canInterpolateInputs: it sees its inputs from the group (a.y -> b.u) at the start of each step only";
    let out = master(&["check", scene.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains(expected), "{}", stderr(&out));
    let out = run(&scene, &dir.join("run"), &[]);
    assert!(stderr(&out).contains(expected), "{}", stderr(&out));
    let s = summary(&dir.join("run"));
    assert!(s["warnings"][0].as_str().unwrap().starts_with(&expected["warning: ".len()..]), "{s}");
    // The project's affine declares it: no warning.
    let out = master(&["check", pair_scene_plain(&dir).to_str().unwrap()]);
    assert!(out.status.success() && !stderr(&out).contains("warning"), "{}", stderr(&out));
}

fn pair_scene_plain(dir: &std::path::Path) -> std::path::PathBuf {
    let scene = dir.join("plain.toml");
    std::fs::write(&scene, AffinePair::new().scene(2, 0.0, "")).unwrap();
    scene
}
