"""The plant beyond the paper's idealisation, through fmpy: end stops (on by
default), cavitation through an entrained-air bulk modulus (off by default),
and the still start (init = equilibrium, output u_trim). Also: with the
defaults, the paper's closed loop is bit-identical to the plant without end
stops, so the stops never touch the paper's scenarios."""

import dataclasses
import math

import numpy as np
import pytest

from conftest import real_outputs
from cosim import metrics, runner, scenarios

ERROR = 3


def raw(c, fname, *args):
    """Calls an FMI function directly, returning its status (no exception)."""
    return c.slave._functions[fname](*args)


def exit_init_error(c, params):
    """Sets params in initialization mode; returns (status, messages) of fmi2ExitInitializationMode."""
    c.slave.setupExperiment(startTime=0.0)
    c.slave.enterInitializationMode()
    for name, value in params.items():
        c.set(name, value)
    st = raw(c, "fmi2ExitInitializationMode", c.slave.component)
    return st, [m for s, cat, m in c.messages if s >= ERROR]


# ------------------------------------------------------------------ end stops

def test_full_current_runs_into_each_stop_and_is_held_there(make):
    c = make("plant").init({"kl": 0.0})
    y_min, y_max = c.get("y_min"), c.get("y_max")
    outs = real_outputs(c)
    vrs = [c.vr[n] for n in outs]
    h = 1e-3
    ys = []
    for k in range(2000):
        c.set("u", 0.02 if k < 1000 else -0.02)
        c.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        row = c.slave.getReal(vrs)
        assert all(math.isfinite(x) for x in row), dict(zip(outs, row))
        ys.append(row[outs.index("y")])
        if k == 999:
            # Held at the upper stop by the stop's force, pressures finite and >= 0.
            assert abs(ys[-1] - y_max) < 2e-3
            assert c.get("F_stop") < -1e4 and c.get("P2") >= 0.0
    ys = np.array(ys)
    assert ys.min() >= y_min - 2e-3 and ys.max() <= y_max + 2e-3, (ys.min(), ys.max())
    assert ys[:1000].max() >= y_max - 5e-3, ys[:1000].max()
    assert ys[1000:].min() <= y_min + 5e-3, ys[1000:].min()
    assert abs(ys[-1] - y_min) < 2e-3 and c.get("F_stop") > 0.0


def test_without_end_stops_the_step_stops_at_the_stroke_end_with_an_error(make):
    c = make("plant").init({"kl": 0.0, "end_stops": False})
    c.set("u", 0.02)
    for k in range(2000):
        st = raw(c, "fmi2DoStep", c.slave.component, k * 1e-3, 1e-3, 1)
        if st >= ERROR:
            break
    else:
        pytest.fail("the rod never left the stroke")
    assert any("leaves the stroke" in m for s, cat, m in c.messages if s == ERROR), c.text()


def test_closed_loop_with_y_ref_beyond_the_stop_ends_at_the_stop_with_a_message(make):
    sc = scenarios.select(scenarios.load(), ["realizable_sign"])[0]
    plant = make("plant", logging_on=True).init({**sc.plant, "d": sc.d})
    ctrl = make("controller").init({**sc.controller, "y_ref": 0.35})
    y_max = plant.get("y_max")
    c_in = [ctrl.vr[n] for n in ("y_ref", "y", "v", "P1", "P2")]
    p_out = [plant.vr[n] for n in ("y", "v", "P1", "P2")]
    vu_c, vu_p = [ctrl.vr["u"]], [plant.vr["u"]]
    h = 1e-4
    x = plant.slave.getReal(p_out)
    for k in range(15000):
        ctrl.slave.setReal(c_in, [0.35, *x])
        u = ctrl.slave.getReal(vu_c)
        plant.slave.setReal(vu_p, u)
        plant.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        ctrl.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        x = plant.slave.getReal(p_out)
        assert all(math.isfinite(v) for v in x), (k, x)
    y, v, p1, p2 = x
    assert y_max - 1e-3 < y < y_max + 2e-3, y
    assert abs(v + sc.d) < 1e-3, v
    # Held with finite pressures: P1 at supply, P2 refilling by leakage only
    # (it went below 0 on the way: no cavitation model by default).
    Ps = plant.get("Ps")
    assert abs(p1 - Ps) < 1e-3 * Ps and -0.1 * Ps < p2 < Ps, (p1, p2)
    events = [m for s, cat, m in plant.messages if "end stop" in m]
    assert any("reached the upper end stop" in m for m in events), plant.text()


# ----------------------------------------------------------------- cavitation

