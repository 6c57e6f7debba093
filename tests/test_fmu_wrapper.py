"""The one FMU wrapper (`cosim.fmu`) and the runner's loop plumbing: the
enumeration lookup, the process-wide logger shared by every instance, the
buffer layout and the coupling orders."""

from ctypes import addressof, c_double, sizeof
from types import SimpleNamespace

import pytest

from conftest import FMUS
from cosim import fmu, runner


def enum_var(*items):
    return SimpleNamespace(name="mode", declaredType=SimpleNamespace(
        items=[SimpleNamespace(name=n, value=v) for n, v in items]))


def test_enum_value_honours_declared_item_values():
    var = enum_var(("slow", "5"), ("fast", "7"))
    assert fmu.enum_value(var, "fast") == 7 and fmu.enum_value(var, "slow") == 5


def test_enum_value_without_declared_values_is_the_position():
    assert fmu.enum_value(enum_var(("a", None), ("b", "")), "b") == 2


def test_unknown_enum_item_names_the_items():
    with pytest.raises(fmu.UnknownName, match=r"mode: no item 'c' in \['a', 'b'\]"):
        fmu.enum_value(enum_var(("a", "1"), ("b", "2")), "c")


def test_enum_items_of_the_real_fmus_by_name(make):
    c = make("controller")
    assert fmu.enum_value(c.var["law"], "ISMC_realizable") == 5
    assert fmu.enum_value(c.var["switching"], "sat") == 3


def test_runner_and_test_instances_share_one_logger(make):
    """A test instance and a runner instance in one process: each one's
    messages are found under its own name."""
    t = make("plant", instantiate=False, guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="Failed to instantiate"):
        t.instantiate()
    r = fmu.FMU(FMUS["plant"], "runner-plant", guid="{00000000-0000-0000-0000-000000000001}")
    try:
        with pytest.raises(fmu.CosimError, match="GUID mismatch") as e:
            r.instantiate()
        assert "00000000-0000-0000-0000-000000000001" in str(e.value)
        assert t.logged("GUID mismatch") and not t.logged("0000-000000000001")
        assert any(n == "runner-plant" and "GUID mismatch" in m for n, _, _, m in fmu.MESSAGES)
    finally:
        r.close()


def test_buffer_views_are_the_layout_slots():
    buf = (c_double * len(runner.BUFFER))()
    for names in (runner.CTRL_IN, runner.PLANT_OUT, runner.CTRL_OUT, ["u"]):
        v = runner.view(buf, names)
        first = runner.SLOT.get(names[0], names[0])
        assert addressof(v) - addressof(buf) == runner.BUFFER.index(first) * sizeof(c_double)
        assert len(v) == len(names)
    with pytest.raises(ValueError, match="not contiguous"):
        runner.view(buf, ["y", "P1"])


def test_coupling_orders():
    assert runner.exchange_order("gauss_seidel") == ([], [0, 1, 2])
    assert runner.exchange_order("jacobi") == ([0], [1, 2, 0])
    with pytest.raises(ValueError, match="gauss_seidel or jacobi"):
        runner.exchange_order("newton")
