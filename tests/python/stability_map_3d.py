"""Where coupling methods fail in 3D: the stability map of the pressure-wave tube with the 3D
fluid and the membrane wall (scenes/tube-3d-supported.toml on a coarse mesh).

The same axes as the 1D map (tests/python/stability_map.py): the time step Δt, the
wall-to-fluid mass ratio ρs h/(ρf R) (set through ρs) and the tissue stiffness k_s, with the
same added-mass estimate κ (the tube's geometry and wall are the 1D tube's). Each coupling
scheme runs a fixed number of steps; the map records whether it converged and its mean
iterations per step. Dirichlet–Neumann (the wall's velocity to the fluid) and Robin–Neumann
(`coupling.interface = "robin-neumann"`, docs/fsi-3d.md) both appear, implicit and explicit.

Writes docs/stability-3d.csv, docs/stability-3d.md and docs/stability-3d.png.
Run with `cargo xtask stability --three-d` (about 15 minutes on one core; FSI_STABILITY_WORKERS=2
for two). `python tests/python/stability_map_3d.py --tables` redraws the page and chart from the CSV;
`--only SCHEME [SCHEME ...]` reruns those schemes' cells and keeps the CSV's other rows.
"""

import csv
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from run_output import scene_with_mesh, tube_nodes
from stability_map import kappa, tables

ROOT = Path(__file__).resolve().parents[2]
MASTER = os.environ.get("FSI_MASTER", str(ROOT / "target" / "release" / "master"))
DOCS = ROOT / "docs"
STEPS = 50
MAX_ITERATIONS = 100
MESH = (12, 3, 20)  # around, rings, along: 777 fluid nodes
WORKERS = int(os.environ.get("FSI_STABILITY_WORKERS", "2"))

DTS = [1e-3, 1e-4, 1e-5]
RATIOS = [0.05, 0.24, 1.0, 10.0]  # ρs h/(ρf R) = ρs 0.1/0.5; 0.24 is the tube's own (ρs = 1.2)
KS = [0.0, 1e7]
DN, RN = [], ["coupling.interface=robin-neumann"]
# Stability, not accuracy: no limit on the residual an explicit pass leaves (a run ends
# only if its values blow up).
EXPLICIT = ["coupling.scheme=explicit", "coupling.predictor=1", "coupling.explicit_max_residual=inf"]
SCHEMES = {
    "explicit": DN + EXPLICIT,
    "constant 0.5": DN + ["coupling.acceleration=constant", "coupling.omega=0.5"],
    "aitken": DN + ["coupling.acceleration=aitken", "coupling.omega=0.01"],
    "iqn-ils": DN + ["coupling.acceleration=iqn-ils", "coupling.omega=0.01"],
    "iqn-imvj": DN + ["coupling.acceleration=iqn-imvj", "coupling.omega=0.01"],
    "RN constant 1": RN + ["coupling.acceleration=constant", "coupling.omega=1.0"],
    "RN iqn-ils": RN + ["coupling.acceleration=iqn-ils", "coupling.omega=0.5"],
    "RN explicit": RN + EXPLICIT,
}


def package(scene):
    """Package the coarse scene's FMUs once (target/fmu/scenes/<stem>/), through one short run."""
    with tempfile.TemporaryDirectory() as d:
        subprocess.run(["cargo", "xtask", "run", str(scene), "--out", d, "--quiet", "--set", "time.stop=1e-5", "--set", "time.step=1e-5"],
                       cwd=ROOT, check=True, capture_output=True, text=True)


def run(scene, case):
    dt, ratio, k_s, scheme = case
    rho_s = ratio * 0.5 / 0.1
    with tempfile.TemporaryDirectory() as d:
        wall = (f'components.wall.parameters={{ h = 0.1, E = 3e6, nu = 0.3, rho_s = {rho_s!r}, "region[1].k_s" = {k_s!r}, '
                f'"inlet_ring.k_s" = {k_s!r}, "outlet_ring.k_s" = {k_s!r} }}')
        args = [MASTER, "run", str(scene), "--out", d, "--quiet", "--fmu-dir", str(ROOT / "target" / "fmu"),
                "--set", f"time.step={dt!r}", "--set", f"time.stop={dt * STEPS!r}", "--set", wall,
                "--set", f"coupling.max_iterations={MAX_ITERATIONS}", "--set", "coupling.reuse=0"]
        for s in SCHEMES[scheme]:
            args += ["--set", s]
        done = subprocess.run(args, capture_output=True, text=True)
        path = Path(d) / "summary.json"
        if not path.exists():
            raise RuntimeError(f"{case}: the master did not start (exit {done.returncode}): {done.stderr[-2000:]}")
        summary = json.loads(path.read_text())
    ok = summary["status"] == "ok"
    message = summary.get("message") or ""
    # A run that stops at the iteration limit diverged if its residual grew, else it was slow.
    outcome = "converged" if ok else ("slow" if "the residual fell" in message else "diverged")
    return {
        "dt": dt, "ratio": ratio, "k_s": k_s, "scheme": scheme, "status": outcome,
        "iterations_mean": round(summary["iterations_mean"], 2) if ok else "", "steps": summary["steps"],
        "kappa": round(kappa(dt, ratio, k_s), 3), "message": message[:200],
    }


