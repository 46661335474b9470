"""How tightly must the coupling converge? scenes/tube-3d.toml (or a scene given) on its own
mesh over its 10 ms, with each acceleration at relative tolerances 1e-3, 1e-4 and 1e-6 on the
wall velocity (the scene's absolute floor kept), against a run converged to 1e-8 with IQN-ILS
(1e-9 is out of reach: the subiterations' pressure solves stall near 1e-6 cm/s): iterations per step, the outlet
pressure's relative L2 difference from the reference, and the wave speed.

    python tolerance_study.py [scene.toml] [--set KEY=VALUE ...]

prints a Markdown table (about 7 minutes for tube-3d on 2 cores). RN: Robin–Neumann
(`coupling.interface = "robin-neumann"`), whose step starts from the wall's velocity ahead."""

import re
import sys
import tempfile
from pathlib import Path

import numpy as np

from mesh_study import wave_speed
from run_output import ROOT, read_series, run_scene

TOLERANCES = [1e-3, 1e-4, 1e-6]
RN = ["coupling.interface=robin-neumann"]
METHODS = {
    "IQN-ILS": ["coupling.acceleration=iqn-ils"],
    "IQN-IMVJ": ["coupling.acceleration=iqn-imvj"],
    "Aitken": ["coupling.acceleration=aitken", "coupling.max_iterations=200"],
    "RN constant 1": RN + ["coupling.acceleration=constant", "coupling.omega=1"],
    "RN Aitken": RN + ["coupling.acceleration=aitken"],
    "RN IQN-ILS": RN + ["coupling.acceleration=iqn-ils"],
    "RN IQN-IMVJ": RN + ["coupling.acceleration=iqn-imvj"],
}
OUTLET = "fluid.probe[5].pressure"


def with_tolerance(scene, folder, rel, absolute=None):
    """The scene with its relative convergence tolerance set to rel (and its absolute one to
    `absolute` if given), written into folder (--set cannot reach into the convergence
    array)."""
    text = re.sub(r"^relative = \S+", f"relative = {rel!r}", scene.read_text(), flags=re.M)
    if absolute is not None:
        text = re.sub(r"^absolute = \S+", f"absolute = {absolute!r}", text, flags=re.M)
    path = Path(folder) / f"{scene.stem}-tol{TOLERANCES.index(rel) if rel in TOLERANCES else 'ref'}.toml"
    path.write_text(text)
    return path


def main(args):
    scene = Path(args[0]) if args and not args[0].startswith("--") else ROOT / "scenes" / "tube-3d.toml"
    sets = [a for k, a in enumerate(args) if k > 0 and args[k - 1] == "--set"]
    with tempfile.TemporaryDirectory() as d:
        def run(label, extra, rel, absolute=None):
            # Unchecked, so that a failed run says why through its summary.
            s = run_scene(with_tolerance(scene, d, rel, absolute), Path(d) / label, 0.01, sets + extra)
            if s["status"] != "ok":
                raise SystemExit(f"{label}: {s['status']}: {s.get('message')}")
            return s, read_series(Path(d) / label)

        _, reference = run("reference", METHODS["IQN-ILS"], 1e-8, 1e-8)
        print(f"{scene.name}: reference IQN-ILS at 1e-8 (absolute 1e-8 cm/s), wave speed {wave_speed(reference):.2f} cm/s\n")
        print("| method | tolerance | iterations per step | outlet pressure, L2 against the reference | wave speed (cm/s) |")
        print("|---|---|---|---|---|")
        for method, extra in METHODS.items():
            for rel in TOLERANCES:
                s, series = run(f"{method}-{rel}", extra, rel)
                p, q = series[OUTLET], reference[OUTLET]
                diff = np.linalg.norm(p - q) / np.linalg.norm(q)
                print(f"| {method} | {rel:g} | {s['iterations_mean']:.2f} | {diff:.2e} | {wave_speed(series):.2f} |", flush=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
