"""The example FMU Dahlquist.fmu (der(x) = -k*x) as Model Exchange through
fmpy: both interfaces in one valid modelDescription, CVode against the
analytic solution, directional derivatives against central finite
differences, and refusals with a message."""

import ctypes
import math
import pathlib
import random

import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.validation import validate_fmu

from conftest import MESSAGES, _callbacks

ROOT = pathlib.Path(__file__).resolve().parent.parent
DAHLQUIST = ROOT / "dist" / "Dahlquist.fmu"
MD = read_model_description(str(DAHLQUIST)) if DAHLQUIST.is_file() else None
_N = [0]


@pytest.fixture(scope="module", autouse=True)
def built():
    if not DAHLQUIST.is_file():
        pytest.fail(f"{DAHLQUIST} is missing: run ./build-fmu.sh")


def vr(name):
    return next(v.valueReference for v in MD.modelVariables if v.name == name)


def instance(cls=FMU2Model):
    _N[0] += 1
    name = f"me-{_N[0]}"
    fmu = cls(guid=MD.guid, unzipDirectory=extract(str(DAHLQUIST)),
              modelIdentifier=MD.modelExchange.modelIdentifier, instanceName=name)
    fmu.instantiate(callbacks=_callbacks(), loggingOn=True)
    return fmu, name


def messages(name):
    return [m for n, _, _, m in MESSAGES if n == name]


def in_continuous_time(k=1.0, x_start=1.0):
    fmu, name = instance()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr("k"), vr("x_start")], [k, x_start])
    fmu.exitInitializationMode()
    assert fmu.newDiscreteStates()[0] is False
    fmu.enterContinuousTimeMode()
    return fmu, name


def test_both_interfaces_are_declared_and_valid():
    assert validate_fmu(str(DAHLQUIST)) == []
    assert MD.modelExchange.modelIdentifier == MD.coSimulation.modelIdentifier
    assert MD.modelExchange.providesDirectionalDerivative
    assert MD.coSimulation.providesDirectionalDerivative
    [der] = MD.derivatives
    assert der.variable.name == "der(x)"
    assert der.variable.derivative.name == "x"
    assert [d.name for d in der.dependencies] == ["x"]


def test_cvode_matches_the_analytic_solution():
    k, x0 = 0.8, 3.0
    res = simulate_fmu(str(DAHLQUIST), fmi_type="ModelExchange", solver="CVode",
                       relative_tolerance=1e-10, stop_time=4.0, output_interval=0.05,
                       start_values={"k": k, "x_start": x0}, output=["x", "der(x)"])
    exact = [x0 * math.exp(-k * t) for t in res["time"]]
    err = max(abs(a - b) / x0 for a, b in zip(res["x"], exact))
    assert err < 1e-7, err
    # der(x) is -k*x at every output point.
    assert max(abs(d + k * x) for d, x in zip(res["der(x)"], res["x"])) < 1e-12


def test_derivatives_equal_the_right_hand_side():
    fmu, _ = in_continuous_time(k=1.5)
    x = (ctypes.c_double * 1)(0.25)
    fmu.setContinuousStates(x, 1)
    dx = (ctypes.c_double * 1)()
    fmu.getDerivatives(dx, 1)
    assert dx[0] == -1.5 * 0.25
    nominal = (ctypes.c_double * 1)()
    fmu.getNominalsOfContinuousStates(nominal, 1)
    assert nominal[0] == 1.0
    fmu.terminate()
    fmu.freeInstance()


def test_directional_derivatives_match_central_differences():
    rng = random.Random(11)
    fmu, _ = in_continuous_time()
    vx, vd = vr("x"), vr("der(x)")
    for _ in range(100):
        k, x = rng.uniform(0.0, 50.0), rng.uniform(-10.0, 10.0)
        fmu.enterEventMode()
        fmu.setReal([vr("k")], [k])
        fmu.newDiscreteStates()
        fmu.enterContinuousTimeMode()
        h = 1e-6 * max(1.0, abs(x))

        def f(xi):
            fmu.setContinuousStates((ctypes.c_double * 1)(xi), 1)
            dx = (ctypes.c_double * 1)()
            fmu.getDerivatives(dx, 1)
            return dx[0], fmu.getReal([vx])[0]

        (dp, xp), (dm, xm) = f(x + h), f(x - h)
        fd = [(dp - dm) / (2 * h), (xp - xm) / (2 * h)]
        fmu.setContinuousStates((ctypes.c_double * 1)(x), 1)
        jd = fmu.getDirectionalDerivative([vd, vx], [vx], [1.0])
        for a, b in zip(jd, fd):
            assert abs(a - b) <= 1e-6 * max(1.0, abs(b)), (k, x, jd, fd)
    fmu.terminate()
    fmu.freeInstance()


def test_co_simulation_directional_derivatives_take_inputs_only():
    """Dahlquist has no inputs: a state is refused as a known in
    Co-Simulation, and an empty seed is answered."""
    fmu, name = instance(FMU2Slave)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    assert fmu.getDirectionalDerivative([vr("x")], [], []) == [0.0]
    with pytest.raises(FMICallException):
        fmu.getDirectionalDerivative([vr("x")], [vr("x")], [1.0])
    assert any("is not a Real input" in m for m in messages(name)), messages(name)
    fmu.freeInstance()


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_states_and_time_are_refused(bad):
    fmu, name = in_continuous_time()
    with pytest.raises(FMICallException):
        fmu.setContinuousStates((ctypes.c_double * 1)(bad), 1)
    assert any("fmi2SetContinuousStates" in m and "not finite" in m
               for m in messages(name)), messages(name)
    fmu.freeInstance()
    fmu, name = in_continuous_time()
    with pytest.raises(FMICallException):
        fmu.setTime(bad)
    assert any("fmi2SetTime" in m and "not finite" in m for m in messages(name))
    fmu.freeInstance()


def test_a_wrong_state_count_and_a_wrong_mode_are_refused():
    fmu, name = in_continuous_time()
    with pytest.raises(FMICallException):
        fmu.getDerivatives((ctypes.c_double * 2)(), 2)
    assert any("nx" in m or "length = 2" in m for m in messages(name)), messages(name)
    fmu.freeInstance()
    fmu, name = in_continuous_time()
    with pytest.raises(FMICallException):
        fmu.newDiscreteStates()
    assert any("fmi2NewDiscreteStates: not allowed in state ContinuousTimeMode" in m
               for m in messages(name)), messages(name)
    fmu.freeInstance()
