"""python -m calibration on the 1D aorta, through the master and a Dask local cluster of two
workers (docs/calibration.md).

- Twin experiment (scenes/calibration/aorta-1d-twin.toml): observations made by the scene at
  Table 3's support with 5% noise; the ensemble smoother starts 10x off. A ring has one radial
  displacement, so the three descending sectors act through their circumferential mean
  (k_s = 1.67e6, 99.8% of it the spine's 1e7): the spine's k_s is recovered, the vicinity's
  and the opposite side's are not (their share of the mean is 0.2%) and keep most of their
  prior spread. One run is made to fail on purpose; the ensemble goes on without it.
- Windkessel fit (scenes/calibration/aorta-1d-windkessel.toml): Levenberg-Marquardt moves the
  distal resistances and the descending capacitance to 120/80 mmHg at the root and a 17/7/9/67%
  split, checked on the estimate's own run, not on the calibrator's arithmetic.
- A sweep over a grid, and specs the master refuses before any run starts."""

import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import MASTER, ROOT
from run_output import read_series

MMHG = 1333.22
PERIOD = 60.0 / 67.0


def calibration(*args):
    env = dict(os.environ, FSI_MASTER=MASTER, FSI_FMU_DIR=str(ROOT / "target" / "fmu"))
    return subprocess.run([sys.executable, "-m", "calibration", *map(str, args), "--quiet"], capture_output=True, text=True, cwd=ROOT, env=env)


@pytest.fixture(scope="module")
def twin(tmp_path_factory):
    out = tmp_path_factory.mktemp("twin") / "run"
    done = calibration("calibrate", ROOT / "scenes/calibration/aorta-1d-twin.toml", "--out", out, "--fail-run", 5)
    assert done.returncode == 0, done.stderr[-3000:]
    return out, json.loads((out / "estimate.json").read_text())


def test_the_twin_recovers_the_spine_support_and_shows_what_the_1d_data_cannot_see(twin):
    _, result = twin
    p = {e["label"]: e for e in result["parameters"]}
    assert abs(p["k_s spine"]["error"]) < 0.1, p["k_s spine"]
    assert p["k_s spine"]["sd"] < 0.2 and p["k_s spine"]["identified"]
    assert abs(p["c_s arch"]["error"]) < 0.2, p["c_s arch"]
    # 0.2% of the circumferential mean: the data leave most of the prior's decade of spread.
    for label in ["k_s spine vicinity", "k_s opposite"]:
        assert p[label]["sd"] > 0.5 and not p[label]["identified"], p[label]
    # The ensemble ends at the noise level (misfit 1) from 8 times it.
    assert result["misfit"][0] > 5 and result["misfit"][-1] < 1.3, result["misfit"]
    assert result["runs"] == 32 * 5 + 1


def test_a_failed_member_is_reported_and_the_ensemble_goes_on_without_it(twin):
    out, result = twin
    failures = json.loads((out / "failures.json").read_text())
    assert [f["run"] for f in failures] == [5] and result["failed_runs"] == 1
    assert failures[0]["status"] == "failed" and "time.step" in failures[0]["message"], failures[0]
    assert [e["failed"] for e in result["evaluations"]] == [1, 0, 0, 0, 0]
    report = (out / "report.md").read_text()
    assert "(1 failed," in report
    for plot in ["fit.png", "parameters.png"]:
        assert (out / plot).stat().st_size > 10_000


def test_the_windkessel_fit_meets_the_pressures_and_the_split(tmp_path):
    out = tmp_path / "run"
    done = calibration("calibrate", ROOT / "scenes/calibration/aorta-1d-windkessel.toml", "--out", out)
    assert done.returncode == 0, done.stderr[-3000:]
    result = json.loads((out / "estimate.json").read_text())
    s = read_series(out / "estimate")
    last = s["time"] >= 7 * PERIOD - 1e-9
    root = s["fluid1.probe[1].pressure"][last] / MMHG
    assert abs(root.max() - 120.0) < 1.0 and abs(root.min() - 80.0) < 1.0, (root.max(), root.min())
    inflow = np.mean(s["inflow.flow"][last])
    for column, share in [("junction1.branch.flow", 0.17), ("junction2.branch.flow", 0.07), ("junction3.branch.flow", 0.09), ("fluid4.outlet.flow", 0.67)]:
        got = np.mean(s[column][last]) / inflow
        assert abs(got / share - 1) < 0.01, (column, got)
    # 2026-12-22: 31 runs (the start, 5 Jacobians of 5 runs, 4 steps, the estimate).
    assert result["runs"] <= 40, result["runs"]


