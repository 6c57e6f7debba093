"""The plant FMU through fmpy: the result does not depend on the
communication step, checked against an independent RK4 of
eqs. (1)-(3) written here from the paper."""

import math

import pytest

# The nomenclature (SI; u in A; gamma in 1/A).
P = dict(B=2.2e9, Ps=300e5, Pr=1e5, m0=50.0, S1=3.1e-3, S2=1.5e-3, V0=0.458e-3,
         m=20.0, b=590.0, kl=150000.0, k=1.46e-5, alpha=4.605e-13, gamma=10622.0)
D = 0.1
GRID = 1e-3  # u is piecewise constant on this grid


def u_at(t):
    k = math.floor(t / GRID + 1e-9)
    return 0.02 * math.sin(2 * math.pi * 5 * k * GRID)


def rhs(x, u):
    """Eqs. (1a)-(1d) with the flows (2)-(3), sqrt arguments clamped at 0."""
    P1, P2, v, y = x
    B, Ps, Pr, S1, S2, V0 = P["B"], P["Ps"], P["Pr"], P["S1"], P["S2"], P["V0"]
    k, a, g = P["k"], P["alpha"], P["gamma"]
    sq = lambda z: math.sqrt(max(z, 0.0))
    if u >= 0:
        Q1 = k * u * sq(Ps - P1) + a * (Ps + Pr - 2 * P1) / (1 + g * u)
        Q2 = -k * u * sq(P2 - Pr) + a * (Ps + Pr - 2 * P2) / (1 + g * u)
    else:
        Q1 = k * u * sq(P1 - Pr) + a * (Ps + Pr - 2 * P1) / (1 - g * u)
        Q2 = -k * u * sq(Ps - P2) + a * (Ps + Pr - 2 * P2) / (1 - g * u)
    dP1 = B / (V0 + S1 * y) * (Q1 - S1 * v)
    dP2 = B / (V0 - S2 * y) * (Q2 + S2 * v)
    dv = (S1 * P1 - S2 * P2 - P["b"] * v - P["kl"] * y) / (P["m"] + P["m0"])
    return (dP1, dP2, dv, v + D)


def rk4(h):
    x = [(P["Ps"] + P["Pr"]) / 2] * 2 + [0.0, 0.0]
    n_per = round(GRID / h)
    for j in range(round(1.0 / GRID)):
        u = u_at(j * GRID)
        for _ in range(n_per):
            k1 = rhs(x, u)
            k2 = rhs([a + h / 2 * b for a, b in zip(x, k1)], u)
            k3 = rhs([a + h / 2 * b for a, b in zip(x, k2)], u)
            k4 = rhs([a + h * b for a, b in zip(x, k3)], u)
            x = [a + h / 6 * (p + 2 * q + 2 * r + s) for a, p, q, r, s in zip(x, k1, k2, k3, k4)]
    return x


@pytest.fixture(scope="module")
def reference():
    fine, coarse = rk4(2.5e-6), rk4(5e-6)
    # The reference is itself converged far below the 1e-6 being tested.
    for a, b in zip(fine, coarse):
        assert abs(a - b) <= 1e-9 * max(abs(a), 1e-3)
    return fine


def run_fmu(make, h):
    c = make("plant").init({"kl": P["kl"]})
    c.set("d", D)
    vr_u, outs = c.vr["u"], [c.vr[n] for n in ("P1", "P2", "v", "y")]
    n = round(1.0 / h)
    for i in range(n):
        c.slave.setReal([vr_u], [u_at(i * h)])
        c.slave.doStep(currentCommunicationPoint=i * h, communicationStepSize=h)
    return c.slave.getReal(outs)


@pytest.mark.parametrize("h", [1e-5, 1e-4, 1e-3])
def test_result_does_not_depend_on_the_communication_step(make, reference, h):
    P1, P2, v, y = run_fmu(make, h)
    rP1, rP2, rv, ry = reference
    assert abs(y - ry) <= 1e-6 * abs(ry), (y, ry)
    assert abs(P1 - rP1) <= 1e-5 * abs(rP1), (P1, rP1)
    assert abs(P2 - rP2) <= 1e-5 * abs(rP2), (P2, rP2)


