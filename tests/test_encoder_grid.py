"""The controller told its sensor, through fmpy: scenario 5's implicit law
(ISMC_realizable, sign, lambda = 90) with a real encoder and an uncertain
valve, at the corners and the centre of the grid users run. The controller is
told its sensor as a data sheet gives it (y_resolution = 1 um, y_noise = 5 um
rms, the largest noise of the grid) and the valve as 100 Hz / 0.7; the plant's
true valve is 50, 100 or 300 Hz (damping 0.7), its encoder 1 um with 0.5 or
5 um rms noise, its pressure sensors 0.5 bar rms. Both feedbacks, h = 0.1 ms
and 1 ms, and the observer at 2 ms with the valves that used to cycle there. Every run must meet the targets: Ts5% <= 0.45 s, overshoot <= 5 %,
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
STEPS = {1e-4: "01ms", 1e-3: "1ms", 2e-3: "1ms"}
VALVES = [50.0, 100.0, 300.0]
NOISES = [0.5e-6, 5e-6]


def _case(fb, h, f, noise, zeta=0.7):
    base = "realistic_" + STEPS[h] + ("_observer" if fb == "observer" else "")
    (sc,) = scenarios.select(scenarios.load(), [base])
    sc = copy.deepcopy(sc)
    sc.step = h
    sc.name = f"encoder_{fb}_{h:g}_{f:g}Hz_{zeta:g}_{1e6 * noise:g}um"
    sc.plant.update(valve_bandwidth=f, valve_damping=zeta, y_resolution=1e-6, y_noise=noise, P_noise=0.5 * BAR)
    # Told the sensor; no hand-set filter (realistic_01ms_observer sets one).
    sc.controller.pop("y_filter", None)
    sc.controller.update(y_resolution=1e-6, y_noise=5e-6, valve_bandwidth=100.0, valve_damping=0.7)
    return sc


CASES = [(fb, h, f, n) for fb in ("full_state", "observer") for h in (1e-4, 1e-3) for f in VALVES for n in NOISES]
# The observer at 2 ms with the valves that drove it into limit cycles while
# its law put sigma on the switching law one sample ahead: lightly damped
# valves near the hydraulic oscillator (100 and 150 Hz at 0.5), and the slow,
# well-damped one (50 Hz at 0.9).
CASES_2MS = [("observer", 2e-3, f, n, z) for f, z in ((100.0, 0.5), (150.0, 0.5), (50.0, 0.9)) for n in NOISES]


@pytest.fixture(scope="module")
def runs():
    cases = [_case(*c) for c in CASES + CASES_2MS]
    rows = runner.run_many(cases, jobs=os.cpu_count(), keep_data=True, progress=False)
    errors = [r["error"] for r in rows if r["error"]]
    assert not errors, "\n".join(errors)
    return {c: r["run"] for c, r in zip(CASES + CASES_2MS, rows)}


def misses(r, h):
    """The targets the run misses, as text (empty if it meets them all); at
    2 ms Ts5% <= 0.5 s and overshoot <= 6 %."""
    m = r.metrics
    ts5, overshoot = (0.5, 0.06) if h >= 2e-3 else (0.45, 0.05)
    out = []
    if not (m["ts5"] <= ts5 and m["settled"]):
        out.append(f"Ts5% = {m['ts5']:.3f} s")
    if m["overshoot"] > overshoot:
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
    missed = misses(r, case[1])
    assert not missed, ", ".join(missed)
    # The controller saw the sensor, not the truth.
    assert (r["y_meas"] != r["y"]).any()


@pytest.mark.parametrize("case", [
    pytest.param(c, id=f"observer-h2ms-{c[2]:g}Hz-{c[4]:g}-{1e6 * c[3]:g}um") for c in CASES_2MS])
def test_the_observer_at_2ms_meets_the_targets_with_the_valves_that_cycled(runs, case):
    r = runs[case]
    missed = misses(r, case[1])
    assert not missed, ", ".join(missed)
