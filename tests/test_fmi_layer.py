"""The generic FMI layer, checked through fmpy on both FMUs."""

import pathlib

import pytest
from fmpy.validation import validate_fmu

from conftest import FMUS, FMICallException, assert_fmutool_check_passes, run_steps

ROOT = pathlib.Path(__file__).resolve().parent.parent


def test_validate_fmu_reports_no_problems(key):
    problems = validate_fmu(str(FMUS[key]))
    assert problems == [], problems


def test_fmutool_check_passes(key):
    assert_fmutool_check_passes(FMUS[key])


def test_wrong_guid_fails_instantiation(make, key):
    c = make(key, instantiate=False, guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="Failed to instantiate"):
        c.instantiate()
    assert c.logged("GUID mismatch"), c.text()


def test_out_of_order_call_is_an_error_with_a_message(make, key):
    c = make(key)
    with pytest.raises(FMICallException) as e:
        c.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-4)
    assert e.value.status == 3
    assert c.logged("fmi2DoStep: not allowed in state Instantiated (FMI 2.0 section 4.2.4); "
                    "the instance is now in the Error state: fmi2SetFMUstate (to a state saved "
                    "earlier) or fmi2Reset recovers it."), c.text()


def test_state_restore_is_bit_identical(make, key):
    c = make(key).init()
    run_steps(c, key, 0, 50)
    s = c.slave.getFMUstate()
    ref = run_steps(c, key, 50, 120)
    c.slave.setFMUstate(s)
    again = run_steps(c, key, 50, 120)
    c.slave.freeFMUstate(s)
    assert again == ref


def test_serialized_state_in_a_new_instance_is_bit_identical(make, key):
    a = make(key, instance_name="a").init()
    run_steps(a, key, 0, 50)
    s = a.slave.getFMUstate()
    blob = a.slave.serializeFMUstate(s)
    ref = run_steps(a, key, 50, 120)
    b = make(key, instance_name="b").init()
    s2 = b.slave.deSerializeFMUstate(blob)
    b.slave.setFMUstate(s2)
    assert run_steps(b, key, 50, 120) == ref


def test_reset_and_rerun_is_bit_identical_to_a_fresh_run(make, key):
    a = make(key).init()
    fresh = run_steps(a, key, 0, 80)
    a.slave.reset()
    a.init()
    assert run_steps(a, key, 0, 80) == fresh
