"""The membrane wall FMU in fmpy: valid; stepping alone under blood pressure it dilates as
Laplace's law says, its inlet ring follows the heart's translation while it still dilates, and
a NaN force is refused with an error, not a crash."""

import shutil
from pathlib import Path

import meshio
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from conftest import fmu_path

R, H, E, NU = 0.5, 0.1, 3e6, 0.3
AROUND = 16  # the default geometry: 41 slices of 16 wall nodes on a straight tube along z


# solid-membrane itself is validated with every component (test_validate.py); the supported
# tube's wall has every variable the unsupported one has, and the support's besides. fmpy takes
# about a minute for each of these (it parses every one of ~6000 variable names).
@pytest.mark.parametrize("name", ["scenes/tube-3d-supported/wall", "scenes/tube-3d/fluid"])
def test_validate_fmu_reports_no_problem(name):
    assert validate_fmu(fmu_path(name)) == []


def pressure_force(mesh, p):
    """The consistent nodal force p ∫ φ n of a uniform pressure on the wall triangles."""
    x, tri = mesh.points, mesh.cells_dict["triangle"]
    area_vectors = 0.5 * np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]])
    f = np.zeros_like(x)
    for k in range(3):
        np.add.at(f, tri[:, k], p * area_vectors / 3.0)
    return f


class Wall:
    def __init__(self, parameters):
        path = fmu_path("solid-membrane")
        md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.dir = extract(path)
        self.mesh = meshio.read(Path(self.dir) / "resources" / "wall-mesh.vtu")
        self.n = len(self.mesh.points)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.dir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="wall")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        if parameters:
            self.fmu.setReal([self.vr[k] for k in parameters], list(parameters.values()))
        self.fmu.exitInitializationMode()
        self.force = [self.vr[f"wall.force[{i + 1}]"] for i in range(3 * self.n)]
        self.displacement = [self.vr[f"wall.displacement[{i + 1}]"] for i in range(3 * self.n)]

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def mean_dilation(mesh, y, k, offset):
    """Mean radial component of y − offset over the wall nodes of slice k."""
    x, s = mesh.points, np.ravel(mesh.point_data["arc_length"])
    nodes = range(AROUND * k, AROUND * (k + 1))
    return np.mean([np.dot(y[i] - offset, (x[i] - [0.0, 0.0, s[i]]) / R) for i in nodes])


def test_inlet_ring_follows_the_heart_and_dilates_and_the_tube_obeys_laplace():
    # Heart translation 0.1 cm; the inlet ring held by h k_s = 1e6 per unit length, the rest
    # free; damped by the ring's dashpot and a little wall viscosity, so that the static state
    # is reached within the 0.3 s run (the free tube's bending settles slowest).
    wall = Wall({"inlet_ring.k_s": 1e7, "inlet_ring.c_s": 1e4, "viscous_time": 1e-3})
    try:
        p = 1000.0
        wall.fmu.setReal(wall.force, list(pressure_force(wall.mesh, p).ravel()))
        wall.fmu.setReal([wall.vr["root.translation[1]"]], [0.1])
        t, h = 0.0, 1e-4
        for _ in range(3000):
            wall.fmu.doStep(t, h)
            t += h
        ring = np.array(wall.fmu.getReal([wall.vr[f"inlet_ring.displacement[{d}]"] for d in (1, 2, 3)]))
        y = np.array(wall.fmu.getReal(wall.displacement)).reshape(-1, 3)
    finally:
        wall.close()
    # An open tube free along its axis: no axial stress, so Laplace's law without 1 − ν².
    laplace = p * R**2 / (E * H)
    ring_dilation = mean_dilation(wall.mesh, y, 0, ring)
    mid = mean_dilation(wall.mesh, y, 20, np.zeros(3))
    print(f"membrane alone: inlet ring at {ring}, its dilation {ring_dilation / laplace:.3f} of Laplace; mid-length {mid / laplace - 1:+.2e} off Laplace")
    # A free tube translates at no cost: the ring follows the heart to the settling error.
    assert abs(ring[0] - 0.1) < 1e-3 * 0.1 and abs(ring[1]) < 1e-6 and abs(ring[2]) < 1e-4 * 0.1
    assert 0.2 * laplace < ring_dilation < laplace
    # Measured −1.9%: the constant-strain triangles lock part of the Poisson contraction that a
    # tube free along its axis has (clamped, in plane strain, the kernel test finds +0.16%).
    assert abs(mid / laplace - 1) < 0.025


def test_a_nan_force_is_an_error_not_a_crash():
    # The FMI layer refuses a non-finite input in fmi2SetReal (status error, message logged).
    wall = Wall({})
    try:
        with pytest.raises(Exception, match="fmi2SetReal failed with status 3"):
            wall.fmu.setReal(wall.force[:1], [float("nan")])
    finally:
        wall.fmu.freeInstance()
        shutil.rmtree(wall.dir, ignore_errors=True)
