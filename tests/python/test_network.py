"""The 1D network FMU (fluid-network): valid and the same in fmpy as in the master; the
carotid and the aortic bifurcation of Boileau et al. (2015) against the independent
Lax–Wendroff solver of reference_1d.py; an outlet FMU on a port against the network's own
Windkessel; the pressure pulse across a 3D–1D interface."""

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

import reference_1d
from conftest import ROOT, fmu_path
from run_output import read_series, run_scene

REFLECTION_WINDOW = (0.009, 0.02)  # s: after the incident pulse has passed z = 1.25 cm


@pytest.mark.parametrize("name", ["scenes/boileau-cca/network", "scenes/boileau-cca-outlet-fmu/network", "scenes/adan56/network", "scenes/tube-3d-1d/distal"])
def test_validate_fmu_reports_no_problem(name):
    assert validate_fmu(fmu_path(name)) == []


def test_fmpy_runs_the_carotid_as_the_master_does(tmp_path):
    # The FMU without a config is the carotid of scenes/boileau-cca.toml.
    columns = ["common_carotid_artery.mid.pressure", "common_carotid_artery.distal.flow"]
    r = simulate_fmu(fmu_path("fluid-network"), stop_time=0.11, step_size=1.1e-3, output_interval=1.1e-3, output=columns)
    summary = run_scene(ROOT / "scenes/boileau-cca.toml", tmp_path / "run", 0.11, check=True)
    assert summary["status"] == "ok"
    s = read_series(tmp_path / "run")
    for c in columns:
        ours, theirs = s[f"network.{c}"], r[c]
        assert len(ours) == len(theirs)
        scale = np.abs(theirs).max()
        print(f"{c}: largest difference fmpy − master {np.abs(ours - theirs).max() / scale:.1e} of {scale:.4g}")
        assert np.abs(ours - theirs).max() <= 1e-12 * scale


def against_reference(tmp_path, case, period, cycles, vessels):
    """Our network FMU and reference_1d.py (Lax–Wendroff on nodes, characteristic ends), both
    at the network file's grid from rest, over the last of `cycles` cycles: the relative L2
    difference of the mid-vessel pressure (of the pulse pressure) and flow (of the largest
    |Q|) for each vessel."""
    summary = run_scene(ROOT / f"scenes/boileau-{case}.toml", tmp_path / case, cycles * period, check=True)
    assert summary["status"] == "ok", summary
    s = read_series(tmp_path / case)
    ref = reference_1d.solve(str(ROOT / f"scenes/networks/boileau2015/{case}.yaml"), cycles=cycles, samples=1000)
    out = {}
    for v in vessels:
        t = ref["t"]
        p, q = np.interp(t, s["time"], s[f"network.{v}.mid.pressure"]), np.interp(t, s["time"], s[f"network.{v}.mid.flow"])
        p_ref, q_ref = ref[v]["p_mid"], ref[v]["q_mid"]
        out[v] = (np.sqrt(np.mean((p - p_ref) ** 2)) / (p_ref.max() - p_ref.min()), np.sqrt(np.mean((q - q_ref) ** 2)) / np.abs(q_ref).max())
        print(f"{case} {v}: mid pressure {p.min() / 1333.22:.3f}–{p.max() / 1333.22:.3f} mmHg (reference {p_ref.min() / 1333.22:.3f}–{p_ref.max() / 1333.22:.3f}); "
              f"L2 difference {out[v][0]:.2e} of the pulse pressure, flow {out[v][1]:.2e}")
    return out


def test_the_carotid_agrees_with_an_independent_solver(tmp_path):
    # Five cycles of 1.1 s (periodic to 5e-5); both grids 1 mm. Measured when this was written:
    # 8.6e-6 (pressure) and 1.7e-5 (flow); each solver's own grid error is about 1e-5.
    (p, q), = against_reference(tmp_path, "cca", 1.1, 5, ["common_carotid_artery"]).values()
    assert p < 1e-4 and q < 1e-4


def test_the_bifurcation_agrees_with_an_independent_solver(tmp_path):
    # Three cycles from rest (not yet periodic: both start alike, so they must agree anyway).
    # Measured: 7.1e-6 and 2.6e-5 in the parent, 1.1e-5 and 4.9e-5 in a daughter.
    for v, (p, q) in against_reference(tmp_path, "ibif", 1.1, 3, ["parent", "d1"]).items():
        assert p < 1e-4 and q < 1e-4, v


def reflection(run_dir, whole_dir, column, whole_column):
    """Incident peak at z = 1.25 cm and the largest departure from the whole tube afterwards,
    relative to it."""
    a, w = read_series(run_dir), read_series(whole_dir)
    t = w["time"]
    assert len(a["time"]) == len(t)
    incident = w[whole_column][t < REFLECTION_WINDOW[0]].max()
    window = (t > REFLECTION_WINDOW[0]) & (t <= REFLECTION_WINDOW[1])
    return np.abs(a[column] - w[whole_column])[window].max() / incident, incident


