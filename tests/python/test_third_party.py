"""FMUs this project did not build, coupled in place of an outlet of windkessel-0d by changing
only that outlet's lines of the scene: a resistance outlet written in C against the FMI 2.0
headers fmpy ships, compiled here with gcc and packaged by hand (fmpy validates and runs it
too), and an RCR outlet built with pythonfmu, whose binary needs libpython loaded by the
master."""

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import fmpy
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import MASTER, ROOT

HERE = Path(__file__).parent / "third_party"


@pytest.fixture(scope="module")
def third_party_fmu(tmp_path_factory):
    out = tmp_path_factory.mktemp("third_party")
    headers = Path(fmpy.__file__).parent / "c-code"
    assert (headers / "fmi2Functions.h").exists(), "fmpy ships the FMI 2.0 headers in c-code/"
    so = out / "thirdparty_resistance.so"
    subprocess.run(["gcc", "-shared", "-fPIC", "-O2", "-Wall", "-Werror", f"-I{headers}", str(HERE / "resistance.c"), "-o", str(so)], check=True)
    fmu = out / "thirdparty-resistance.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(HERE / "modelDescription.xml", "modelDescription.xml")
        z.write(so, "binaries/linux64/thirdparty_resistance.so")
    return fmu


def test_fmpy_validates_and_runs_it(third_party_fmu):
    assert validate_fmu(str(third_party_fmu)) == []
    r = simulate_fmu(str(third_party_fmu), stop_time=0.01, start_values={"R": 10.0, "flow": 2.0})
    assert r["pressure"][-1] == 20.0


def master_run(scene_text, tmp_path, name):
    scene = tmp_path / f"{name}.toml"
    scene.write_text(scene_text)
    out = tmp_path / name
    if not Path(MASTER).exists():
        pytest.fail(f"{MASTER} is missing: run `cargo xtask test`, which builds it")
    p = subprocess.run([MASTER, "run", str(scene), "--out", str(out), "--quiet", "--fmu-dir", str(ROOT / "target" / "fmu")], capture_output=True, text=True)
    return p, out


def scene_with_outlet4(fmu_path, parameters):
    text = (ROOT / "scenes" / "windkessel-0d.toml").read_text()
    old = '[components.outlet4]\nfmu = "rcr"\nparameters = { Rp = 150.0, Rd = 2500.0, C = 3.17e-4, Pd = 0.0, P0 = 1.0666e5 }'
    assert old in text
    return text.replace(old, f'[components.outlet4]\npath = "{fmu_path}"\nparameters = {parameters}')


def read_series(out):
    import numpy as np
    return np.genfromtxt(out / "series.csv", delimiter=",", names=True)


def test_the_master_couples_it_as_an_outlet(third_party_fmu, tmp_path):
    p, out = master_run(scene_with_outlet4(third_party_fmu, "{ R = 2650.0 }"), tmp_path, "swapped")
    assert p.returncode == 0, p.stderr
    s = read_series(out)
    q, p4 = s["inflowflow"], s["outlet4pressure"]
    # The C FMU holds its input over the step (canInterpolateInputs = false), so the pressure
    # at t_{k+1} is R times the flow it was given at t_k.
    for k in range(len(q) - 1):
        assert abs(p4[k + 1] - 2650.0 * 0.636 * q[k]) <= 1e-9 * (1.0 + abs(p4[k + 1]))


def test_its_printf_style_error_message_reaches_the_user(third_party_fmu, tmp_path):
    p, out = master_run(scene_with_outlet4(third_party_fmu, "{ R = -5.0 }"), tmp_path, "negative")
    assert p.returncode == 1
    assert "R = -5 is negative; a resistance must be >= 0 (instance outlet4)" in p.stderr, p.stderr
    assert '"status": "error"' in (out / "summary.json").read_text()


def test_a_nan_output_stops_the_run_with_the_component_step_and_time(third_party_fmu, tmp_path):
    # The C FMU does not check its parameters: R = nan makes its pressure NaN.
    p, out = master_run(scene_with_outlet4(third_party_fmu, "{ R = nan }"), tmp_path, "nan")
    assert p.returncode == 3, p.stderr
    assert "output 'outlet4.pressure' element 1 of component 'outlet4' is NaN" in p.stderr, p.stderr
    summary = (out / "summary.json").read_text()
    assert '"status": "diverged"' in summary
    # Everything up to the failure is on disk: the header and the initial row.
    assert len((out / "series.csv").read_text().splitlines()) >= 1


ONE_CYCLE = ("stop = 8.955223880597014   # 10 cycles of 60/67 s", "stop = 0.8955223880597014")


@pytest.fixture(scope="module")
def pythonfmu_rcr(tmp_path_factory):
    """An RCR outlet built with pythonfmu (third_party/pyrcr.py): its binary calls the Python
    runtime without linking libpython, which the master's importer must load for it."""
    import sys

    out = tmp_path_factory.mktemp("pythonfmu")
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(HERE / "pyrcr.py"), "-d", str(out)], check=True, capture_output=True)
    return out / "pyrcr.fmu"


def test_a_pythonfmu_outlet_runs_in_the_master_as_its_own_equations_say(pythonfmu_rcr, tmp_path):
    import numpy as np

    rp, c, rd, pd, p0 = 150.0, 3.17e-4, 2500.0, 0.0, 1.0666e5
    scene = scene_with_outlet4(pythonfmu_rcr, f"{{ Rp = {rp}, C = {c}, Rd = {rd}, Pd = {pd}, P0 = {p0} }}")
    scene = scene.replace(*ONE_CYCLE)
    p, out = master_run(scene, tmp_path, "pythonfmu")
    assert p.returncode == 0, p.stderr
    s = read_series(out)
    t, q, p4 = s["time"], 0.636 * s["inflowflow"], s["outlet4pressure"]
    assert len(t) == 1001
    # The outlet holds the flow it was given at t_k over the step and integrates its
    # compliance exactly: the same recurrence here must give its pressures.
    pc = p0
    for k in range(len(t) - 1):
        target = pd + rd * q[k]
        pc = target + (pc - target) * np.exp(-(t[k + 1] - t[k]) / (rd * c))
        assert abs(p4[k + 1] - (pc + rp * q[k])) <= 1e-9 * abs(p4[k + 1]), (k, p4[k + 1], pc + rp * q[k])
    # Against the project's RCR on the unchanged scene, which takes the flow as linear over
    # the step: the two flows differ by at most a step's change |Δq|, and the outlet's gain
    # from flow to pressure is at most Rp + Rd.
    own, own_out = master_run((ROOT / "scenes" / "windkessel-0d.toml").read_text().replace(ONE_CYCLE[0], ONE_CYCLE[1]), tmp_path, "own")
    assert own.returncode == 0, own.stderr
    reference = read_series(own_out)["outlet4pressure"]
    lag = (rp + rd) * np.max(np.abs(np.diff(q)))
    assert np.max(np.abs(p4 - reference)) <= lag, (np.max(np.abs(p4 - reference)), lag)
