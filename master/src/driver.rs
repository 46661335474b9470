//! One run from start to end: the time loop of a `Runner`, and the run directory it writes as
//! it goes (DESIGN.md: run directories are records). `summary.json` says "running" from the
//! start, the CSV files are written together at accepted steps, checkpoints replace each other
//! safely, and a restart that cannot resume leaves the directory as it found it.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::bind::Bound;
use crate::checkpoint;
use crate::clock;
use crate::output::{ComponentTime, CsvFile, FieldMax, Status, Summary, Written};
use crate::failure::Failure;
use crate::checkpoint::MasterState;
use crate::run::Runner;
use crate::rundir::Identity;
use crate::scene::LoadedScene;

pub struct Options {
    pub out_dir: PathBuf,
    pub checkpoint_every: Option<u64>,
    /// Continue from the checkpoint in `out_dir`.
    pub restart: bool,
    pub progress: bool,
    /// Said at the start (`warnings::of`), kept in the summary.
    pub warnings: Vec<String>,
}

/// The two CSV files are written, both at the same accepted step, when they hold this many
/// bytes of rows or after this long: few writes in a fast run, fresh files in a slow one.
const FLUSH_BYTES: usize = 1 << 20;
const FLUSH_EVERY: Duration = Duration::from_secs(1);
/// Ticks between two looks at the wall clock: 1 ms at a time-stamp counter's 1 GHz, less at
/// the faster rates of today's processors, and 1 ms where ticks are nanoseconds (no invariant
/// counter; there a tick count is itself a clock read and nothing is saved). `Instant::now`
/// read after every 0D step was 3% of a 10⁵-step run; `rdtsc` is a few nanoseconds.
const LOOK_TICKS: u64 = 1_000_000;

/// Whether FLUSH_EVERY has passed since `last_flush`, reading the wall clock at most once per
/// LOOK_TICKS.
fn flush_due(last_look: &mut u64, last_flush: Instant) -> bool {
    let now = clock::ticks();
    if now.saturating_sub(*last_look) < LOOK_TICKS {
        return false;
    }
    *last_look = now;
    last_flush.elapsed() >= FLUSH_EVERY
}

fn io_failure(path: &Path, e: std::io::Error) -> Failure {
    Failure::error(format!("cannot write {}: {e}", path.display()))
}

fn fail(summary: &mut Summary, f: Failure) {
    summary.status = f.status;
    summary.message = Some(f.message);
}

fn write_summary(summary: &Summary, dir: &Path) -> Result<(), String> {
    summary.write(dir).map_err(|e| format!("cannot write {}: {e}", dir.join("summary.json").display()))
}

/// The standard's order: terminate every instance before it is freed.
pub(crate) fn terminate(runner: &mut Runner) {
    for c in &mut runner.components {
        let _ = c.slave.terminate();
    }
}

/// Run a bound scene to its end (or to its failure); every output file is flushed either way
/// and the summary says how it ended. `Err` when the run could not start: a new run that cannot
/// write its directory, or a restart that cannot resume (which changes nothing in the directory,
/// its previous summary included).
pub fn run(loaded: &LoadedScene, bound: Bound, opts: &Options) -> Result<Summary, String> {
    let started = Instant::now();
    let rate = crate::clock::Rate::start();
    let dir = &opts.out_dir;
    let identity = Identity::of(loaded, &bound);
    let mut summary = Summary::running(&loaded.name);
    summary.warnings = opts.warnings.clone();
    if !opts.restart {
        let scene = dir.join("scene.toml");
        std::fs::write(&scene, &loaded.text).map_err(|e| format!("cannot write {}: {e}", scene.display()))?;
        write_summary(&summary, dir)?;
    }
    let mut runner = match Runner::new(loaded, bound) {
        Ok(r) => Some(r),
        Err(f) if opts.restart => return Err(f.message),
        Err(f) => {
            fail(&mut summary, f);
            None
        }
    };
    // Ticks each component spent within the time loop.
    let mut in_loop: Vec<u64> = Vec::new();
    if let Some(runner) = runner.as_mut() {
        summary.scheme = runner.scheme_name();
        match open(runner, opts, &identity, &mut summary) {
            Ok(files) => {
                if opts.restart {
                    if let Err(e) = write_summary(&summary, dir) {
                        terminate(runner);
                        return Err(e);
                    }
                }
                let (loop_started, before) = (Instant::now(), runner.components.iter().map(|c| c.time).collect::<Vec<u64>>());
                if let Err(f) = time_loop(runner, loaded, opts, &identity, &mut summary, files) {
                    fail(&mut summary, f);
                }
                summary.loop_time_s = loop_started.elapsed().as_secs_f64();
                in_loop = runner.components.iter().zip(&before).map(|(c, b)| c.time.saturating_sub(*b)).collect();
            }
            Err(f) if opts.restart => {
                terminate(runner);
                return Err(f.message);
            }
            Err(f) => fail(&mut summary, f),
        }
        terminate(runner);
        in_loop.resize(runner.components.len(), 0);
        summary.time_in_components_s = runner.components.iter().zip(&in_loop).map(|(c, &l)| ComponentTime { name: c.name.clone(), seconds: rate.seconds(c.time), loop_seconds: rate.seconds(l) }).collect();
    }
    if summary.status == Status::Running {
        summary.status = Status::Ok;
    }
    summary.iterations_mean = if summary.steps > 0 { summary.iterations_total as f64 / summary.steps as f64 } else { 0.0 };
    summary.wall_time_s = started.elapsed().as_secs_f64();
    let in_components: f64 = summary.time_in_components_s.iter().map(|c| c.seconds).sum();
    summary.time_in_master_s = (summary.wall_time_s - in_components).max(0.0);
    write_summary(&summary, dir)?;
    Ok(summary)
}

