"""HydraulicServo.fmu as Model Exchange through fmpy: both interfaces in one
valid modelDescription, CVode against the Co-Simulation interface, the
open stroke refused with a message, and directional derivatives in both
interfaces against central finite differences."""

import ctypes
import math
import pathlib
import random

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.validation import validate_fmu

from conftest import MESSAGES, _callbacks, assert_fmutool_check_passes

ROOT = pathlib.Path(__file__).resolve().parent.parent
PLANT = ROOT / "dist" / "HydraulicServo.fmu"
MD = read_model_description(str(PLANT)) if PLANT.is_file() else None
STATES = ["P1", "P2", "v", "y"]
# Model Exchange's state vector: the four of eqs. (1a)-(1d) and the servo
# valve's spool (always declared; constant with valve_bandwidth = 0).
ME_STATES = STATES + ["spool", "spool_rate"]
NX = len(ME_STATES)
INPUTS = ["u", "d", "F_load"]
_N = [0]


@pytest.fixture(scope="module", autouse=True)
def built():
    if not PLANT.is_file():
        pytest.fail(f"{PLANT} is missing: run ./build-fmu.sh")


@pytest.fixture(scope="module")
def unzipped():
    return extract(str(PLANT))


def vr(name):
    return next(v.valueReference for v in MD.modelVariables if v.name == name)


def instance(unzipped, cls):
    _N[0] += 1
    name = f"plant-me-{_N[0]}"
    ident = (MD.modelExchange if cls is FMU2Model else MD.coSimulation).modelIdentifier
    fmu = cls(guid=MD.guid, unzipDirectory=unzipped, modelIdentifier=ident, instanceName=name)
    fmu.instantiate(callbacks=_callbacks(), loggingOn=True)
    return fmu, name


def messages(name):
    return [m for n, _, _, m in MESSAGES if n == name]


def test_both_interfaces_are_declared_and_valid():
    assert validate_fmu(str(PLANT)) == []
    assert MD.modelExchange.modelIdentifier == MD.coSimulation.modelIdentifier
    assert MD.modelExchange.providesDirectionalDerivative
    assert MD.coSimulation.providesDirectionalDerivative
    assert MD.numberOfEventIndicators == 0
    ders = {d.variable.name: [k.name for k in d.dependencies] for d in MD.derivatives}
    assert [d.variable.derivative.name for d in MD.derivatives] == ME_STATES
    assert sorted(ders["der(P1)"]) == sorted(["P1", "v", "y", "u", "d", "spool"])
    assert sorted(ders["der(P2)"]) == sorted(["P2", "v", "y", "u", "d", "spool"])
    assert sorted(ders["der(v)"]) == sorted(["P1", "P2", "v", "y", "d", "F_load"])
    assert sorted(ders["der(y)"]) == sorted(["v", "d"])
    assert sorted(ders["der(spool)"]) == ["spool_rate"]
    assert sorted(ders["der(spool_rate)"]) == sorted(["spool", "spool_rate", "u"])
    # The derivatives of eqs. (1a)-(1d) came after every other variable of
    # the paper's table and keep their value references (46-49); the
    # spool's, appended later, follow its states.
    names = [v.name for v in MD.modelVariables]
    assert names[46:50] == ["der(P1)", "der(P2)", "der(v)", "der(y)"]
    assert names[50:54] == ["spool", "spool_rate", "der(spool)", "der(spool_rate)"]


def test_fmutool_check_passes():
    assert_fmutool_check_passes(PLANT)


def u_profile(k):
    """u on the 1 ms grid: 0.005 A for 0.5 s, then the open-loop sine
    u_k = 0.02*sin(2*pi*5*t_k)."""
    t = k * 1e-3
    return 0.005 if t < 0.5 else 0.02 * math.sin(2 * math.pi * 5 * t)


T_END = 1.0
N = round(T_END / 1e-3)


def me_run():
    """CVode on the Model Exchange interface, u held on the 1 ms grid (an
    input step at every grid point)."""
    rows = []
    for k in range(N):
        rows.append((k * 1e-3, u_profile(k), 0.1))
        rows.append(((k + 1) * 1e-3, u_profile(k), 0.1))
    sig = np.array(rows, dtype=[("time", float), ("u", float), ("d", float)])
    return simulate_fmu(str(PLANT), fmi_type="ModelExchange", solver="CVode",
                        relative_tolerance=1e-10, stop_time=T_END, input=sig,
                        output_interval=1e-3, output=STATES)


