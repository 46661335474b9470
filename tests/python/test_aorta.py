"""The aorta scenes (scenes/aorta.toml, the branched aorta Gmsh meshes at packaging) through
the master on a coarse CI mesh (2283 nodes; the scenes' own is the main job's, 7592): three
cycles each with tissue support and heart motion and without. The fluid's volume change balances
the wall's swept volume, the outlet pressures tend to periodicity, the outflow splits between
the four outlets, support holds the spine region, and the report command writes its files."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aorta_report import PERIOD, RESISTANCES, change, cycles
from conftest import ROOT
from run_output import read_series, scene_with_gmsh_args


# The CI mesh: Gmsh's element size and elements around a vessel (the scenes' own: 0.45 and 20).
CI_GMSH_ARGS = '["--size", "0.8", "--per-circle", "12"]'


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Both scenes at once (a core each) on the CI mesh, three cycles each. Each is written with
    that mesh under a name of its own and packaged by `cargo xtask run` (a config is packaged
    into the component), so that the scenes' own packages stay as they are."""
    out = tmp_path_factory.mktemp("aorta")
    jobs = {}
    for name, count in [("aorta", 3), ("aorta-nosupport", 3)]:
        scene = scene_with_gmsh_args(out, f"{name}.toml", "ci", CI_GMSH_ARGS)
        args = ["cargo", "xtask", "run", str(scene), "--out", str(out / name), "--quiet", "--set", f"time.stop={count * PERIOD}"]
        # Wall snapshots at the supported scene's times, for the regional wall distance.
        args += ["--set", f"components.wall.parameters.snapshot_interval={PERIOD / 20!r}"]
        jobs[name] = subprocess.Popen(args, cwd=ROOT, stderr=subprocess.PIPE, text=True)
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


# Over a periodic cycle every Windkessel compliance returns to its state, so outlet k carries
# its mean pressure over Rp + Rd; the pressure differences along the aorta are below 0.2 mmHg of
# about 105 (docs/aorta.md), so the shares are those of the conductances 1/(Rp + Rd).


@pytest.mark.parametrize("name", ["aorta", "aorta-nosupport"])
def test_the_aorta_tends_to_a_periodic_state_and_splits_the_flow_as_its_windkessels(runs, name):
    s = read_series(runs / name)
    cs = cycles(s)
    # The report's measure (largest change of an outlet pressure against its range), as a fraction.
    changes = [change(s, cs[k], cs[k + 1]) / 100 for k in range(2)]
    print(f"{name}: cycle-to-cycle change of the outlet pressures {changes[0]:.3%} then {changes[1]:.3%}")
    assert changes[1] < changes[0]
    # Measured on the CI mesh: 0.67% then 0.036% with support, 1.62% then 0.80% without.
    assert changes[1] < 0.01
    last = list(cs[2])
    flows = np.array([np.mean(s[f][last]) for f in ["fluid.port1.flow", "fluid.port2.flow", "fluid.port3.flow", "fluid.outlet.flow"]])
    inflow = np.mean(s["inflow.flow"][last])
    conductances = np.array([1.0 / r for r in RESISTANCES])
    print(f"{name}, third cycle: inflow {inflow:.2f} mL/s, outflows {np.round(flows, 2)} (shares {np.round(flows / flows.sum(), 4)}, "
          f"closed form {np.round(conductances / conductances.sum(), 4)})")
    assert abs(flows.sum() / inflow - 1) < 0.01
    # Measured within 0.6% of the closed form in both runs (the left subclavian; the others 0.3%).
    assert flows / flows.sum() == pytest.approx(conductances / conductances.sum(), rel=0.01)


def test_support_holds_the_spine_region(runs):
    peak = {}
    for name in ["aorta", "aorta-nosupport"]:
        s = read_series(runs / name)
        first = list(cycles(s)[0])
        peak[name] = np.max(np.abs(s["wall.region[4].displacement"][first]))
    print(f"spine region, first cycle: peak mean radial displacement {peak['aorta']:.3e} cm with support, {peak['aorta-nosupport']:.3e} without")
    assert peak["aorta"] < 0.2 * peak["aorta-nosupport"]


def test_the_regional_wall_distance_is_zero_to_itself_and_within_the_displacement_difference(runs, tmp_path):
    # The seed's measure (wall_distance.py) between the walls without and with support. Both
    # are on one undeformed mesh, so each node of one wall is at most |y_a − y_b| from the other
    # wall's surface (its own node there): a bound from outside the measure.
    import meshio
    from wall_distance import measure, series, summary

    supported, free = runs / "aorta" / "wall" / "wall.pvd", runs / "aorta-nosupport" / "wall" / "wall.pvd"
    assert all(linf == 0.0 and l2 == 0.0 for _, _, linf, l2 in measure(supported, supported))
    rows = measure(free, supported)
    names = ["ascending aorta and arch", "opposite to spine", "spine vicinity", "spine"]
    assert sorted({r[1] for r in rows}) == sorted(names)
    for (t, a), (_, b) in zip(series(free), series(supported)):
        ma, mb = meshio.read(a), meshio.read(b)
        difference = np.linalg.norm(ma.point_data["displacement"] - mb.point_data["displacement"], axis=1)
        region = np.ravel(ma.cell_data_dict["region"]["triangle"]).astype(int)
        triangles = ma.cells_dict["triangle"]
        for k, name in enumerate(names, start=1):
            bound = difference[np.unique(triangles[region == k])].max()
            linf = next(r[2] for r in rows if r[0] == t and r[1] == name)
            assert linf <= bound + 1e-12, (t, name, linf, bound)
    table = summary(rows)
    print("wall without support against the wall with support, per region (max L∞, RMS L2 over time, cm):")
    for name in names:
        print(f"  {name}: {table[name][0]:.3e}, {table[name][1]:.3e}")
    # Support holds the spine region, so there the two walls part.
    assert table["spine"][0] > 0.0


def test_the_report_command_writes_its_tables_and_plots(runs, tmp_path):
    subprocess.run([sys.executable, str(ROOT / "tests" / "python" / "aorta_report.py"), str(runs / "aorta"), str(runs / "aorta-nosupport"), str(tmp_path)], check=True)
    text = (tmp_path / "aorta-results.md").read_text()
    assert "| spine |" in text and "systolic" in text
    for png in ["aorta-outlets.png", "aorta-displacement.png"]:
        assert (tmp_path / png).stat().st_size > 10_000
    summary = json.loads((runs / "aorta" / "summary.json").read_text())
    assert summary["status"] == "ok"


def test_the_main_job_writes_snapshot_series_that_paraview_opens_as_animations(runs):
    # 20 snapshots per cycle and the initial state, each series listing its files in order.
    for series, stem in [("fluid/fluid-3d.pvd", "fluid-3d"), ("wall/wall.pvd", "wall")]:
        text = (runs / "aorta" / series).read_text()
        files = [line.split('file="')[1].split('"')[0] for line in text.splitlines() if line.startswith("<DataSet")]
        assert files == [f"{stem}-{k:05d}.vtu" for k in range(61)], series
        assert all((runs / "aorta" / series).parent.joinpath(f).stat().st_size > 0 for f in files)
