"""Mesh studies of the coupled 3D scenes, each refined in all three directions from a few
thousand to more than 100k fluid nodes (the projection fluid and the membrane wall, serial
IQN-ILS, the scene's own Δt on every mesh):

- the pressure-wave tube, scenes/tube-3d.toml over 10 ms, (around, rings, along) = (4r, r, 10r),
  r = 5 to 17 (5k to 198k nodes);
- the same tube driven by a raised-cosine pulse of the same amplitude and duration (no jump:
  the pressure-wave benchmark's rectangular pulse has a front that no mesh resolves), r = 5
  to 14;
- the thoracic aorta with support, scenes/aorta-ports.toml over its first 250 ms (the window of the
  speed-versus-accuracy chart), (4r, r, 16r), r = 3 to 12 (1.8k to 111k nodes).

For each mesh: the series the chart compares (speed_accuracy.py), a few scalars, and the
relative L2 difference of the outlet pressure's change from t = 0 against the next finer mesh
(the change, since the aorta's pressure sits on 77 mmHg). From the three finest: each scalar's
observed order and its Richardson extrapolation (h ∝ 1/r).

    python mesh_study.py [tube] [tube-smooth] [aorta] [--levels R,R,...] [--replot]

runs the named studies (all by default), keeps the others' data, and writes docs/mesh-study.md,
docs/mesh-study-<name>.png and docs/mesh-study.json, which the chart reads its references
from; --levels runs only those r and merges them into the study's saved levels (to extend a
study or redo one mesh); --replot redraws from the JSON. `--set KEY=VALUE` (repeatable) runs
a variant with that scene override on every mesh: it prints each level and the outlet
pressure's L2 between successive meshes, and writes nothing. Run with `cargo xtask bench --mesh-study` (about 50
minutes here). The text from "## What it shows" on in docs/mesh-study.md is kept."""

import json
import math
import sys
import tempfile
import dataclasses
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from run_output import ROOT, read_series, run_scene, scene_with_mesh, tube_nodes  # noqa: E402
from speed_accuracy import AORTA, TUBE  # noqa: E402

DOCS = ROOT / "docs"
TUBE_AMPLITUDE = 1.3332e4


def arrival(t, p):
    """The time p first reaches half the inlet pulse's amplitude, interpolated."""
    k = int(np.argmax(p > 0.5 * TUBE_AMPLITUDE))
    return t[k - 1] + (0.5 * TUBE_AMPLITUDE - p[k - 1]) / (p[k] - p[k - 1]) * (t[k] - t[k - 1])


def wave_speed(s):
    return 2.5 / (arrival(s["time"], s["fluid.probe[4].pressure"]) - arrival(s["time"], s["fluid.probe[2].pressure"]))


@dataclass
class Study:
    """A scene refined as mesh(r) for r in levels, run to stop with the chart geometry's
    `--set`s (and no snapshots); it keeps the chart's series and the named scalars."""

    name: str
    chart: object  # the speed_accuracy Geometry: its scene, sets and quantities
    levels: list
    mesh: object  # r → (around, rings, along)
    shape: str  # the same, in words
    outlet: str  # the quantity whose L2 difference between meshes is the criterion
    scalars: dict  # label → function of the series and the chart's quantities


TUBE_STUDY = Study(
    "tube", TUBE, [5, 7, 9, 11, 14, 17], lambda r: (4 * r, r, 10 * r), "(4r, r, 10r)", "outlet pressure",
    {
        "wave speed (cm/s)": lambda s, q: wave_speed(s),
        "peak at 3L/4 (dyn/cm²)": lambda s, q: float(np.max(s["fluid.probe[4].pressure"])),
    },
)

AORTA_STUDY = Study(
    "aorta", AORTA, [3, 4, 6, 8, 10, 12], lambda r: (4 * r, r, 16 * r), "(4r, r, 16r)", "descending outlet pressure",
    {
        "peak descending outlet pressure (dyn/cm²)": lambda s, q: float(np.max(q["descending outlet pressure"])),
        "peak brachiocephalic flow (cm³/s)": lambda s, q: float(np.max(q["brachiocephalic flow"])),
        "peak ring-mean displacement at 18.7 cm (cm)": lambda s, q: float(np.max(q["wall displacement, ring mean at 18.7 cm"])),
    },
)

SMOOTH_TUBE_STUDY = dataclasses.replace(
    TUBE_STUDY, name="tube-smooth", levels=[5, 7, 9, 11, 14],
    chart=dataclasses.replace(TUBE, title="the pressure-wave tube, raised-cosine pulse", sets_3d=["components.inlet.parameters.shape=1"]),
)

STUDIES = {"tube": TUBE_STUDY, "tube-smooth": SMOOTH_TUBE_STUDY, "aorta": AORTA_STUDY}
NO_SNAPSHOTS = ["components.fluid.parameters.snapshot_interval=0", "components.wall.parameters.snapshot_interval=0"]


