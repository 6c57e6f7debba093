"""The controller at real sampling rates, through fmpy: the implicit
(backward-Euler) discretization of the sliding-mode laws at communication
steps of 0.5 ms and 1 ms against the plant's true kl = 150 000 N/m and
d = +0.1 m/s, the explicit law's logged-only warning above its step limit,
and the common DefaultExperiment of the two FMUs.

The runs are the scenarios of cosim/scenarios.toml where one exists, else a
scenario 5 or 7 with the step and the law changed; they run once per module,
in parallel processes.
"""

import copy
import os
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from conftest import FMUS
from cosim import runner, scenarios

BAR = 1e5


def variant(base, name, step, **controller):
    (sc,) = scenarios.select(scenarios.load(), [base])
    sc = copy.deepcopy(sc)
    sc.name, sc.step, sc.csv_every = name, step, 1
    sc.controller = {**sc.controller, **controller}
    return sc


def cases():
    implicit = {"discretization": "implicit"}
    return [
        variant("realizable_sign", "full_1ms", 1e-3, **implicit),
        variant("realizable_sign", "full_05ms", 5e-4, **implicit),
        variant("realizable_sign", "full_10us", 1e-5, **implicit),
        variant("realizable_sign", "full_1ms_explicit", 1e-3, discretization="explicit"),
        variant("observer", "observer_sat_1ms", 1e-3, **implicit),
        variant("observer", "observer_sign_1ms", 1e-3, switching="sign", **implicit),
        variant("ismc", "ismc_1ms", 1e-3, **implicit),
    ]


@pytest.fixture(scope="module")
def runs():
    rows = runner.run_many(cases(), jobs=os.cpu_count(), keep_data=True, progress=False)
    errors = [r["error"] for r in rows if r["error"]]
    assert not errors, "\n".join(errors)
    return {r["name"]: r["run"] for r in rows}


def fmt(m):
    return (f"Ts5% = {m['ts5']:.4f} s (settled {m['settled']}), overshoot = {100 * m['overshoot']:.2f} %, "
            f"SSE = {100 * m['sse']:.3f} %, std(u) = {1e3 * m['u_std']:.3f} mA")


def pressures_in_band(r):
    after = r.t >= 0.05
    for p in ("P1", "P2"):
        lo, hi = r[p][after].min(), r[p][after].max()
        assert 0.0 <= lo and hi <= 301 * BAR, f"{p} in [{lo / BAR:.2f}, {hi / BAR:.2f}] bar"


@pytest.mark.parametrize("name", ["full_1ms", "full_05ms"])
def test_implicit_full_state_at_real_rates(runs, name):
    r = runs[name]
    m = r.metrics
    assert m["ts5"] <= 0.40 and m["settled"], fmt(m)
    assert m["overshoot"] <= 0.03, fmt(m)
    assert abs(m["sse"]) <= 0.002, fmt(m)
    assert m["u_std"] <= 1e-3, fmt(m)  # chattering-free
    pressures_in_band(r)


def test_explicit_chatters_at_1ms(runs):
    # The contrast: u = -u_max*sign(sigma_k) toggles between the limits.
    m = runs["full_1ms_explicit"].metrics
    assert m["u_std"] >= 0.01, fmt(m)


@pytest.mark.parametrize("name", ["observer_sat_1ms", "observer_sign_1ms"])
def test_implicit_observer_at_1ms(runs, name):
    r = runs[name]
    m = r.metrics
    assert m["ts5"] <= 0.45 and m["settled"], fmt(m)
    assert m["overshoot"] <= 0.05, fmt(m)
    assert abs(m["sse"]) <= 0.005, fmt(m)
    pressures_in_band(r)


@pytest.mark.parametrize("name", ["observer_sat_1ms", "observer_sign_1ms"])
def test_observer_converges_from_minus_10_cm_at_1ms(runs, name):
    r = runs[name]
    assert r["y_hat"][0] == -0.1
    after = r.t >= 0.05
    # One sample of lag at the rod's top speed (about 0.6 m/s) is 0.6 mm.
    err = np.abs(r["y_hat"][after] - r["y"][after])
    assert err.max() <= 1e-3, f"max |y_hat - y| after 0.05 s = {err.max() * 1e3:.3f} mm"
    assert err[-100:].max() <= 1e-6, f"|y_hat - y| at rest = {err[-100:].max():.3e} m"


def test_implicit_keeps_the_paper_bands_at_10us(runs):
    m = runs["full_10us"].metrics
    assert abs(m["ts5"] - 0.35) <= 0.03 and m["settled"], fmt(m)
    assert m["overshoot"] <= 0.03, fmt(m)