def test_an_outlet_fmu_on_a_port_converges_to_the_networks_own_windkessel(tmp_path):
    # scenes/boileau-cca-outlet-fmu.toml: the carotid's RCR as a separate rcr FMU on a port,
    # staggered, against the network's own RCR (scenes/boileau-cca.toml), over the last of 8
    # cycles. The staggered outlet lags the capacitor by a communication step, so the
    # difference is first order in it. Measured: 1.09e-3, 5.47e-4 and 2.73e-4 of the pulse
    # pressure (mid-vessel, relative L2) at steps of 1.1e-3, 5.5e-4 and 2.75e-4 s.
    stop, period = 8.8, 1.1
    assert run_scene(ROOT / "scenes/boileau-cca.toml", tmp_path / "own", stop, check=True)["status"] == "ok"
    own = read_series(tmp_path / "own")
    last = own["time"] > stop - period - 1e-9
    column = "network.common_carotid_artery.mid.pressure"
    reference = own[column][last]
    differences = []
    for step in (1.1e-3, 5.5e-4):
        out = tmp_path / f"port-{step}"
        assert run_scene(ROOT / "scenes/boileau-cca-outlet-fmu.toml", out, stop, sets=[f"time.step={step}"], check=True)["status"] == "ok"
        s = read_series(out)
        p = np.interp(own["time"][last], s["time"], s[column])
        differences.append(np.sqrt(np.mean((p - reference) ** 2)) / (reference.max() - reference.min()))
    order = np.log2(differences[0] / differences[1])
    print(f"outlet FMU on a port against the network's RCR: {differences[0]:.2e} and {differences[1]:.2e} of the pulse pressure; order {order:.2f}")
    assert differences[0] < 2e-3
    assert 0.9 < order < 1.1


def test_a_pulse_crosses_the_3d_1d_interface_and_reflects_by_five_percent(tmp_path):
    # Half 3D and half 1D (scenes/tube-3d-1d.toml) against the whole 10 cm tube in 3D (the
    # same mesh density, 80 cells along) and in 1D (scenes/tube-1d-network.toml).
    stop = REFLECTION_WINDOW[1]
    half = run_scene(ROOT / "scenes/tube-3d-1d.toml", tmp_path / "half", stop, check=True)
    assert half["status"] == "ok", half
    probes = "[0.0, 1.25, 2.5, 3.75, 5.0, 7.5]"
    whole_3d = ["geometry.tube.length=10.0", "geometry.tube.along=80"] + [f"components.{c}.config.probes={probes}" for c in ("fluid", "wall")] + ['components.wall.parameters={ h = 0.1, E = 3e6, nu = 0.3, rho_s = 1.2, "outlet_ring.c_s" = 1e3 }', 'output.variables=["fluid.probe[2].pressure", "fluid.probe[6].pressure"]']
    assert run_scene(ROOT / "scenes/tube-3d.toml", tmp_path / "whole3d", stop, sets=whole_3d, check=True)["status"] == "ok"
    assert run_scene(ROOT / "scenes/tube-1d-network.toml", tmp_path / "whole1d", stop, check=True)["status"] == "ok"
    r_3d, incident = reflection(tmp_path / "half", tmp_path / "whole3d", "fluid.probe[2].pressure", "fluid.probe[2].pressure")
    # The 1D tube alone has no interface at 5 cm: its background is the largest |p| in the
    # window over the incident peak.
    w1 = read_series(tmp_path / "whole1d")
    t = w1["time"]
    incident_1d = w1["tube.first.mid.pressure"][t < REFLECTION_WINDOW[0]].max()
    background_1d = np.abs(w1["tube.first.mid.pressure"][(t > REFLECTION_WINDOW[0]) & (t <= stop)]).max() / incident_1d
    # The transmitted pulse's peak at z = 7.5 cm, in the 1D half, against the whole tube in 1D
    # and in 3D (whose coarse mesh steepens the pulse: its peak grows along the tube, so that
    # ratio is printed for the docs, not checked).
    h, w3 = read_series(tmp_path / "half"), read_series(tmp_path / "whole3d")
    peak = h["distal.distal.mid.pressure"].max()
    to_1d, to_3d = peak / w1["tube.distal.mid.pressure"].max(), peak / w3["fluid.probe[6].pressure"].max()
    print(f"incident {incident:.0f} dyn/cm²; reflection at the 3D–1D interface {r_3d:.4f}; 1D background {background_1d:.1e}; "
          f"transmitted peak over the whole tube's: {to_1d:.4f} (1D), {to_3d:.4f} (3D)")
    # Measured when this was written: 0.0519, 2.2e-4, 1.012 and 0.763.
    assert r_3d < 0.07
    assert background_1d < 1e-3
    assert 0.95 < to_1d < 1.05
