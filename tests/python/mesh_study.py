"""Mesh study of the coupled 3D pressure-wave tube (scenes/tube-3d.toml: the projection fluid
and the membrane wall, IQN-ILS, Δt = 1e-4, 10 ms) on tubes refined in all three directions,
(around, rings, along) = (4r, r, 10r), r = 5, 7, 9, 11, 14 (5k to 110k fluid nodes).

For each mesh: the wave speed (half-amplitude arrival between L/4 and 3L/4), the peak pressure
at 3L/4, and the relative L2 difference of the outlet pressure over the 10 ms against the next
finer mesh. From the three finest: the observed order of each scalar and its Richardson
extrapolation (h ∝ 1/r). Writes docs/mesh-study.md, docs/mesh-study.png and
docs/mesh-study.json; `--replot` redraws them from the JSON.

Run with `cargo xtask bench --mesh-study` (about 25 minutes here)."""

import json
import math
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from run_output import ROOT, read_series, run_scene, scene_with_mesh  # noqa: E402

LEVELS = [5, 7, 9, 11, 14]
AMPLITUDE = 1.3332e4
DOCS = ROOT / "docs"


def arrival(t, p):
    k = int(np.argmax(p > 0.5 * AMPLITUDE))
    return t[k - 1] + (0.5 * AMPLITUDE - p[k - 1]) / (p[k] - p[k - 1]) * (t[k] - t[k - 1])


def run_all():
    runs = []
    with tempfile.TemporaryDirectory() as folder:
        for r in LEVELS:
            mesh = (4 * r, r, 10 * r)
            nodes = (mesh[2] + 1) * (1 + mesh[1] * mesh[0])
            scene = scene_with_mesh(folder, "tube-3d.toml", f"study{r}", mesh)
            out = Path(folder) / f"run-{r}"
            s = run_scene(scene, out, 0.01)
            if s["status"] != "ok":
                raise SystemExit(f"r = {r}: {s['status']}: {s.get('message')}")
            d = read_series(out)
            t = d["time"]
            runs.append({
                "r": r, "nodes": nodes, "wall_time_s": s["wall_time_s"], "iterations_mean": s["iterations_mean"],
                "time": t.tolist(), "outlet": d["fluid.probe[5].pressure"].tolist(),
                "speed": 2.5 / (arrival(t, d["fluid.probe[4].pressure"]) - arrival(t, d["fluid.probe[2].pressure"])),
                "peak": float(np.max(d["fluid.probe[4].pressure"])),
            })
            print(f"r = {r}: {nodes} nodes, {s['wall_time_s']:.0f} s, speed {runs[-1]['speed']:.2f}, peak {runs[-1]['peak']:.1f}", flush=True)
    return runs


def order(values, h):
    """Observed order p and extrapolated value from three (h, f) with any ratios:
    f_i = f* + C h_i^p, solved for p by bisection on the ratio of differences."""
    (f1, f2, f3), (h1, h2, h3) = values, h  # coarse to fine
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


def report(runs):
    lines = [
        "# Mesh study: the coupled 3D pressure-wave tube",
        "",
        "Made by `cargo xtask bench --mesh-study` (`tests/python/mesh_study.py`): `scenes/tube-3d.toml` (the",
        "projection fluid and the membrane wall, serial IQN-ILS, Δt = 1e-4, 10 ms) on tubes refined as",
        "(around, rings, along) = (4r, r, 10r). Wave speed: half-amplitude arrival between L/4 and 3L/4;",
        "peak: the largest pressure at 3L/4; outlet L2: the relative L2 difference of the outlet's",
        "pressure over the 10 ms against the next finer mesh (interpolated in time, same steps).",
        "",
        "| r | fluid nodes | wall time (s) | iterations per step | wave speed (cm/s) | peak at 3L/4 (dyn/cm²) | outlet L2 against the next finer |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, run in enumerate(runs):
        diff = ""
        if k + 1 < len(runs):
            a, b = np.array(run["outlet"]), np.array(runs[k + 1]["outlet"])
            diff = f"{np.linalg.norm(a - b) / np.linalg.norm(b):.2%}"
        lines.append(f"| {run['r']} | {run['nodes']} | {run['wall_time_s']:.0f} | {run['iterations_mean']:.2f} | {run['speed']:.2f} | {run['peak']:.1f} | {diff} |")
    h = [1.0 / run["r"] for run in runs[-3:]]
    lines += ["", "From the three finest meshes (h ∝ 1/r):", ""]
    for name, key in [("wave speed (cm/s)", "speed"), ("peak at 3L/4 (dyn/cm²)", "peak")]:
        values = [run[key] for run in runs[-3:]]
        p, f = order(values, h)
        if math.isnan(p):
            lines.append(
                f"- {name}: no asymptotic range. The successive differences {values[0] - values[1]:+.3g} and "
                f"{values[1] - values[2]:+.3g} do not fit C h^p with 0.05 < p < 8, so no order and no "
                f"Richardson value (finest {values[2]:.2f})"
            )
        else:
            lines.append(f"- {name}: observed order {p:.2f}, Richardson-extrapolated {f:.2f} (finest {values[2]:.2f}, {values[2] / f - 1:+.2%})")
    lines.append("")
    (DOCS / "mesh-study.md").write_text("\n".join(lines) + "\n")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for run in runs:
        ax.plot(1e3 * np.array(run["time"]), np.array(run["outlet"]) / 1e3, label=f"r = {run['r']} ({run['nodes']} nodes)")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("outlet pressure (10³ dyn/cm²)")
    ax.set_title("tube-3d, projection fluid: the outlet pressure under refinement")
    ax.legend()
    fig.tight_layout()
    fig.savefig(DOCS / "mesh-study.png", dpi=120)
    print("\n".join(lines))


def main():
    if "--replot" in sys.argv:
        runs = json.loads((DOCS / "mesh-study.json").read_text())
    else:
        runs = run_all()
        (DOCS / "mesh-study.json").write_text(json.dumps(runs))
    report(runs)


if __name__ == "__main__":
    sys.exit(main())
