"""A real servo valve and real sensors, through fmpy: scenario 5's implicit
law at the realistic point (100 Hz spool with damping 0.7, 1 um encoder,
0.5 um rms position noise, 0.5 bar rms pressure noise; cosim/scenarios.toml,
`realistic_*`) meets the targets at h = 0.1 ms and 1 ms, with full state and
with the observer; the controller as it was without the valve model does not;
the sensors' noise is deterministic and continues across a restored FMU
state; the native master gives the same metrics with the sensors wired.
"""

import copy
import os

import numpy as np
import pytest

from cosim import native, runner, scenarios

BAR = 1e5
REALISTIC = ["realistic_01ms", "realistic_01ms_observer", "realistic_1ms", "realistic_1ms_observer"]


def _cases():
    out = scenarios.select(scenarios.load(), REALISTIC)
    # The contrast: the controller without the valve model (full state, 1 ms).
    (sc,) = scenarios.select(scenarios.load(), ["realistic_1ms"])
    sc = copy.deepcopy(sc)
    sc.name = "realistic_1ms_static_model"
    sc.controller = {k: v for k, v in sc.controller.items() if not k.startswith("valve_")}
    return out + [sc]


@pytest.fixture(scope="module")
def runs():
    rows = runner.run_many(_cases(), jobs=os.cpu_count(), keep_data=True, progress=False)
    errors = [r["error"] for r in rows if r["error"]]
    assert not errors, "\n".join(errors)
    return {r["name"]: r["run"] for r in rows}


def fmt(m):
    return (f"Ts5% = {m['ts5']:.4f} s, overshoot = {100 * m['overshoot']:.2f} %, "
            f"SSE = {100 * m['sse']:.3f} %, std(u) = {1e3 * m['u_std']:.3f} mA")


@pytest.mark.parametrize("name", REALISTIC)
def test_realistic_point_meets_the_targets(runs, name):
    r = runs[name]
    m = r.metrics
    assert m["ts5"] <= 0.45 and m["settled"], fmt(m)
    assert m["overshoot"] <= 0.05, fmt(m)
    assert abs(m["sse"]) <= 0.005, fmt(m)
    assert m["u_std"] <= 2e-3, fmt(m)
    after = r.t >= 0.05
    for p in ("P1", "P2"):
        lo, hi = r[p][after].min(), r[p][after].max()
        assert 0.0 <= lo and hi <= 301 * BAR, f"{p} in [{lo / BAR:.2f}, {hi / BAR:.2f}] bar"
    # The controller saw the sensors, not the truth.
    assert np.any(r["y_meas"] != r["y"]) and np.any(r["P1_meas"] != r["P1"])
    assert np.max(np.abs(r["y_meas"] - r["y"])) < 5e-6


def test_without_the_valve_model_the_law_chatters(runs):
    m = runs["realistic_1ms_static_model"].metrics
    assert m["u_std"] >= 5e-3, fmt(m)


def test_native_master_wires_the_sensors_the_same_way(runs):
    (sc,) = scenarios.select(scenarios.load(), ["realistic_1ms"])
    nat = native.simulate(sc, record=True)
    assert nat.status == "ok", nat.status
    r = runs["realistic_1ms"]
    for c in ("y", "v", "P1", "P2", "u"):
        assert np.array_equal(nat.data[c], r[c]), c


def _noisy(make):
    c = make("plant")
    c.init({"valve_bandwidth": 100.0, "y_resolution": 1e-6, "y_noise": 0.5e-6, "P_noise": 0.5e5,
            "noise_seed": 11})
    return c


def _record(c, k0, k1, h=1e-3):
    vrs = [c.vr[n] for n in ("y_meas", "P1_meas", "P2_meas", "y", "P1")]
    rows = []
    for k in range(k0, k1):
        c.set("u", 0.01 * np.sin(2 * np.pi * 5 * k * h))
        c.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        rows.append(tuple(c.slave.getReal(vrs)))
    return rows


def test_noise_is_deterministic_and_continues_after_a_restored_state(make):
    a, b = _noisy(make), _noisy(make)
    first = _record(a, 0, 100)
    assert first == _record(b, 0, 100)
    state = a.slave.getFMUState()
    cont = _record(a, 100, 200)
    a.slave.setFMUState(state)
    assert _record(a, 100, 200) == cont
    # Into another instance, through the serialized bytes.
    blob = a.slave.serializeFMUState(state)
    c = _noisy(make)
    c.slave.setFMUState(c.slave.deserializeFMUState(blob))
    assert _record(c, 100, 200) == cont
    a.slave.freeFMUState(state)
    # The noise has the rms it was given (0.5 bar), and the position sensor
    # is quantized to 1 um.
    rows = np.array(first + cont)
    dp = rows[:, 1] - rows[:, 4]
    assert 0.4 * BAR < np.std(dp) < 0.6 * BAR, np.std(dp)
    n = rows[:, 0] / 1e-6
    assert np.allclose(n, np.round(n), atol=1e-6, rtol=0)


def test_valve_parameters_out_of_range_are_refused_by_name(make):
    for name, value in [("valve_bandwidth", -1.0), ("y_noise", -1e-6), ("P_noise", -1.0),
                        ("y_resolution", -1e-6)]:
        c = make("plant")
        c.slave.setupExperiment(startTime=0.0)
        c.slave.enterInitializationMode()
        c.set(name, value)
        status = c.slave._functions["fmi2ExitInitializationMode"](c.slave.component)
        errors = [m for s, cat, m in c.messages if s >= 3]
        assert status >= 3, (name, status)
        assert any(name in m for m in errors), errors


def test_with_y_filter_a_restored_state_repeats_the_loop_bit_for_bit(make):
    # realistic_01ms_observer's controller (y_filter = 1 ms) in the loop with
    # its plant; both FMU states taken at 0.4 s, in the settling, and the
    # next 0.1 s run twice (restored in place, and the controller's state
    # serialized into a new instance): the same u and states to the last bit.
    (sc,) = scenarios.select(scenarios.load(), ["realistic_01ms_observer"])
    h = sc.step
    plant, ctrl = make("plant"), make("controller")
    plant.init({**sc.plant, "d": sc.d}, stop=sc.stop_time)
    ctrl.init({**sc.controller, "y_ref": sc.y_ref}, stop=sc.stop_time)

    def loop(c, k0, k1):
        us = []
        for k in range(k0, k1):
            for name, meas in (("y", "y_meas"), ("v", "v"), ("P1", "P1_meas"), ("P2", "P2_meas")):
                c.set(name, plant.get(meas))
            us.append(c.get("u"))
            plant.set("u", us[-1])
            plant.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            c.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        return us + [c.get(n) for n in ("y_int", "y_hat", "v_hat", "E_hat")]

    k0, k1 = 4000, 5000
    loop(ctrl, 0, k0)
    p_state, c_state = plant.slave.getFMUState(), ctrl.slave.getFMUState()
    first = loop(ctrl, k0, k1)
    plant.slave.setFMUState(p_state)
    ctrl.slave.setFMUState(c_state)
    assert loop(ctrl, k0, k1) == first
    other = make("controller")
    other.init({**sc.controller, "y_ref": sc.y_ref}, stop=sc.stop_time)
    other.slave.setFMUState(other.slave.deserializeFMUState(ctrl.slave.serializeFMUState(c_state)))
    plant.slave.setFMUState(p_state)
    assert loop(other, k0, k1) == first
