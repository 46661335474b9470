"""Where coupling methods fail: the stability map of the 1D pressure-wave tube.

For each time step Δt, wall-to-fluid mass ratio ρs h/(ρf R) (set through ρs) and tissue
stiffness k_s, run scenes/tube-1d.toml for a fixed number of steps with each coupling scheme
and record whether it converged and its mean iterations per step. The added-mass estimate
of DESIGN.md (Causin, Gerbeau and Nobile 2005) is drawn on the same chart:

    κ ≈ ρf μ_max / (ρs h + Δt² (E h/((1−ν²) R²) + k_s)),   μ_max = L²/(π² R),

constant relaxation converging for ω < 2/(1 + κ), explicit coupling for κ < 1 (shape only).

Writes docs/stability-1d.csv, docs/stability-1d.md and docs/stability-1d.png.
Run with `cargo xtask stability`.
"""

import csv
import json
import math
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MASTER = os.environ.get("FSI_MASTER", str(ROOT / "target" / "release" / "master"))
DOCS = ROOT / "docs"
STEPS = 40

DTS = [1e-3, 1e-4, 1e-5]
RATIOS = [0.05, 0.24, 1.0, 10.0]  # ρs h/(ρf R); 0.24 is the tube's own (ρs = 1.2)
KS = [0.0, 1e4, 1e6, 1e7]
SCHEMES = {
    # Stability, not accuracy: no limit on the residual an explicit pass leaves.
    "explicit": ["coupling.scheme=explicit", "coupling.predictor=1", "coupling.explicit_max_residual=inf"],
    "constant 0.5": ["coupling.acceleration=constant", "coupling.omega=0.5"],
    "constant 0.1": ["coupling.acceleration=constant", "coupling.omega=0.1"],
    "constant 0.02": ["coupling.acceleration=constant", "coupling.omega=0.02"],
    "aitken": ["coupling.acceleration=aitken", "coupling.omega=0.01"],
    "iqn-ils": ["coupling.acceleration=iqn-ils", "coupling.omega=0.01"],
}
L, R, H, E, NU, RHO_F = 5.0, 0.5, 0.1, 3e6, 0.3, 1.0


def kappa(dt, ratio, k_s):
    rho_s = ratio * RHO_F * R / H
    mu_max = L * L / (math.pi ** 2 * R)
    return RHO_F * mu_max / (rho_s * H + dt * dt * (E * H / ((1 - NU * NU) * R * R) + k_s))


def run(case):
    dt, ratio, k_s, scheme = case
    rho_s = ratio * RHO_F * R / H
    with tempfile.TemporaryDirectory() as d:
        wall = f'components.wall.parameters={{ R0 = 0.5, h = 0.1, E = 3e6, nu = 0.3, rho_s = {rho_s!r}, "region[1].k_s" = {k_s!r} }}'
        args = [MASTER, "run", str(ROOT / "scenes" / "tube-1d.toml"), "--out", d, "--quiet", "--fmu-dir", str(ROOT / "target" / "fmu"),
                "--set", f"time.step={dt!r}", "--set", f"time.stop={dt * STEPS!r}", "--set", wall,
                "--set", "coupling.max_iterations=200", "--set", "coupling.reuse=0", "--set", "coupling.convergence=[{ relative = 1e-8 }]"]
        for s in SCHEMES[scheme]:
            args += ["--set", s]
        subprocess.run(args, capture_output=True, text=True)
        summary = json.loads((Path(d) / "summary.json").read_text())
    ok = summary["status"] == "ok"
    message = summary.get("message", "")
    # A run that stops at the iteration limit diverged if its residual grew, else it was slow.
    outcome = "converged" if ok else ("slow" if "the residual fell" in message else "diverged")
    return {
        "dt": dt, "ratio": ratio, "k_s": k_s, "scheme": scheme, "status": outcome,
        "iterations_mean": round(summary["iterations_mean"], 2) if ok else "", "steps": summary["steps"], "kappa": round(kappa(dt, ratio, k_s), 3),
    }