def cs_run(unzipped):
    """The Co-Simulation interface stepped on the same 1 ms grid."""
    fmu, _ = instance(unzipped, FMU2Slave)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    out = {n: [] for n in ["time"] + STATES}
    vrs = [vr(n) for n in STATES]

    def record(t):
        out["time"].append(t)
        for n, x in zip(STATES, fmu.getReal(vrs)):
            out[n].append(x)

    record(0.0)
    for k in range(N):
        fmu.setReal([vr("u"), vr("d")], [u_profile(k), 0.1])
        fmu.doStep(k * 1e-3, 1e-3)
        record((k + 1) * 1e-3)
    fmu.terminate()
    fmu.freeInstance()
    return {n: np.array(x) for n, x in out.items()}


def test_cvode_model_exchange_agrees_with_co_simulation(unzipped):
    me, cs = me_run(), cs_run(unzipped)
    # Compare at the common 1 ms grid points.
    t_me = np.round(me["time"] / 1e-3).astype(int)
    idx = {k: i for i, k in enumerate(t_me)}
    ks = [k for k in range(N + 1) if k in idx]
    assert len(ks) > 0.99 * (N + 1)
    tol = {"y": 1e-6, "P1": 1e-5, "P2": 1e-5}
    for n, rel in tol.items():
        a = np.array([me[n][idx[k]] for k in ks])
        b = cs[n][ks]
        scale = np.max(np.abs(b))
        err = np.max(np.abs(a - b)) / scale
        assert err <= rel, (n, err)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_leaving_the_open_stroke_is_refused_with_a_message(unzipped):
    # Without end stops, a constant opening drives the rod out of the stroke.
    with pytest.raises(Exception):
        simulate_fmu(str(PLANT), fmi_type="ModelExchange", solver="CVode",
                     stop_time=3.0, start_values={"end_stops": False, "u": 0.02})
    fmu, name = instance(unzipped, FMU2Model)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setBoolean([vr("end_stops")], [False])
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    x = (ctypes.c_double * NX)(1e7, 1e7, 0.0, 0.31, 0.0, 0.0)
    with pytest.raises(FMICallException):
        fmu.setContinuousStates(x, NX)
    assert any("leaves the stroke" in m for m in messages(name)), messages(name)
    fmu.freeInstance()


ROW_SCALE = {"der(P1)": 1e7, "der(P2)": 1e7, "der(v)": 1.0, "der(y)": 0.1, "Q1": 1e-4,
             "Q2": 1e-4, "F_hyd": 1e4, "F_stop": 1e4, "y": 0.1, "v": 1.0, "P1": 1e7, "P2": 1e7,
             "der(spool)": 10.0, "der(spool_rate)": 1e4}
STEP_FLOOR = {"P1": 1e5, "P2": 1e5, "v": 0.1, "y": 0.01, "u": 1e-3, "d": 0.1, "F_load": 1e4,
              "spool": 1e-3, "spool_rate": 1.0}


def check_columns(jac, fd, rows, what):
    """Each column's largest row-scaled error within 1e-6 of its largest
    row-scaled entry."""
    for j in range(len(jac[0])):
        err = max(abs(jac[i][j] - fd[i][j]) / ROW_SCALE[r] for i, r in enumerate(rows))
        norm = max(abs(jac[i][j]) / ROW_SCALE[r] for i, r in enumerate(rows))
        assert err <= 1e-6 * norm or err < 1e-12, (what, j, jac, fd)


def central_differences(evaluate, z, knowns, nrows):
    """The Jacobian of `evaluate` at z by central differences, a column per
    known (its step scaled by STEP_FLOOR), `nrows` rows."""
    fd = [[0.0] * len(knowns) for _ in range(nrows)]
    for j, n in enumerate(knowns):
        h = 1e-6 * max(abs(z[j]), STEP_FLOOR[n])
        zp, zm = list(z), list(z)
        zp[j] += h
        zm[j] -= h
        fp, fm = evaluate(zp), evaluate(zm)
        for i in range(nrows):
            fd[i][j] = (fp[i] - fm[i]) / (2 * h)
    return fd


