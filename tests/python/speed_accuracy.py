"""Speed against accuracy on the pressure-wave tube and on the thoracic aorta: each fidelity
(1D; 3D coarse, medium, fine) and coupling scheme, its error against a reference (outlet
pressure and flow waveforms, wall displacement) against its wall time. The references are the
finest runs of the mesh studies (docs/mesh-study.json, `cargo xtask bench --mesh-study`; 198k
and 111k fluid nodes); a geometry without one (the tests') is compared with its own finest
mesh.

    python speed_accuracy.py OUT_DIR [tube|aorta ...]
    python speed_accuracy.py OUT_DIR --replot

writes OUT_DIR/speed-accuracy.md, .png and .json (the data; both geometries unless named);
--replot redraws the table and plot from the .json. `cargo xtask chart` runs it into docs/."""

import json
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from bench_fsi_3d import MESHES  # noqa: E402
from run_output import ROOT, read_series, run_scene, scene_with_mesh  # noqa: E402

SCHEMES = {"serial IQN-ILS": [], "serial Aitken": ["coupling.acceleration=aitken"], "parallel IQN-ILS": ["coupling.mode=parallel"]}
MESH_STUDY = ROOT / "docs" / "mesh-study.json"
# The aorta's wall displacement is the ring mean at 18.7 cm (descending aorta), where 1D has its
# one radial displacement: twelve probes around the ring.
RING_ANGLES = [30.0 * k for k in range(12)]


def column(name):
    return lambda s: s[name]


def ring_mean(s):
    return np.mean([s[f"wall.probe[{k + 1}].displacement"] for k in range(len(RING_ANGLES))], axis=0)


@dataclass
class Geometry:
    """One chart row: the 1D and 3D scenes, the meshes (coarsest first), the time window, extra
    `--set`s for the 3D runs, per quantity how to read it from a 1D and from a 3D run, and the
    mesh study whose finest run is the reference (None: the finest mesh here, serial IQN-ILS)."""

    title: str
    scene_1d: str
    scene_3d: str
    meshes: dict
    stop: float
    sets_3d: list
    quantities: dict  # name → (1D reader, 3D reader)
    reference: object = None


TUBE = Geometry(
    "the pressure-wave tube", "tube-1d.toml", "tube-3d.toml", MESHES, 0.01, [],
    {
        "outlet pressure": (column("fluid.probe[5].pressure"), column("fluid.probe[5].pressure")),
        "outlet flow": (column("fluid.outlet.flow"), column("fluid.outlet.flow")),
        "wall displacement at L/2": (column("wall.probe[3].displacement"), column("wall.probe[3].displacement")),
    },
    "tube",
)

# The aorta scenes' step (1000 per cycle of 60/67 s); the master refuses a stop time that is
# not a whole number of steps, so windows are counted in steps (279: 0.2499 s, as run before).
AORTA_STEP = 60.0 / 67.0 / 1000.0

AORTA = Geometry(
    "the thoracic aorta (with support)", "aorta-1d.toml", "aorta-ports.toml",
    {"coarse (the CI mesh)": (12, 3, 48), "medium": (16, 4, 64), "fine": (20, 5, 80)}, 279 * AORTA_STEP,
    ["components.wall.config.probes=[18.7]", f"components.wall.config.probe_angles={RING_ANGLES}",
     'output.variables=["outlet4.pressure", "fluid.port1.flow", "fluid.outlet.flow"' + "".join(f', "wall.probe[{k + 1}].displacement"' for k in range(len(RING_ANGLES))) + "]"],
    {
        "descending outlet pressure": (column("outlet4.pressure"), column("outlet4.pressure")),
        "brachiocephalic flow": (column("junction1.branch.flow"), column("fluid.port1.flow")),
        "descending outlet flow": (column("fluid4.outlet.flow"), column("fluid.outlet.flow")),
        "wall displacement, ring mean at 18.7 cm": (column("wall4.probe[2].displacement"), ring_mean),
    },
    "aorta",
)

GEOMETRIES = {"tube": TUBE, "aorta": AORTA}


