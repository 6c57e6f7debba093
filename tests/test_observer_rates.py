"""The implicit law on the observer and on full state at every supported
communication step: the grid h in {1e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3} s x
switching {sign, tanh, sat} x feedback {observer, full_state}, scenario 7's
law (ISMC_realizable, lambda = 90) against the plant's true kl = 150 000 N/m
and d = +0.1 m/s, 3 s.

The grid runs through the native master `cosim-loop` (300 000 steps at
1e-5 s); one run per feedback mode also runs through fmpy, which must give
the same trajectory bit for bit. The observer's convergence from
y_hat(0) = -0.1 m is checked through fmpy, which records y_hat, at every step.
"""

import copy
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from cosim import native, runner, scenarios

BAR = 1e5
STEPS = [1e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3]
SWITCHINGS = ["sign", "tanh", "sat"]
FEEDBACKS = ["observer", "full_state"]


def case(h, switching, feedback, stop_time=3.0):
    (sc,) = scenarios.select(scenarios.load(), ["observer"])
    sc = copy.deepcopy(sc)
    sc.name = f"grid_{feedback}_{switching}_{h:g}"
    sc.step, sc.stop_time, sc.csv_every = h, stop_time, 1
    sc.controller = {**sc.controller, "discretization": "implicit", "switching": switching,
                     "feedback": feedback}
    return sc


GRID = [(h, s, f) for h in STEPS for s in SWITCHINGS for f in FEEDBACKS]


@pytest.fixture(scope="module")
def grid():
    with ThreadPoolExecutor(max_workers=os.cpu_count()) as pool:
        runs = list(pool.map(lambda c: native.simulate(case(*c), record=True), GRID))
    return dict(zip(GRID, runs))


def fmt(m):
    return (f"Ts5% = {m['ts5']:.4f} s (settled {m['settled']}), overshoot = {100 * m['overshoot']:.2f} %, "
            f"SSE = {100 * m['sse']:.3f} %, std(u) = {1e3 * m['u_std']:.3f} mA")


@pytest.mark.parametrize("h,switching,feedback", GRID)
def test_implicit_law_is_chattering_free_and_meets_the_targets(grid, h, switching, feedback):
    r = grid[(h, switching, feedback)]
    assert r.status == "ok", r.status
    m = r.metrics
    ts_max, os_max, sse_max = (0.45, 0.05, 0.005) if h >= 2e-3 else (0.40, 0.03, 0.002)
    assert m["u_std"] <= 1e-3, fmt(m)
    assert m["ts5"] <= ts_max and m["settled"], fmt(m)
    assert m["overshoot"] <= os_max, fmt(m)
    assert abs(m["sse"]) <= sse_max, fmt(m)
    after = r.t >= 0.05
    for p in ("P1", "P2"):
        lo, hi = r.data[p][after].min(), r.data[p][after].max()
        assert 0.0 <= lo and hi <= 301 * BAR, f"{p} in [{lo / BAR:.2f}, {hi / BAR:.2f}] bar"


@pytest.fixture(scope="module")
def fmpy_runs():
    cases = [case(1e-4, "sat", f) for f in FEEDBACKS]
    cases += [case(h, "sat", "observer", stop_time=0.1) for h in STEPS]
    for sc in cases[2:]:
        sc.name += "_start"
    rows = runner.run_many(cases, jobs=os.cpu_count(), keep_data=True, progress=False)
    errors = [r["error"] for r in rows if r["error"]]
    assert not errors, "\n".join(errors)
    return {r["name"]: r["run"] for r in rows}


@pytest.mark.parametrize("feedback", FEEDBACKS)
def test_fmpy_gives_the_native_trajectory_bit_for_bit(grid, fmpy_runs, feedback):
    theirs = fmpy_runs[case(1e-4, "sat", feedback).name]
    ours = grid[(1e-4, "sat", feedback)]
    for col in native.COLUMNS:
        np.testing.assert_array_equal(np.asarray(theirs[col]), ours.data[col], err_msg=col)


@pytest.mark.parametrize("h", STEPS)
def test_observer_converges_from_minus_10_cm_within_20_ms(fmpy_runs, h):
    r = fmpy_runs[case(h, "sat", "observer", stop_time=0.1).name + "_start"]
    assert r["y_hat"][0] == -0.1
    after = r.t >= 0.02
    err = np.abs(r["y_hat"][after] - r["y"][after])
    assert err.max() <= 1e-4, f"max |y_hat - y| after 20 ms = {err.max() * 1e3:.4f} mm"