def test_a_sweep_writes_percentile_bands_of_every_column(tmp_path):
    spec = tmp_path / "sweep.toml"
    spec.write_text(f"""scene = "{ROOT / 'scenes/aorta-1d.toml'}"
set = ["time.stop={PERIOD}"]
[[parameters]]
name = 'components.wall4.parameters."region[2].k_s"'
values = [1e5, 1e6, 1e7]
[sweep]
percentiles = [5, 50, 95]
""")
    out = tmp_path / "run"
    done = calibration("sweep", spec, "--out", out)
    assert done.returncode == 0, done.stderr[-3000:]
    rows = list(csv.reader(open(out / "bands.csv")))
    header, data = rows[0], np.array([[float(x) for x in r] for r in rows[1:]])
    col = {name: data[:, k] for k, name in enumerate(header)}
    d = "wall4.probe[2].displacement"
    # The spine's spring sets the descending wall's motion, not the inflow it is driven by.
    assert np.max(col[f"{d}:p95"] - col[f"{d}:p5"]) > 0.5 * np.max(np.abs(col[f"{d}:p50"]))
    assert np.all(col["inflow.flow:p95"] == col["inflow.flow:p5"])
    members = list(csv.reader(open(out / "members.csv")))
    assert [r[-2] for r in members[1:]] == ["ok"] * 3
    assert (out / "bands.png").stat().st_size > 10_000


@pytest.mark.parametrize("edit, message", [
    (("region[2].k_s", "region[9].k_s"), "has no parameter 'region[9].k_s'"),
    (("prior = { mean = 6.0, sd = 1.0 }", "start = 1e6"), "give prior = { mean, sd }"),
    (('noise = 0.05', 'noise = { "wall1.probe[2].displacement" = 0.05 }'), "'wall4.probe[2].displacement' has None"),
    (('file = "aorta-1d-twin.csv"', 'file = "aorta-1d-twin.csv"\ncolumns = ["wall9.x"]'), "['wall9.x'] not in aorta-1d-twin.csv"),
])
def test_a_spec_the_master_or_the_calibration_refuses_stops_before_any_run(tmp_path, edit, message):
    text = (ROOT / "scenes/calibration/aorta-1d-twin.toml").read_text()
    assert edit[0] in text
    text = text.replace('scene = "../aorta-1d.toml"', f'scene = "{ROOT / "scenes/aorta-1d.toml"}"')
    (tmp_path / "aorta-1d-twin.csv").write_bytes((ROOT / "scenes/calibration/aorta-1d-twin.csv").read_bytes())
    spec = tmp_path / "bad.toml"
    spec.write_text(text.replace(edit[0], edit[1], 1))
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "estimate.json").write_text("{}")  # an earlier calibration: kept, as nothing ran
    done = calibration("calibrate", spec, "--out", tmp_path / "run", "--overwrite")
    assert (tmp_path / "run" / "estimate.json").read_text() == "{}"
    assert done.returncode != 0
    assert message in done.stderr, done.stderr[-2000:]
    assert not (tmp_path / "run" / "runs").exists()


def test_a_sweep_runs_unchanged_on_a_cluster_given_by_its_scheduler_address(tmp_path):
    """A scheduler and two workers started apart (as on other machines: their own working
    folder, this package through PYTHONPATH); the sweep only gets --scheduler."""
    import socket
    import time
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    dask = os.path.join(os.path.dirname(sys.executable), "dask")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], cwd=tmp_path, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        time.sleep(3)
        for _ in range(2):
            procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-dashboard"], cwd=tmp_path, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        spec = tmp_path / "sweep.toml"
        spec.write_text(f"""scene = "{ROOT / 'scenes/aorta-1d.toml'}"
set = ["time.stop={PERIOD / 10}"]
[[parameters]]
name = 'components.wall4.parameters."region[2].k_s"'
values = [1e6, 1e7]
""")
        done = calibration("sweep", spec, "--out", tmp_path / "run", "--scheduler", address)
        assert done.returncode == 0, done.stderr[-3000:]
        result = json.loads((tmp_path / "run" / "sweep.json").read_text())
        assert result["engine"] == address and result["runs"] == 2 and result["failed"] == 0
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=30)
