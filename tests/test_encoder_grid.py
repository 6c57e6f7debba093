"""The controller told its sensor, through fmpy: scenario 5's implicit law
(ISMC_realizable, sign, lambda = 90) with a real encoder and an uncertain
valve, at the corners and the centre of the grid users run. The controller is
told its sensor as a data sheet gives it (y_resolution = 1 um, y_noise = 5 um
rms, the largest noise of the grid) and the valve as 100 Hz / 0.7; the plant's
true valve is 50, 100 or 300 Hz (damping 0.7), its encoder 1 um with 0.5 or
5 um rms noise, its pressure sensors 0.5 bar rms. Both feedbacks, h = 0.1 ms
and 1 ms. Every run must meet the targets: Ts5% <= 0.45 s, overshoot <= 5 %,
|SSE| <= 0.5 %, std(u) over the last second <= 2 mA, both pressures in
[0, 301] bar after 50 ms. The chamber model, the law's sampling period and
the exact prediction are all derived by the controller from what it is told
(fmu-controller/src/sensor.rs); nothing is set here but the declaration.
docs/encoder-grid.md has the whole grid.
"""

import copy
import os

import pytest

from cosim import runner, scenarios

BAR = 1e5
STEPS = {1e-4: "01ms", 1e-3: "1ms"}
VALVES = [50.0, 100.0, 300.0]
NOISES = [0.5e-6, 5e-6]


def _case(fb, h, f, noise):
    base = "realistic_" + STEPS[h] + ("_observer" if fb == "observer" else "")
    (sc,) = scenarios.select(scenarios.load(), [base])
    sc = copy.deepcopy(sc)
    sc.name = f"encoder_{fb}_{STEPS[h]}_{f:g}Hz_{1e6 * noise:g}um"
    sc.plant.update(valve_bandwidth=f, valve_damping=0.7, y_resolution=1e-6, y_noise=noise, P_noise=0.5 * BAR)
    # Told the sensor; no hand-set filter (realistic_01ms_observer sets one).
    sc.controller.pop("y_filter", None)
    sc.controller.update(y_resolution=1e-6, y_noise=5e-6, valve_bandwidth=100.0, valve_damping=0.7)
    return sc


CASES = [(fb, h, f, n) for fb in ("full_state", "observer") for h in STEPS for f in VALVES for n in NOISES]


@pytest.fixture(scope="module")
def runs():
    cases = [_case(*c) for c in CASES]
    rows = runner.run_many(cases, jobs=os.cpu_count(), keep_data=True, progress=False)
    errors = [r["error"] for r in rows if r["error"]]
    assert not errors, "\n".join(errors)
    return {c: r["run"] for c, r in zip(CASES, rows)}


def misses(r):
    """The targets the run misses, as text (empty if it meets them all)."""
    m = r.metrics
    out = []
    if not (m["ts5"] <= 0.45 and m["settled"]):
        out.append(f"Ts5% = {m['ts5']:.3f} s")
    if m["overshoot"] > 0.05:
        out.append(f"overshoot = {100 * m['overshoot']:.2f} %")
    if abs(m["sse"]) > 0.005:
        out.append(f"SSE = {100 * m['sse']:.3f} %")
    if m["u_std"] > 2e-3:
        out.append(f"std(u) = {1e3 * m['u_std']:.2f} mA")
    after = r.t >= 0.05
    for p in ("P1", "P2"):
        lo, hi = r[p][after].min(), r[p][after].max()
        if not (0.0 <= lo and hi <= 301 * BAR):
            out.append(f"{p} in [{lo / BAR:.1f}, {hi / BAR:.1f}] bar")
    return out


@pytest.mark.parametrize("case", [
    pytest.param(c, id=f"{c[0]}-h{c[1]:g}-{c[2]:g}Hz-{1e6 * c[3]:g}um") for c in CASES])
def test_the_grid_meets_the_targets(runs, case):
    r = runs[case]
    missed = misses(r)
    assert not missed, ", ".join(missed)
    # The controller saw the sensor, not the truth.
    assert (r["y_meas"] != r["y"]).any()