def test_implicit_ismc_lambda15_at_1ms(runs):
    m = runs["ismc_1ms"].metrics
    assert abs(m["ts5"] - 0.91) <= 0.1 and m["settled"], fmt(m)
    assert 0.20 <= m["overshoot"] <= 0.30, fmt(m)


# --- the explicit law's warning -------------------------------------------------

def step_controller(c, h, n):
    statuses = []
    for k in range(n):
        c.set("y", 0.2 * (1 - np.exp(-10 * k * h)))
        statuses.append(c.slave.fmi2DoStep(c.slave.component, k * h, h, 1))
    return statuses


def chatter_warnings(c):
    return [(s, m) for s, _, m in c.messages if "discretization = explicit chatters" in m]


def test_explicit_above_the_step_limit_warns_once_and_returns_ok(make):
    c = make("controller").init({"discretization": "explicit"}, stop=1.0)
    statuses = step_controller(c, 1e-3, 20)
    assert statuses == [0] * 20, "every step returns fmi2OK"
    warned = chatter_warnings(c)
    assert len(warned) == 1, c.text()
    status, msg = warned[0]
    assert status == 1, "logged with status fmi2Warning"
    # It names the step and the limit (0.136 ms for the default gains:
    # 3*lambda^2*(m+m0)*2 mm/(G0*u_max)).
    assert "h = 0.001 s (1 ms)" in msg and "above 0.136" in msg and " ms," in msg, msg


def test_no_warning_below_the_limit_or_with_implicit(make):
    below = make("controller").init({"discretization": "explicit"}, stop=1.0)
    step_controller(below, 1e-4, 20)
    implicit = make("controller").init({"discretization": "implicit"}, stop=1.0)
    step_controller(implicit, 1e-3, 20)
    assert not chatter_warnings(below), below.text()
    assert not chatter_warnings(implicit), implicit.text()


def range_warnings(c):
    return [(s, m) for s, _, m in c.messages
            if "lies outside" in m or "settles with feedback = observer" in m]


@pytest.mark.parametrize("h,shown", [(5e-3, "0.005 s"), (1e-6, "1e-6 s")])
@pytest.mark.parametrize("feedback", ["full_state", "observer"])
def test_implicit_outside_its_measured_steps_warns_once_and_returns_ok(make, h, shown, feedback):
    c = make("controller").init({"discretization": "implicit", "feedback": feedback}, stop=1.0)
    statuses = step_controller(c, h, 5)
    assert statuses == [0] * 5, "every step returns fmi2OK"
    warned = range_warnings(c)
    assert len(warned) == 1, c.text()
    status, msg = warned[0]
    assert status == 1, "logged with status fmi2Warning"
    assert f"h = {shown}" in msg and "outside 2e-6 s ... 2e-3 s" in msg, msg
    assert f"feedback = {feedback}" in msg, msg


def test_explicit_with_the_observer_above_10_us_warns_once(make):
    c = make("controller").init({"discretization": "explicit", "feedback": "observer"}, stop=1.0)
    assert step_controller(c, 1e-4, 5) == [0] * 5
    warned = range_warnings(c)
    assert len(warned) == 1 and warned[0][0] == 1, c.text()
    assert "h = 0.0001 s" in warned[0][1] and "above 0.01 ms" in warned[0][1], warned[0][1]


@pytest.mark.parametrize("h", [1e-5, 1e-4, 2e-3])
def test_no_range_warning_inside_the_measured_steps(make, h):
    for fb in ("full_state", "observer"):
        c = make("controller").init({"discretization": "implicit", "feedback": fb}, stop=1.0)
        step_controller(c, h, 3)
        assert not range_warnings(c), c.text()
    paper = make("controller").init({"discretization": "explicit", "feedback": "observer"}, stop=1.0)
    step_controller(paper, 1e-5, 3)
    assert not range_warnings(paper), paper.text()


def test_default_discretization_is_implicit(make):
    c = make("controller")
    var = c.var["discretization"]
    items = [i.name for i in var.declaredType.items]
    assert items == ["explicit", "implicit"]
    assert items[int(var.start) - 1] == "implicit"


def test_both_fmus_declare_the_same_default_experiment():
    def default_experiment(path):
        with zipfile.ZipFile(path) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        return root.find("DefaultExperiment").attrib

    plant, ctrl = (default_experiment(FMUS[k]) for k in ("plant", "controller"))
    assert plant == ctrl, (plant, ctrl)
    assert float(plant["stepSize"]) == 1e-4