def error(x, y):
    """Relative L2 error of x's change from t = 0 against the reference y's, both at the
    reference's times: the change, since the aorta's pressure sits on 77 mmHg."""
    x, y = x - x[0], y - y[0]
    return np.sqrt(np.mean((x - y) ** 2) / np.mean(y**2))


def run_cases(g, folder):
    """Every (fidelity, scheme) of a geometry, 1D first, then the 3D meshes coarse to fine:
    [(fidelity, scheme, (series, 0 for a 1D run or 1 for a 3D one), summary)]."""
    models = [("1D", ROOT / "scenes" / g.scene_1d, [], 0)]
    scenes = {label: scene_with_mesh(folder, g.scene_3d, label, mesh) for label, mesh in g.meshes.items()}
    models += [("3D " + label.split()[0], scenes[label], g.sets_3d, 1) for label in g.meshes]
    cases = []
    for fidelity, scene, extra, dim in models:
        for scheme, sets in SCHEMES.items():
            out = folder / f"{fidelity}-{scheme}".replace(" ", "-")
            summary = run_scene(scene, out, g.stop, extra + sets)
            cases.append((fidelity, scheme, (read_series(out), dim), summary))
            print(f"{g.title}, {fidelity}, {scheme}: {summary['status']}, {summary['wall_time_s']:.2f} s", flush=True)
    return cases


def chart_rows(g, cases):
    """The geometry's chart data: its title, quantities, reference and per case the fidelity,
    scheme, status, wall time, iterations per step and errors (None where the run failed)."""
    if g.reference is None:
        finest = len(g.meshes) * len(SCHEMES)  # after 1D and the coarser meshes: the finest, serial IQN-ILS
        series = cases[finest][2][0]
        t, ref = series["time"], [read[1](series) for read in g.quantities.values()]
        resolution = " × ".join(str(n) for n in list(g.meshes.values())[-1])
        reference = {"label": f"the finest 3D run ({resolution}, serial IQN-ILS)", "wall_time_s": cases[finest][3]["wall_time_s"]}
    else:
        study = json.loads(MESH_STUDY.read_text())[g.reference][-1]
        t, ref = np.array(study["time"]), [np.array(study["series"][name]) for name in g.quantities]
        if t[-1] < g.stop * (1 - 1e-9):
            raise SystemExit(f"the mesh study's {g.reference} runs end at {t[-1]:.6g} s, before the chart's {g.stop:.6g} s: "
                             "rerun `cargo xtask bench --mesh-study` with the chart's window")
        keep = t <= g.stop * (1 + 1e-9)  # the chart's window, if the study ran longer
        t, ref = t[keep], [y[keep] for y in ref]
        mesh = " × ".join(str(n) for n in study["mesh"])
        reference = {"label": f"the mesh study's finest run ({mesh}, {study['nodes']} fluid nodes, serial IQN-ILS; docs/mesh-study.md)",
                     "wall_time_s": study["wall_time_s"]}
    points = []
    for fidelity, scheme, (series, dim), summary in cases:
        ok = summary["status"] == "ok"
        errors = [error(np.interp(t, series["time"], read[dim](series)), y) if ok else None for read, y in zip(g.quantities.values(), ref)]
        points.append({"fidelity": fidelity, "scheme": scheme, "status": summary["status"], "wall_time_s": summary["wall_time_s"],
                       "iterations_per_step": summary["iterations_mean"], "errors": errors})
    return {"title": g.title, "stop": g.stop, "reference": reference, "quantities": list(g.quantities), "points": points}


def table(row):
    lines = [f"## {row['title'][0].upper() + row['title'][1:]}", "",
             f"Errors: relative L2 of the change from t = 0 over the first {row['stop'] * 1e3:.0f} ms against {row['reference']['label']}, "
             f"which took {row['reference']['wall_time_s']:.0f} s; wall time of the whole run on this 2-core machine, one run each.", "",
             "| fidelity | scheme | status | wall time (s) | iterations per step | " + " | ".join(row["quantities"]) + " |",
             "|---|---|---|---|---|" + "---|" * len(row["quantities"])]
    for p in row["points"]:
        errors = " | ".join("–" if e is None else f"{e:.2e}" for e in p["errors"])
        lines.append(f"| {p['fidelity']} | {p['scheme']} | {p['status']} | {p['wall_time_s']:.2f} | {p['iterations_per_step']:.2f} | {errors} |")
    return lines + [""]


