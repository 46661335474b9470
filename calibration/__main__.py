"""python -m calibration {calibrate,sweep,observe}: see --help of each."""

import argparse
import csv
import os
import shutil
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _out_folder(path, overwrite):
    path = Path(path)
    if path.exists() and any(path.iterdir()):
        if not overwrite:
            sys.exit(f"error: {path} is not empty; pass --overwrite to replace it, or another --out")
        if not ((path / "estimate.json").exists() or (path / "sweep.json").exists() or (path / "runs").is_dir()):
            sys.exit(f"error: {path} does not hold a calibration or sweep; not clearing it")
        shutil.rmtree(path)
    return path


def _common(p):
    p.add_argument("spec", help="the specification (TOML): scene, parameters, observations or targets, method")
    p.add_argument("--out", help="the run folder (default runs/<command>-<spec name>/)")
    p.add_argument("--overwrite", action="store_true", help="replace a run folder that holds an earlier calibration or sweep")
    p.add_argument("--workers", type=int, help="workers of the local Dask cluster (default [engine] workers, else 2; one run each)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786) instead of a local cluster (default [engine] scheduler); its workers must see the same paths")
    p.add_argument("--master", default=os.environ.get("FSI_MASTER", str(ROOT / "target/release/master")), help="the master binary (default $FSI_MASTER, else target/release/master)")
    p.add_argument("--fmu-dir", default=os.environ.get("FSI_FMU_DIR", str(ROOT / "target/fmu")), help="the packaged components (default $FSI_FMU_DIR, else target/fmu)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def observe(args):
    """Observations for a twin experiment from a run: every k-th row, with Gaussian noise of
    sd = noise x max |y| per column."""
    from .observations import read_csv
    if args.every < 1 or not args.noise >= 0:
        sys.exit(f"error: --every {args.every} --noise {args.noise}: give --every of at least 1 and --noise of at least 0")
    series = read_csv(Path(args.run) / "series.csv")
    time_name = next(iter(series))
    missing = [c for c in args.columns if c not in series]
    if missing:
        sys.exit(f"error: {args.run}/series.csv has no column(s) {missing}; its columns: {list(series)[1:]}")
    rng = np.random.default_rng(args.seed)
    rows = slice(args.every - 1, None, args.every)
    t = series[time_name][rows]
    data = [series[c][rows] + args.noise * np.max(np.abs(series[c])) * rng.standard_normal(len(t)) for c in args.columns]
    with open(args.out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + args.columns)
        for i in range(len(t)):
            w.writerow([repr(float(t[i]))] + [repr(float(d[i])) for d in data])
    print(f"{args.out}: {len(t)} times x {len(args.columns)} columns, noise {args.noise:g} x max |y|, seed {args.seed}")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m calibration", description=(
        "Estimate scene parameters from observations, or propagate their uncertainty. Every model "
        "evaluation is a whole `master run` with --set overrides, run on Dask distributed. "
        "docs/calibration.md describes the spec files; scenes/calibration/ holds examples."))
    sub = parser.add_subparsers(dest="command", required=True)
    c = sub.add_parser("calibrate", help="estimate parameters and their uncertainty (report in the run folder)")
    _common(c)
    c.add_argument("--fail-run", type=int, action="append", default=[], metavar="N",
                   help="make run N (0-based, as numbered in runs/) fail on purpose, to see how the calibration handles a failed member (repeatable)")
    c.add_argument("--method", choices=["esmda", "lm"], help="override the spec's [method] name: the ensemble smoother (esmda) or Levenberg-Marquardt (lm)")
    s = sub.add_parser("sweep", help="run a scene over a grid or prior samples; percentile bands of every output column")
    _common(s)
    o = sub.add_parser("observe", help="make twin-experiment observations from a run folder's series.csv")
    o.add_argument("run", help="a master run folder")
    o.add_argument("--columns", nargs="+", required=True, help="the series.csv columns to observe")
    o.add_argument("--noise", type=float, default=0.05, help="relative noise: sd = noise x max |y| of the column (default 0.05)")
    o.add_argument("--every", type=int, default=10, help="keep every k-th row (default 10)")
    o.add_argument("--seed", type=int, default=1)
    o.add_argument("--out", required=True, help="the CSV to write")
    args = parser.parse_args(argv)
    from .spec import SpecError, load
    out = None
    try:
        if args.command == "observe":
            return observe(args)
        spec = load(args.spec)
        # Absolute: a cluster's workers run in folders of their own.
        args.master, args.fmu_dir = str(Path(args.master).resolve()), str(Path(args.fmu_dir).resolve())
        if not Path(args.master).is_file():
            sys.exit(f"error: no master binary at {args.master}; build it (cargo build --release -p master) or give --master")
        workers = args.workers if args.workers is not None else spec.engine.get("workers", 2)
        scheduler = args.scheduler or spec.engine.get("scheduler")
        if not isinstance(workers, int) or workers < 1:
            raise SpecError(f"workers = {workers!r}: give at least one worker")
        # Everything the spec and the scene can be refused for, before an old folder is cleared.
        if args.command == "calibrate":
            from .calibrate import calibrate, prepare
            prepared = prepare(spec, args.master, args.fmu_dir, args.method)
        else:
            from .sweep import prepare, sweep
            prepared = prepare(spec, args.master, args.fmu_dir)
        out = _out_folder(Path(args.out or ROOT / "runs" / f"{args.command}-{Path(args.spec).stem}").resolve(), args.overwrite)
        if args.command == "calibrate":
            result = calibrate(spec, out, prepared, workers, scheduler, args.quiet, args.fail_run)
            for e in result["parameters"]:
                truth = f", truth {e['truth']:.3f}" if "truth" in e else ""
                print(f"{e['label']}: {e['estimate']:.3f} ± {e['sd']:.3f} ({e['scale']}){truth}")
            print(f"{result['runs']} runs ({result['failed_runs']} failed), {result['wall_time_s']:.0f} s, {result['stopped']}; report: {out / 'report.md'}")
        else:
            result = sweep(spec, out, prepared, workers, scheduler, args.quiet)
            print(f"{result['runs']} runs ({result['failed']} failed), {result['wall_time_s']:.0f} s; bands: {out / 'bands.csv'}, {out / 'bands.png'}")
    except SpecError as e:
        sys.exit(f"error: {e}")
    except RuntimeError as e:
        sys.exit(f"error: {e} (what ran is in {out})")


if __name__ == "__main__":
    main()