def test_outputs_are_consistent_with_the_state(make):
    c = make("plant").init()
    c.set("u", 0.004)
    for i in range(100):
        c.slave.doStep(currentCommunicationPoint=i * 1e-4, communicationStepSize=1e-4)
    P1, P2, F = c.get("P1"), c.get("P2"), c.get("F_hyd")
    assert F == pytest.approx(P["S1"] * P1 - P["S2"] * P2, rel=1e-12)
    assert c.get("n_steps") >= 100 and c.get("n_rhs") > c.get("n_steps")


def test_a_pressure_below_zero_is_logged_as_a_warning_once_per_excursion(make):
    """Eq. (1) has no cavitation limit. From the default start with u = +u_max
    the rod accelerates at about 340 m/s^2 and chamber 1 expands faster than
    the valve fills it: P1 goes below 0 Pa absolute for a while. Each
    excursion is logged once with status fmi2Warning (logStatusWarning) and
    counted in n_cavitation_events; the step itself returns fmi2OK, because
    strict masters stop on a returned fmi2Warning."""
    c = make("plant").init({"kl": P["kl"]})
    c.set("d", D)
    c.set("u", 0.02)
    statuses, p1, events = [], [], []
    for i in range(200):
        statuses.append(c.slave.fmi2DoStep(c.slave.component, i * 1e-4, 1e-4, 1))
        p1.append(c.get("P1"))
        events.append(c.get("n_cavitation_events"))
    below = [x < 0 for x in p1]
    entries = sum(1 for i, b in enumerate(below) if b and (i == 0 or not below[i - 1]))
    assert entries >= 1, min(p1)
    assert set(statuses) == {0}, statuses
    warned = [(cat, m) for s, cat, m in c.messages if s == 1]
    assert len(warned) == entries, c.text()
    assert all(cat == "logStatusWarning" for cat, _ in warned), warned
    assert "P1 =" in warned[0][1] and "below 0 Pa absolute" in warned[0][1]
    # The counter steps exactly at each entry below 0 Pa.
    first = below.index(True)
    assert all(e == 0 for e in events[:first]) and events[first] == 1
    assert events[-1] == entries


def test_the_papers_start_returns_ok_at_every_step(make):
    """The paper's start (u = +u_max = 0.02 A, d = 0.1 m/s, true kl) for
    0.5 s: fmi2OK at every step, the excursion warning reaches the logger
    once, and n_cavitation_events counts it."""
    c = make("plant").init({"kl": P["kl"]})
    c.set("d", D)
    c.set("u", 0.02)
    h = 1e-4
    bad = [(i, st) for i in range(5000)
           if (st := c.slave.fmi2DoStep(c.slave.component, i * h, h, 1)) != 0]
    assert not bad, bad[:5]
    warned = [m for s, cat, m in c.messages if s == 1 and cat == "logStatusWarning"]
    assert len(warned) == 1, c.text()
    assert "below 0 Pa absolute" in warned[0]
    assert c.get("n_cavitation_events") >= 1
    assert c.get("n_cavitation_events") == len(warned)


def _open_loop(make, tolerance):
    c = make("plant")
    c.slave.setupExperiment(tolerance=tolerance, startTime=0.0)
    c.slave.enterInitializationMode()
    c.set("kl", P["kl"])
    c.slave.exitInitializationMode()
    c.set("d", D)
    for i in range(1000):
        c.slave.setReal([c.vr["u"]], [u_at(i * 1e-3)])
        c.slave.doStep(currentCommunicationPoint=i * 1e-3, communicationStepSize=1e-3)
    return c.get("y"), c.get("n_steps")


def test_the_master_tolerance_tightens_the_solver_but_never_loosens_it(make, reference):
    """fmi2SetupExperiment's tolerance (fmpy's relative_tolerance) becomes the
    integrator's rtol when it is smaller than the rtol parameter (1e-8)."""
    ry = reference[3]
    y0, n0 = _open_loop(make, None)
    y_loose, n_loose = _open_loop(make, 1e-3)
    y_tight, n_tight = _open_loop(make, 1e-11)
    assert (y_loose, n_loose) == (y0, n0)
    assert n_tight > 2 * n0
    assert abs(y_tight - ry) < abs(y0 - ry)
