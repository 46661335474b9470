"""The aorta (scenes/aorta.toml: the supra-aortic branches as vessels of their own, meshed by
Gmsh when the scene is packaged) on test_aorta.py's coarse CI mesh, 2283 nodes.

Steady inflow into Windkessels whose compliances start at their steady state, Q_k Rd_k: in
steady flow the outlet pressures are all about P = Q / sum(1/(Rp + Rd)) (the 3D pressure
differences are small), so outlet k carries P/(Rp + Rd), the conductances' share of the
inflow. The fluid starts at P and the wall is prestressed by it. After 0.5 s the transient of
the start (the inflow from rest, the outlets' Rp Q_k) has settled enough: the outflow is
within 0.2% of the inflow. The test checks that the branches take their closed-form shares,
that the outflow balances the inflow, and that the fluid's volume change is the wall's swept
volume."""

import numpy as np
import pytest

from aorta_report import FLOWS, RESISTANCES
from run_output import read_series, run_scene, scene_with_gmsh_args
from test_aorta import CI_GMSH_ARGS

Q = 5000.0 / 60.0
DISTAL = [8500.0, 32200.0, 12500.0, 2500.0]
# 560 steps of the scene's 1000 per cycle: 0.5 s.
STOP = 560 * 8.955223880597014e-4


@pytest.fixture(scope="module")
def steady(tmp_path_factory):
    out = tmp_path_factory.mktemp("aorta-steady")
    text = scene_with_gmsh_args(out, "aorta.toml", "ci", CI_GMSH_ARGS).read_text()
    conductances = 1.0 / np.array(RESISTANCES)
    pressure = float(Q / conductances.sum())
    shares = conductances / conductances.sum()
    # The scene's 77.2 mmHg (the fluid's start, the wall's prestress per region, the outlets'
    # P0, overridden below) becomes P; --set cannot reach the dotted region keys.
    assert text.count("1.0293e5") == 9
    text = text.replace("1.0293e5", repr(pressure))
    scene = out / "aorta-steady.toml"
    scene.write_text(text)
    sets = ["components.inflow.parameters.mode=2", f"components.inflow.parameters.mean={Q!r}", "components.inflow.parameters.amplitude=0.0"]
    sets += ["components.fluid.parameters.snapshot_interval=0.0", "components.wall.parameters.snapshot_interval=0.0"]
    sets += [f"components.outlet{k + 1}.parameters.P0={float(Q * shares[k] * DISTAL[k])!r}" for k in range(4)]
    summary = run_scene(scene, out / "run", STOP, sets)
    assert summary["status"] == "ok", summary
    return read_series(out / "run"), shares, pressure


def test_the_branches_take_their_windkessels_closed_form_shares(steady):
    s, shares, pressure = steady
    flows = np.array([s[f][-1] for f in FLOWS])
    print(f"aorta, steady inflow {Q:.2f} mL/s at t = {STOP:.3f} s: outflows {np.round(flows, 3)}, shares {np.round(flows / flows.sum(), 4)}, "
          f"closed form {np.round(shares, 4)}; outlet pressures {np.round([s[f'outlet{k}.pressure'][-1] / pressure for k in range(1, 5)], 4)} of P")
    # Measured: outflow 83.24 mL/s; shares 0.1874, 0.0496, 0.1270, 0.6361 against the closed
    # form's 0.1873, 0.0494, 0.1272, 0.6361 (within 0.5%); outlet pressures 1.012-1.016 P.
    assert abs(flows.sum() / Q - 1) < 0.01
    assert flows / flows.sum() == pytest.approx(shares, rel=0.01)


def test_the_fluid_volume_change_is_the_wall_swept_volume(steady):
    s, _, _ = steady
    t = s["time"]
    net = s["fluid.probe[1].flow"] - sum(s[f] for f in FLOWS)
    fluid = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(t) * (net[1:] + net[:-1]))])
    swept = s["wall.wall.swept_volume"]
    mismatch = np.max(np.abs(fluid - swept)) / max(np.max(np.abs(swept)), 1e-12)
    print(f"aorta, steady inflow: fluid volume change against the swept volume {mismatch:.2e} (largest swept volume {np.max(np.abs(swept)):.2e} cm3)")
    # Measured 3.3e-6; the coupling tolerance is 1e-5 relative.
    assert mismatch < 1e-4