/// The CSV files, new (with their headers and the initial row) or, on a restart, cut back to
/// the checkpoint the components were restored from.
struct Files {
    series: CsvFile,
    coupling: CsvFile,
    first_step: u64,
}

fn open(runner: &mut Runner, opts: &Options, identity: &Identity, summary: &mut Summary) -> Result<Files, Failure> {
    let dir = &opts.out_dir;
    let (series_path, coupling_path) = (dir.join("series.csv"), dir.join("coupling.csv"));
    if opts.restart {
        let state = checkpoint::restore(runner, dir, identity)?;
        summary.restarted_from_step = Some(state.step);
        summary.iterations_total = state.iterations_total;
        summary.unconverged_steps = state.unconverged_steps;
        summary.steps = state.step;
        summary.residual_max = state.residual_max.clone();
        // Both checked before either is cut: a restart that cannot resume changes nothing.
        for (path, len) in [(&series_path, state.series_len), (&coupling_path, state.coupling_len)] {
            CsvFile::check_resumable(path, len).map_err(|e| Failure::error(format!("cannot resume {}: {e}", path.display())))?;
        }
        return Ok(Files {
            series: CsvFile::resume(&series_path, state.series_len).map_err(|e| io_failure(&series_path, e))?,
            coupling: CsvFile::resume(&coupling_path, state.coupling_len).map_err(|e| io_failure(&coupling_path, e))?,
            first_step: state.step,
        });
    }
    summary.residual_max = runner.coupling.residual_max();
    let mut series = CsvFile::create(&series_path, &runner.output_header()).map_err(|e| io_failure(&series_path, e))?;
    let mut line = String::new();
    runner.output_line(0, runner.time_of_step(0), &mut line)?;
    series.line(&line).map_err(|e| io_failure(&series_path, e))?;
    let coupling = CsvFile::create(&coupling_path, &runner.coupling.header()).map_err(|e| io_failure(&coupling_path, e))?;
    Ok(Files { series, coupling, first_step: 0 })
}

fn time_loop(runner: &mut Runner, loaded: &LoadedScene, opts: &Options, identity: &Identity, summary: &mut Summary, files: Files) -> Result<(), Failure> {
    let dir = &opts.out_dir;
    let Files { mut series, mut coupling, first_step } = files;
    let every = loaded.scene.output.every as u64;
    let bar = if opts.progress { indicatif::ProgressBar::new(runner.steps) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps, {elapsed} (eta {eta}) {msg}").expect("valid template"));
    bar.set_position(first_step);
    let mut row = String::new();
    let mut outcome = Ok(());
    let mut last_flush = Instant::now();
    let mut last_look = clock::ticks();
    for k in first_step..runner.steps {
        let (iterations, residuals, converged) = match runner.step(k) {
            Ok(r) => r,
            Err(f) => {
                outcome = Err(f);
                break;
            }
        };
        summary.steps = k + 1;
        summary.iterations_total += iterations as u64;
        if !converged && runner.coupling.implicit() {
            summary.unconverged_steps += 1;
        }
        let t = runner.time_of_step(k + 1);
        FieldMax::update(&mut summary.residual_max, t, &residuals);
        let line = [t, iterations as f64].into_iter().chain(residuals.iter().flat_map(|r| [r.absolute, r.relative]));
        if let Err(e) = coupling.row(line) {
            outcome = Err(io_failure(coupling.path(), e));
            break;
        }
        if (k + 1) % every == 0 || k + 1 == runner.steps {
            if let Err(f) = runner.output_line(k, t, &mut row) {
                outcome = Err(f);
                break;
            }
            if let Err(e) = series.line(&row) {
                outcome = Err(io_failure(series.path(), e));
                break;
            }
        }
        let at_checkpoint = opts.checkpoint_every.is_some_and(|n| n > 0 && (k + 1) % n == 0 && k + 1 < runner.steps);
        // Both files at once, after a whole accepted step, then the summary says where they
        // are in step (the lengths to cut a kill's half-done write back to).
        if at_checkpoint || series.pending() + coupling.pending() >= FLUSH_BYTES || flush_due(&mut last_look, last_flush) {
            last_flush = Instant::now();
            // Synced before a checkpoint: it names their lengths.
            let written = if at_checkpoint { series.sync().and_then(|_| coupling.sync()) } else { series.flush().and_then(|_| coupling.flush()) };
            if let Err(e) = written {
                outcome = Err(io_failure(dir, e));
                break;
            }
            summary.written = Some(Written { series_bytes: series.len, coupling_bytes: coupling.len });
            if let Err(e) = summary.write(dir) {
                outcome = Err(io_failure(&dir.join("summary.json"), e));
                break;
            }
        }
        if at_checkpoint {
            let state = MasterState {
                step: k + 1,
                links_at_tc: runner.links.iter().map(|l| l.at_tc.clone()).collect(),
                coupling: runner.coupling.state(),
                iterations_total: summary.iterations_total,
                unconverged_steps: summary.unconverged_steps,
                series_len: series.len,
                coupling_len: coupling.len,
                residual_max: summary.residual_max.clone(),
                identity: identity.clone(),
            };
            if let Err(f) = checkpoint::save(runner, dir, &state) {
                outcome = Err(f);
                break;
            }
        }
        if opts.progress {
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    series.flush().map_err(|e| io_failure(series.path(), e))?;
    coupling.flush().map_err(|e| io_failure(coupling.path(), e))?;
    // Whole files from here: the lengths only matter while running.
    summary.written = None;
    outcome
}