def main():
    cases = [(dt, ratio, k_s, s) for dt in DTS for ratio in RATIOS for k_s in KS for s in SCHEMES]
    with ThreadPoolExecutor(max_workers=2) as pool:
        rows = list(pool.map(run, cases))
    DOCS.mkdir(exist_ok=True)
    with open(DOCS / "stability-1d.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    write_markdown(rows)
    write_chart(rows)
    counts = {o: sum(r["status"] == o for r in rows) for o in ("converged", "slow", "diverged")}
    print(f"{len(rows)} runs: {counts}; docs/stability-1d.{{csv,md,png}} written")


def cell(r, max_iterations=200):
    if r["status"] == "diverged" and "explicit" in r["scheme"]:
        return f"✗ {r['steps']}"  # the steps it completed before its values left physics
    return {"converged": f"{r['iterations_mean']}", "slow": f"≥{max_iterations}", "diverged": "✗"}[r["status"]]


def tables(rows, dts, ratios, kss, schemes, max_iterations=200):
    """One table per Δt: a row per mass ratio and k_s, a column per scheme (also the 3D map's)."""
    lines = []
    for dt in dts:
        lines += [f"## Δt = {dt:g} s", "", "| ρs h/(ρf R) | k_s | κ | 2/(1+κ) | " + " | ".join(schemes) + " |",
                  "|---|---|---|---|" + "---|" * len(schemes)]
        for ratio in ratios:
            for k_s in kss:
                sel = {r["scheme"]: r for r in rows if r["dt"] == dt and r["ratio"] == ratio and r["k_s"] == k_s}
                k = kappa(dt, ratio, k_s)
                lines.append(f"| {ratio:g} | {k_s:g} | {k:.3g} | {2 / (1 + k):.3g} | " + " | ".join(cell(sel[s], max_iterations) for s in schemes) + " |")
        lines.append("")
    return lines


def write_markdown(rows):
    lines = [
        "# Stability map of the 1D pressure-wave tube",
        "",
        f"`cargo xtask stability` ({STEPS} steps of scenes/tube-1d.toml per run, relative tolerance 1e-8, at most 200",
        "iterations, IQN-ILS without reuse). Each cell: mean iterations per step; ✗ where the run diverged",
        "(a growing residual, NaN, a non-positive area); ≥200 where the residual fell but too slowly. κ is the added-mass estimate of",
        "DESIGN.md; constant relaxation should converge for ω < 2/(1 + κ). Explicit runs (predictor 1) have no residual limit:",
        "✗ n means their values left physics after n completed steps, 1.0 that they lasted the 40.",
        "",
    ]
    lines += tables(rows, DTS, RATIOS, KS, SCHEMES)
    (DOCS / "stability-1d.md").write_text("\n".join(lines) + "\n")


def write_chart(rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(DTS), figsize=(5 * len(DTS), 4.8), sharey=True)
    markers = {"explicit": "x", "constant 0.5": "s", "constant 0.1": "D", "constant 0.02": "v", "aitken": "^", "iqn-ils": "o"}
    omegas = {"constant 0.5": 0.5, "constant 0.1": 0.1, "constant 0.02": 0.02}
    for ax, dt in zip(axes, DTS):
        for r in rows:
            if r["dt"] != dt:
                continue
            k = kappa(dt, r["ratio"], r["k_s"])
            x = k
            y = list(SCHEMES).index(r["scheme"])
            color = {"converged": "tab:green", "slow": "tab:orange", "diverged": "tab:red"}[r["status"]]
            filled = r["status"] == "converged"
            ax.scatter(x, y + 0.08 * KS.index(r["k_s"]) - 0.12, marker=markers[r["scheme"]], s=36,
                       c=color if filled or markers[r["scheme"]] == "x" else "none", edgecolors=color)
        # The added-mass bound: constant relaxation with ω converges for κ < 2/ω − 1;
        # explicit coupling for κ below O(1).
        for name, w in omegas.items():
            y = list(SCHEMES).index(name)
            ax.plot([2 / w - 1] * 2, [y - 0.4, y + 0.4], color="black", lw=1.5)
        ax.plot([1, 1], [-0.4, 0.4], color="black", lw=1.5)
        ax.set_xscale("log")
        ax.set_title(f"Δt = {dt:g} s")
        ax.set_xlabel("added-mass κ = ρf μmax / (ρs h + Δt²(Eh/((1−ν²)R²) + k_s))")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_yticks(range(len(SCHEMES)))
    axes[0].set_yticklabels(list(SCHEMES))
    fig.suptitle("1D pressure-wave tube: green = converged, red = diverged, orange = too slow; bars: κ < 2/ω − 1 (explicit: κ < 1)")
    fig.tight_layout()
    fig.savefig(DOCS / "stability-1d.png", dpi=110)


if __name__ == "__main__":
    sys.exit(main())
