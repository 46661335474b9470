"""A straight tube meshed by Gmsh, written as .msh 4.1 with physical groups.

The geometry of the pressure-wave tube (scenes/tube-3d.toml): radius R and length L in cm,
the axis along z from the inlet at z = 0. Surfaces are tagged "inlet", "outlet" and "wall",
the volume "blood". The project reads the file with mesh::gmsh (a scene's
[geometry.<name>] with file = "...").

    python mesh/gmsh/tube.py OUT.msh [--radius 0.5] [--length 5] [--size 0.25] [--binary]

Needs the gmsh wheel (pip install gmsh); `cargo xtask venv` puts it in .venv.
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
    a = ap.parse_args()

    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("tube")
        volume = gmsh.model.occ.addCylinder(0, 0, 0, 0, 0, a.length, a.radius)
        gmsh.model.occ.synchronize()
        parts = {"inlet": [], "outlet": [], "wall": []}
        for _, tag in gmsh.model.getBoundary([(3, volume)], oriented=False):
            z = gmsh.model.occ.getCenterOfMass(2, tag)[2]
            part = "inlet" if abs(z) < 1e-9 * a.length else "outlet" if abs(z - a.length) < 1e-9 * a.length else "wall"
            parts[part].append(tag)
        for name, tags in parts.items():
            gmsh.model.addPhysicalGroup(2, tags, name=name)
        gmsh.model.addPhysicalGroup(3, [volume], name="blood")
        gmsh.option.setNumber("Mesh.MeshSizeMin", a.size)
        gmsh.option.setNumber("Mesh.MeshSizeMax", a.size)
        gmsh.option.setNumber("Mesh.Optimize", 1)
        gmsh.model.mesh.generate(3)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.option.setNumber("Mesh.Binary", 1 if a.binary else 0)
        gmsh.write(a.out)
    finally:
        gmsh.finalize()


if __name__ == "__main__":
    main()
