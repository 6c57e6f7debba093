"""The paper's closed loop through fmpy: the metrics on synthetic
signals, scenario loading, the runner's failure handling, and the project's
thresholds on the seven scenarios of cosim/scenarios.toml.

The scenarios run once per session, in parallel processes (module fixture).
The thresholds are fixed; they are not to be loosened.
"""

import math
import os

import numpy as np
import pytest

from cosim import metrics, runner, scenarios

BAR = 1e5


# --- metrics on signals with known answers ---------------------------------

def first_order(tau=0.1, y_ref=0.2, T=3.0, h=1e-4):
    t = np.arange(round(T / h) + 1) * h
    return t, y_ref * (1 - np.exp(-t / tau))


def test_settling_time_first_order():
    t, y = first_order()
    ts, settled = metrics.settling_time(t, y, 0.2)
    assert settled
    assert ts == pytest.approx(0.1 * math.log(20), abs=1e-4)  # exp(-t/tau) = 5 %


def test_overshoot_and_sse_first_order():
    t, y = first_order()
    assert metrics.overshoot(y, 0.2) == pytest.approx(-math.exp(-30), abs=1e-12)
    assert metrics.steady_state_error(t, y, 0.2) == pytest.approx(0.0, abs=1e-9)


def test_second_order_overshoot():
    zeta, wn, h = 0.3, 20.0, 1e-5
    t = np.arange(300001) * h
    wd = wn * math.sqrt(1 - zeta**2)
    y = 0.2 * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t)))
    expected = math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    assert metrics.overshoot(y, 0.2) == pytest.approx(expected, rel=1e-6)


def test_sse_offset_and_not_settled():
    t = np.linspace(0, 3, 30001)
    y = np.where(t < 2.5, 0.1, 0.18)  # last 0.5 s at 0.18: SSE = 10 %, never inside the band
    assert metrics.steady_state_error(t, y, 0.2) == pytest.approx(0.1, abs=1e-3)
    ts, settled = metrics.settling_time(t, y, 0.2)
    assert not settled and ts == t[-1]


def test_settling_never_outside():
    t = np.linspace(0, 1, 11)
    assert metrics.settling_time(t, np.full(11, 0.2), 0.2) == (0.0, True)


def test_velocity_ripple():
    t = np.linspace(0, 3, 300001)
    v = -0.1 + 0.01 * np.sin(2 * math.pi * 50 * t) + np.where(t < 1, 5.0, 0.0)
    assert metrics.velocity_ripple(t, v, 0.1) == pytest.approx(0.01 / math.sqrt(2), rel=1e-3)


def test_compute_ranges():
    t = np.linspace(0, 3, 31)
    m = metrics.compute(t, np.full(31, 0.2), np.full(31, -0.1), np.linspace(1e5, 3e7, 31),
                        np.linspace(2e7, 5e6, 31), 0.2, 0.1)
    assert (m["P1_min"], m["P1_max"], m["P2_min"], m["P2_max"]) == (1e5, 3e7, 5e6, 2e7)
    assert m["v_ripple"] == pytest.approx(0.0, abs=1e-15)


# --- scenario file ----------------------------------------------------------

PAPER_SEVEN = ["p", "pi", "pi_antiwindup", "ismc", "realizable_sign", "realizable_smooth", "observer"]
SAMPLED = ["realizable_sign_1ms_implicit", "realizable_sign_1ms_explicit", "realizable_sign_05ms_implicit",
           "observer_1ms_implicit", "observer_05ms_implicit", "observer_01ms_implicit",
           "observer_2ms_implicit"]
REALISTIC = ["realistic_1ms", "realistic_1ms_observer", "realistic_01ms", "realistic_01ms_observer"]


def test_scenarios_file():
    scs = scenarios.load()
    assert [s.name for s in scs] == PAPER_SEVEN + SAMPLED + REALISTIC
    for s in scs:
        paper = s.name in PAPER_SEVEN
        assert (s.y_ref, s.d, s.stop_time) == (0.2, 0.1, 3.0)
        assert s.step == 1e-5 if paper else s.step in ((1e-3, 1e-4) if s.name in REALISTIC else (2e-3, 1e-3, 5e-4, 1e-4))
        # Only the realistic scenarios have a valve that lags and wire the sensors.
        assert s.measured == (s.name in REALISTIC)
        assert (s.plant.get("valve_bandwidth", 0.0) == 100.0) == (s.name in REALISTIC)
        # The paper's runs use the law they were published with.
        assert s.controller["discretization"] == ("explicit" if paper else
                                                  "explicit" if s.name.endswith("_explicit") else "implicit")
        assert s.plant["kl"] == 150000.0 and s.controller["kl"] == 125000.0
        assert s.controller["u_max"] == 0.02
        assert s.plant["P1_start"] == s.plant["P2_start"] == (300e5 + 1e5) / 2
    obs = scenarios.select(scs, ["observer"])[0]
    assert obs.controller["feedback"] == "observer" and obs.controller["y_hat_start"] == -0.1


