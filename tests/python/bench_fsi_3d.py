"""Benchmark: the 3D pressure-wave tube (scenes/tube-3d.toml, its first 3 ms: 30 steps of
1e-4 s) on three meshes, serial and parallel, IQN-ILS and Aitken: time per step in the fluid,
the wall and the master, and iterations per step. Run with `cargo xtask bench --fsi-3d`; the
table goes to stdout (docs/fsi-3d.md quotes it)."""

import sys
import tempfile

from run_output import run_scene, scene_with_mesh, tube_nodes

# (around, rings, along) of the scene's tube geometry.
MESHES = {"coarse": (12, 3, 20), "medium (the scene's)": (16, 4, 40), "fine": (20, 5, 50)}
SCHEMES = {
    "serial, IQN-ILS": [],
    "parallel, IQN-ILS": ["coupling.mode=parallel"],
    "serial, Aitken": ["coupling.acceleration=aitken"],
    "parallel, Aitken": ["coupling.mode=parallel", "coupling.acceleration=aitken"],
}


def run(scene, sets):
    with tempfile.TemporaryDirectory() as out:
        return run_scene(scene, out, 0.003, sets)


def main():
    print("| mesh (fluid nodes) | scheme | status | iterations per step | fluid (s/step) | wall (s/step) | master (s/step) | total (s/step) |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for label, mesh in MESHES.items():
            nodes = tube_nodes(mesh)
            scene = scene_with_mesh(folder, "tube-3d.toml", label, mesh)
            for name, sets in SCHEMES.items():
                s = run(scene, sets)
                steps = max(s["steps"], 1)
                part = {c["name"]: c["seconds"] / steps for c in s["time_in_components_s"]}
                print(
                    f"| {label} ({nodes}) | {name} | {s['status']} | {s['iterations_mean']:.2f} | {part.get('fluid', 0):.3f} | "
                    f"{part.get('wall', 0):.4f} | {s['time_in_master_s'] / steps:.4f} | {s['wall_time_s'] / steps:.3f} |",
                    flush=True,
                )


if __name__ == "__main__":
    sys.exit(main())
