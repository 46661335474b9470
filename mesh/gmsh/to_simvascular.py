"""A Gmsh .msh file written as SimVascular's mesh-complete folder, the layout its mesher
writes and its solvers read:

    OUT/mesh-complete.mesh.vtu           tetrahedra; point array GlobalNodeID (1-based),
                                         cell arrays GlobalElementID, ModelRegionID
    OUT/mesh-surfaces/<surface>.vtp      the triangles of each named physical surface; point
                                         array GlobalNodeID (the volume's), cell arrays
                                         GlobalElementID (the tetrahedron the face is on),
                                         ModelFaceID
    OUT/mesh-complete.exterior.vtp       every face together

in the encoding SimVascular's VTK writers use: appended raw data, zlib-compressed in blocks of
32 KiB, 32-bit headers, little-endian, 64-bit connectivity. The project reads such folders
(mesh::simvascular); this script makes test data from a Gmsh mesh.

    python mesh/gmsh/to_simvascular.py IN.msh OUT_DIR

Needs meshio and numpy (tests/python/requirements.txt).
"""
import argparse
import struct
import zlib
from pathlib import Path

import meshio
import numpy as np

BLOCK = 32768
TYPES = {np.dtype("int32"): "Int32", np.dtype("int64"): "Int64", np.dtype("float64"): "Float64", np.dtype("uint8"): "UInt8"}


def compressed(array):
    """vtkZLibDataCompressor's layout: [blocks, block size, last block size, compressed sizes...]
    as UInt32, then the compressed blocks."""
    raw = np.ascontiguousarray(array).astype(array.dtype.newbyteorder("<")).tobytes()
    blocks = [raw[k:k + BLOCK] for k in range(0, len(raw), BLOCK)] or [b""]
    packed = [zlib.compress(b) for b in blocks]
    last = len(blocks[-1]) if len(blocks[-1]) < BLOCK else 0
    return struct.pack(f"<{3 + len(packed)}I", len(blocks), BLOCK, last, *[len(p) for p in packed]) + b"".join(packed)


def write(path, kind, points, cells, cell_type, point_data, cell_data):
    """A .vtu (kind "UnstructuredGrid") or .vtp ("PolyData") file."""
    arrays, blobs, offset = [], [], 0

    def array(name, values, components=1):
        nonlocal offset
        blob = compressed(values)
        arrays.append(f'<DataArray type="{TYPES[values.dtype]}" Name="{name}" NumberOfComponents="{components}" format="appended" offset="{offset}"/>')
        blobs.append(blob)
        offset += len(blob)
        return arrays[-1]

    n, m = len(points), len(cells)
    xml = [f'<VTKFile type="{kind}" version="1.0" byte_order="LittleEndian" header_type="UInt32" compressor="vtkZLibDataCompressor">', f"<{kind}>"]
    counts = f'NumberOfPoints="{n}" NumberOfCells="{m}"' if kind == "UnstructuredGrid" else f'NumberOfPoints="{n}" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="{m}"'
    xml.append(f"<Piece {counts}>")
    xml.append("<PointData>" + "".join(array(k, v) for k, v in point_data.items()) + "</PointData>")
    xml.append("<CellData>" + "".join(array(k, v) for k, v in cell_data.items()) + "</CellData>")
    xml.append("<Points>" + array("Points", points.astype(np.float64).ravel(), 3) + "</Points>")
    block = "Cells" if kind == "UnstructuredGrid" else "Polys"
    parts = array("connectivity", cells.astype(np.int64).ravel()) + array("offsets", np.arange(1, m + 1, dtype=np.int64) * cells.shape[1])
    if kind == "UnstructuredGrid":
        parts += array("types", np.full(m, cell_type, dtype=np.uint8))
    xml.append(f"<{block}>{parts}</{block}>")
    xml += ["</Piece>", f"</{kind}>", '<AppendedData encoding="raw">']
    with open(path, "wb") as f:
        f.write("\n".join(xml).encode() + b"\n_" + b"".join(blobs) + b"\n</AppendedData>\n</VTKFile>\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("msh", help="a Gmsh .msh file with named physical surfaces")
    ap.add_argument("out", help="the mesh-complete folder to write")
    a = ap.parse_args()
    m = meshio.read(a.msh)
    tets = np.vstack([c.data for c in m.cells if c.type == "tetra"])
    used = np.unique(tets)
    index = np.full(len(m.points), -1)
    index[used] = np.arange(len(used))
    points, tets = m.points[used], index[tets]
    ids = np.arange(1, len(points) + 1, dtype=np.int32)
    out = Path(a.out)
    (out / "mesh-surfaces").mkdir(parents=True, exist_ok=True)
    write(out / "mesh-complete.mesh.vtu", "UnstructuredGrid", points, tets, 10, {"GlobalNodeID": ids},
          {"GlobalElementID": np.arange(1, len(tets) + 1, dtype=np.int32), "ModelRegionID": np.ones(len(tets), dtype=np.int32)})
    # The tetrahedron each boundary face is on, by its sorted nodes.
    owner = {}
    for k, t in enumerate(tets):
        for f in ((t[1], t[2], t[3]), (t[0], t[2], t[3]), (t[0], t[1], t[3]), (t[0], t[1], t[2])):
            owner[tuple(sorted(f))] = k + 1
    exterior = []
    for face_id, (name, (tag, dim)) in enumerate(sorted(m.field_data.items()), start=1):
        if dim != 2:
            continue
        tris = np.vstack([c.data[tags == tag] for c, tags in zip(m.cells, m.cell_data["gmsh:physical"]) if c.type == "triangle"])
        tris = index[tris]
        nodes = np.unique(tris)
        local = {g: i for i, g in enumerate(nodes)}
        cells = np.vectorize(local.get)(tris)
        elements = np.array([owner[tuple(sorted(t))] for t in tris], dtype=np.int32)
        data = {"GlobalElementID": elements, "ModelFaceID": np.full(len(tris), face_id, dtype=np.int32)}
        write(out / "mesh-surfaces" / f"{name}.vtp", "PolyData", points[nodes], cells, 5, {"GlobalNodeID": ids[nodes]}, data)
        exterior.append((tris, elements, face_id))
    tris = np.vstack([e[0] for e in exterior])
    nodes = np.unique(tris)
    local = {g: i for i, g in enumerate(nodes)}
    write(out / "mesh-complete.exterior.vtp", "PolyData", points[nodes], np.vectorize(local.get)(tris), 5, {"GlobalNodeID": ids[nodes]},
          {"GlobalElementID": np.concatenate([e[1] for e in exterior]), "ModelFaceID": np.concatenate([np.full(len(e[0]), e[2], dtype=np.int32) for e in exterior])})


if __name__ == "__main__":
    main()
