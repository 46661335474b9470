"""Time-step study of the pressure-wave tube under the raised-cosine pulse (the mesh study's
tube-smooth, scenes/tube-3d.toml over 10 ms) on one mesh, (around, rings, along) = (4r, r, 10r):

    python time_step_study.py R DT,DT,... [--set KEY=VALUE ...]

runs each Δt (finest last) with the `--set`s and prints, per run, its wall time, coupling
iterations and wave speed, then the outlet pressure's relative L2 change (from t = 0, on the
1e-4 s grid) between successive Δt and against the finest. Example, the numbers in
docs/fluid-3d.md:

    python tests/python/time_step_study.py 5 1e-4,5e-5,2.5e-5,1.25e-5
"""

import argparse
import tempfile
from pathlib import Path

import numpy as np

from mesh_study import change_l2, wave_speed
from run_output import read_series, run_scene, scene_with_mesh

OUTLET = "fluid.probe[5].pressure"
STOP = 0.01


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("r", type=int, help="mesh level: (4r, r, 10r) cells around, in the radius and along")
    parser.add_argument("steps", help="time steps in seconds, comma-separated, finest last")
    parser.add_argument("--set", action="append", default=[], dest="sets", metavar="KEY=VALUE", help="a scene override for every run")
    args = parser.parse_args()
    steps = [float(s) for s in args.steps.split(",")]
    grid = np.linspace(0.0, STOP, 101)
    outlet = []
    with tempfile.TemporaryDirectory() as folder:
        scene = scene_with_mesh(folder, "tube-3d.toml", f"dt{args.r}", (4 * args.r, args.r, 10 * args.r))
        for dt in steps:
            out = Path(folder) / f"dt-{dt:g}"
            s = run_scene(scene, out, STOP, ["components.inlet.parameters.shape=1", f"time.step={dt}"] + args.sets)
            if s["status"] != "ok":
                raise SystemExit(f"Δt = {dt:g}: {s['status']}: {s.get('message')}")
            series = read_series(out)
            outlet.append(np.interp(grid, series["time"], series[OUTLET]))
            print(f"Δt = {dt:g}: {s['wall_time_s']:.1f} s, {s['iterations_mean']:.2f} iterations per step, wave speed {wave_speed(series):.2f} cm/s", flush=True)
    for k in range(len(steps) - 1):
        print(f"outlet pressure, Δt = {steps[k]:g} against {steps[k + 1]:g}: {100 * change_l2(outlet[k], outlet[k + 1]):.2f}%, "
              f"against {steps[-1]:g}: {100 * change_l2(outlet[k], outlet[-1]):.2f}%")


if __name__ == "__main__":
    main()