def test_scenario_5_with_cavitation_keeps_pressures_positive_and_still_settles():
    sc = scenarios.select(scenarios.load(), ["realizable_sign"])[0]
    sc = dataclasses.replace(sc, plant={**sc.plant, "cavitation": True})
    run = runner.simulate(sc, progress=None)
    p_min = min(run["P1"].min(), run["P2"].min())
    ts, settled = metrics.settling_time(run.t, run["y"], sc.y_ref)
    over = metrics.overshoot(run["y"], sc.y_ref)
    print(f"cavitation: min(P1, P2) = {p_min:.4g} Pa, Ts5% = {ts:.4f} s, overshoot {100 * over:.2f} %")
    assert p_min >= 0.0
    assert settled and ts <= 0.38
    assert over <= 0.03


def test_without_cavitation_the_papers_start_goes_below_zero(make):
    """The other side of the previous test: the same start without the air
    model has P1 < 0 (eq. (1a) has no limit), so the test above can fail."""
    c = make("plant").init({"kl": 150000.0})
    c.set("d", 0.1)
    c.set("u", 0.02)
    p1 = []
    for k in range(100):
        c.slave.fmi2DoStep(c.slave.component, k * 1e-4, 1e-4, 1)
        p1.append(c.get("P1"))
    assert min(p1) < 0.0


# ---------------------------------------------------------------- still start

@pytest.mark.parametrize("y0", [0.1, -0.03, 0.25])
def test_holding_u_trim_keeps_the_rod_still(make, y0):
    c = make("plant").init({"kl": 150000.0, "y_start": y0, "init": "equilibrium"})
    u_trim = c.get("u_trim")
    assert math.isfinite(u_trim) and abs(u_trim) < 0.02
    assert c.get("y") == y0 and c.get("v") == 0.0
    c.set("u", u_trim)
    vrs = [c.vr["y"], c.vr["v"]]
    worst_v = worst_y = 0.0
    for k in range(1000):
        c.slave.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        y, v = c.slave.getReal(vrs)
        worst_v, worst_y = max(worst_v, abs(v)), max(worst_y, abs(y - y0))
    print(f"y_start = {y0}: u_trim = {u_trim:.6e} A, max |v| = {worst_v:.3e}, max |y - y0| = {worst_y:.3e}")
    assert worst_v <= 1e-6 and worst_y <= 1e-6


def test_given_start_has_u_trim_zero_and_is_not_at_rest(make):
    """The default start is not an equilibrium (the reason for init = equilibrium)."""
    c = make("plant").init({"kl": 150000.0})
    assert c.get("u_trim") == 0.0
    c.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    assert abs(c.get("v")) > 0.1


@pytest.mark.parametrize("params, needles", [
    ({"y_start": 0.29}, ["y_start = 0.29 m (290 mm)", "no equilibrium"]),
    ({"F_load": 2e5}, ["init = equilibrium: no equilibrium", "hydraulic force"]),
], ids=["beyond_the_stop", "too_much_load"])
def test_an_unreachable_equilibrium_fails_exit_initialization_with_a_message(make, params, needles):
    c = make("plant")
    st, errors = exit_init_error(c, {"kl": 150000.0, "init": "equilibrium", **params})
    assert st == ERROR
    assert any(all(n in m for n in needles) for m in errors), errors


# ------------------------------------- the paper's scenarios never touch a stop

@pytest.mark.parametrize("name", ["ismc", "realizable_sign"])
def test_paper_scenario_with_default_end_stops_is_bit_identical_to_none(name):
    """Scenario 4 has the largest overshoot (y up to 0.245 m), scenario 5 is
    the paper's headline run: with the default stops every recorded signal
    is bit-identical to the paper's open stroke."""
    sc = scenarios.select(scenarios.load(), [name])[0]
    free = dataclasses.replace(sc, plant={**sc.plant, "end_stops": False})
    a, b = runner.simulate(sc, progress=None), runner.simulate(free, progress=None)
    for col in runner.BUFFER:
        assert np.array_equal(a.data[col], b.data[col]), col
    assert a["y"].max() < 0.25


def test_cosim_limits_writes_its_figures_and_numbers(tmpdir_path):
    from cosim import limits

    names = limits.write_all(tmpdir_path)
    for n in ("stroke_end.png", "cavitation_start.png", "still_start.png", "limits.md"):
        assert n in names and (tmpdir_path / n).stat().st_size > 0
    text = (tmpdir_path / "limits.md").read_text()
    assert "cavitation = true" in text and "u_trim =" in text
    cav = np.loadtxt(tmpdir_path / "cavitation_start.csv", delimiter=",", skiprows=1)
    assert cav[:, 1:3].min() < 0.0 <= cav[:, 3:5].min()
