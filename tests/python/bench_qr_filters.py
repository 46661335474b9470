"""Benchmark: the QR filters of IQN-ILS and IQN-IMVJ (`coupling.filter_type`, `coupling.filter`)
on the scenes the accelerations are measured on: iterations per step and the distance of
the answer from the default filter's (QR3, 1e-3). Run with `cargo xtask bench --qr-filters`;
the table goes to stdout (docs/master.md#qr-filters)."""

import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np

from run_output import read_series, run_scene

ROOT = Path(__file__).resolve().parents[2]
# (scene, stop, the column compared)
SCENES = [
    ("elastic-tube-1d.toml", None, "fluid.probe[3].pressure"),
    ("tube-1d.toml", None, "fluid.probe[3].pressure"),
    ("tube-3d.toml", 0.01, "fluid.probe[5].pressure"),
]
FILTERS = [("qr3", 1e-3), ("qr3", 1e-2), ("qr2", 1e-3), ("qr2", 1e-2), ("qr1", 1e-6), ("qr1", 1e-5)]
ACCELERATIONS = ["iqn-ils", "iqn-imvj"]


def stop_of(scene):
    return tomllib.loads((ROOT / "scenes" / scene).read_text())["time"]["stop"]


def main():
    print("| scene | acceleration | filter | status | iterations per step | max relative difference from QR3 1e-3 | wall time (s) |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for scene, stop, column in SCENES:
            stop = stop or stop_of(scene)
            for acceleration in ACCELERATIONS:
                reference = None
                for kind, limit in FILTERS:
                    out = Path(folder) / f"{scene}-{acceleration}-{kind}-{limit}"
                    s = run_scene(ROOT / "scenes" / scene, out, stop, [f"coupling.acceleration={acceleration}", f"coupling.filter_type={kind}", f"coupling.filter={limit}"])
                    series = read_series(out) if s["status"] == "ok" else None
                    if reference is None:
                        reference = series
                    difference = ""
                    if series is not None and reference is not None:
                        a, b = series[column], reference[column]
                        difference = f"{np.max(np.abs(a - b)) / np.max(np.abs(b)):.1e}"
                    print(f"| {scene[:-5]} | {acceleration} | {kind} {limit:g} | {s['status']} | {s['iterations_mean']:.2f} | {difference} | {s['wall_time_s']:.2f} |", flush=True)


if __name__ == "__main__":
    sys.exit(main())
