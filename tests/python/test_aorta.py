"""The aorta scenes through the master at their coarse CI resolution (the scenes' own): three
cycles with tissue support and heart motion, one without. The fluid's volume change balances
the wall's swept volume, the outlet pressures tend to periodicity, the outflow splits between
the four outlets, support holds the spine region, and the report command writes its files."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aorta_report import PERIOD, change, cycles
from conftest import MASTER, ROOT
from run_output import read_series


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Both scenes at once (a core each): 3 cycles with support, 1 without."""
    out = tmp_path_factory.mktemp("aorta")
    jobs = {}
    for name, count in [("aorta", 3), ("aorta-nosupport", 1)]:
        args = [MASTER, "run", str(ROOT / "scenes" / f"{name}.toml"), "--out", str(out / name), "--quiet",
                "--fmu-dir", str(ROOT / "target" / "fmu"), "--set", f"time.stop={count * PERIOD}"]
        jobs[name] = subprocess.Popen(args, stderr=subprocess.PIPE, text=True)
    for name, job in jobs.items():
        _, err = job.communicate()
        assert job.returncode == 0, f"{name}: {err}"
    return out


def test_the_fluid_volume_change_is_the_wall_swept_volume(runs):
    for name in ["aorta", "aorta-nosupport"]:
        s = read_series(runs / name)
        t = s["time"]
        net = s["fluid.probe[1].flow"] - s["fluid.port1.flow"] - s["fluid.port2.flow"] - s["fluid.port3.flow"] - s["fluid.outlet.flow"]
        fluid = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(t) * (net[1:] + net[:-1]))])
        swept = s["wall.wall.swept_volume"]
        mismatch = np.max(np.abs(fluid - swept)) / np.max(np.abs(swept))
        print(f"{name}: fluid volume change against the swept volume {mismatch:.2e} (largest swept volume {np.max(np.abs(swept)):.3f} cm3)")
        # The coupling tolerance is 1e-5 relative on the wall velocity.
        assert mismatch < 1e-4


def test_the_supported_aorta_tends_to_a_periodic_state_and_splits_the_flow(runs):
    s = read_series(runs / "aorta")
    cs = cycles(s)
    # The report's measure (largest change of an outlet pressure against its range), as a fraction.
    changes = [change(s, cs[k], cs[k + 1]) / 100 for k in range(2)]
    print(f"aorta: cycle-to-cycle change of the outlet pressures {changes[0]:.3%} then {changes[1]:.3%}")
    assert changes[1] < changes[0]
    # Started at the periodic diastolic pressure: measured 1.2%, then 0.23%.
    assert changes[1] < 0.01
    last = list(cs[2])
    flows = np.array([np.mean(s[f][last]) for f in ["fluid.port1.flow", "fluid.port2.flow", "fluid.port3.flow", "fluid.outlet.flow"]])
    inflow = np.mean(s["inflow.flow"][last])
    print(f"aorta, third cycle: inflow {inflow:.2f} mL/s, outflows {np.round(flows, 2)} (shares {np.round(flows / flows.sum(), 3)})")
    assert abs(flows.sum() / inflow - 1) < 0.05
    assert np.all(flows > 0) and flows[3] == flows.max()


def test_support_holds_the_spine_region(runs):
    peak = {}
    for name in ["aorta", "aorta-nosupport"]:
        s = read_series(runs / name)
        first = list(cycles(s)[0])
        peak[name] = np.max(np.abs(s["wall.region[4].displacement"][first]))
    print(f"spine region, first cycle: peak mean radial displacement {peak['aorta']:.3e} cm with support, {peak['aorta-nosupport']:.3e} without")
    assert peak["aorta"] < 0.2 * peak["aorta-nosupport"]


def test_the_report_command_writes_its_tables_and_plots(runs, tmp_path):
    subprocess.run([sys.executable, str(ROOT / "tests" / "python" / "aorta_report.py"), str(runs / "aorta"), str(runs / "aorta-nosupport"), str(tmp_path)], check=True)
    text = (tmp_path / "aorta-results.md").read_text()
    assert "| spine |" in text and "systolic" in text
    for png in ["aorta-outlets.png", "aorta-displacement.png"]:
        assert (tmp_path / png).stat().st_size > 10_000
    summary = json.loads((runs / "aorta" / "summary.json").read_text())
    assert summary["status"] == "ok"