def change_l2(a, b):
    """Relative L2 difference of a's change from its first value against b's."""
    a, b = np.asarray(a) - a[0], np.asarray(b) - b[0]
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def run_level(study, r, folder):
    mesh = study.mesh(r)
    nodes = tube_nodes(mesh)
    scene = scene_with_mesh(folder, study.chart.scene_3d, f"study{r}", mesh)
    out = Path(folder) / f"{study.name}-{r}"
    sets = study.chart.sets_3d + (NO_SNAPSHOTS if study is AORTA_STUDY else [])
    s = run_scene(scene, out, study.chart.stop, sets)
    if s["status"] != "ok":
        raise SystemExit(f"{study.name}, r = {r}: {s['status']}: {s.get('message')}")
    series = read_series(out)
    quantities = {name: read[1](series).tolist() for name, read in study.chart.quantities.items()}
    q = {k: np.array(v) for k, v in quantities.items()}
    return {
        "r": r, "mesh": mesh, "nodes": nodes, "wall_time_s": s["wall_time_s"], "iterations_mean": s["iterations_mean"],
        "time": series["time"].tolist(), "series": quantities,
        "scalars": {label: f(series, q) for label, f in study.scalars.items()},
    }


def run_study(study, levels=None, save=lambda runs: None):
    """The study's levels coarse to fine; save(runs) after each, so that a failure keeps them."""
    runs = []
    with tempfile.TemporaryDirectory() as folder:
        for r in levels or study.levels:
            runs.append(run_level(study, r, folder))
            save(runs)
            run = runs[-1]
            print(f"{study.name}, r = {r}: {run['nodes']} nodes, {run['wall_time_s']:.0f} s, {run['iterations_mean']:.2f} it/step, "
                  + ", ".join(f"{k} {v:.6g}" for k, v in run["scalars"].items()), flush=True)
    return runs


def order(values, h):
    """Observed order p and extrapolated value from three (h, f) with any ratios:
    f_i = f* + C h_i^p, solved for p by bisection on the ratio of differences; NaN where the
    differences do not fit such a law with 0.05 < p < 8."""
    (f1, f2, f3), (h1, h2, h3) = values, h  # coarse to fine
    if f2 == f3:
        return float("nan"), float("nan")
    target = (f1 - f2) / (f2 - f3)
    g = lambda p: (h1**p - h2**p) / (h2**p - h3**p) - target  # noqa: E731
    lo, hi = 0.05, 8.0
    if g(lo) * g(hi) > 0:
        return float("nan"), float("nan")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(lo) * g(mid) > 0 else (lo, mid)
    p = 0.5 * (lo + hi)
    c = (f2 - f3) / (h2**p - h3**p)
    return p, f3 - c * h3**p


def section(study, runs):
    """The markdown of one study: per mesh its cost, scalars and outlet L2 against the next
    finer, then the orders and Richardson values of the three finest."""
    g = study.chart
    labels = list(study.scalars)
    lines = [f"## {g.title[0].upper() + g.title[1:]}", "",
             f"`scenes/{g.scene_3d}` over {g.stop * 1e3:.0f} ms, (around, rings, along) = {study.shape}.", "",
             "| r | mesh | fluid nodes | wall time (s) | iterations per step | " + " | ".join(labels) + f" | {study.outlet}: L2 against the next finer |",
             "|---|---|---|---|---|" + "---|" * len(labels) + "---|"]
    for k, run in enumerate(runs):
        diff = f"{change_l2(run['series'][study.outlet], runs[k + 1]['series'][study.outlet]):.2%}" if k + 1 < len(runs) else ""
        scalars = " | ".join(f"{run['scalars'][label]:.6g}" for label in labels)
        mesh = " × ".join(str(n) for n in run["mesh"])
        lines.append(f"| {run['r']} | {mesh} | {run['nodes']} | {run['wall_time_s']:.0f} | {run['iterations_mean']:.2f} | {scalars} | {diff} |")
    if len(runs) >= 2:
        nodes, times = np.log([run["nodes"] for run in runs]), np.log([run["wall_time_s"] for run in runs])
        per_step = runs[-1]["wall_time_s"] / (len(runs[-1]["time"]) - 1)
        lines += ["", f"Wall time grows as n^{np.polyfit(nodes, times, 1)[0]:.2f} in fluid nodes n (log–log fit over the table); "
                  f"a step on the finest mesh, its coupling iterations included, takes {per_step:.2f} s."]
    if len(runs) >= 3:
        h = [1.0 / run["r"] for run in runs[-3:]]
        lines += ["", "From the three finest meshes (h ∝ 1/r):", ""]
        for label in labels:
            values = [run["scalars"][label] for run in runs[-3:]]
            p, f = order(values, h)
            if math.isnan(p):
                lines.append(f"- {label}: no asymptotic range. The successive differences {values[1] - values[0]:+.3g} and "
                             f"{values[2] - values[1]:+.3g} do not fit C h^p with 0.05 < p < 8 (finest {values[2]:.6g}).")
            else:
                lines.append(f"- {label}: observed order {p:.2f}, Richardson-extrapolated {f:.6g} (finest {values[2]:.6g}, {values[2] / f - 1:+.2%}).")
    return lines + ["", f"![{g.title}](mesh-study-{study.name}.png)", ""]


