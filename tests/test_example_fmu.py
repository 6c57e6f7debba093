"""The example FMU Dahlquist.fmu (der(x) = -k*x), built by the same path as
the others: validated by fmpy and fmutool, and simulated by fmpy against the
analytic solution."""

import math
import pathlib

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import assert_fmutool_check_passes

ROOT = pathlib.Path(__file__).resolve().parent.parent
DAHLQUIST = ROOT / "dist" / "Dahlquist.fmu"


@pytest.fixture(scope="module", autouse=True)
def built():
    if not DAHLQUIST.is_file():
        pytest.fail(f"{DAHLQUIST} is missing: run ./build-fmu.sh")


def test_validate_fmu_reports_no_problems():
    assert validate_fmu(str(DAHLQUIST)) == []


def test_fmutool_check_passes():
    assert_fmutool_check_passes(DAHLQUIST)


def test_initial_unknown_x_depends_on_x_start():
    md = read_model_description(str(DAHLQUIST))
    x = next(u for u in md.initialUnknowns if u.variable.name == "x")
    assert [d.name for d in x.dependencies] == ["x_start"]


def test_simulation_matches_the_analytic_solution():
    k, x0 = 0.8, 3.0
    res = simulate_fmu(str(DAHLQUIST), stop_time=4.0, output_interval=0.05,
                       start_values={"k": k, "x_start": x0}, output=["x", "steps"])
    exact = [x0 * math.exp(-k * t) for t in res["time"]]
    err = max(abs(a - b) for a, b in zip(res["x"], exact))
    assert err < 1e-12, err
    assert res["steps"][-1] == round(4.0 / 0.05)


def test_negative_rate_is_refused_with_its_name():
    messages = []

    def logger(component, instance, status, category, message):
        messages.append(message.decode())

    with pytest.raises(Exception):
        simulate_fmu(str(DAHLQUIST), stop_time=1.0, start_values={"k": -1.0},
                     logger=logger, debug_logging=True)
    assert any("k = -1" in m for m in messages), messages
