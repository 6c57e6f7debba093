"""`python -m cosim linearize`: the trim point is an equilibrium of the FMU's
own derivatives, the linear model's eigenvalues equal those of an
independent central-difference linearization, an unreachable position is
refused with a message, and --set values are recorded. The Model Exchange
plumbing (derivatives, directional derivatives by name) is also checked on
the example FMU Dahlquist.fmu, whose Jacobian is known exactly."""

import json
import math
import pathlib

import numpy as np
import pytest
from fmpy import read_model_description

from cosim import linearize
from cosim.__main__ import main

ROOT = pathlib.Path(__file__).resolve().parent.parent
PLANT = ROOT / "dist" / "HydraulicServo.fmu"
DAHLQUIST = ROOT / "dist" / "Dahlquist.fmu"


def _plant_me_reason():
    if not PLANT.is_file():
        return f"{PLANT} is missing: run ./build-fmu.sh"
    md = read_model_description(str(PLANT))
    if md.modelExchange is None or not md.modelExchange.providesDirectionalDerivative:
        return "HydraulicServo.fmu has no Model Exchange interface with directional derivatives"
    return None


needs_plant_me = pytest.mark.skipif(_plant_me_reason() is not None, reason=str(_plant_me_reason()))


def test_me_plumbing_on_the_example_fmu():
    if not DAHLQUIST.is_file():
        pytest.fail(f"{DAHLQUIST} is missing: run ./build-fmu.sh")
    k = 0.7
    m = linearize.MEModel(DAHLQUIST, {"k": k})
    try:
        assert m.states == ["x"] and m.derivatives_of == {"x": "der(x)"}
        for x in (2.5, -1.0, 0.0):
            assert m.derivatives([x])[0] == pytest.approx(-k * x, rel=1e-15, abs=0.0)
            assert m.jacobian(["der(x)"], ["x"])[0, 0] == pytest.approx(-k, rel=1e-15)
    finally:
        m.close()


@pytest.fixture(scope="module")
def lin(tmp_path_factory):
    reason = _plant_me_reason()
    if reason:
        pytest.skip(reason)
    out = tmp_path_factory.mktemp("lin")
    assert main(["linearize", "--y", "0.2", "--out", str(out)]) == 0
    return json.loads((out / "linearization.json").read_text()), out


def _fd_A(x0, u0, params=None):
    """A by central differences of fmi2GetDerivatives (steps 1e-6 of the nominals)."""
    m = linearize.MEModel(PLANT, params)
    try:
        order = [m.states.index(n) for n in linearize.STATES]
        inputs = {"u": u0, "d": 0.0, "F_load": 0.0}

        def f(x):
            xs = np.zeros(m.nx)  # the spool states (constant, static valve) at 0
            xs[order] = x
            return m.derivatives(xs, inputs)[order]

        A = np.zeros((4, 4))
        for j, n in enumerate(linearize.STATES):
            h = 1e-6 * linearize.NOMINALS[n]
            xp, xm = np.array(x0, float), np.array(x0, float)
            xp[j] += h
            xm[j] -= h
            A[:, j] = (f(xp) - f(xm)) / (2 * h)
        return A, f(np.array(x0, float))
    finally:
        m.close()


@needs_plant_me
def test_json_has_the_declared_keys(lin):
    res, out = lin
    for key in ("states", "inputs", "outputs", "x0", "u0", "parameters", "A", "B", "C", "D", "eigenvalues"):
        assert key in res, key
    assert res["states"] == ["P1", "P2", "v", "y"]
    assert res["inputs"] == ["u", "d", "F_load"]
    assert res["outputs"] == ["y", "v", "P1", "P2"]
    assert np.shape(res["A"]) == (4, 4) and np.shape(res["B"]) == (4, 3)
    assert np.shape(res["C"]) == (4, 4) and np.shape(res["D"]) == (4, 3)
    assert (out / "bode.png").stat().st_size > 10_000


