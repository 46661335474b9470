"""The tube meshes' VTU files read in meshio (what ParaView reads), with the regions and the
volume the mesher reports."""

import subprocess
from pathlib import Path

import meshio
import numpy as np
import pytest

from conftest import TUBE_MESH


def mesh(tmp_path, *args):
    if not Path(TUBE_MESH).exists():
        pytest.fail(f"{TUBE_MESH} is missing: run `cargo xtask test`, which builds it")
    p = subprocess.run([TUBE_MESH, "--out", str(tmp_path), *args], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p.stdout


def tet_volume(m):
    tets = m.cells_dict["tetra"]
    p = m.points[tets]
    return np.sum(np.einsum("ij,ij->i", p[:, 1] - p[:, 0], np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]))) / 6.0


def test_a_straight_tube_reads_back_with_its_volume_and_regions(tmp_path):
    out = mesh(tmp_path, "--around", "16", "--rings", "3", "--along", "20")
    volume = meshio.read(tmp_path / "volume.vtu")
    surface = meshio.read(tmp_path / "surface.vtu")
    assert len(volume.cells_dict["tetra"]) == 3 * (16 + 2 * 16 * 2) * 20
    polygon = 0.5 * 16 * 0.25 * np.sin(2 * np.pi / 16)
    assert abs(tet_volume(volume) - polygon * 5.0) < 1e-9
    region = surface.cell_data["region"][0]
    assert (region == 1).sum() == (region == 2).sum() == 16 + 2 * 16 * 2
    assert (region == 3).sum() == 2 * 16 * 20
    assert "0 inverted" in out
    arc = volume.point_data["wall_arc_length"]
    assert np.isclose(arc.max(), 5.0) and (arc >= 0).sum() == 16 * 21


def test_a_bend_reads_back_with_pappus_volume(tmp_path):
    mesh(tmp_path, "--bend-radius", "3", "--bend-angle", "90", "--along", "80")
    volume = meshio.read(tmp_path / "volume.vtu")
    polygon = 0.5 * 16 * 0.25 * np.sin(2 * np.pi / 16)
    assert abs(tet_volume(volume) - polygon * 3 * np.pi / 2) < 2e-3 * polygon * 3 * np.pi / 2