def test_user_scenario_merges_defaults(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[defaults]\nstop_time = 1.0\n[defaults.plant]\nkl = 1.0\nb = 2.0\n'
                 '[[scenario]]\nname = "mine"\nplant = { kl = 3.0 }\n')
    (s,) = scenarios.load(f)
    assert (s.name, s.stop_time, s.plant) == ("mine", 1.0, {"kl": 3.0, "b": 2.0})
    with pytest.raises(ValueError, match="unknown"):
        scenarios.select([s], ["nope"])


# --- runner failure handling --------------------------------------------------

def test_fmu_error_is_reported_and_no_csv(tmp_path):
    (sc,) = scenarios.select(scenarios.load(), ["realizable_sign"])
    sc.plant = {**sc.plant, "B": -1.0}  # invalid: B > 0
    sc.stop_time = 0.01
    row = runner.run_one(sc, out_dir=tmp_path, progress=False)
    assert row["error"], "an invalid parameter must fail the run"
    msg = row["error"]
    assert "realizable_sign" in msg and "plant" in msg and "Error" in msg, msg
    assert "log messages" in msg and "B" in msg, msg
    assert not list(tmp_path.glob("*.csv")) and not list(tmp_path.glob("*.part"))


# --- the closed loop (thresholds) ---------------------------------------------

@pytest.fixture(scope="module")
def runs():
    rows = runner.run_many(scenarios.load(), jobs=os.cpu_count(), keep_data=True, progress=False)
    errors = [r["error"] for r in rows if r["error"]]
    assert not errors, "\n".join(errors)
    return {r["name"]: r["run"] for r in rows}


def fmt(m):
    return (f"Ts5% = {m['ts5']:.4f} s (settled {m['settled']}), overshoot = {100 * m['overshoot']:.2f} %, "
            f"SSE = {100 * m['sse']:.3f} %")


def test_ismc_lambda15(runs):
    m = runs["ismc"].metrics
    assert abs(m["ts5"] - 0.91) <= 0.06 and m["settled"], fmt(m)
    assert 0.20 <= m["overshoot"] <= 0.30, fmt(m)


@pytest.mark.parametrize("name", ["realizable_sign", "realizable_smooth"])
def test_ismc_realizable_lambda90(runs, name):
    m = runs[name].metrics
    assert abs(m["ts5"] - 0.35) <= 0.03 and m["settled"], fmt(m)
    assert m["overshoot"] <= 0.03, fmt(m)
    assert abs(m["sse"]) <= 0.002, fmt(m)


def test_observer_tracks_y(runs):
    r = runs["observer"]
    after = r.t >= 0.05
    err = np.max(np.abs(r["y_hat"][after] - r["y"][after]))
    assert err <= 1e-3, f"max |y_hat - y| after 0.05 s = {err * 1e3:.3f} mm"


def test_observer_closed_loop(runs):
    m = runs["observer"].metrics
    assert m["ts5"] <= 0.45 and m["settled"], fmt(m)
    assert abs(m["sse"]) <= 0.01, fmt(m)


def test_observer_pressures_in_range(runs):
    r = runs["observer"]
    pr, ps = runner.parameter(r.scenario, "plant", "Pr"), runner.parameter(r.scenario, "plant", "Ps")
    after = r.t >= 0.05
    for p in ("P1", "P2"):
        lo, hi = r[p][after].min(), r[p][after].max()
        assert pr - BAR <= lo and hi <= ps + BAR, f"{p} in [{lo / BAR:.3f}, {hi / BAR:.3f}] bar"


def test_p_leaves_error(runs):
    m = runs["p"].metrics
    assert abs(m["sse"]) > 0.02 or not m["settled"], fmt(m)


def test_pi_winds_up(runs):
    pi, aw = runs["pi"].metrics, runs["pi_antiwindup"].metrics
    assert pi["ts5"] > aw["ts5"], f"PI: {fmt(pi)}; PI_antiwindup: {fmt(aw)}"


# --- the native master (cosim-loop) against the fmpy runner -------------------

@pytest.mark.parametrize("name", [s.name for s in scenarios.load()])
def test_native_loop_equals_fmpy_runner(runs, name):
    """cosim-loop (Rust, the FMUs' C ABI) gives the fmpy runner's record and
    metrics bit for bit, on each of the paper's seven scenarios."""
    from cosim import native

    ref = runs[name]
    got = native.simulate(ref.scenario, record=True)
    assert got.status == "ok", got.status
    for col in native.COLUMNS:
        assert np.array_equal(got.data[col], ref[col]), f"{col} differs"
    want = {k: v for k, v in ref.metrics.items() if k != "wall"}
    assert got.metrics == want
