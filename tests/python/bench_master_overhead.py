"""Benchmark: the master against a Python master loop over fmpy's FMU2Slave, on the
windkessel-0d scene (inflow feeding four rcr outlets) for 10^5 steps. Both drive the same
.fmu files with the same steps and the same arithmetic, and must give the same results.

Each side runs in three alternating rounds (the master three times a round, since its runs are
short against the machine's hiccups), and the fastest run of each is compared (the machine is
small and noisy; the slowest runs are shown too). The master also runs with a series row
only at the end, so that the cost of its output rows is measured rather than estimated.

Run with `cargo xtask bench` (which packages the FMUs and builds the master first).
"""

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parents[2]
MASTER = os.environ.get("FSI_MASTER", str(ROOT / "target" / "release" / "master"))
# FSI_FMU_DIR: another build's FMUs, to compare two builds (the Python loop uses them too).
FMU_DIR = Path(os.environ.get("FSI_FMU_DIR", ROOT / "target" / "fmu"))
H = 8.955223880597014e-4
STEPS = 100_000
OUTLETS = {
    "outlet1": (0.187, {"Rp": 500.0, "Rd": 8500.0, "C": 0.95e-4, "Pd": 0.0, "P0": 1.0666e5}),
    "outlet2": (0.049, {"Rp": 1900.0, "Rd": 32200.0, "C": 0.25e-4, "Pd": 0.0, "P0": 1.0666e5}),
    "outlet3": (0.128, {"Rp": 750.0, "Rd": 12500.0, "C": 0.64e-4, "Pd": 0.0, "P0": 1.0666e5}),
    "outlet4": (0.636, {"Rp": 150.0, "Rd": 2500.0, "C": 3.17e-4, "Pd": 0.0, "P0": 1.0666e5}),
}


def slave(name, instance):
    path = str(FMU_DIR / f"{name}.fmu")
    md = read_model_description(path)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance)
    return fmu, vrs


def python_master(out_csv):
    inflow, iv = slave("inflow", "inflow")
    outlets = {n: slave("rcr", n) for n in OUTLETS}
    stop = STEPS * H
    for fmu, vrs in [(inflow, iv)] + list(outlets.values()):
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0, stopTime=stop)
        fmu.enterInitializationMode()
    inflow.setReal([iv["cardiac_output"], iv["heart_rate"], iv["systolic_fraction"]], [83.33333333333333, 67.0, 0.3333333333333333])
    inflow.exitInitializationMode()
    q0 = inflow.getReal([iv["flow"]])[0]
    for name, (fmu, vrs) in outlets.items():
        params = OUTLETS[name][1]
        fmu.setReal([vrs[k] for k in params], list(params.values()))
        fmu.setReal([vrs["flow"]], [OUTLETS[name][0] * q0])
        fmu.exitInitializationMode()
    rows = []
    start = time.perf_counter()
    for k in range(STEPS):
        t = 0.0 + k * H
        inflow.doStep(t, H)
        q1 = inflow.getReal([iv["flow"]])[0]
        row = [(k + 1) * H, q1]
        for name, (fmu, vrs) in outlets.items():
            f = OUTLETS[name][0]
            a, b = f * q0, f * q1
            fmu.setReal([vrs["flow"]], [a])
            fmu.setRealInputDerivatives([vrs["flow"]], [1], [(b - a) / H])
            fmu.doStep(t, H)
            row.append(fmu.getReal([vrs["pressure"]])[0])
        rows.append(row)
        q0 = q1
    elapsed = time.perf_counter() - start
    np.savetxt(out_csv, np.array(rows), delimiter=",")
    return elapsed, np.array(rows)


REPEATS = 3
MASTER_RUNS = 3


def rust_master(out_dir, *sets):
    cmd = [MASTER, "run", str(ROOT / "scenes" / "windkessel-0d.toml"), "--out", str(out_dir), "--quiet", "--overwrite", "--fmu-dir", str(FMU_DIR), "--set", f"time.stop={STEPS * H!r}"]
    for s in sets:
        cmd += ["--set", s]
    start = time.perf_counter()
    subprocess.run(cmd, check=True)
    elapsed = time.perf_counter() - start
    summary = json.loads((out_dir / "summary.json").read_text())
    series = np.genfromtxt(out_dir / "series.csv", delimiter=",", skip_header=1)
    return elapsed, summary, series


def main():
    runs = {"rust": [], "quiet": [], "python": []}
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for _ in range(REPEATS):
            # The master's runs are short against the machine's hiccups: several per round.
            for _ in range(MASTER_RUNS):
                rust_elapsed, summary, series = rust_master(d / "rust")
                runs["rust"].append((summary["wall_time_s"], rust_elapsed, summary))
                # One series row, at the end: the loop without its output rows.
                runs["quiet"].append(rust_master(d / "quiet", f"output.every={STEPS}")[1]["wall_time_s"])
            py_elapsed, rows = python_master(d / "python.csv")
            runs["python"].append(py_elapsed)
    assert summary["steps"] == STEPS, summary
    # Same steps, same results: the last row, and the whole pressure history.
    assert np.array_equal(series[1:, 0], rows[:, 0]), "time grids differ"
    worst = np.max(np.abs(series[1:, 2:] - rows[:, 2:]) / np.abs(rows[:, 2:]))
    assert worst < 1e-12, f"results differ by {worst}"
    loop, rust_elapsed, summary = min(runs["rust"], key=lambda r: r[0])
    py_elapsed, quiet = min(runs["python"]), min(runs["quiet"])
    in_components = sum(c["seconds"] for c in summary["time_in_components_s"])
    print(f"windkessel-0d, {STEPS} steps, 5 components (inflow + 4 rcr), results equal to {worst:.1e}; fastest of {REPEATS} Python and {REPEATS * MASTER_RUNS} master runs")
    print(f"Python FMU2Slave loop: {py_elapsed:.3f} s (slowest {max(runs['python']):.3f})")
    print(f"master run loop:       {loop:.3f} s (slowest {max(r[0] for r in runs['rust']):.3f}; whole process with unpacking: {rust_elapsed:.3f} s)")
    print(f"ratio Python / master: {py_elapsed / loop:.1f} (loop), {py_elapsed / rust_elapsed:.1f} (whole process)")
    print(f"master's own share of its run: {summary['time_in_master_s'] / loop:.1%} (components {in_components:.3f} s, master {summary['time_in_master_s']:.3f} s)")
    print(f"output rows: the loop takes {quiet:.3f} s with one series row, so the rows are {(loop - quiet) / loop:.1%} of it")


if __name__ == "__main__":
    sys.exit(main())
