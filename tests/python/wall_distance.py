"""The seed's measure of a model against image contours (Figs. 7 and 10), per wall region and
over time: the distance from each node of a run's deformed wall to a reference wall surface.

The run is the wall's snapshot series (`<run dir>/wall/wall.pvd`: the undeformed nodes, the
`displacement` point field and the `region` cell field, 1-based, 0 outside every region). The
reference is a series of surfaces at the same times, in VTU files listed in a `.pvd`: another
run's wall snapshots (deformed by their own displacement), or surfaces given already deformed
(no displacement field), such as segmented contours. Per snapshot and region:

- L∞: the largest distance of a region's node to the reference surface (cm);
- L2: the root mean square of those distances weighted by the nodes' area shares (a third of
  each of the region's triangles), so over the region's area (cm).

The distance to a surface is to its nearest triangle (the exact closest point of a triangle,
Ericson, Real-Time Collision Detection, 5.1.5), among the triangles around the surface's 8
nodes nearest to the point: exact wherever the surface's cells are small against its
curvature radius, as a vessel's are.

Region names come from the run's scene.toml (the regions of its geometry), else "region k".

Usage: python tests/python/wall_distance.py RUN_DIR REFERENCE.pvd [--out DIR]
(RUN_DIR may also be the run's wall .pvd). Writes DIR/wall-distance.csv, .md and .png
(DIR: the run directory)."""

import argparse
import math
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

NEAREST = 8  # surface nodes whose triangles are searched for each point


def closest_on_triangles(p, a, b, c):
    """The closest points to p (n×3) on the triangles (a, b, c) (each n×3), row by row."""
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = np.einsum("ij,ij->i", ab, ap), np.einsum("ij,ij->i", ac, ap)
    bp = p - b
    d3, d4 = np.einsum("ij,ij->i", ab, bp), np.einsum("ij,ij->i", ac, bp)
    cp = p - c
    d5, d6 = np.einsum("ij,ij->i", ab, cp), np.einsum("ij,ij->i", ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denominator = va + vb + vc
        v, w = vb / denominator, vc / denominator
        out = a + ab * v[:, None] + ac * w[:, None]  # inside the face
        # The seven Voronoi regions outside the face, from the cheapest tests up (Ericson).
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
    cases = [
        ((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0), lambda: b + (c - b) * t_bc[:, None]),
        ((vb <= 0) & (d2 >= 0) & (d6 <= 0), lambda: a + ac * t_ac[:, None]),
        ((d6 >= 0) & (d5 <= d6), lambda: c),
        ((vc <= 0) & (d1 >= 0) & (d3 <= 0), lambda: a + ab * t_ab[:, None]),
        ((d3 >= 0) & (d4 <= d3), lambda: b),
        ((d1 <= 0) & (d2 <= 0), lambda: a),
    ]
    # Ericson returns early in the order A, B, AB, C, AC, BC: here the later case overrides.
    for mask, point in cases:
        if mask.any():
            out[mask] = point()[mask]
    return out


def distance_to_surface(points, nodes, triangles):
    """Each point's distance to the surface of `triangles` over `nodes`."""
    around = [[] for _ in range(len(nodes))]
    for t, tri in enumerate(triangles):
        for i in tri:
            around[i].append(t)
    best = np.full(len(points), np.inf)
    for start in range(0, len(points), 256):
        chunk = points[start:start + 256]
        d2 = ((chunk[:, None, :] - nodes[None, :, :]) ** 2).sum(axis=2)
        nearest = np.argpartition(d2, min(NEAREST, len(nodes) - 1), axis=1)[:, :NEAREST]
        rows, candidates = [], []
        for k, near in enumerate(nearest):
            tris = sorted({t for i in near for t in around[i]})
            rows.extend([k] * len(tris))
            candidates.extend(tris)
        rows, candidates = np.array(rows), np.array(candidates)
        tri = triangles[candidates]
        q = closest_on_triangles(chunk[rows], nodes[tri[:, 0]], nodes[tri[:, 1]], nodes[tri[:, 2]])
        d = np.linalg.norm(chunk[rows] - q, axis=1)
        out = np.full(len(chunk), np.inf)
        np.minimum.at(out, rows, d)
        best[start:start + len(chunk)] = out
    return best


def series(pvd):
    """(time, file) of a .pvd collection, in time order."""
    root = ET.parse(pvd).getroot()
    sets = [(float(d.get("timestep")), Path(pvd).parent / d.get("file")) for d in root.iter("DataSet")]
    if not sets:
        raise SystemExit(f"{pvd}: lists no DataSet (not a .pvd series?)")
    return sorted(sets)


def surface(path):
    """The deformed surface of one snapshot: nodes, triangles, and the region per triangle."""
    import meshio

    m = meshio.read(path)
    if "triangle" not in m.cells_dict:
        raise SystemExit(f"{path}: has no triangles (a wall surface is needed)")
    x = np.asarray(m.points, dtype=float)
    if "displacement" in m.point_data:
        x = x + np.asarray(m.point_data["displacement"], dtype=float).reshape(x.shape)
    regions = m.cell_data_dict.get("region", {}).get("triangle")
    return x, np.asarray(m.cells_dict["triangle"]), None if regions is None else np.asarray(regions).astype(int).ravel()


def region_names(run_dir, count):
    """The regions of the geometry in the run's scene.toml, else 'region k'."""
    names = [f"region {k + 1}" for k in range(count)]
    scene = Path(run_dir) / "scene.toml"
    if scene.is_file():
        geometries = tomllib.loads(scene.read_text()).get("geometry", {})
        listed = [[r["name"] for r in g.get("regions", [])] for g in geometries.values()]
        listed = [names for names in listed if len(names) == count]
        if len(listed) == 1:
            names = listed[0]
    return names


def measure(run_pvd, reference_pvd):
    """Rows (time, region name, L∞, L2) for every snapshot time of the run."""
    reference = series(reference_pvd)
    rows = []
    names = None
    for t, path in series(run_pvd):
        match = [f for s, f in reference if abs(s - t) <= 1e-9 * max(1.0, abs(t))]
        if not match:
            raise SystemExit(f"{reference_pvd}: no surface at t = {t!r} (its times: {', '.join(repr(s) for s, _ in reference[:8])}...); give the reference the run's snapshot times")
        x, tri, region = surface(path)
        if region is None:
            raise SystemExit(f"{path}: no 'region' cell field (wall snapshots written by solid-membrane have one)")
        y, rtri, _ = surface(match[0])
        d = distance_to_surface(x, y, rtri)
        area = 0.5 * np.linalg.norm(np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]]), axis=1)
        count = int(region.max()) if len(region) else 0
        names = names or region_names(Path(run_pvd).parent.parent, count)
        for k in range(1, count + 1):
            weight = np.zeros(len(x))
            for j in range(3):
                np.add.at(weight, tri[region == k, j], area[region == k] / 3.0)
            held = weight > 0
            if not held.any():
                continue
            rows.append((t, names[k - 1], float(d[held].max()), float(math.sqrt((weight[held] * d[held] ** 2).sum() / weight[held].sum()))))
    return rows


