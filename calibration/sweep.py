"""The `sweep` workflow: run a scene over a grid of parameter values (every parameter gives
`values`) or over samples of the parameters' priors ([sweep] samples = N), and write the
percentile bands of every output column: bands.csv (time, then <column>:p<q> for each
percentile), bands.png, and members.csv (each run's values and status)."""

import csv
import itertools
import json
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .engine import Engine  # noqa: E402
from .runner import Model  # noqa: E402
from .spec import SpecError, check_keys, clip, is_number, point_values  # noqa: E402


def points(spec):
    """The sweep's points in the estimation scale (log10 or as is), one row per run."""
    grids = [p.values for p in spec.parameters]
    if all(grids):
        return np.array(list(itertools.product(*[[p.to_scale(v) for v in p.values] for p in spec.parameters])))
    if any(grids):
        raise SpecError(f"{spec.path}: give values = [...] for every parameter (a grid) or for none (samples of the priors)")
    samples, seed = spec.sweep.get("samples"), spec.sweep.get("seed", 1)
    if not isinstance(samples, int) or isinstance(samples, bool) or samples < 2:
        raise SpecError(f"{spec.path}: [sweep] samples = {samples!r}: give the number of runs (at least 2) to draw from the priors")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise SpecError(f"{spec.path}: [sweep] seed = {seed!r}: give a non-negative integer")
    rng = np.random.default_rng(seed)
    mean = np.array([p.mean for p in spec.parameters])
    sd = np.array([p.sd for p in spec.parameters])
    return clip(spec.parameters, mean + sd * rng.standard_normal((samples, len(mean))))


def prepare(spec, master, fmu_dir):
    """What can be refused before a run: the [sweep] table, the points, and `master check` of
    the scene at the first point."""
    check_keys(spec.sweep, {"samples", "seed", "percentiles"}, f"{spec.path}: [sweep]")
    percentiles = spec.sweep.get("percentiles", [5, 50, 95])
    if not (isinstance(percentiles, list) and len(percentiles) >= 2 and all(is_number(q) and 0 <= q <= 100 for q in percentiles) and percentiles == sorted(set(percentiles))):
        raise SpecError(f"{spec.path}: [sweep] percentiles = {percentiles!r}: give at least two increasing numbers in [0, 100]")
    Z = points(spec)
    model = Model(str(master), str(spec.scene), str(fmu_dir), spec.sets, spec.engine.get("timeout"))
    refused = model.check(point_values(spec.parameters, Z[0]))
    if refused:
        raise SpecError(f"{spec.path}: the master refuses the scene at the sweep's first point: {refused}")
    return Z, model, percentiles


def sweep(spec, out, prepared, workers=2, scheduler=None, quiet=False):
    Z, model, percentiles = prepared
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(out / "runs" / f"run-{k:04d}", point_values(spec.parameters, z)) for k, z in enumerate(Z)]
    start = time.time()
    engine = Engine(workers=workers, scheduler=scheduler, quiet=quiet)
    try:
        results = engine.run(model, jobs, None, "sweep")
    finally:
        engine.close()
    with open(out / "members.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run"] + [p.name for p in spec.parameters] + ["status", "message"])
        for k, r in enumerate(results):
            w.writerow([k] + [repr(r["values"][p.name]) for p in spec.parameters] + [r["status"], r["message"]])
    good = [r["series"] for r in results if r["status"] == "ok"]
    if len(good) < 2:
        raise RuntimeError(f"only {len(good)} of {len(results)} runs succeeded (members.csv says why); no bands")
    t = good[0]["time"]
    columns = [c for c in good[0] if c != "time"]
    bands = {c: np.percentile(np.array([s[c] for s in good]), percentiles, axis=0) for c in columns}
    with open(out / "bands.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + [f"{c}:p{q:g}" for c in columns for q in percentiles])
        for i in range(len(t)):
            w.writerow([repr(float(t[i]))] + [repr(float(bands[c][j][i])) for c in columns for j in range(len(percentiles))])
    _plot(out / "bands.png", t, bands, percentiles, spec)
    summary = {"runs": len(results), "failed": len(results) - len(good), "wall_time_s": time.time() - start,
               "engine": engine.where, "percentiles": percentiles,
               "spread": {c: float(np.max(bands[c][-1] - bands[c][0])) for c in columns}}
    (out / "sweep.json").write_text(json.dumps(summary, indent=1))
    return summary


def _plot(path, t, bands, percentiles, spec):
    columns = list(bands)
    cols = 3
    rows = -(-len(columns) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(12, 2.4 * rows), squeeze=False)
    for ax, c in zip(axes.flat, columns):
        b = bands[c]
        ax.fill_between(t, b[0], b[-1], alpha=0.35, label=f"p{percentiles[0]:g}-p{percentiles[-1]:g}")
        ax.plot(t, b[len(percentiles) // 2], lw=1, label=f"p{percentiles[len(percentiles) // 2]:g}")
        ax.set_title(c, fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(columns):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"{spec.scene.name}: {len(spec.parameters)} parameters swept", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
