"""The 1D aorta (scenes/aorta-1d.toml: four vessels, three junctions, four RCRs) over three
cycles through the master: volume is conserved through the junctions, and the periodic mean
state is the Windkessels' closed form.

Over a periodic cycle every compliance returns to its state, so the mean flow through outlet k
is its mean pressure over Rp + Rd. The vessels' viscous pressure drops are below 0.1% of the
mean pressure (8 mu L Q / R^4, about 0.1 mmHg), so all outlets see nearly one mean pressure P
and Q_k = P / (Rp + Rd)_k, P = Q_mean / sum_k 1/(Rp + Rd)_k."""

import subprocess

import numpy as np
import pytest

from aorta_report import MMHG, RESISTANCES, change, cycles
from conftest import MASTER, ROOT
from test_rcr import slave
from run_output import read_series

FLOWS = ["junction1.branch.flow", "junction2.branch.flow", "junction3.branch.flow", "fluid4.outlet.flow"]


@pytest.fixture(scope="module")
def series(tmp_path_factory):
    out = tmp_path_factory.mktemp("aorta-1d")
    args = [MASTER, "run", str(ROOT / "scenes" / "aorta-1d.toml"), "--out", str(out), "--quiet", "--fmu-dir", str(ROOT / "target" / "fmu")]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return read_series(out)


def test_the_junctions_conserve_volume(series):
    """∫ (inflow − the four outflows) dt is the change of the four vessels' volume, to 1e-4 of its
    largest value (as for the 3D aorta). What is left is the coupling tolerance: each junction's
    branch flow balances the two vessel flows of the last iteration, 1e-5 relative."""
    s = series
    net = s["inflow.flow"] - sum(s[f] for f in FLOWS)
    into = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(s["time"]) * (net[1:] + net[:-1]))])
    volume = sum(s[f"fluid{k}.volume"] for k in range(1, 5))
    stored = volume[1:] - volume[1]  # row 0 is written before the first exchange of inputs
    assert np.max(np.abs(into[1:] - into[1] - stored)) < 1e-4 * np.max(np.abs(stored))


def test_the_mean_split_and_pressure_are_the_windkessels_closed_form(series):
    s = series
    last = list(cycles(s)[-1])
    conductance = sum(1.0 / r for r in RESISTANCES)
    mean_in = np.mean(s["inflow.flow"][last])
    for k, (flow, r) in enumerate(zip(FLOWS, RESISTANCES)):
        p = s[f"outlet{k + 1}.pressure"][last] / MMHG
        print(f"outlet {k + 1}: {p.max():.1f}/{p.min():.1f} mmHg, {100 * np.mean(s[flow][last]) / mean_in:.2f}% of the inflow "
              f"(closed form {100 / r / conductance:.2f}%)")
    print(f"mean pressure at outlet 4: {np.mean(s['outlet4.pressure'][last]) / MMHG:.2f} mmHg (closed form {mean_in / conductance / MMHG:.2f})")
    for flow, r in zip(FLOWS, RESISTANCES):
        share = np.mean(s[flow][last]) / mean_in
        assert share == pytest.approx((1.0 / r) / conductance, rel=5e-3), flow
    pressure = np.mean(s["outlet4.pressure"][last])
    assert pressure == pytest.approx(mean_in / conductance, rel=5e-3)
    assert 100 < pressure / MMHG < 110


def test_the_outlet_pressures_tend_to_periodicity(series):
    cs = cycles(series)
    assert len(cs) == 3
    changes = [change(series, cs[k], cs[k + 1]) for k in range(2)]
    print(f"cycle-to-cycle change {changes[0]:.2f}%, then {changes[1]:.2f}%")
    assert changes[1] < changes[0] and changes[1] < 1.0, changes


def test_the_junction_alone_in_fmpy_passes_on_what_the_trunk_does_not_carry():
    """Linear inputs over a step (input derivatives): the branch flow at the step's end is the
    difference of the inputs there; the directional derivatives are +1 and -1."""
    fmu, vrs = slave("junction")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vrs["inflow"], vrs["outflow"]], [10.0, 3.0])
    fmu.exitInitializationMode()
    assert fmu.getReal([vrs["branch.flow"]]) == [7.0]
    fmu.setRealInputDerivatives([vrs["inflow"], vrs["outflow"]], [1, 1], [100.0, -50.0])
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert fmu.getReal([vrs["branch.flow"]])[0] == pytest.approx((10.0 + 1.0) - (3.0 - 0.5), abs=1e-12)
    d = fmu.getDirectionalDerivative([vrs["branch.flow"]], [vrs["inflow"], vrs["outflow"]], [1.0, 0.0])
    assert d == [1.0]
    d = fmu.getDirectionalDerivative([vrs["branch.flow"]], [vrs["inflow"], vrs["outflow"]], [0.0, 1.0])
    assert d == [-1.0]
    fmu.terminate()
    fmu.freeInstance()
