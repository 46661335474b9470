"""Benchmark: wall time of scenes/tube-1d.toml (400 steps) for each coupling scheme, and
the time the master spends outside the components. Run with `cargo xtask bench`."""

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MASTER = os.environ.get("FSI_MASTER", str(ROOT / "target" / "release" / "master"))

SCHEMES = {
    "iqn-ils, reuse 8 (the scene's)": [],
    "iqn-ils, no reuse": ["coupling.reuse=0"],
    "iqn-ils, parallel (Jacobi)": ["coupling.mode=parallel"],
    "aitken": ["coupling.acceleration=aitken"],
    "constant, omega 0.01": ["coupling.acceleration=constant", "coupling.omega=0.01", "coupling.max_iterations=2000"],
    "explicit (predictor 1)": ["coupling.scheme=explicit", "coupling.predictor=1"],
}


def main():
    print("| scheme | status | iterations per step | wall time (s) | in components (s) | in the master (s) |")
    print("|---|---|---|---|---|---|")
    for name, sets in SCHEMES.items():
        best = None
        for _ in range(3):
            with tempfile.TemporaryDirectory() as d:
                args = [MASTER, "run", str(ROOT / "scenes" / "tube-1d.toml"), "--out", d, "--quiet", "--fmu-dir", str(ROOT / "target" / "fmu")]
                for s in sets:
                    args += ["--set", s]
                subprocess.run(args, capture_output=True)
                s = json.loads((Path(d) / "summary.json").read_text())
            if best is None or s["wall_time_s"] < best["wall_time_s"]:
                best = s
        comp = sum(c["seconds"] for c in best["time_in_components_s"])
        print(f"| {name} | {best['status']} (step {best['steps']}) | {best['iterations_mean']:.2f} | {best['wall_time_s']:.3f} | {comp:.3f} | {best['time_in_master_s']:.3f} |")


if __name__ == "__main__":
    sys.exit(main())
