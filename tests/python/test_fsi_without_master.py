"""The packaged fluid and wall of tube-1d, coupled by a fixed-point loop of this test's own,
written with fmpy's FMU2Slave (IQN-ILS in numpy, rollback with getFMUstate/setFMUstate). It
reproduces the master's probe series: the components are usable without our master.

The loop keeps the FMI time convention of DESIGN.md, as the master does: each input gets its
value at the start of the step, and the derivative that makes it reach the producer's
end-of-step value when that is known (the source stepped first, the iterate of the
interface); otherwise it is held.
"""

import json
import subprocess
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import MASTER, ROOT, fmu_path

H, STEPS = 5e-5, 400
TOLERANCE = 1e-12


class Component:
    def __init__(self, name, instance, parameters):
        path = fmu_path(name)
        md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0, stopTime=H * STEPS)
        self.fmu.enterInitializationMode()
        reals = {k: v for k, v in parameters.items() if isinstance(v, float)}
        ints = {k: v for k, v in parameters.items() if isinstance(v, int)}
        if reals:
            self.fmu.setReal([self.vr[k] for k in reals], list(reals.values()))
        if ints:
            self.fmu.setInteger([self.vr[k] for k in ints], list(ints.values()))

    def vrs(self, name, n=None):
        return [self.vr[name]] if n is None else [self.vr[f"{name}[{i}]"] for i in range(1, n + 1)]

    def get(self, vrs):
        return np.array(self.fmu.getReal(vrs))

    def set_input(self, vrs, start, end=None):
        """Value at the start of the step; derivative towards `end` if known, else held."""
        self.fmu.setReal(vrs, list(start))
        slope = np.zeros(len(vrs)) if end is None else (np.asarray(end) - np.asarray(start)) / H
        self.fmu.setRealInputDerivatives(vrs, [1] * len(vrs), list(slope))


def couple():
    inlet = Component("pressure-pulse", "inlet", {"amplitude": 1.3332e4, "duration": 3e-3})
    fluid = Component("scenes/tube-1d/fluid", "fluid", {"rho": 1.0, "K_R": 0.7539822368615503, "inlet_mode": 1, "outlet_robin": 1})
    wall = Component("scenes/tube-1d/wall", "wall", {"R0": 0.5, "h": 0.1, "E": 3e6, "nu": 0.3, "rho_s": 1.2})
    outlet = Component("resistance", "outlet", {"R": 731.06})
    n = 101
    f_area, f_pin, f_pout, f_dpdq = fluid.vrs("wall.area", n), fluid.vrs("inlet.pressure"), fluid.vrs("outlet.pressure"), fluid.vrs("outlet.dP_dQ")
    f_press, f_qout = fluid.vrs("wall.pressure", n), fluid.vrs("outlet.flow")
    w_press, w_area = wall.vrs("wall.pressure", n), wall.vrs("wall.area", n)
    probes = [fluid.vr[f"probe[{k}].pressure"] for k in range(1, 6)]

    # Initialization in the master's order: the source, the group, then the outlet.
    inlet.fmu.exitInitializationMode()
    p_in = inlet.get(inlet.vrs("pressure"))
    fluid.fmu.setReal(f_pin, list(p_in))
    fluid.fmu.exitInitializationMode()
    wall.fmu.setReal(w_press, list(fluid.get(f_press)))
    wall.fmu.exitInitializationMode()
    outlet.fmu.setReal(outlet.vrs("flow"), list(fluid.get(f_qout)))
    outlet.fmu.exitInitializationMode()
    area, pressure, q_out = wall.get(w_area), fluid.get(f_press), fluid.get(f_qout)
    p_out, dpdq = outlet.get(outlet.vrs("pressure")), outlet.get(outlet.vrs("dP_dQ"))

    series, iterations = [], 0
    for k in range(STEPS):
        t = k * H
        inlet.fmu.doStep(t, H)
        p_in_end = inlet.get(inlet.vrs("pressure"))
        states = (fluid.fmu.getFMUstate(), wall.fmu.getFMUstate())
        x = area.copy()
        V, W, prev = [], [], None
        for it in range(200):
            if it > 0:
                fluid.fmu.setFMUstate(states[0])
                wall.fmu.setFMUstate(states[1])
            fluid.set_input(f_pin, p_in, p_in_end)
            fluid.set_input(f_area, area, x)
            fluid.set_input(f_pout, p_out)
            fluid.set_input(f_dpdq, dpdq)
            fluid.fmu.doStep(t, H)
            pressure_end, q_out_end = fluid.get(f_press), fluid.get(f_qout)
            wall.set_input(w_press, pressure, pressure_end)
            wall.fmu.doStep(t, H)
            x_tilde = wall.get(w_area)
            r = x_tilde - x
            iterations += 1
            if np.linalg.norm(r) <= TOLERANCE * np.linalg.norm(x_tilde):
                break
            # IQN-ILS: x ← H(x) + W α, α = argmin ‖V α + r‖, over this step's iterations.
            if prev is not None:
                V.insert(0, r - prev[0])
                W.insert(0, x_tilde - prev[1])
            prev = (r, x_tilde)
            if V:
                alpha = np.linalg.lstsq(np.array(V).T, -r, rcond=None)[0]
                x = x_tilde + np.array(W).T @ alpha
            else:
                x = x + 0.01 * r
        else:
            raise AssertionError(f"no convergence at step {k}")
        fluid.fmu.freeFMUstate(states[0])
        wall.fmu.freeFMUstate(states[1])
        outlet.set_input(outlet.vrs("flow"), q_out, q_out_end)
        outlet.fmu.doStep(t, H)
        area, pressure, q_out, p_in = x_tilde, pressure_end, q_out_end, p_in_end
        p_out, dpdq = outlet.get(outlet.vrs("pressure")), outlet.get(outlet.vrs("dP_dQ"))
        series.append(fluid.get(probes))
    for c in (inlet, fluid, wall, outlet):
        c.fmu.terminate()
        c.fmu.freeInstance()
    return np.array(series), iterations


def test_a_python_fixed_point_loop_reproduces_the_masters_probe_series(tmp_path):
    out = tmp_path / "master"
    p = subprocess.run(
        [MASTER, "run", str(ROOT / "scenes" / "tube-1d.toml"), "--out", str(out), "--quiet", "--fmu-dir", str(ROOT / "target" / "fmu"),
         "--set", "coupling.convergence=[{ relative = 1e-12 }]"],
        capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    master = np.genfromtxt(out / "series.csv", delimiter=",", names=True)
    columns = [f"fluidprobe{k}pressure" for k in range(1, 6)]
    reference = np.array([master[c] for c in columns]).T[1:]
    ours, iterations = couple()
    scale = np.max(np.abs(reference))
    worst = np.max(np.abs(ours - reference)) / scale
    print(f"Python loop: {iterations} iterations; largest difference from the master {worst:.2e} of the peak pressure")
    assert worst < 1e-6