def main(only=None):
    if only and (unknown := [s for s in only if s not in SCHEMES]):
        raise SystemExit(f"--only: unknown scheme {unknown} (schemes: {', '.join(SCHEMES)})")
    kept = [r for r in read_csv() if r["scheme"] not in only] if only else []
    with tempfile.TemporaryDirectory() as folder:
        scene = scene_with_mesh(folder, "tube-3d-supported.toml", "map", MESH)
        package(scene)
        cases = [(dt, ratio, k_s, s) for dt in DTS for ratio in RATIOS for k_s in KS for s in SCHEMES if not only or s in only]
        with ThreadPoolExecutor(max_workers=WORKERS) as pool:
            rows = []
            for k, r in enumerate(pool.map(lambda c: run(scene, c), cases)):
                rows.append(r)
                print(f"[{k + 1}/{len(cases)}] Δt {r['dt']:g}, ratio {r['ratio']:g}, k_s {r['k_s']:g}, {r['scheme']}: {r['status']} {r['iterations_mean']}", flush=True)
    order = {(dt, ratio, k_s, s): k for k, (dt, ratio, k_s, s) in enumerate((dt, ratio, k_s, s) for dt in DTS for ratio in RATIOS for k_s in KS for s in SCHEMES)}
    rows = sorted(kept + rows, key=lambda r: order[(r["dt"], r["ratio"], r["k_s"], r["scheme"])])
    DOCS.mkdir(exist_ok=True)
    with open(DOCS / "stability-3d.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    write_markdown(rows)
    write_chart(rows)
    counts = {o: sum(r["status"] == o for r in rows) for o in ("converged", "slow", "diverged")}
    print(f"{len(rows)} runs: {counts}; docs/stability-3d.{{csv,md,png}} written")


def write_markdown(rows):
    lines = [
        "# Stability map of the 3D pressure-wave tube",
        "",
        f"`cargo xtask stability --three-d`: {STEPS} steps of scenes/tube-3d-supported.toml per run on a coarse mesh",
        f"({MESH[0]} × {MESH[1]} × {MESH[2]} cells, {tube_nodes(MESH)} fluid nodes), the scene's tolerance (1e-6 relative and absolute on",
        f"the wall velocity), at most {MAX_ITERATIONS} iterations, no reuse of past steps; k_s on the wall and on both end rings.",
        "Each cell: mean iterations per step; ✗ where the run diverged (a growing residual, NaN); ≥N where the residual fell",
        "but too slowly. κ is the added-mass estimate of DESIGN.md, as in `stability-1d.md`; constant relaxation should",
        "converge for ω < 2/(1 + κ). RN: Robin–Neumann (`coupling.interface = \"robin-neumann\"`). First relaxation",
        "0.01 for the Dirichlet–Neumann accelerations (as in 1D), 0.5 for Robin–Neumann with IQN-ILS. Explicit runs",
        "(predictor 1) have no residual limit: ✗ n means the values blew up after n completed steps, 1.0 that they did not.",
        "RN explicit takes the wall's velocity ahead (docs/fsi-3d.md), so its predictor has no effect.",
        "",
    ]
    lines += tables(rows, DTS, RATIOS, KS, SCHEMES, MAX_ITERATIONS)
    (DOCS / "stability-3d.md").write_text("\n".join(lines) + "\n")


def write_chart(rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, axes = plt.subplots(1, len(DTS), figsize=(5 * len(DTS), 5.2), sharey=True)
    names = list(SCHEMES)
    for ax, dt in zip(axes, DTS):
        for r in rows:
            if r["dt"] != dt:
                continue
            y = names.index(r["scheme"]) + 0.12 * (KS.index(r["k_s"]) - 0.5)
            color = {"converged": "tab:green", "slow": "tab:orange", "diverged": "tab:red"}[r["status"]]
            filled = r["status"] == "converged"
            ax.scatter(r["kappa"], y, marker="o", s=36, c=color if filled else "none", edgecolors=color)
        # Constant relaxation with ω converges for κ < 2/ω − 1; explicit coupling below O(1).
        y = names.index("constant 0.5")
        ax.plot([3, 3], [y - 0.4, y + 0.4], color="black", lw=1.5)
        y = names.index("explicit")
        ax.plot([1, 1], [y - 0.4, y + 0.4], color="black", lw=1.5)
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_title(f"Δt = {dt:g} s")
        ax.set_xlabel("added-mass κ = ρf μmax / (ρs h + Δt²(Eh/((1−ν²)R²) + k_s))")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_yticks(range(len(names)))
    axes[0].set_yticklabels(names)
    fig.suptitle("3D pressure-wave tube: green = converged, red = diverged, orange = too slow; bars: κ < 2/ω − 1 (explicit: κ < 1)")
    fig.tight_layout()
    fig.savefig(DOCS / "stability-3d.png", dpi=110)


def read_csv():
    numbers = {"dt": float, "ratio": float, "k_s": float, "kappa": float, "steps": int}
    return [{k: numbers[k](v) if k in numbers else v for k, v in r.items()} for r in csv.DictReader(open(DOCS / "stability-3d.csv"))]


def tables_from_csv():
    """Redraw the page and the chart from docs/stability-3d.csv, without running."""
    rows = read_csv()
    write_markdown(rows)
    write_chart(rows)


if __name__ == "__main__":
    if sys.argv[1:] == ["--tables"]:
        sys.exit(tables_from_csv())
    if sys.argv[1:2] == ["--only"] and not sys.argv[2:]:
        raise SystemExit(f"--only needs the schemes to rerun (schemes: {', '.join(SCHEMES)})")
    if sys.argv[1:] and sys.argv[1] != "--only":
        raise SystemExit(f"unknown argument {sys.argv[1]!r}: give --tables, --only SCHEME ..., or nothing for the whole map")
    sys.exit(main(sys.argv[2:] if sys.argv[1:2] == ["--only"] else None))
