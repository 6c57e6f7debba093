"""cosim-loop's metrics, computed as the loop runs (`fmi-host/src/metrics.rs`),
against the specification `cosim/metrics.py` applied to the full record of
the same run, on every scenario of cosim/scenarios.toml.

Agreement: 1e-12 relative; the ratios overshoot and SSE (fractions of
y_ref) to 1e-12 absolute; the standard deviations u_std [A] and v_ripple
[m/s] to 1e-12 of their value or of 1e-6, whichever is larger (numpy's own
round-off gives 8.7e-19 A for a u that is constant to the bit); Ts5, settled
and the extrema exactly.
"""

import math
from concurrent.futures import ThreadPoolExecutor

import pytest

from cosim import native, scenarios

TOL = 1e-12
EXACT = {"ts5", "settled", "P1_min", "P1_max", "P2_min", "P2_max", "P_min_50ms", "P_max_50ms", "y_swing"}
RATIOS = {"overshoot", "sse"}
STD_FLOOR = {"u_std": 1e-6, "v_ripple": 1e-6}


@pytest.fixture(scope="module")
def runs():
    scs = scenarios.load()
    with ThreadPoolExecutor(max_workers=2) as pool:  # each run is its own cosim-loop process
        return dict(zip([s.name for s in scs], pool.map(lambda s: native.simulate(s, record=True), scs)))


@pytest.mark.parametrize("name", [s.name for s in scenarios.load()])
def test_native_metrics_equal_python_definitions(runs, name):
    run = runs[name]
    assert run.status == "ok", run.status
    py, rs = run.metrics, run.native_metrics
    assert set(rs) == set(py) - {"plant_steps_per_s", "plant_rhs_per_s"}
    for k, want in py.items():
        if k.startswith("plant_"):
            continue
        got = rs[k]
        if isinstance(want, float) and math.isnan(want):
            assert math.isnan(got), f"{k}: {got} (want NaN)"
        elif k in EXACT:
            assert got == want, f"{k}: {got!r} != {want!r}"
        else:
            scale = 1.0 if k in RATIOS else max(abs(want), STD_FLOOR.get(k, 0.0))
            assert abs(got - want) <= TOL * scale, f"{k}: {got!r} != {want!r} ({abs(got - want):.3g})"


def test_without_record_only_the_metrics_come_back():
    (sc,) = scenarios.select(scenarios.load(), ["realizable_sign"])
    sc = scenarios.override(sc, {"stop_time": 0.05})
    run = native.simulate(sc)
    assert run.status == "ok", run.status
    assert run.data == {} and run.t is None
    assert run.metrics["ts5"] == run.native_metrics["ts5"] and "plant_rhs_per_s" in run.metrics