def plot(rows, path):
    """One row of panels per geometry: error against wall time, a marker per scheme, a colour
    per mesh; the reference's wall time is a vertical line, runs with no error (the reference
    itself) are dotted lines, runs that failed are listed."""
    width = max(len(row["quantities"]) for row in rows)
    fig, axes = plt.subplots(len(rows), width, figsize=(4 * width, 4.2 * len(rows)), squeeze=False)
    markers = {"serial IQN-ILS": "o", "serial Aitken": "s", "parallel IQN-ILS": "^"}
    for r, row in enumerate(rows):
        meshes = list(dict.fromkeys(p["fidelity"] for p in row["points"]))
        colors = {f: f"C{3 if f == '1D' else k - 1}" for k, f in enumerate(meshes)}
        failed = [f"{p['fidelity']}, {p['scheme']}: {p['status']}" for p in row["points"] if p["status"] != "ok"]
        for k in range(width):
            ax = axes[r, k]
            if k >= len(row["quantities"]):
                ax.axis("off")
                continue
            ax.axvline(row["reference"]["wall_time_s"], color="0.3", label="the reference's wall time")
            for p in row["points"]:
                if p["status"] != "ok":
                    continue
                color = colors[p["fidelity"]]
                label = f"{p['fidelity']}, {p['scheme']}"
                if p["errors"][k] == 0:
                    ax.axvline(p["wall_time_s"], ls=":", color=color, label=label + " (no error: the reference)")
                else:
                    ax.loglog(p["wall_time_s"], p["errors"][k], markers[p["scheme"]], color=color, label=label)
            ax.set_xscale("log")
            ax.set_title(f"{row['title'].split('(')[0].strip()}:\n{row['quantities'][k]}", fontsize=9)
            ax.set_xlabel("wall time (s)")
            ax.grid(True, which="both", alpha=0.3)
        axes[r, 0].set_ylabel("relative L2 error against the reference")
        axes[r, 0].legend(fontsize=5)
        if failed:
            axes[r, 0].text(0.02, 0.02, "not shown:\n" + "\n".join(failed), transform=axes[r, 0].transAxes, fontsize=6, va="bottom")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def write(rows, out_dir):
    lines = ["# Speed against accuracy", "",
             "Regenerate with `cargo xtask chart` (the runs, about 12 minutes, after `cargo xtask bench --mesh-study`, whose finest runs are the references); redraw the plot from `speed-accuracy.json` with "
             "`python tests/python/speed_accuracy.py docs --replot`. `docs/choosing-a-model.md` reads it.", ""]
    for row in rows:
        lines += table(row)
    (out_dir / "speed-accuracy.md").write_text("\n".join(lines))
    plot(rows, out_dir / "speed-accuracy.png")
    print(f"wrote {out_dir / 'speed-accuracy.md'}, {out_dir / 'speed-accuracy.png'} and {out_dir / 'speed-accuracy.json'}")


def main(out_dir, geometries=GEOMETRIES):
    """The chart over `geometries` (name → Geometry): runs every case, then writes the table,
    the plot and the data (speed-accuracy.json) into out_dir."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for name, g in geometries.items():
            (Path(folder) / name).mkdir()
            rows.append(chart_rows(g, run_cases(g, Path(folder) / name)))
    (out_dir / "speed-accuracy.json").write_text(json.dumps(rows, indent=1))
    write(rows, out_dir)


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[1:] == ["--replot"]:
        write(json.loads((Path(args[0]) / "speed-accuracy.json").read_text()), Path(args[0]))
    elif not args or any(a not in GEOMETRIES for a in args[1:]):
        sys.exit(__doc__)
    else:
        main(args[0], {a: GEOMETRIES[a] for a in args[1:]} or GEOMETRIES)