def summary(rows):
    """Per region: the largest L∞ over time and the time-RMS of L2."""
    out = {}
    for t, name, linf, l2 in rows:
        worst, squares, n = out.get(name, (0.0, 0.0, 0))
        out[name] = (max(worst, linf), squares + l2 * l2, n + 1)
    return {name: (worst, math.sqrt(squares / n)) for name, (worst, squares, n) in out.items()}


def write(rows, out, run, reference):
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "wall-distance.csv", "w") as f:
        f.write("time,region,linf_cm,l2_cm\n")
        for t, name, linf, l2 in rows:
            f.write(f"{t!r},{name},{linf!r},{l2!r}\n")
    lines = [f"Wall distance of `{run}` to `{reference}` (`python tests/python/wall_distance.py`).", "",
             "| region | max L∞ over time (cm) | L2, RMS over time (cm) |", "|---|---|---|"]
    lines += [f"| {name} | {worst:.3e} | {l2:.3e} |" for name, (worst, l2) in summary(rows).items()]
    (out / "wall-distance.md").write_text("\n".join(lines) + "\n")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for name in summary(rows):
        ts = [r[0] for r in rows if r[1] == name]
        ax.plot(ts, [1e4 * r[2] for r in rows if r[1] == name], label=f"{name}, L∞")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance to the reference (µm)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "wall-distance.png", dpi=120)
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=Path, help="the run directory (its wall/wall.pvd) or a wall .pvd")
    parser.add_argument("reference", type=Path, help="a .pvd of reference surfaces at the run's snapshot times")
    parser.add_argument("--out", type=Path, help="where the csv, md and png go (default: the run directory)")
    a = parser.parse_args(argv)
    run_pvd = a.run if a.run.suffix == ".pvd" else a.run / "wall" / "wall.pvd"
    reference = a.reference if a.reference.suffix == ".pvd" else a.reference / "wall" / "wall.pvd"
    for p in (run_pvd, reference):
        if not p.is_file():
            raise SystemExit(f"{p} does not exist (a run writes it with the wall's snapshot_interval > 0)")
    rows = measure(run_pvd, reference)
    print(write(rows, a.out or run_pvd.parent.parent, run_pvd, reference))


if __name__ == "__main__":
    sys.exit(main())
