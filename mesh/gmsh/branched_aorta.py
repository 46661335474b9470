"""The idealized thoracic aorta with its three supra-aortic branches as vessels, meshed by Gmsh.

The aorta is a pipe of radius R along the Catmull-Rom centreline of scenes/aorta.toml (the
same curve mesh::tube::Centreline::spline samples, so the scene's centreline, probes and
regions fit it). Each branch is a straight tube of its own radius, leaving the arch's outer
curvature at arc length s, with its axis along the arch's outward normal there, ending
`--branch-length` cm beyond the aortic wall. Gmsh fuses them (OpenCASCADE), so the wall is one
surface continuous across the junctions, and meshes the volume with tetrahedra.

Physical surfaces: "inlet" (the aortic root), "outlet" (the descending aorta's end), one end
face per branch ("brachiocephalic", "left_carotid", "left_subclavian"), and "wall" for the
rest; the volume is "blood". Units cm. Element size: `--size` on the aorta, and at least
`--per-circle` elements around every vessel (Gmsh's size from curvature), so the branches are
resolved as well as the aorta.

    python mesh/gmsh/branched_aorta.py OUT.msh [--size 0.45] [--per-circle 20]

Needs the gmsh wheel (tests/python/requirements.txt; `cargo xtask venv` installs it).
"""
import argparse
import math

import gmsh

# scenes/aorta.toml's centreline (cm), its radius, and the branches: name, arc length of the
# axis's foot on the aortic centreline, radius (cm).
CENTRELINE = [(0, 0, 0), (0, 0, 4.0), (1.0, 0, 6.5), (3.5, 0, 7.5), (6.0, 0, 6.5), (7.0, 0, 4.0), (7.0, 0, 0), (7.0, 0, -6.0)]
RADIUS = 1.25
BRANCHES = [("brachiocephalic", 7.289, 0.6), ("left_carotid", 9.372, 0.4), ("left_subclavian", 11.455, 0.45)]


def catmull_rom(points, samples=8):
    """mesh::tube::Centreline::spline: uniform Catmull-Rom, the ends extended by the quadratic
    through the last three points."""
    n = len(points)
    quad = lambda a, b, c: tuple(3 * a[d] - 3 * b[d] + c[d] for d in range(3))
    at = lambda i: quad(points[0], points[1], points[2]) if i < 0 else quad(points[-1], points[-2], points[-3]) if i >= n else points[i]
    out = []
    for k in range(n - 1):
        p0, p1, p2, p3 = at(k - 1), at(k), at(k + 1), at(k + 2)
        for j in range(samples):
            t = j / samples
            out.append(tuple(0.5 * (2 * p1[d] + (p2[d] - p0[d]) * t + (2 * p0[d] - 5 * p1[d] + 4 * p2[d] - p3[d]) * t * t
                                    + (3 * p1[d] - p0[d] - 3 * p2[d] + p3[d]) * t ** 3) for d in range(3)))
    out.append(tuple(points[-1]))
    return out


def sub(a, b):
    return tuple(a[d] - b[d] for d in range(3))


def unit(a):
    n = math.sqrt(sum(x * x for x in a))
    return tuple(x / n for x in a)


def at_arc_length(line, s):
    """Point and unit tangent of the polyline at arc length s."""
    for a, b in zip(line, line[1:]):
        seg = math.dist(a, b)
        if s <= seg:
            f = s / seg
            return tuple(a[d] + f * (b[d] - a[d]) for d in range(3)), unit(sub(b, a))
        s -= seg
    return line[-1], unit(sub(line[-1], line[-2]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", help="the .msh file to write")
    ap.add_argument("--size", type=float, default=0.45, help="largest element size, cm (0.45)")
    ap.add_argument("--per-circle", type=float, default=20, help="elements around a vessel at least (20)")
    ap.add_argument("--branch-length", type=float, default=3.0, help="branch length beyond the aortic wall, cm (3)")
    a = ap.parse_args()

    line = catmull_rom(CENTRELINE)
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        occ = gmsh.model.occ
        gmsh.model.add("branched-aorta")
        points = [occ.addPoint(*p) for p in line]
        wire = occ.addWire([occ.addSpline(points)])
        t0 = unit(sub(line[1], line[0]))
        disk = occ.addDisk(*line[0], RADIUS, RADIUS, zAxis=list(t0))
        aorta = occ.addPipe([(2, disk)], wire, "DiscreteTrihedron")
        ends = {"inlet": line[0], "outlet": line[-1]}
        branches = []
        for name, s, r in BRANCHES:
            foot, tangent = at_arc_length(line, s)
            # The arch's outer curvature: away from the centre of the arch, in its plane (y = 0).
            normal = unit((-tangent[2], 0.0, tangent[0]))
            length = RADIUS + a.branch_length
            branches.append(occ.addCylinder(*foot, *(length * c for c in normal), r))
            ends[name] = tuple(foot[d] + length * normal[d] for d in range(3))
        fused, _ = occ.fuse(aorta, [(3, b) for b in branches])
        occ.synchronize()
        volumes = [t for d, t in fused if d == 3]
        parts = {name: [] for name in ends}
        parts["wall"] = []
        for _, tag in gmsh.model.getBoundary([(3, v) for v in volumes], oriented=False):
            c = occ.getCenterOfMass(2, tag)
            near = [name for name, p in ends.items() if math.dist(c, p) < 1e-3]
            parts[near[0] if near else "wall"].append(tag)
        for name, tags in parts.items():
            if not tags:
                raise SystemExit(f"branched_aorta: no surface found for {name}")
            gmsh.model.addPhysicalGroup(2, tags, name=name)
        gmsh.model.addPhysicalGroup(3, volumes, name="blood")
        gmsh.option.setNumber("Mesh.MeshSizeMax", a.size)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", a.per_circle)
        gmsh.option.setNumber("Mesh.Optimize", 1)
        gmsh.model.mesh.generate(3)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.write(a.out)
    finally:
        gmsh.finalize()


if __name__ == "__main__":
    main()
