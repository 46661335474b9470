"""The 3D fluid FMU in fmpy: valid, and stepping alone it conserves mass exactly (the outlet
flow equals the inlet flow through a rigid wall) and writes its wall force."""

import shutil
import tempfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from conftest import fmu_path


@pytest.mark.parametrize("name", ["fluid-3d", "scenes/womersley/fluid", "scenes/poiseuille/fluid"])
def test_validate_fmu_reports_no_problem(name):
    assert validate_fmu(fmu_path(name)) == []


def test_steps_alone_and_conserves_mass():
    path = fmu_path("scenes/womersley/fluid")
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    wall = [v.valueReference for v in md.modelVariables if v.name.startswith("wall.force[")]
    assert len(wall) == 3 * 9 * 24  # 9 slices of 24 wall nodes
    unzipped = extract(path)
    try:
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fluid")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setInteger([vr["inlet_profile"]], [1])
        fmu.exitInitializationMode()
        # 20 steps: past the start's transient (the fluid settles by step 20), so that the drop
        # is the steady flow's.
        t, h = 0.0, 0.01
        for _ in range(20):
            fmu.setReal([vr["inlet.flow"], vr["outlet.pressure"]], [1.5, 100.0])
            fmu.doStep(t, h)
            t += h
        outlet, inlet_p = fmu.getReal([vr["outlet.flow"], vr["inlet.pressure"]])
        force = np.array(fmu.getReal(wall)).reshape(-1, 3)
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    print(f"fluid-3d alone in fmpy: outlet flow {outlet:.15f} for 1.5 in, inlet pressure {inlet_p:.3f}, total wall force {force.sum(axis=0)}")
    assert abs(outlet - 1.5) < 1e-9
    assert inlet_p > 100.0  # the flow needs a pressure drop
    assert np.all(np.isfinite(force)) and np.abs(force).max() > 0.0
