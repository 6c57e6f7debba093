"""The metadata of the shipped modelDescription.xml: minimums that exclude 0
for strictly positive parameters, display units, nominal values, Integer
counters and a reproducible generationDateAndTime."""

import os
import re
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import pytest

from conftest import FMUS, PACKED, ROOT, repack

# The parameters a model refuses at 0 whatever the other parameters are.
STRICTLY_POSITIVE = {
    "plant": ["B", "S1", "S2", "V0", "rtol", "atol", "max_step"],
    "controller": ["S1", "S2", "u_max", "internal_step", "B", "V0", "k"],
}

# Display units as an engineer converts them: 1 bar = 1e5 Pa, 1 mm = 1e-3 m,
# 1 mA = 1e-3 A, 1 mm/s = 1e-3 m/s.
DISPLAY = {"Pa": ("bar", 1e-5), "m": ("mm", 1e3), "A": ("mA", 1e3), "m/s": ("mm/s", 1e3)}

NOMINAL = {
    "plant": {"u": 0.02, "d": 0.1, "F_load": 1e4, "y": 0.1, "v": 1.0, "P1": 1e7, "P2": 1e7},
    "controller": {"y_ref": 0.1, "y": 0.1, "v": 1.0, "P1": 1e7, "P2": 1e7,
                   "y_hat": 0.1, "v_hat": 1.0, "E_hat": 1e4},
}

FALLBACK_DATE = "1980-01-01T00:00:00Z"


def shipped(ident):
    with zipfile.ZipFile(PACKED[ident][1]) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def root_of(key):
    with zipfile.ZipFile(FMUS[key]) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def variables(key):
    """name -> (ScalarVariable element, its type element)."""
    return {sv.get("name"): (sv, sv[0]) for sv in root_of(key).iter("ScalarVariable")}


@pytest.mark.parametrize("key", sorted(STRICTLY_POSITIVE))
def test_strictly_positive_parameters_have_a_minimum_above_zero(key):
    vs = variables(key)
    for name in STRICTLY_POSITIVE[key]:
        sv, real = vs[name]
        assert sv.get("causality") == "parameter", name
        lo = float(real.get("min"))
        assert 0 < lo < float(real.get("start")), (name, lo)


def initializing_with(make, key, name, value):
    """An instance of `key` in initialization mode, `name` set to `value`."""
    c = make(key)
    c.slave.setupExperiment(startTime=0.0)
    c.slave.enterInitializationMode()
    c.set(name, value)
    return c


@pytest.mark.parametrize("key", sorted(STRICTLY_POSITIVE))
def test_a_value_below_the_minimum_is_refused_naming_the_rule(make, key):
    vs = variables(key)
    for name in STRICTLY_POSITIVE[key]:
        lo = float(vs[name][1].get("min"))
        c = initializing_with(make, key, name, lo / 2)
        with pytest.raises(Exception):
            c.slave.exitInitializationMode()
        assert c.logged(f"{name} = ") and c.logged("is below its minimum"), c.text()


@pytest.mark.parametrize("key", sorted(STRICTLY_POSITIVE))
def test_the_minimum_itself_passes_the_layer_range_check(make, key):
    """The bound is inclusive: exactly `min` is not refused as below it."""
    vs = variables(key)
    for name in STRICTLY_POSITIVE[key]:
        lo = float(vs[name][1].get("min"))
        c = initializing_with(make, key, name, lo)
        try:
            c.slave.exitInitializationMode()
        except Exception:
            pass  # the model's own rules may refuse such an extreme value
        assert not c.logged("is below its minimum"), (name, c.text())


@pytest.mark.parametrize("key", sorted(FMUS))
def test_display_units_are_defined_and_used(key):
    root = root_of(key)
    units = {u.get("name"): u for u in root.iter("Unit")}
    for unit, (name, factor) in DISPLAY.items():
        if unit not in units:
            continue
        (du,) = units[unit].findall("DisplayUnit")
        assert du.get("name") == name
        assert float(du.get("factor")) == pytest.approx(factor, rel=1e-15)
        assert float(du.get("offset")) == 0.0
    used = set()
    for sv, ty in variables(key).values():
        if ty.tag == "Real" and ty.get("unit") in DISPLAY:
            assert ty.get("displayUnit") == DISPLAY[ty.get("unit")][0], sv.get("name")
            used.add(ty.get("unit"))
        else:
            assert ty.get("displayUnit") is None, sv.get("name")
    assert {"Pa", "m", "m/s", "A"} <= used


@pytest.mark.parametrize("key", sorted(NOMINAL))
def test_states_and_inputs_have_their_nominal_values(key):
    vs = variables(key)
    for name, nominal in NOMINAL[key].items():
        assert float(vs[name][1].get("nominal")) == nominal, name
    for sv, _ in vs.values():
        if sv.get("causality") == "input":
            assert sv.get("name") in NOMINAL[key], f"input {sv.get('name')} without nominal"


def test_solver_counters_are_integer_outputs_that_count(make):
    vs = variables("plant")
    for name in ["n_steps", "n_rhs"]:
        sv, ty = vs[name]
        assert ty.tag == "Integer" and sv.get("causality") == "output", name
        assert sv.get("variability") == "discrete", name
    c = make("plant").init()
    assert (c.get("n_steps"), c.get("n_rhs")) == (0, 0)
    for k in range(10):
        c.slave.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
    steps, rhs = c.get("n_steps"), c.get("n_rhs")
    assert isinstance(steps, int) and isinstance(rhs, int)
    # Dormand-Prince 5(4) with FSAL: at least one step per communication step,
    # six new evaluations per attempted step, plus the first.
    assert steps >= 10 and rhs >= 6 * steps + 1, (steps, rhs)


def _expected_date():
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch is None:
        out = subprocess.run(["git", "log", "-1", "--format=%ct"], cwd=ROOT,
                             capture_output=True, text=True)
        if out.returncode != 0:
            return FALLBACK_DATE
        epoch = out.stdout.strip()
    out = subprocess.run(["date", "-u", "-d", f"@{epoch}", "+%Y-%m-%dT%H:%M:%SZ"],
                         capture_output=True, text=True, check=True)
    return out.stdout.strip()


@pytest.mark.parametrize("ident", sorted(PACKED))
def test_generation_date_is_the_source_date(ident):
    date = shipped(ident).get("generationDateAndTime")
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", date), date
    assert date == _expected_date()
    kept = ET.parse(ROOT / "modelDescription" / "generated" / ident / "modelDescription.xml")
    assert kept.getroot().get("generationDateAndTime") == FALLBACK_DATE


def test_source_date_epoch_sets_the_date_and_repacks_identically(tmp_path):
    env = dict(os.environ, SOURCE_DATE_EPOCH="1700000000")
    for out in ["a", "b"]:
        for package, _ in PACKED.values():
            r = repack(package, tmp_path / out, tmp_path / f"gen-{out}", env=env)
            assert r.returncode == 0, r.stderr
    for _, path in PACKED.values():
        a, b = (tmp_path / d / path.name for d in ["a", "b"])
        assert a.read_bytes() == b.read_bytes(), path.name
        with zipfile.ZipFile(a) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        # date -u -d @1700000000
        assert root.get("generationDateAndTime") == "2023-11-14T22:13:20Z"
