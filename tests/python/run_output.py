"""Reading a master run folder, running a scene through `cargo xtask run` and changing a 3D
scene's mesh, for the benchmark, chart and report scripts and their tests."""

import csv
import json
import re
import subprocess
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def read_series(run):
    """series.csv of a run folder as {column name: array}."""
    rows = list(csv.reader(open(Path(run) / "series.csv")))
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {name: data[:, k] for k, name in enumerate(rows[0])}


def run_scene(scene, out, stop, sets=(), check=False):
    """Package and run `scene` up to `stop` with `--set` overrides into `out`; its summary.
    With check, a failed run raises; otherwise its summary says what happened."""
    args = ["cargo", "xtask", "run", str(scene), "--out", str(out), "--quiet", "--set", f"time.stop={stop}"]
    for s in sets:
        args += ["--set", s]
    done = subprocess.run(args, capture_output=True, text=True, cwd=ROOT, check=check)
    summary = Path(out) / "summary.json"
    if not summary.exists():  # packaging or the master's start failed: say how
        raise RuntimeError(f"{scene}: no {summary} (exit {done.returncode}):\n{done.stderr[-3000:]}")
    return json.loads(summary.read_text())


def tube_nodes(mesh):
    """The fluid nodes of a swept tube of (around, rings, along) cells."""
    around, rings, along = mesh
    return (along + 1) * (1 + rings * around)


def scene_with_mesh(folder, scene, label, mesh):
    """scenes/`scene` with the (around, rings, along) of its geometry replaced, written into
    `folder` under its own file name (so that it is packaged apart)."""
    text = (ROOT / "scenes" / scene).read_text()
    for key, value in zip(["around", "rings", "along"], mesh):
        text, count = re.subn(rf"^{key} = \d+$", f"{key} = {value}", text, flags=re.M)
        assert count == 1, f"scenes/{scene}: {count} lines '{key} = <n>' (one [geometry.*] table expected)"
    path = Path(folder) / f"{Path(scene).stem}-{label.split()[0]}.toml"
    path.write_text(text)
    return path


def scene_with_gmsh_args(folder, scene, label, args):
    """scenes/`scene`, whose geometry Gmsh makes at packaging, with its `gmsh_args` replaced by
    `args` (a TOML array) and its script's path made absolute, written into `folder` under its
    own file name (so that it is packaged apart)."""
    text = (ROOT / "scenes" / scene).read_text()
    text, count = re.subn(r'^gmsh = "\.\./', f'gmsh = "{ROOT}/', text, flags=re.M)
    assert count == 1, f"scenes/{scene}: {count} lines 'gmsh = \"../...\"' (one [geometry.*] table made by Gmsh expected)"
    text, count = re.subn(r"^gmsh_args = .*$", f"gmsh_args = {args}", text, flags=re.M)
    assert count == 1, f"scenes/{scene}: {count} lines 'gmsh_args = [...]'"
    path = Path(folder) / f"{Path(scene).stem}-{label.split()[0]}.toml"
    path.write_text(text)
    return path