@needs_plant_me
def test_trim_is_an_equilibrium(lin):
    res, _ = lin
    x0 = res["x0"]
    assert x0[2] == 0.0 and x0[3] == 0.2
    assert res["u0"][1:] == [0.0, 0.0]
    _, f0 = _fd_A(x0, res["u0"][0])
    scaled = [abs(fi) / linearize.NOMINALS[n] for fi, n in zip(f0, linearize.STATES)]
    assert max(scaled) < 1e-9, scaled
    # The holding current is not the closed valve: the spring needs more than
    # the force of equal mid pressures at y = 0.2 m.
    assert res["u0"][0] > 0.0


@needs_plant_me
def test_eigenvalues_match_a_finite_difference_linearization(lin):
    res, _ = lin
    A_fd, _ = _fd_A(res["x0"], res["u0"][0])
    ev_fd = np.linalg.eigvals(A_fd)
    ev = np.array([complex(a, b) for a, b in res["eigenvalues"]])
    assert np.allclose(np.sort_complex(np.linalg.eigvals(np.array(res["A"]))), np.sort_complex(ev),
                       rtol=1e-12, atol=0)
    for lam in ev:
        nearest = ev_fd[np.argmin(np.abs(ev_fd - lam))]
        assert abs(nearest - lam) <= 1e-6 * abs(lam), (lam, nearest)


@needs_plant_me
def test_hydraulic_mode_agrees_with_the_textbook_frequency(lin):
    res, _ = lin
    p = res["parameters"]
    y = res["x0"][3]
    V1, V2 = p["V0"] + p["S1"] * y, p["V0"] - p["S2"] * y
    mt = p["m"] + p["m0"]
    wh = math.sqrt(p["B"] / mt * (p["S1"] ** 2 / V1 + p["S2"] ** 2 / V2) + p["kl"] / mt)
    lam = max((complex(a, b) for a, b in res["eigenvalues"]), key=lambda z: abs(z.imag))
    assert abs(abs(lam) / wh - 1) < 1e-3, (abs(lam), wh)


@needs_plant_me
@pytest.mark.parametrize("y, needle", [(0.5, "outside the stroke"), (-0.2, "outside the stroke"),
                                       (0.28, "beyond the end stops")])
def test_unreachable_position_is_refused(tmp_path, capsys, y, needle):
    assert main(["linearize", "--y", str(y), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert needle in err and "no equilibrium" in err, err
    assert not (tmp_path / "linearization.json").exists()


@needs_plant_me
def test_set_values_appear_in_parameters(tmp_path):
    out = tmp_path / "lin"
    assert main(["linearize", "--y", "0.1", "--set", "kl=150000", "--set", "plant.m=35",
                 "--out", str(out)]) == 0
    res = json.loads((out / "linearization.json").read_text())
    assert res["parameters"]["kl"] == 150000.0 and res["parameters"]["m"] == 35.0
    assert res["set"] == {"kl": 150000.0, "m": 35.0}
    # The set mass is the one linearized: dv/dP1 = S1/(m + m0).
    p = res["parameters"]
    assert res["A"][2][0] == pytest.approx(p["S1"] / (p["m"] + p["m0"]), rel=1e-12)
    _, f0 = _fd_A(res["x0"], res["u0"][0], {"kl": 150000.0, "m": 35.0})
    assert max(abs(fi) / linearize.NOMINALS[n] for fi, n in zip(f0, linearize.STATES)) < 1e-9


def test_bad_set_is_refused(tmp_path, capsys):
    assert main(["linearize", "--set", "kl", "--out", str(tmp_path)]) == 2
    assert "expected NAME=VALUE" in capsys.readouterr().err


@needs_plant_me
def test_trim_agrees_with_the_plants_still_start(lin):
    # The Co-Simulation interface's init = equilibrium solves the same balance
    # with its own solver (plain Rust, a finite-difference Newton method).
    from cosim.fmu import FMU

    res, _ = lin
    f = FMU(PLANT, "still-start", unique=True).instantiate()
    try:
        f.init({"init": "equilibrium", "y_start": 0.2})
        u_trim, P1, P2 = f.get("u_trim"), f.get("P1"), f.get("P2")
    finally:
        f.close()
    assert res["u0"][0] == pytest.approx(u_trim, rel=1e-9)
    assert res["x0"][:2] == pytest.approx([P1, P2], rel=1e-12)
