//! Run directories are records (DESIGN.md): one run per directory, a checkpoint that names its
//! scene and FMUs, restarts that bind what the run bound, and a kill at any instant that leaves
//! a complete checkpoint and files flushed at the same accepted step.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::*;

fn read(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

/// The master with a temporary folder of its own (`TMPDIR`), where it unpacks FMUs.
fn master_in(tmp: &Path, args: &[&str]) -> Command {
    std::fs::create_dir_all(tmp).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_master"));
    cmd.args(args).env("TMPDIR", tmp).stdout(Stdio::null()).stderr(Stdio::piped());
    if matches!(args[0], "run" | "check") {
        cmd.arg("--fmu-dir").arg(fmu_dir());
    }
    cmd
}

fn scratch_dirs(tmp: &Path) -> Vec<String> {
    std::fs::read_dir(tmp).unwrap().filter_map(|e| e.ok()?.file_name().into_string().ok()).filter(|n| n.starts_with("fsi-master-")).collect()
}

/// Wait until `path` exists (and is at least `bytes` long), or the child ends.
fn wait_for(child: &mut Child, path: &Path, bytes: u64) {
    let start = Instant::now();
    while !path.metadata().is_ok_and(|m| m.len() >= bytes) && child.try_wait().unwrap().is_none() {
        assert!(start.elapsed() < Duration::from_secs(20), "{} did not appear", path.display());
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// The time of the last row within the first `bytes` of a CSV file, which must end a line.
fn last_time(path: &Path, bytes: u64) -> f64 {
    let text = read(path.parent().unwrap(), path.file_name().unwrap().to_str().unwrap());
    assert!(text.len() as u64 >= bytes, "{} is shorter than the summary says", path.display());
    let text = std::str::from_utf8(&text[..bytes as usize]).unwrap();
    assert!(text.ends_with('\n'), "{} is cut mid-line at {bytes} bytes", path.display());
    text.lines().skip(1).last().expect("rows").split(',').next().unwrap().parse().unwrap()
}

/// The affine pair over `steps` steps with a moving fixed point, IQN-ILS with reuse and a
/// predictor: a restart has accelerator and predictor state to bring back.
fn pair_scene(dir: &Path, steps: usize) -> PathBuf {
    let scene = dir.join("pair.toml");
    let coupling = "acceleration = \"iqn-ils\"\nomega = 0.1\nreuse = 2\npredictor = 2\n[[coupling.convergence]]\nrelative = 1e-8";
    std::fs::write(&scene, AffinePair::new().scene(steps, 0.3, coupling)).unwrap();
    scene
}

/// Start `cmd`, wait until `run_dir` holds a checkpoint, let it run for `after`, and kill it
/// (SIGKILL); whether it was still running then.
fn kill_after_a_checkpoint(mut cmd: Command, run_dir: &Path, after: Duration) -> bool {
    let mut child = cmd.spawn().unwrap();
    wait_for(&mut child, &run_dir.join("checkpoint/master.state"), 1);
    std::thread::sleep(after);
    let running = child.try_wait().unwrap().is_none();
    child.kill().unwrap();
    child.wait().unwrap();
    running
}

#[test]
fn a_kill_at_any_instant_leaves_a_checkpoint_that_restarts_to_the_uninterrupted_result() {
    let dir = scratch("kill-loop");
    let scene = pair_scene(&dir, 500);
    let plain = dir.join("plain");
    let out = run(&scene, &plain, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let tmp = dir.join("tmp");
    // 0 to 60 ms after a checkpoint: a checkpoint takes tens of ms here (its files are synced),
    // so the kills land at different points of writing and swapping one.
    let instant = |i: u64| Duration::from_micros(5000 * (i % 12) + 500 * (i % 4));
    let mut kills = 0;
    for i in 0..12u64 {
        let run_dir = dir.join(format!("killed-{i}"));
        let d = run_dir.to_str().unwrap();
        kills += kill_after_a_checkpoint(master_in(&tmp, &["run", scene.to_str().unwrap(), "--out", d, "--quiet", "--checkpoint-every", "1"]), &run_dir, instant(i)) as usize;
        if i % 2 == 1 {
            // A restarted run killed too, while it replaces the checkpoint it started from.
            kills += kill_after_a_checkpoint(master_in(&tmp, &["run", "--restart", d, "--quiet", "--checkpoint-every", "1"]), &run_dir, instant(i + 7)) as usize;
        }
        let restarted = master_in(&tmp, &["run", "--restart", d, "--quiet"]).output().unwrap();
        assert!(restarted.status.success(), "kill {i}: {}", stderr(&restarted));
        assert_eq!(summary(&run_dir)["status"], "ok");
        for f in ["series.csv", "coupling.csv"] {
            assert!(read(&plain, f) == read(&run_dir, f), "kill {i}: {f} differs from the uninterrupted run's");
        }
    }
    assert!(kills >= 15, "only {kills} of the 18 runs were killed before their end");
}

#[test]
fn restarting_a_scene_packaged_per_scene_binds_its_own_components() {
    // tube-1d's fluid and wall are packaged into target/fmu/scenes/tube-1d/; the restart reads
    // the run's copy, scene.toml, and must still find them there.
    restart_matches_the_uninterrupted_run("restart-per-scene", &[]);
}

#[test]
fn a_restart_brings_back_iqn_imvj_s_jacobian() {
    // IQN-IMVJ carries a Jacobian from step to step, merged at step 17 (restart = 16): the
    // checkpoint at step 30 must hold it for the restarted steps to be the same bits.
    let s = restart_matches_the_uninterrupted_run("restart-imvj", &["--set", "coupling.acceleration=iqn-imvj"]);
    assert!(s["scheme"].as_str().unwrap().contains("iqn-imvj"), "{}", s["scheme"]);
}

#[test]
fn a_robin_neumann_restart_starts_its_step_from_the_restored_area_ahead() {
    // The area ahead is the ring's output, part of its FMU state: the master reads it again
    // from the restored wall, and IQN-ILS's reused columns come back with the checkpoint.
    restart_matches_the_uninterrupted_run("restart-robin", &["--set", "coupling.interface=robin-neumann"]);
}

/// tube-1d for 40 steps, and again with checkpoints every 15 steps restarted from step 30:
/// both CSV files must be the same bytes. Returns the restarted run's summary.
fn restart_matches_the_uninterrupted_run(name: &str, extra: &[&str]) -> serde_json::Value {
    let dir = scratch(name);
    let scene = root().join("scenes/tube-1d.toml");
    let short = [&["--set", "time.stop=0.002"][..], extra].concat();
    let plain = dir.join("plain");
    let out = run(&scene, &plain, &short);
    assert!(out.status.success(), "{}", stderr(&out));
    let resumed = dir.join("resumed");
    let out = run(&scene, &resumed, &[&short[..], &["--checkpoint-every", "15"]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let out = master(&["run", "--restart", resumed.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = summary(&resumed);
    assert_eq!((s["scene"].as_str(), s["restarted_from_step"].as_u64()), (Some("tube-1d"), Some(30)));
    for f in ["series.csv", "coupling.csv"] {
        assert!(read(&plain, f) == read(&resumed, f), "{f} differs after the restart");
    }
    s
}

#[test]
fn a_restart_resolves_relative_paths_from_the_original_scene() {
    let dir = scratch("restart-relative-path");
    let scenes = dir.join("scenes");
    std::fs::create_dir_all(&scenes).unwrap();
    std::fs::copy(fmu_dir().join("affine.fmu"), scenes.join("mine.fmu")).unwrap();
    let text = std::fs::read_to_string(pair_scene(&dir, 10)).unwrap().replace("[components.b]\nfmu = \"affine\"", "[components.b]\npath = \"mine.fmu\"");
    std::fs::write(scenes.join("pair.toml"), text).unwrap();
    let out_dir = dir.join("runs/pair");
    let out = run(&scenes.join("pair.toml"), &out_dir, &["--checkpoint-every", "4"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = master(&["run", "--restart", out_dir.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(summary(&out_dir)["restarted_from_step"], 8);
}

#[test]
fn a_run_directory_holds_one_run_unless_told_to_overwrite() {
    let dir = scratch("one-run");
    let scene = root().join("scenes/windkessel-0d.toml");
    let out_dir = dir.join("run");
    assert!(run(&scene, &out_dir, &["--set", "time.stop=0.1", "--set", "time.step=1e-3", "--checkpoint-every", "50"]).status.success());
    assert!(out_dir.join("series.svg").exists() && out_dir.join("checkpoint").exists());
    let before = read(&out_dir, "summary.json");

    // Another run into it is refused, and changes nothing.
    let out = run(&scene, &out_dir, &["--set", "time.stop=0.2", "--set", "time.step=1e-3"]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("is not empty") && err.contains("--overwrite") && !err.contains("results"), "{err}");
    assert_eq!(read(&out_dir, "summary.json"), before);

    // With --overwrite the earlier run goes entirely: a run that fails leaves only its own files.
    let out = run(&scene, &out_dir, &["--overwrite", "--set", "components.outlet2.parameters={ C = -1.0 }"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(summary(&out_dir)["status"], "error");
    for stale in ["series.svg", "checkpoint", "series.csv", "coupling.csv"] {
        assert!(!out_dir.join(stale).exists(), "{stale} of the earlier run is still there");
    }
    assert!(String::from_utf8(read(&out_dir, "scene.toml")).unwrap().contains("C = -1.0"));
    // A restart finds no checkpoint, says so, and keeps that run's summary.
    let before = read(&out_dir, "summary.json");
    let out = master(&["run", "--restart", out_dir.to_str().unwrap(), "--quiet"]);
    assert!(!out.status.success() && stderr(&out).contains("--checkpoint-every"), "{}", stderr(&out));
    assert_eq!(read(&out_dir, "summary.json"), before);

    // --overwrite clears run directories only.
    let other = dir.join("not-a-run");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    let out = run(&scene, &other, &["--overwrite"]);
    assert!(!out.status.success() && stderr(&out).contains("not a run directory"), "{}", stderr(&out));
    assert!(other.join("notes.txt").exists());
}

#[test]
fn a_restart_refuses_a_checkpoint_of_another_scene_and_keeps_the_summary() {
    let dir = scratch("restart-identity");
    let scene = pair_scene(&dir, 10);
    let out_dir = dir.join("run");
    assert!(run(&scene, &out_dir, &["--checkpoint-every", "4"]).status.success());
    let before = read(&out_dir, "summary.json");
    let copy = out_dir.join("scene.toml");
    let original = std::fs::read_to_string(&copy).unwrap();
    std::fs::write(&copy, original.replace("g = 0.3", "g = 0.4")).unwrap();
    let out = master(&["run", "--restart", out_dir.to_str().unwrap(), "--quiet"]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("does not belong to this run: it was written for another scene"), "{err}");
    assert_eq!(read(&out_dir, "summary.json"), before);

    // A coupling.csv shorter than the checkpoint says: refused before series.csv is cut.
    std::fs::write(&copy, original).unwrap();
    let series = read(&out_dir, "series.csv");
    std::fs::write(out_dir.join("coupling.csv"), "time\n").unwrap();
    let out = master(&["run", "--restart", out_dir.to_str().unwrap(), "--quiet"]);
    assert!(!out.status.success() && stderr(&out).contains("was it edited?"), "{}", stderr(&out));
    assert_eq!((read(&out_dir, "series.csv"), read(&out_dir, "summary.json")), (series, before));
}

#[test]
fn a_killed_run_says_running_has_its_files_in_step_and_its_scratch_goes_at_the_next_start() {
    let dir = scratch("killed");
    let tmp = dir.join("tmp");
    let out_dir = dir.join("run");
    let scene = root().join("scenes/windkessel-0d.toml");
    // 100 cycles, 10⁵ steps: the files are written every 1 MB of rows, many times before the end.
    let args = ["run", scene.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--quiet", "--set", "time.stop=89.55223880597015"];
    let mut child = master_in(&tmp, &args).spawn().unwrap();
    // Killed just after the files were written once (the summary then says so): the worst
    // moment, while they may be written again.
    let start = Instant::now();
    while !std::fs::read_to_string(out_dir.join("summary.json")).is_ok_and(|s| s.contains("\"written\"")) {
        assert!(child.try_wait().unwrap().is_none() && start.elapsed() < Duration::from_secs(20), "the run never wrote its files");
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // The summary says it was running, and where both files last were whole and in step (a
    // kill can cut a write short; what lies beyond is the write it cut).
    let s = summary(&out_dir);
    assert_eq!(s["status"], "running");
    let bytes = |f: &str| s["written"][f].as_u64().unwrap_or_else(|| panic!("no written.{f} in {s}"));
    let series = last_time(&out_dir.join("series.csv"), bytes("series_bytes"));
    let coupling = last_time(&out_dir.join("coupling.csv"), bytes("coupling_bytes"));
    assert_eq!(series.to_bits(), coupling.to_bits(), "series.csv ends at t = {series}, coupling.csv at {coupling}");
    let step = 8.955223880597014e-4; // scenes/windkessel-0d.toml
    assert!((series - step * s["steps"].as_f64().unwrap()).abs() < 1e-9, "the files end at t = {series}, not at step {}", s["steps"]);
    assert_eq!(scratch_dirs(&tmp), [format!("fsi-master-{}", child.id())]);
    let out = master_in(&tmp, &["check", scene.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(scratch_dirs(&tmp).is_empty(), "left: {:?}", scratch_dirs(&tmp));
}

#[test]
fn info_into_a_closed_pipe_ends_quietly_and_cleans_up() {
    let dir = scratch("broken-pipe");
    let tmp = dir.join("tmp");
    let fmu = fmu_dir().join("rcr.fmu");
    let mut child = master_in(&tmp, &["info", fmu.to_str().unwrap()]).stdout(Stdio::piped()).spawn().unwrap();
    // Closed long before the master has unpacked the FMU and prints.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success() && out.stderr.is_empty(), "{:?}: {}", out.status, stderr(&out));
    assert!(scratch_dirs(&tmp).is_empty(), "left: {:?}", scratch_dirs(&tmp));
}

#[test]
fn an_unusable_run_directory_names_the_cause_and_no_results() {
    let dir = scratch("unwritable");
    std::fs::write(dir.join("file"), "").unwrap();
    let out_dir = dir.join("file/run");
    let out = run(&root().join("scenes/windkessel-0d.toml"), &out_dir, &[]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains(&format!("cannot create the run directory {}: Not a directory", out_dir.display())), "{err}");
    assert!(!err.contains("results"), "names results that do not exist: {err}");
}
