"""The mesh-study script end to end on tiny meshes and short windows (two tube meshes, one
aorta mesh, since each level is packaged apart): each level runs, its series and scalars are
finite, the tube's coarse-to-fine L2 difference is finite and non-zero, and the page, plots and
data are written."""

import dataclasses
import math

import numpy as np

import mesh_study
from speed_accuracy import AORTA, AORTA_STEP


def test_the_mesh_study_runs_both_scenes_and_writes_its_page(tmp_path, monkeypatch):
    short_aorta = dataclasses.replace(mesh_study.AORTA_STUDY, chart=dataclasses.replace(AORTA, stop=11 * AORTA_STEP))
    monkeypatch.setitem(mesh_study.STUDIES, "aorta", short_aorta)
    data = {"tube": mesh_study.run_study(mesh_study.TUBE_STUDY, [2, 3]), "aorta": mesh_study.run_study(short_aorta, [2])}
    for name, runs in data.items():
        study = mesh_study.STUDIES[name]
        assert [run["nodes"] for run in runs] == sorted(run["nodes"] for run in runs)
        for run in runs:
            assert set(run["series"]) == set(study.chart.quantities)
            assert all(np.all(np.isfinite(v)) and len(v) == len(run["time"]) for v in run["series"].values())
            assert all(math.isfinite(v) for v in run["scalars"].values()), run["scalars"]
    tube = data["tube"]
    diff = mesh_study.change_l2(tube[0]["series"]["outlet pressure"], tube[1]["series"]["outlet pressure"])
    assert 0 < diff < 2, diff
    mesh_study.write(data, tmp_path)
    text = (tmp_path / "mesh-study.md").read_text()
    assert text.count("\n## ") == 2 and "| 3 |" in text and "| 2 |" in text
    assert all((tmp_path / f"mesh-study-{name}.png").stat().st_size > 10_000 for name in data)


def test_the_observed_order_recovers_a_power_law_and_refuses_what_is_not_one():
    h = [1 / 5, 1 / 7, 1 / 9]
    p, f = mesh_study.order([3 + 2 * x**2 for x in h], h)
    assert abs(p - 2) < 1e-6 and abs(f - 3) < 1e-9
    assert math.isnan(mesh_study.order([1.0, 2.0, 1.5], h)[0])  # oscillating: no order


def test_levels_rerun_replace_their_own_and_keep_the_others_and_sets_are_parsed():
    old = [{"r": 3, "run": "old"}, {"r": 5, "run": "old"}, {"r": 7, "run": "old"}]
    assert mesh_study.merged(old, [{"r": 5, "run": "new"}, {"r": 9, "run": "new"}]) == [
        {"r": 3, "run": "old"}, {"r": 5, "run": "new"}, {"r": 7, "run": "old"}, {"r": 9, "run": "new"}]
    assert mesh_study.parse(["aorta", "--levels", "12,14"]) == (["aorta"], [12, 14], False, [])
    assert mesh_study.parse(["--replot"]) == (list(mesh_study.STUDIES), None, True, [])
    assert mesh_study.parse(["tube", "--set", "a.b=1", "--levels", "9", "--set", "c=2"]) == (["tube"], [9], False, ["a.b=1", "c=2"])
    for bad in (["aorta", "--levels"], ["aorta", "--levels", "x"], ["no-such-study"], ["tube", "--set"], ["tube", "--set", "novalue"]):
        try:
            mesh_study.parse(bad)
        except SystemExit as e:
            assert "--levels" in str(e) or "no study named" in str(e) or "--set takes" in str(e), e
        else:
            raise AssertionError(f"{bad} was accepted")
