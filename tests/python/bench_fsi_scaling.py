"""Benchmark: the coupled 3D pressure-wave tube (scenes/tube-3d.toml: the projection fluid and
the membrane wall, serial IQN-ILS, tolerance 1e-6) on tubes refined in all three directions,
(around, rings, along) = (4r, r, 10r), for the first 1 ms (10 steps of 1e-4 s, the pulse
entering): time per coupled step with all its iterations (the time loop's, set-up apart), by
component, the iterations, the set-up, and the peak resident memory of the whole run (GNU time's maximum RSS over the master process
tree). Run with `cargo xtask bench --fsi-scaling`; the table goes to stdout (docs/fluid-3d.md).

    python bench_fsi_scaling.py [--levels R ...] [--set KEY=VALUE ...] [--master BIN --fmu-dir DIR]

runs only the levels given, each with the overrides (`--set coupling.interface=robin-neumann`),
and with another build's master and FMUs (packaged before) if given."""

import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

from run_output import ROOT, scene_with_mesh, tube_nodes

LEVELS = [5, 7, 9, 11, 14]


def run(scene, out, sets, master=None, fmu_dir=None):
    """Package and run the scene (or, with `master` and `fmu_dir`, run that binary on FMUs
    packaged before); its summary and the peak RSS (MB) of the run."""
    if master:
        args = ["/usr/bin/time", "-f", "%M", master, "run", str(scene), "--fmu-dir", str(fmu_dir), "--overwrite", "--out", str(out), "--quiet", "--set", "time.stop=0.001"]
    else:
        args = ["/usr/bin/time", "-f", "%M", "cargo", "xtask", "run", str(scene), "--out", str(out), "--quiet", "--set", "time.stop=0.001"]
    for s in sets:
        args += ["--set", s]
    done = subprocess.run(args, capture_output=True, cwd=ROOT, text=True)
    rss = float(done.stderr.strip().splitlines()[-1]) / 1024.0
    return json.loads((Path(out) / "summary.json").read_text()), rss


def main(argv):
    parser = argparse.ArgumentParser(description="The coupled 3D tube's step time and memory by mesh level.")
    parser.add_argument("--levels", type=int, nargs="+", default=LEVELS, help=f"refinement levels r (default {LEVELS})")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="an override for every run")
    parser.add_argument("--master", help="a master binary to run instead of packaging (with --fmu-dir): to compare two builds")
    parser.add_argument("--fmu-dir", help="the FMUs for --master, the scenes tube-3d-r<R> packaged in it")
    args = parser.parse_args(argv)
    if bool(args.master) != bool(args.fmu_dir):
        parser.error("--master and --fmu-dir go together")
    sets, levels = args.set, sorted(set(args.levels))
    if sets:
        print(f"overrides: {' '.join(sets)}\n")
    # Per step: the time loop's share only (`loop_time_s`, `loop_seconds`); instantiation, meshing
    # and the components' set-up are the set-up column.
    print("| r | fluid nodes | status | iterations per step | fluid (s/step) | wall (s/step) | master (s/step) | coupled step (s) | set-up (s) | peak RSS (MB) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    points = []
    with tempfile.TemporaryDirectory() as folder:
        for r in levels:
            mesh = (4 * r, r, 10 * r)
            nodes = tube_nodes(mesh)
            scene = scene_with_mesh(folder, "tube-3d.toml", f"r{r}", mesh)
            s, rss = run(scene, Path(folder) / f"run-{r}", sets, args.master, args.fmu_dir)
            steps = max(s["steps"], 1)
            # A master before loop_time_s (commit c664342) gives whole-run times only: its rows
            # then include the set-up, and the set-up column reads 0.
            part = {c["name"]: c.get("loop_seconds", c["seconds"]) / steps for c in s["time_in_components_s"]}
            s.setdefault("loop_time_s", s["wall_time_s"])
            total = s["loop_time_s"] / steps
            master = total - sum(part.values())
            print(
                f"| {r} | {nodes} | {s['status']} | {s['iterations_mean']:.2f} | {part.get('fluid', 0):.4f} | "
                f"{part.get('wall', 0):.4f} | {master:.4f} | {total:.4f} | {s['wall_time_s'] - s['loop_time_s']:.1f} | {rss:.0f} |",
                flush=True,
            )
            if 4000 <= nodes <= 120000:
                points.append((math.log(nodes), math.log(total)))
    n = len(points)
    if n < 2:
        print("\n(the cost exponent needs two levels with 4k to 120k fluid nodes)")
        return
    mx, my = sum(p[0] for p in points) / n, sum(p[1] for p in points) / n
    slope = sum((p[0] - mx) * (p[1] - my) for p in points) / sum((p[0] - mx) ** 2 for p in points)
    print(f"\ncost exponent of a coupled step, 5k to 110k fluid nodes (log-log least squares): {slope:.2f}")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
