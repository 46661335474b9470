"""The rcr FMU in fmpy against the closed form of the RCR's periodic state.

Time convention (DESIGN.md): without input derivatives the FMU holds the flow at its value at
the start of each step, so the error is first order in the step; with the derivative
(u(tc+h) - u(tc))/h set before each step the flow is linear over the step and the error is
second order.
"""

import math

import numpy as np
from fmpy import read_model_description, simulate_fmu, extract
from fmpy.fmi2 import FMU2Slave

from conftest import fmu_path, flow, rcr_exact, rcr_periodic_pc0, OMEGA

PERIOD = 2 * math.pi / OMEGA


def relative_error(times, pressures):
    """max |P - P_exact| / max |P_exact| over the last period of the run."""
    last = times >= times[-1] - PERIOD
    exact = np.array([rcr_exact(t) for t in times[last]])
    return np.max(np.abs(pressures[last] - exact)) / np.max(np.abs(exact))


def run_without_derivatives(h):
    t = np.arange(0.0, 3 * PERIOD + 1e-4, 1e-4)
    signal = np.array(list(zip(t, [flow(x) for x in t])), dtype=[("time", np.float64), ("flow", np.float64)])
    result = simulate_fmu(
        fmu_path("rcr"),
        stop_time=2 * PERIOD,
        output_interval=h,
        input=signal,
        start_values={"P0": rcr_periodic_pc0()},
        output=["pressure"],
    )
    return relative_error(result["time"], result["pressure"])


def test_without_input_derivatives_the_error_is_first_order():
    e1, e2 = run_without_derivatives(2e-3), run_without_derivatives(1e-3)
    order = math.log2(e1 / e2)
    print(f"held inputs: relative error {e1:.3e} at h=2e-3, {e2:.3e} at h=1e-3, order {order:.2f}")
    assert 0.85 < order < 1.15
    assert e2 < 5e-3


def slave(name="rcr"):
    path = fmu_path(name)
    md = read_model_description(path)
    unzipped = extract(path)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="test")
    return fmu, vrs


def start(fmu, vrs):
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vrs["P0"]], [rcr_periodic_pc0()])
    fmu.exitInitializationMode()


def run_with_derivatives(h, periods=2.0):
    """A master loop over FMU2Slave: setReal, setRealInputDerivatives, doStep."""
    fmu, vrs = slave()
    start(fmu, vrs)
    n = int(round(periods * PERIOD / h))
    times, pressures = [], []
    for k in range(n):
        t = k * h
        fmu.setReal([vrs["flow"]], [flow(t)])
        fmu.setRealInputDerivatives([vrs["flow"]], [1], [(flow(t + h) - flow(t)) / h])
        fmu.doStep(t, h)
        times.append(t + h)
        pressures.append(fmu.getReal([vrs["pressure"]])[0])
    fmu.terminate()
    fmu.freeInstance()
    return relative_error(np.array(times), np.array(pressures))


def test_with_input_derivatives_the_error_is_below_1e_4_and_second_order():
    e1, e2 = run_with_derivatives(2e-3), run_with_derivatives(1e-3)
    order = math.log2(e1 / e2)
    print(f"interpolated inputs: relative error {e1:.3e} at h=2e-3, {e2:.3e} at h=1e-3, order {order:.2f}")
    assert e2 < 1e-4
    assert 1.85 < order < 2.15


def plain_and_rolled_back(h=1e-3, n=400):
    """The same run twice: plainly, and as an implicit master would, trying a wrong input
    first, restoring the state, then stepping with the right one."""
    runs = []
    for rollback in (False, True):
        fmu, vrs = slave()
        start(fmu, vrs)
        out = []
        for k in range(n):
            t = k * h
            if rollback:
                state = fmu.getFMUstate()
                fmu.setReal([vrs["flow"]], [3 * flow(t) + 7.0])
                fmu.doStep(t, h)
                fmu.setFMUstate(state)
                fmu.freeFMUstate(state)
            fmu.setReal([vrs["flow"]], [flow(t)])
            fmu.setRealInputDerivatives([vrs["flow"]], [1], [(flow(t + h) - flow(t)) / h])
            fmu.doStep(t, h)
            out.append(tuple(fmu.getReal([vrs["pressure"], vrs["dP_dQ"]])))
        fmu.terminate()
        fmu.freeInstance()
        runs.append(out)
    return runs


def test_rollback_with_get_and_set_fmu_state_reproduces_the_plain_run_exactly():
    plain, rolled = plain_and_rolled_back()
    assert plain == rolled


def test_directional_derivative_is_rp():
    fmu, vrs = slave()
    start(fmu, vrs)
    d = fmu.getDirectionalDerivative([vrs["pressure"]], [vrs["flow"]], [1.0])
    assert d == [500.0]
    fmu.terminate()
    fmu.freeInstance()
