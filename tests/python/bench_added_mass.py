"""Benchmark: coupling in the added-mass regime. The 3D pressure-wave tube (scenes/tube-3d.toml,
its first 3 ms, serial IQN-ILS, tolerance 1e-6) with the wall's density lowered, so that
ρf μ_max/(ρs h) grows from 42 to 5000 (the fluid is semi-implicit: an iteration is a pressure
solve): iterations per step, status and time per step. Run with `cargo xtask bench
--added-mass`; the table goes to stdout (docs/fsi-3d.md)."""

import sys
import tempfile
from pathlib import Path

from run_output import run_scene

ROOT = Path(__file__).resolve().parents[2]
DENSITIES = [1.2, 0.3, 0.1, 0.03, 0.01]


def main():
    print("| ρs (g/cm³) | ρf μ_max/(ρs h) | status | iterations per step | s per step |")
    print("|---|---|---|---|---|")
    mu_max = 5.0**2 / (3.14159265**2 * 0.5)
    with tempfile.TemporaryDirectory() as folder:
        for rho_s in DENSITIES:
            out = Path(folder) / f"run-{rho_s}"
            s = run_scene(ROOT / "scenes" / "tube-3d.toml", out, 0.003, [f"components.wall.parameters.rho_s={rho_s}", "coupling.max_iterations=200"])
            steps = max(s["steps"], 1)
            print(f"| {rho_s} | {1.0 * mu_max / (rho_s * 0.1):.0f} | {s['status']} | {s['iterations_mean']:.2f} | {s['wall_time_s'] / steps:.3f} |", flush=True)


if __name__ == "__main__":
    sys.exit(main())
