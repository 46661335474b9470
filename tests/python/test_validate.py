"""Every packaged FMU is valid for fmpy and steps alone with its defaults."""

import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import COMPONENTS, fmu_path


@pytest.mark.parametrize("name", COMPONENTS)
def test_validate_fmu_reports_no_problem(name):
    assert validate_fmu(fmu_path(name)) == []


@pytest.mark.parametrize("name", COMPONENTS)
def test_steps_alone_in_fmpy(name):
    result = simulate_fmu(fmu_path(name), stop_time=0.05, output_interval=1e-3)
    assert len(result) == 51
    for field in result.dtype.names:
        assert all(abs(x) < 1e12 for x in result[field]), field