def random_point(rng):
    x = [rng.uniform(2e5, 2.9e7), rng.uniform(2e5, 2.9e7), rng.uniform(-0.5, 0.5),
         rng.uniform(-0.049, 0.269)]
    w = [rng.choice([-1, 1]) * rng.uniform(1e-4, 0.03), rng.uniform(-0.2, 0.2),
         rng.uniform(-5e3, 5e3)]
    # The spool (x_v inside its travel), drawn last: the points of eqs. (1)
    # stay those of the tests before the spool existed.
    spool = [rng.choice([-1, 1]) * rng.uniform(1e-4, 0.019), rng.uniform(-5.0, 5.0)]
    return x + spool, w


@pytest.mark.parametrize("bandwidth", [0.0, 100.0], ids=["static_valve", "spool_100Hz"])
def test_model_exchange_directional_derivatives_match_central_differences(unzipped, bandwidth):
    rng = random.Random(7)
    fmu, _ = instance(unzipped, FMU2Model)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr("valve_bandwidth")], [bandwidth])
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    outputs = ["y", "v", "P1", "P2", "Q1", "Q2", "F_hyd", "F_stop"]
    rows = [f"der({n})" for n in ME_STATES] + outputs
    knowns = ME_STATES + INPUTS
    out_vrs = [vr(n) for n in outputs]

    def evaluate(z):
        fmu.setContinuousStates((ctypes.c_double * NX)(*z[:NX]), NX)
        fmu.setReal([vr(n) for n in INPUTS], z[NX:])
        dx = (ctypes.c_double * NX)()
        fmu.getDerivatives(dx, NX)
        return list(dx) + fmu.getReal(out_vrs)

    for _ in range(100):
        x, w = random_point(rng)
        z = x + w
        fd = central_differences(evaluate, z, knowns, len(rows))
        evaluate(z)
        jac = [[0.0] * len(knowns) for _ in rows]
        for j, n in enumerate(knowns):
            col = fmu.getDirectionalDerivative([vr(r) for r in rows], [vr(n)], [1.0])
            for i, c in enumerate(col):
                jac[i][j] = c
        check_columns(jac, fd, rows, ("ME", z))
        if bandwidth == 0.0:
            # A static valve: the spool's states change nothing, and are constant.
            spool = [knowns.index("spool"), knowns.index("spool_rate")]
            assert all(jac[i][j] == 0.0 for i in range(len(rows)) for j in spool)
            assert all(jac[rows.index(r)][j] == 0.0 for r in ("der(spool)", "der(spool_rate)")
                       for j in range(len(knowns)))
    fmu.terminate()
    fmu.freeInstance()


def test_co_simulation_directional_derivatives_match_central_differences(unzipped):
    """Outputs with respect to inputs at the communication point (the state
    fixed): the valve flows and the end-stop force feed through."""
    rng = random.Random(8)
    fmu, _ = instance(unzipped, FMU2Slave)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    rows = ["y", "v", "P1", "P2", "Q1", "Q2", "F_hyd", "F_stop"]
    row_vrs = [vr(n) for n in rows]

    def outputs_at(w):
        fmu.setReal([vr(n) for n in INPUTS], w)
        return fmu.getReal(row_vrs)

    t = 0.0
    for _ in range(100):
        _, w = random_point(rng)
        fmu.setReal([vr(n) for n in INPUTS], w)
        fmu.doStep(t, 1e-3)
        t += 1e-3
        fd = central_differences(outputs_at, w, INPUTS, len(rows))
        fmu.setReal([vr(n) for n in INPUTS], w)
        jac = [[0.0] * 3 for _ in rows]
        for j, n in enumerate(INPUTS):
            col = fmu.getDirectionalDerivative(row_vrs, [vr(n)], [1.0])
            for i, c in enumerate(col):
                jac[i][j] = c
        assert all(jac[i][j] == 0.0 for i in range(4) for j in range(3))
        check_columns(jac, fd, rows, ("CS", t, w))
    fmu.terminate()
    fmu.freeInstance()
