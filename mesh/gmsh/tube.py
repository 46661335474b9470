"""A straight tube meshed by Gmsh, written as .msh 4.1 with physical groups.

The geometry of the pressure-wave tube (scenes/tube-3d.toml): radius R and length L in cm,
the axis along z from the inlet at z = 0. Surfaces are tagged "inlet", "outlet" and "wall",
the volume "blood". The project reads the file with mesh::gmsh (a scene's
[geometry.<name>] with file = "...").

    python mesh/gmsh/tube.py OUT.msh [--radius 0.5] [--length 5] [--size 0.25] [--binary] [--order 2]
                                     [--tissue 0.2]

With --tissue T the tube is wrapped in a second volume, "tissue", a shell T cm thick that
shares the wall's nodes (its other surfaces are "tissue_ends" and "tissue_outer"): a file
with two volumes, whose blood the scene names with volume = "blood".

Needs the gmsh wheel (tests/python/requirements.txt; `cargo xtask venv` puts it in .venv).
"""
import argparse

import gmsh


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", help="the .msh file to write")
    ap.add_argument("--radius", type=float, default=0.5, help="tube radius, cm (0.5)")
    ap.add_argument("--length", type=float, default=5.0, help="tube length, cm (5)")
    ap.add_argument("--size", type=float, default=0.25, help="target element size, cm (0.25)")
    ap.add_argument("--binary", action="store_true", help="write the binary form of .msh 4.1")
    ap.add_argument("--tissue", type=float, default=0.0, help="thickness of a tissue shell around the tube, cm (0: none)")
    ap.add_argument("--order", type=int, default=1, help="element order (1; 2 makes the quadratic elements the project refuses, for its tests)")
    a = ap.parse_args()

    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("tube")
        volume = gmsh.model.occ.addCylinder(0, 0, 0, 0, 0, a.length, a.radius)
        tissue = None
        if a.tissue > 0:
            outer = gmsh.model.occ.addCylinder(0, 0, 0, 0, 0, a.length, a.radius + a.tissue)
            shell, _ = gmsh.model.occ.cut([(3, outer)], [(3, volume)], removeTool=False)
            # Fragment, so that blood and tissue share the wall's surface and nodes.
            gmsh.model.occ.fragment([(3, volume)], shell)
            tissue = shell[0][1]
        gmsh.model.occ.synchronize()
        parts = {"inlet": [], "outlet": [], "wall": []}
        for _, tag in gmsh.model.getBoundary([(3, volume)], oriented=False):
            z = gmsh.model.occ.getCenterOfMass(2, tag)[2]
            part = "inlet" if abs(z) < 1e-9 * a.length else "outlet" if abs(z - a.length) < 1e-9 * a.length else "wall"
            parts[part].append(tag)
        if tissue is not None:
            wall = set(parts["wall"])
            parts["tissue_ends"], parts["tissue_outer"] = [], []
            for _, tag in gmsh.model.getBoundary([(3, tissue)], oriented=False):
                if tag in wall:
                    continue
                z = gmsh.model.occ.getCenterOfMass(2, tag)[2]
                ends = abs(z) < 1e-9 * a.length or abs(z - a.length) < 1e-9 * a.length
                parts["tissue_ends" if ends else "tissue_outer"].append(tag)
        for name, tags in parts.items():
            gmsh.model.addPhysicalGroup(2, tags, name=name)
        gmsh.model.addPhysicalGroup(3, [volume], name="blood")
        if tissue is not None:
            gmsh.model.addPhysicalGroup(3, [tissue], name="tissue")
        gmsh.option.setNumber("Mesh.MeshSizeMin", a.size)
        gmsh.option.setNumber("Mesh.MeshSizeMax", a.size)
        gmsh.option.setNumber("Mesh.Optimize", 1)
        gmsh.model.mesh.generate(3)
        gmsh.model.mesh.setOrder(a.order)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.option.setNumber("Mesh.Binary", 1 if a.binary else 0)
        gmsh.write(a.out)
    finally:
        gmsh.finalize()


if __name__ == "__main__":
    main()