def plot(study, runs, path):
    """One panel per chart quantity, a line per mesh."""
    names = list(study.chart.quantities)
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.8), squeeze=False)
    for ax, name in zip(axes[0], names):
        for run in runs:
            ax.plot(1e3 * np.array(run["time"]), run["series"][name], lw=1, label=f"r = {run['r']} ({run['nodes']} nodes)")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("time (ms)")
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=6)
    fig.suptitle(f"{study.chart.title} under refinement", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def write(data, docs=DOCS):
    """docs/mesh-study.md and its plots from {study name: runs}, keeping the hand-written part."""
    path = docs / "mesh-study.md"
    kept = ""
    if path.exists() and "## What it shows" in path.read_text():
        kept = path.read_text()[path.read_text().index("## What it shows"):]
    lines = ["# Mesh studies: the coupled 3D tube and aorta", "",
             "Made by `cargo xtask bench --mesh-study` (`tests/python/mesh_study.py`; `python tests/python/mesh_study.py "
             "--replot` redraws from `mesh-study.json`): the projection fluid and the membrane wall, serial IQN-ILS, the "
             "scene's Δt on every mesh, one run each on this 2-core machine. The L2 column is the relative L2 difference "
             "of the outlet pressure's change from t = 0 over the window against the next finer mesh. The finest runs are "
             "the references of `docs/speed-accuracy.md`.", ""]
    for name, runs in data.items():
        lines += section(STUDIES[name], runs)
        plot(STUDIES[name], runs, docs / f"mesh-study-{name}.png")
    path.write_text("\n".join(lines) + "\n" + kept)
    print("\n".join(lines))


def parse(args):
    """(study names, levels or None, replot) from the command line; the usage on anything else."""
    levels = None
    if "--levels" in args:
        k = args.index("--levels")
        try:
            levels = [int(r) for r in args[k + 1].split(",")]
        except (IndexError, ValueError):
            sys.exit(f"--levels takes a comma-separated list of r, e.g. --levels 12 or --levels 5,7\n\n{__doc__}")
        args = args[:k] + args[k + 2:]
    sets = []
    while "--set" in args:
        k = args.index("--set")
        if k + 1 >= len(args) or "=" not in args[k + 1]:
            sys.exit(f"--set takes KEY=VALUE, a scene override\n\n{__doc__}")
        sets.append(args[k + 1])
        args = args[:k] + args[k + 2:]
    names = [a for a in args if a != "--replot"] or list(STUDIES)
    unknown = [n for n in names if n not in STUDIES]
    if unknown:
        sys.exit(f"no study named {', '.join(unknown)} (the studies: {', '.join(STUDIES)})\n\n{__doc__}")
    return names, levels, "--replot" in args, sets


def merged(old, new):
    """The runs of old whose r is not rerun in new, and new, coarse to fine."""
    rerun = {run["r"] for run in new}
    return sorted([run for run in old if run["r"] not in rerun] + new, key=lambda run: run["r"])


def run_variant(names, levels, sets):
    """The named studies with `sets` added to their overrides: printed, not saved."""
    for name in names:
        study = STUDIES[name]
        study = dataclasses.replace(study, chart=dataclasses.replace(study.chart, sets_3d=study.chart.sets_3d + sets))
        runs = run_study(study, levels)
        for coarse, fine in zip(runs, runs[1:]):
            diff = change_l2(coarse["series"]["outlet pressure"], fine["series"]["outlet pressure"])
            print(f"{name} with {' '.join(sets)}: outlet pressure, r = {coarse['r']} against r = {fine['r']}: L2 {100 * diff:.2f}%", flush=True)


def main(args):
    names, levels, replot, sets = parse(args)
    if sets:
        return run_variant(names, levels, sets)
    path = DOCS / "mesh-study.json"
    data = json.loads(path.read_text()) if path.exists() else {}
    data = data if isinstance(data, dict) else {}  # an older layout (a list of tube runs) is rerun
    if not replot:
        for name in names:
            kept = data.get(name, []) if levels else []

            def save(runs, name=name, kept=kept):
                data[name] = merged(kept, runs)
                path.write_text(json.dumps(data))
            run_study(STUDIES[name], levels, save=save)
    write({n: data[n] for n in STUDIES if n in data})


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
