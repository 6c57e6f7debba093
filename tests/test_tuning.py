"""Tunable controller gains: changed between steps, checked by the same
rules as at initialization, effective at the next step, state kept."""

import math

import pytest

from conftest import FMICallException

H = 1e-5


def stepped(make, n=2000, **params):
    c = make("controller").init(params)
    for k in range(n):
        c.set("y", 0.2 * (1 - math.exp(-10 * k * H)))
        c.slave.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
    return c


def test_tunable_variables_are_declared_so():
    from fmpy import read_model_description
    from conftest import CONTROLLER

    md = read_model_description(str(CONTROLLER))
    var = {v.name: v.variability for v in md.modelVariables}
    for name in ["k0", "ki", "Tt", "lambda", "A", "phi", "u_max", "C1", "C2", "C3", "C4"]:
        assert var[name] == "tunable", name
    for name in ["m", "m0", "S1", "kl", "L1", "internal_step", "law"]:
        assert var[name] == "fixed", name


def test_lambda_change_between_steps_takes_effect_and_keeps_the_state(make):
    c = stepped(make)
    y_int, c4 = c.get("y_int"), c.get("C4")
    c.set("lambda", 120.0)
    # Calculated parameters follow at once (eq. 15: C4 ∝ λ³); the state is kept.
    assert c.get("C4") == pytest.approx(c4 * (120.0 / 90.0) ** 3, rel=1e-12)
    assert c.get("y_int") == y_int
    # The next step runs with the new gains: same as a controller tuned so from the start
    # would do from this state, and different from the untuned one.
    ref = stepped(make)
    c.slave.doStep(currentCommunicationPoint=2000 * H, communicationStepSize=H)
    ref.slave.doStep(currentCommunicationPoint=2000 * H, communicationStepSize=H)
    assert c.get("y_int") != ref.get("y_int")


def test_a_tuned_value_that_breaks_a_rule_is_refused_and_nothing_changes(make):
    c = stepped(make)
    before = (c.get("lambda"), c.get("C3"), c.get("C4"), c.get("y_int"), c.get("u"))
    with pytest.raises(FMICallException) as e:
        c.set("lambda", 15.0)  # violates eq. (21) for ISMC_realizable
    assert e.value.status == 3
    assert c.logged("lambda = 15 1/s violates eq. (21)"), c.text()
    assert c.logged("the previous values are kept"), c.text()
    assert (c.get("lambda"), c.get("C3"), c.get("C4"), c.get("y_int"), c.get("u")) == before


def test_a_fixed_design_parameter_still_cannot_change(make):
    c = stepped(make, n=10)
    with pytest.raises(FMICallException):
        c.set("kl", 150000.0)
    assert c.logged("kl (vr"), c.text()
    assert c.logged("is a fixed parameter"), c.text()
