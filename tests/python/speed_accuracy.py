"""Speed against accuracy on the pressure-wave tube: each fidelity (1D; 3D coarse, medium,
fine) and coupling scheme, its error against the finest 3D run (outlet pressure and flow
waveforms, wall displacement at mid-length) against its wall time.

    python speed_accuracy.py OUT_DIR

writes OUT_DIR/speed-accuracy.md and OUT_DIR/speed-accuracy.png. `cargo xtask chart` runs it
into docs/. The aorta is not in it yet (docs/aorta.md says why)."""

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from bench_fsi_3d import MESHES, scene_with_mesh  # noqa: E402
from run_output import ROOT, read_series, run_scene  # noqa: E402

STOP = 0.01
QUANTITIES = {"outlet pressure": "fluid.probe[5].pressure", "outlet flow": "fluid.outlet.flow", "wall displacement at L/2": "wall.probe[3].displacement"}
SCHEMES = {"serial IQN-ILS": [], "serial Aitken": ["coupling.acceleration=aitken"], "parallel IQN-ILS": ["coupling.mode=parallel"]}


def run(scene, sets, out):
    summary = run_scene(scene, out, STOP, sets, check=True)
    return read_series(out), summary


def error(series, reference, column):
    """Relative L2 error over the reference's times (the 1D run is interpolated onto them)."""
    t = reference["time"]
    x = np.interp(t, series["time"], series[column])
    y = reference[column]
    return np.sqrt(np.mean((x - y) ** 2) / np.mean(y**2))


def main(out_dir, meshes=MESHES):
    """The chart over `meshes` (label → resolution, coarsest first; the last is the reference)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cases = []  # (fidelity, scheme, series, summary)
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        series, summary = run(ROOT / "scenes" / "tube-1d.toml", [], folder / "1d")
        cases.append(("1D", "serial IQN-ILS", series, summary))
        finest = list(meshes)[-1]
        for label, mesh in meshes.items():
            fidelity = "3D " + label.split()[0]
            scene = scene_with_mesh(folder, label, mesh)
            schemes = SCHEMES if label != finest else {"serial IQN-ILS": []}
            for scheme, sets in schemes.items():
                series, summary = run(scene, sets, folder / f"{fidelity}-{scheme}".replace(" ", "-"))
                cases.append((fidelity, scheme, series, summary))
                print(f"{fidelity}, {scheme}: {summary['status']}, {summary['wall_time_s']:.1f} s", flush=True)
    reference = cases[-1][2]
    resolution = " × ".join(str(n) for n in meshes[finest])
    lines = ["# Speed against accuracy: the pressure-wave tube", "",
             f"Errors: relative L2 over the first {STOP * 1e3:.0f} ms against the finest 3D run ({resolution}, serial IQN-ILS); "
             "wall time of the whole run on this 2-core machine, one run each. Regenerate with `cargo xtask chart`.", "",
             "| fidelity | scheme | status | wall time (s) | " + " | ".join(QUANTITIES) + " |", "|---|---|---|---|" + "---|" * len(QUANTITIES)]
    points = []
    for fidelity, scheme, series, summary in cases:
        ok = summary["status"] == "ok"
        errors = [error(series, reference, c) if ok else float("nan") for c in QUANTITIES.values()]
        points.append((fidelity, scheme, summary["wall_time_s"], errors, ok))
        lines.append(f"| {fidelity} | {scheme} | {summary['status']} | {summary['wall_time_s']:.2f} | " + " | ".join(f"{e:.2e}" for e in errors) + " |")
    (out_dir / "speed-accuracy.md").write_text("\n".join(lines) + "\n")

    fig, axes = plt.subplots(1, len(QUANTITIES), figsize=(15, 4.2))
    markers = {"serial IQN-ILS": "o", "serial Aitken": "s", "parallel IQN-ILS": "^"}
    colors = {"1D": "C3"} | {"3D " + label.split()[0]: f"C{k}" for k, label in enumerate(meshes)}
    for k, (name, ax) in enumerate(zip(QUANTITIES, axes)):
        for fidelity, scheme, seconds, errors, ok in points:
            if ok and errors[k] > 0:
                ax.loglog(seconds, errors[k], markers[scheme], color=colors[fidelity], label=f"{fidelity}, {scheme}")
        ax.set_title(name)
        ax.set_xlabel("wall time (s)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("relative L2 error against the finest 3D")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / "speed-accuracy.png", dpi=100)
    print(f"wrote {out_dir / 'speed-accuracy.md'} and {out_dir / 'speed-accuracy.png'}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
