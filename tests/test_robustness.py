"""Robustness of both FMUs against bad input, through fmpy: one test per
case, for each FMU where the case applies. Each test checks the returned
status AND the text the FMU logged, and where the case says so, that the
instance kept its state (compared through its own serialized FMU state: the
model's payload and the layer's clock, bit for bit).

The randomized call sequences, memory cycles, threads and determinism are
Rust tests of the native host (fmi-host/tests/)."""

import ctypes
import math
import random
import re
import struct
from ctypes import byref, c_double, c_int, c_size_t, c_uint

import pytest
from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2FMUstate

import conftest
from conftest import FMUS, MESSAGES

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
CO_SIMULATION, MODEL_EXCHANGE = 1, 0
H = 1e-4

# An input, a fixed Real parameter, an Enumeration parameter and a Real
# output of each FMU.
INPUT = {"plant": "u", "controller": "y"}
FIXED = {"plant": "B", "controller": "m"}
ENUM = {"plant": "orifice", "controller": "law"}
OUTPUT = {"plant": "y", "controller": "u"}
OTHER = {"plant": "controller", "controller": "plant"}


# --------------------------------------------------------------- helpers


def raw(c, fname, *args):
    """Calls an FMI function directly, returning its status (no exception)."""
    return c.slave._functions[fname](*args)


def mark(c):
    """Where the log stands now, for `logged_since`."""
    return len(c.messages)


def assert_error(c, status, since, *needles):
    """fmi2Error, and one message logged since `since` under logStatusError
    with status fmi2Error that contains every needle."""
    new = c.messages[since:]
    assert status == ERROR, f"status {status}, log:\n{c.text()}"
    hits = [
        m for s, cat, m in new if s == ERROR and cat == "logStatusError" and all(n in m for n in needles)
    ]
    assert hits, f"no error message with {needles!r}; log since the call:\n" + "\n".join(
        f"[{s}] {cat}: {m}" for s, cat, m in new
    )
    return hits[-1]


def fnv1a(data, h=0xCBF29CE484222325):
    for b in data:
        h ^= b
        h = (h * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def blob_of(c):
    """The instance's serialized FMU state (allowed in every state but Fatal)."""
    s = c.slave.getFMUstate()
    try:
        return c.slave.serializeFMUstate(s)
    finally:
        c.slave.freeFMUstate(s)


def parse(blob):
    """The serialized-state layout of fmi-layer/src/fmustate.rs."""
    assert blob[:8] == b"RSFMI2ST"
    version, checksum = struct.unpack_from("<IQ", blob, 8)
    off = 20
    (glen,) = struct.unpack_from("<Q", blob, off)
    off += 8
    guid = blob[off : off + glen].decode()
    off += glen
    state_at = off
    (state, start) = struct.unpack_from("<Id", blob, off)
    off += 12
    stop = struct.unpack_from("<?d", blob, off)
    off += 9
    tol = struct.unpack_from("<?d", blob, off)
    off += 9
    time, t_base, h_const, n_const, last = struct.unpack_from("<3dQd", blob, off)
    off += 40
    (worst, plen) = struct.unpack_from("<IQ", blob, off)
    off += 12
    payload = blob[off : off + plen]
    assert off + plen == len(blob)
    return dict(
        version=version, checksum=checksum, guid=guid, state=state, state_at=state_at,
        start=start, stop=stop, tol=tol, time=time, t_base=t_base, h_const=h_const,
        n_const=n_const, last=last, worst=worst, payload=payload,
    )


def kept(c):
    """What must not change when a call is refused: the model's data and the
    layer's clock, bit for bit."""
    p = parse(blob_of(c))
    return (p["payload"], struct.pack("<4dQ", p["start"], p["time"], p["t_base"], p["last"], p["n_const"]))


def with_checksum(blob):
    """A blob whose checksum matches its (edited) body."""
    b = bytearray(blob)
    b[12:20] = struct.pack("<Q", fnv1a(bytes(b[20:])))
    return bytes(b)


def ready(make, key, params=None, **kw):
    """An instance after initialization with a few steps done."""
    c = make(key, **kw).init(params)
    for k in range(5):
        c.slave.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
    return c


def instantiate_raw(c, name="default", fmu_type=CO_SIMULATION, guid=None, callbacks="default"):
    """fmi2Instantiate with exactly these arguments (the instance's own name by
    default, by which its messages are found); the result is kept so the
    fixture frees it should it (wrongly) not be NULL."""
    if callbacks == "default":
        # conftest's callbacks, routed to its process-wide log (registered
        # anew, as conftest's own instantiate does).
        c._raw_cb = conftest._callbacks()
        callbacks = byref(c._raw_cb)
    cb = callbacks
    comp = c.slave._functions["fmi2Instantiate"](
        c.name.encode() if name == "default" else name,
        fmu_type,
        (c.md.guid if guid is None else guid).encode() if guid is not False else None,
        b"file:///tmp",
        cb,
        0,
        0,
    )
    c.slave.component = comp
    return comp


def vr_array(*vrs):
    return (c_uint * len(vrs))(*vrs)


def real_array(*xs):
    return (c_double * len(xs))(*xs)


# ----------------------------------------- row 1: fmi2Instantiate refusals


def test_instantiate_wrong_guid_is_null_with_a_message(make, key):
    c = make(key, instantiate=False)
    assert instantiate_raw(c, guid="{00000000-0000-0000-0000-000000000000}") is None
    zero = "{00000000-0000-0000-0000-000000000000}"
    assert_error(c, ERROR, 0, "fmi2Instantiate", "GUID mismatch", zero, c.md.guid)


def test_instantiate_null_guid_is_null_with_a_message(make, key):
    c = make(key, instantiate=False)
    assert instantiate_raw(c, guid=False) is None
    assert_error(c, ERROR, 0, "fmi2Instantiate", "fmuGUID is NULL")


@pytest.mark.parametrize(
    "fmu_type, needle",
    [
        (MODEL_EXCHANGE, "fmi2ModelExchange; this FMU supports Co-Simulation only"),
        (7, "fmuType 7 is not an fmi2Type"),
    ],
)
def test_instantiate_wrong_fmu_type_is_null_with_a_message(make, key, fmu_type, needle):
    c = make(key, instantiate=False)
    if key == "plant" and fmu_type == MODEL_EXCHANGE:
        # The plant offers Model Exchange too (the fixture frees the instance).
        assert instantiate_raw(c, fmu_type=fmu_type) is not None
        assert not any(m[0] == ERROR for m in c.messages), c.messages
        return
    assert instantiate_raw(c, fmu_type=fmu_type) is None
    assert_error(c, ERROR, 0, "fmi2Instantiate", needle)


def test_instantiate_null_logger_or_callbacks_is_null(make, key):
    """No logger exists, so there is nothing to log to: the result is NULL."""
    c = make(key, instantiate=False)
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE()  # a NULL function pointer
    assert instantiate_raw(c, callbacks=byref(cb)) is None
    assert instantiate_raw(c, callbacks=None) is None
    assert c.messages == []
    # The same call with the logger is accepted (the refusal was the logger).
    assert instantiate_raw(c) is not None


@pytest.mark.parametrize("name", [None, b""], ids=["NULL", "empty"])
def test_instantiate_null_or_empty_instance_name_is_null_with_a_message(make, key, name):
    c = make(key, instantiate=False)
    since = len(MESSAGES)
    assert instantiate_raw(c, name=name) is None
    # Logged under the (empty) name the master gave.
    new = [(s, cat, m) for n, s, cat, m in MESSAGES[since:] if n == ""]
    want = (ERROR, "logStatusError", "fmi2Instantiate: instanceName is NULL or empty")
    assert want in new, MESSAGES[since:]


# --------------------- row 2: unknown value reference, NULL array with nvr > 0


@pytest.mark.parametrize("fname", ["fmi2GetReal", "fmi2SetReal"])
def test_unknown_value_reference_is_an_error_naming_it(make, key, fname):
    c = ready(make, key)
    before = kept(c)
    m = mark(c)
    st = raw(c, fname, c.slave.component, vr_array(9999), 1, real_array(0.0))
    assert_error(c, st, m, fname, "unknown value reference 9999")
    assert kept(c) == before


@pytest.mark.parametrize("fname", ["fmi2GetReal", "fmi2SetReal"])
def test_a_mistyped_value_reference_is_an_error_naming_it(make, key, fname):
    c = ready(make, key)
    vr = c.vr[ENUM[key]]
    m = mark(c)
    st = raw(c, fname, c.slave.component, vr_array(vr), 1, real_array(1.0))
    assert_error(c, st, m, fname, f"value reference {vr} ({ENUM[key]}) is a Integer, not a Real")


@pytest.mark.parametrize("fname", ["fmi2GetReal", "fmi2SetReal"])
@pytest.mark.parametrize("null", ["vr", "value"])
def test_null_array_with_nvr_above_zero_is_an_error(make, key, fname, null):
    c = ready(make, key)
    before = kept(c)
    vr = c.vr[INPUT[key]]
    vrs = None if null == "vr" else vr_array(vr)
    values = None if null == "value" else real_array(0.01)
    m = mark(c)
    st = raw(c, fname, c.slave.component, vrs, 1, values)
    assert_error(c, st, m, fname, f"{null} is NULL but its length is 1")
    assert kept(c) == before


@pytest.mark.parametrize("fname", ["fmi2GetReal", "fmi2SetReal"])
def test_null_arrays_with_nvr_zero_are_fine(make, key, fname):
    c = ready(make, key)
    assert raw(c, fname, c.slave.component, None, 0, None) == OK


# --------------------- row 3: a fixed parameter after init, or an output


def test_setting_a_fixed_parameter_after_initialization_is_an_error(make, key):
    c = ready(make, key)
    name = FIXED[key]
    old = c.get(name)
    before = kept(c)
    m = mark(c)
    st = raw(c, "fmi2SetReal", c.slave.component, vr_array(c.vr[name]), 1, real_array(old * 2))
    assert_error(
        c, st, m, "fmi2SetReal",
        f"{name} (vr {c.vr[name]}) is a fixed parameter and cannot change after initialization",
        "state StepComplete",
    )
    assert c.get(name) == old
    assert kept(c) == before


def test_setting_a_fixed_enumeration_after_initialization_is_an_error(make, key):
    c = ready(make, key)
    name = ENUM[key]
    m = mark(c)
    st = raw(c, "fmi2SetInteger", c.slave.component, vr_array(c.vr[name]), 1, (c_int * 1)(1))
    assert_error(c, st, m, "fmi2SetInteger", f"{name} (vr {c.vr[name]}) is a fixed parameter")


@pytest.mark.parametrize("phase", ["instantiated", "initialization", "step"])
def test_setting_an_output_is_an_error(make, key, phase):
    c = make(key)
    if phase == "initialization":
        c.slave.setupExperiment(startTime=0.0)
        c.slave.enterInitializationMode()
    elif phase == "step":
        c = ready(make, key)
    name = OUTPUT[key]
    m = mark(c)
    st = raw(c, "fmi2SetReal", c.slave.component, vr_array(c.vr[name]), 1, real_array(0.1))
    assert_error(c, st, m, "fmi2SetReal", f"{name} (vr {c.vr[name]}) is an output; it cannot be set")


def test_setting_a_calculated_parameter_is_an_error(make):
    c = make("controller")
    m = mark(c)
    st = raw(c, "fmi2SetReal", c.slave.component, vr_array(c.vr["C3"]), 1, real_array(1.0))
    assert_error(c, st, m, "fmi2SetReal", "C3", "is a calculated parameter")


# ---------------------------------------------- row 4: a NaN or ±Inf input


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("phase", ["initialization", "step"])
def test_a_non_finite_input_is_refused_and_the_state_kept(make, key, bad, phase):
    if phase == "step":
        c = ready(make, key)
    else:
        c = make(key)
        c.slave.setupExperiment(startTime=0.0)
        c.slave.enterInitializationMode()
    name = INPUT[key]
    old = c.get(name)
    before = kept(c)
    m = mark(c)
    # The bad value second, after a good one: the whole call changes nothing.
    vrs = vr_array(c.vr[name], c.vr[name])
    st = raw(c, "fmi2SetReal", c.slave.component, vrs, 2, real_array(old + 0.001, bad))
    text = "NaN" if math.isnan(bad) else ("inf" if bad > 0 else "-inf")  # as Rust prints them
    assert_error(c, st, m, "fmi2SetReal", f"{name} (vr {c.vr[name]}) = {text}", "not finite; the value is kept")
    assert c.get(name) == old
    assert kept(c) == before


@pytest.mark.parametrize(
    "args, needle",
    [
        ((0, 0.0, math.nan, 0, 0.0), "startTime = NaN s is not finite"),
        ((0, 0.0, 1.0, 1, 0.5), "stopTime = 0.5 s (500 ms) must be finite and >= startTime = 1 s"),
        ((1, -1e-6, 0.0, 0, 0.0), "tolerance = -1e-6 must be finite and > 0"),
    ],
    ids=["start=nan", "stop<start", "tolerance<0"],
)
def test_a_bad_setup_experiment_is_refused_with_the_values_and_units(make, key, args, needle):
    c = make(key)
    m = mark(c)
    st = raw(c, "fmi2SetupExperiment", c.slave.component, *args)
    assert_error(c, st, m, "fmi2SetupExperiment", needle)


# ------------------------------------------ row 5: fmi2DoStep refusals


@pytest.mark.parametrize(
    "case, needle",
    [
        ("h=0", "communicationStepSize = 0 s must be finite and > 0; the state is kept"),
        ("h<0", "communicationStepSize = -0.0001 s (-0.1 ms) must be finite and > 0"),
        ("h=nan", "communicationStepSize = NaN s must be finite and > 0"),
        ("h=inf", "communicationStepSize = inf s must be finite and > 0"),
        ("t ahead", "currentCommunicationPoint = 0.0015 s (1.5 ms) but the FMU is at t = 0.0005 s (0.5 ms)"),
        ("t behind", "currentCommunicationPoint = 0 s but the FMU is at t = 0.0005 s (0.5 ms)"),
        ("t=nan", "currentCommunicationPoint = NaN"),
        ("past stop", "a step of 0.01 s (10 ms) from t = 0.0005 s (0.5 ms) passes the stop time "
                      "0.001 s (1 ms); the state is kept"),
    ],
)
def test_a_bad_do_step_is_refused_and_the_state_kept(make, key, case, needle):
    c = make(key).init(stop=1e-3)
    for k in range(5):
        c.slave.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
    t, h = {
        "h=0": (5 * H, 0.0),
        "h<0": (5 * H, -H),
        "h=nan": (5 * H, math.nan),
        "h=inf": (5 * H, math.inf),
        "t ahead": (15 * H, H),
        "t behind": (0.0, H),
        "t=nan": (math.nan, H),
        "past stop": (5 * H, 1e-2),
    }[case]
    before = kept(c)
    m = mark(c)
    st = raw(c, "fmi2DoStep", c.slave.component, t, h, 1)
    assert_error(c, st, m, "fmi2DoStep", needle)
    assert kept(c) == before
    # The refusal is not a model failure: restored, the same FMU steps on.
    assert parse(blob_of(c))["time"] == 5 * H


def test_steps_up_to_the_stop_time_are_fine_and_one_more_is_not(make, key):
    """The stop-time check above could fail: it refuses only steps past it."""
    c = make(key).init(stop=1e-3)
    for k in range(10):
        c.slave.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
    m = mark(c)
    st = raw(c, "fmi2DoStep", c.slave.component, 1e-3, H, 1)
    assert_error(c, st, m, "fmi2DoStep", "passes the stop time")


# ------------------------------------------ row 6: calls in a wrong state


def _terminated(c):
    c.init()
    c.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    c.slave.terminate()


def _errored(c):
    c.init()
    with pytest.raises(Exception):
        c.slave.doStep(currentCommunicationPoint=1.0, communicationStepSize=H)


PHASES = {
    "Instantiated": lambda c: None,
    "InitializationMode": lambda c: _enter(c, {}),
    "StepComplete": lambda c: c.init(),
    "Terminated": _terminated,
    "Error": _errored,
}


def _vr(c):
    return vr_array(c.vr[INPUT_KEY[c.path.name]])


INPUT_KEY = {FMUS[k].name: INPUT[k] for k in FMUS}

CALLS = {
    "fmi2DoStep": lambda c: raw(c, "fmi2DoStep", c.slave.component, 0.0, H, 1),
    "fmi2SetupExperiment": lambda c: raw(c, "fmi2SetupExperiment", c.slave.component, 0, 0.0, 0.0, 0, 0.0),
    "fmi2EnterInitializationMode": lambda c: raw(c, "fmi2EnterInitializationMode", c.slave.component),
    "fmi2ExitInitializationMode": lambda c: raw(c, "fmi2ExitInitializationMode", c.slave.component),
    "fmi2Terminate": lambda c: raw(c, "fmi2Terminate", c.slave.component),
    "fmi2GetReal": lambda c: raw(c, "fmi2GetReal", c.slave.component, _vr(c), 1, real_array(0.0)),
    "fmi2SetReal": lambda c: raw(c, "fmi2SetReal", c.slave.component, _vr(c), 1, real_array(0.0)),
    "fmi2CancelStep": lambda c: raw(c, "fmi2CancelStep", c.slave.component),
    "fmi2GetRealStatus": lambda c: raw(c, "fmi2GetRealStatus", c.slave.component, 2, byref(c_double())),
}

FORBIDDEN = [
    ("Instantiated", "fmi2DoStep"),
    ("InitializationMode", "fmi2DoStep"),
    ("Terminated", "fmi2DoStep"),
    ("Error", "fmi2DoStep"),
    ("StepComplete", "fmi2SetupExperiment"),
    ("InitializationMode", "fmi2SetupExperiment"),
    ("InitializationMode", "fmi2EnterInitializationMode"),
    ("StepComplete", "fmi2EnterInitializationMode"),
    ("Instantiated", "fmi2ExitInitializationMode"),
    ("StepComplete", "fmi2ExitInitializationMode"),
    ("Instantiated", "fmi2Terminate"),
    ("Terminated", "fmi2Terminate"),
    ("Instantiated", "fmi2GetReal"),
    ("Terminated", "fmi2SetReal"),
    ("Error", "fmi2SetReal"),
    ("Error", "fmi2Terminate"),
    ("StepComplete", "fmi2CancelStep"),
    ("Instantiated", "fmi2GetRealStatus"),
    ("Error", "fmi2GetRealStatus"),
]


@pytest.mark.parametrize("state, fname", FORBIDDEN, ids=[f"{f}-in-{s}" for s, f in FORBIDDEN])
def test_a_call_in_a_forbidden_state_is_an_error_naming_function_and_state(make, key, state, fname):
    c = make(key)
    PHASES[state](c)
    before = kept(c)
    m = mark(c)
    assert_error(c, CALLS[fname](c), m, f"{fname}: not allowed in state {state}")
    assert kept(c) == before


def test_after_an_error_inspection_and_reset_still_work(make, key):
    """The other side of the table: what the standard allows after fmi2Error."""
    c = make(key)
    _errored(c)
    assert CALLS["fmi2GetReal"](c) == OK
    assert c.slave.getFMUstate() is not None
    c.slave.reset()
    c.init()
    c.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)


# ------------------------- row 7: fmi2DeSerializeFMUstate with bad bytes


def _good_blob(make, key, name="donor"):
    return blob_of(ready(make, key, instance_name=name))


def _bad_blob(make, key, case):
    good = _good_blob(make, key)
    if case == "random bytes":
        rng = random.Random(6)
        return bytes(rng.randrange(256) for _ in range(len(good))), "bad magic"
    if case == "truncated":
        return good[: len(good) - 9], "checksum mismatch: the state is truncated or corrupted"
    if case == "truncated header":
        return good[:11], "11 bytes is too short for an FMU state"
    if case == "other FMU":
        return _good_blob(make, OTHER[key], "other"), "state of another FMU"
    if case == "other version":
        b = bytearray(good)
        b[8:12] = struct.pack("<I", 2)
        return bytes(b), "state format version 2; this FMU reads version 1"
    if case == "flipped bit":
        b = bytearray(good)
        b[len(b) // 2] ^= 0x10
        return bytes(b), "checksum mismatch"
    if case == "bad content, good checksum":
        p = parse(good)
        b = bytearray(good)
        b[p["state_at"] : p["state_at"] + 4] = struct.pack("<I", 77)
        return with_checksum(b), "invalid machine state 77"
    if case == "Fatal state, good checksum":
        p = parse(good)
        b = bytearray(good)
        b[p["state_at"] : p["state_at"] + 4] = struct.pack("<I", 8)
        return with_checksum(b), "machine state Fatal cannot have been saved"
    if case == "NaN time, good checksum":
        p = parse(good)
        b = bytearray(good)
        at = p["state_at"] + 4 + 8 + 9 + 9  # state, start, stop, tolerance: then time
        b[at : at + 8] = struct.pack("<d", math.nan)
        return with_checksum(b), "time = NaN is not finite"
    raise AssertionError(case)


BLOBS = ["random bytes", "truncated", "truncated header", "other FMU", "other version", "flipped bit",
         "bad content, good checksum", "Fatal state, good checksum", "NaN time, good checksum"]


@pytest.mark.parametrize("case", BLOBS)
def test_deserializing_bad_bytes_is_an_error_and_the_instance_keeps_its_state(make, key, case):
    bad, needle = _bad_blob(make, key, case)
    c = ready(make, key, instance_name="victim")
    own = c.slave.getFMUstate()
    before = kept(c)
    m = mark(c)
    buf = ctypes.create_string_buffer(bad, len(bad))
    state = fmi2FMUstate()
    st = raw(c, "fmi2DeSerializeFMUstate", c.slave.component, buf, len(bad), byref(state))
    assert_error(c, st, m, "fmi2DeSerializeFMUstate", needle, "the instance keeps its own state")
    assert not state, "no state may be handed out for refused bytes"
    assert kept(c) == before
    # It still holds its own state, and can return to its own good state.
    c.slave.setFMUstate(own)
    c.slave.doStep(currentCommunicationPoint=5 * H, communicationStepSize=H)
    c.slave.freeFMUstate(own)


def test_deserializing_a_good_state_works(make, key):
    """The refusals above could fail: intact bytes are accepted."""
    blob = _good_blob(make, key)
    c = ready(make, key, instance_name="receiver")
    s = c.slave.deSerializeFMUstate(blob)
    c.slave.setFMUstate(s)
    c.slave.freeFMUstate(s)


# -------------------------------------------- row 8: parameters out of range

LAMBDA_MIN = math.sqrt(125000.0 / (3.0 * (20.0 + 50.0)))  # eq. (21), nominal design

OUT_OF_RANGE = [
    ("plant", {"B": 0.0}, ["B = 0 Pa is below its minimum 1000000 Pa (10 bar)"]),
    ("plant", {"B": -1.0}, ["B = -1 Pa (-1e-5 bar) is below its minimum 1000000 Pa (10 bar)"]),
    ("plant", {"S1": 0.0}, ["S1 = 0 m2 is below its minimum 1e-6 m2"]),
    ("plant", {"S2": 0.0}, ["S2 = 0 m2 is below its minimum 1e-6 m2"]),
    ("plant", {"V0": 0.0}, ["V0 = 0 m3 is below its minimum 1e-9 m3"]),
    ("plant", {"V0": -1e-3}, ["V0 = -0.001 m3 is below its minimum 1e-9 m3"]),
    ("plant", {"Ps": 1e5, "Pr": 1e5}, ["Ps = 100000 Pa (1 bar) violates the rule Ps > Pr"]),
    ("plant", {"Ps": 5e4, "Pr": 1e5}, ["Ps = 50000 Pa (0.5 bar) violates the rule Ps > Pr"]),
    ("plant", {"m": 0.0, "m0": 0.0}, ["m + m0 > 0"]),
    ("plant", {"y_start": 0.31}, ["y_start = 0.31 m (310 mm)", "-V0/S1 < y_start < V0/S2"]),
    ("plant", {"y_start": -0.15}, ["y_start = -0.15 m (-150 mm)", "-V0/S1 < y_start < V0/S2"]),
    ("plant", {"P1_start": 7e7}, ["P1_start = 7e7 Pa (700 bar)", "2*Ps"]),
    ("plant", {"y_start": 0.28}, ["y_start = 0.28 m (280 mm)", "y_min <= y_start <= y_max"]),
    ("plant", {"y_min": 0.3}, ["y_min = 0.3 m (300 mm)", "y_min < y_max"]),
    ("plant", {"y_min": -0.2}, ["y_min = -0.2 m (-200 mm)", "y_min > -V0/S1"]),
    ("plant", {"y_max": 0.31}, ["y_max = 0.31 m (310 mm)", "y_max < V0/S2"]),
    ("plant", {"k_stop": 0.0}, ["k_stop = 0 N/m", "k_stop > 0"]),
    ("plant", {"cavitation": True, "n_poly": 1.0, "P_dissolve": 1e5},
     ["P_dissolve = 100000 Pa (1 bar)", "P_dissolve > 101325 Pa (1.013 bar)"]),
    ("plant", {"init": "equilibrium", "F_load": 2e5},
     ["init = equilibrium: no equilibrium at y = 0 m", "hydraulic force"]),
    ("plant", {"rtol": 0.5}, ["rtol = 0.5 is above its maximum 0.1"]),
    ("plant", {"max_step": 0.0}, ["max_step = 0 s is below its minimum 1e-9 s"]),
    ("controller", {"law": "ISMC_realizable", "lambda": 20.0},
     ["lambda = 20 1/s violates eq. (21)", "ISMC_realizable"]),
    ("controller", {"law": "ISMC_realizable", "lambda": LAMBDA_MIN},
     [f"lambda = {LAMBDA_MIN!r} 1/s (24.4 1/s) violates eq. (21)"]),
    ("controller", {"law": "ISMC_realizable", "lambda": 50.0, "kl": 3 * 70 * 50.0**2},
     ["lambda = 50 1/s violates eq. (21)"]),
    ("controller", {"law": "ISMC", "lambda": 0.0}, ["lambda = 0 1/s violates lambda > 0", "law = ISMC"]),
    ("controller", {"u_max": 0.0}, ["u_max = 0 A is below its minimum 1e-6 A (0.001 mA)"]),
    ("controller", {"u_max": -0.01}, ["u_max = -0.01 A (-10 mA) is below its minimum 1e-6 A (0.001 mA)"]),
    ("controller", {"switching": "tanh", "A": 0.0}, ["A = 0 1/Pa violates A > 0 (required by switching = tanh)"]),
    ("controller", {"switching": "sat", "phi": 0.0},
     ["phi = 0 Pa violates phi > 0 (required by switching = sat)"]),
    ("controller", {"internal_step": 0.0}, ["internal_step = 0 s is below its minimum 1e-9 s"]),
]


def _enter(c, params):
    c.slave.setupExperiment(startTime=0.0)
    c.slave.enterInitializationMode()
    for name, value in params.items():
        c.set(name, value)


@pytest.mark.parametrize(
    "which, params, needles",
    OUT_OF_RANGE,
    ids=[f"{k}-{'-'.join(f'{n}={v}' for n, v in p.items())}" for k, p, _ in OUT_OF_RANGE],
)
def test_a_parameter_out_of_range_fails_exit_initialization_naming_it(make, which, params, needles):
    c = make(which)
    _enter(c, params)
    m = mark(c)
    st = raw(c, "fmi2ExitInitializationMode", c.slave.component)
    assert_error(c, st, m, "fmi2ExitInitializationMode", *needles,
                 "the instance is now in the Error state: fmi2SetFMUstate (to a state saved "
                 "earlier) or fmi2Reset recovers it.")
    # Nothing runs with the refused parameters.
    m = mark(c)
    assert_error(c, CALLS["fmi2DoStep"](c), m, "fmi2DoStep: not allowed in state Error")


IN_RANGE = [
    ("plant", {"y_start": 0.3, "end_stops": False}),
    ("plant", {"y_start": -0.14, "end_stops": False}),
    ("plant", {"y_start": 0.27}),
    ("plant", {"y_start": -0.05}),
    ("plant", {"cavitation": True, "n_poly": 1.0, "P_dissolve": 1.1e5}),
    ("plant", {"init": "equilibrium", "y_start": 0.27, "kl": 150000.0}),
    ("plant", {"kl": 0.0, "b": 0.0, "gamma": 0.0}),
    ("controller", {"law": "ISMC", "lambda": 20.0}),  # eq. (21) is for ISMC_realizable only
    ("controller", {"law": "ISMC_realizable", "lambda": LAMBDA_MIN * 1.001}),
    ("controller", {"switching": "sign", "A": 0.0, "phi": 0.0}),  # A, phi unused by sign
]


@pytest.mark.parametrize("which, params", IN_RANGE, ids=[f"{k}-{p}" for k, p in IN_RANGE])
def test_the_rules_refuse_only_what_they_should(make, which, params):
    """The refusals above could fail: values just inside the rules pass."""
    c = make(which)
    _enter(c, params)
    c.slave.exitInitializationMode()
    c.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)


def test_lambda_just_above_the_eq21_bound_is_refused_or_runs(make):
    """Either fmi2ExitInitializationMode refuses such a lambda (naming it), or
    the controller runs with it: accepted parameters must not blow up."""
    c = make("controller")
    _enter(c, {"law": "ISMC_realizable", "lambda": LAMBDA_MIN * (1 + 1e-9)})
    m = mark(c)
    if raw(c, "fmi2ExitInitializationMode", c.slave.component) == ERROR:
        assert_error(c, ERROR, m, "lambda")
        return
    for k in range(100):
        c.slave.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
    assert math.isfinite(c.get("y_int"))


@pytest.mark.parametrize("name", ["P1_start", "P2_start", "v_start", "y_start"])
@pytest.mark.parametrize("bad", [math.nan, math.inf], ids=["nan", "inf"])
def test_a_non_finite_start_is_refused_at_once(make, name, bad):
    c = make("plant")
    c.slave.setupExperiment(startTime=0.0)
    c.slave.enterInitializationMode()
    m = mark(c)
    st = raw(c, "fmi2SetReal", c.slave.component, vr_array(c.vr[name]), 1, real_array(bad))
    assert_error(c, st, m, "fmi2SetReal", f"{name} (vr {c.vr[name]})", "not finite")
    m = mark(c)
    assert_error(c, raw(c, "fmi2ExitInitializationMode", c.slave.component), m, "not allowed in state Error")


@pytest.mark.parametrize("name", ["P1_start", "y_start"])
def test_a_non_finite_start_smuggled_in_a_state_fails_exit_initialization(make, name):
    """SetReal refuses NaN, so put one into a (checksum-correct) serialized
    state of initialization mode: fmi2ExitInitializationMode must refuse it."""
    c = make("plant")
    c.slave.setupExperiment(startTime=0.0)
    c.slave.enterInitializationMode()
    marker = 0.123456789012345 if name == "y_start" else 1.23456789012345e7
    c.set(name, marker)
    blob = bytearray(blob_of(c))
    pat = struct.pack("<d", marker)
    assert blob.count(pat) >= 1
    blob = with_checksum(blob.replace(pat, struct.pack("<d", math.nan)))
    s = c.slave.deSerializeFMUstate(blob)
    c.slave.setFMUstate(s)
    c.slave.freeFMUstate(s)
    m = mark(c)
    st = raw(c, "fmi2ExitInitializationMode", c.slave.component)
    assert_error(c, st, m, "fmi2ExitInitializationMode", f"{name} = NaN", "finite")


# --------------------------------------- row 9: the rod driven out of the stroke

NUM = r"(-?[0-9.]+(?:e-?[0-9]+)?|NaN|-?inf)"


@pytest.mark.parametrize("u", [0.5, -0.5, 0.02], ids=["out", "in", "u_max"])
def test_the_rod_driven_out_of_the_stroke(make, u):
    # The paper's open stroke: without end stops, leaving it is an error.
    c = make("plant").init({"kl": 0.0, "end_stops": False})
    V0, S1, S2 = c.get("V0"), c.get("S1"), c.get("S2")
    h = 1e-3
    good = c.slave.getFMUstate()
    for k in range(3000):
        c.set("u", u)
        c.set("d", 0.0)
        m = mark(c)
        st = raw(c, "fmi2DoStep", c.slave.component, k * h, h, 1)
        # A pressure below 0 Pa is logged as a warning, and the step is fmi2OK.
        if st != OK:
            break
        # The last good communication point, into the same state.
        assert raw(c, "fmi2GetFMUstate", c.slave.component, byref(good)) == OK
    else:
        pytest.fail("the rod never reached the end of the stroke")
    msg = assert_error(c, st, m, "fmi2DoStep", "failed", "last good point t = ")
    # The message says where: t and y.
    t_msg = float(re.search(r"last good point t = " + NUM, msg).group(1))
    y_msg = [float(x) for x in re.findall(r"\by = " + NUM, msg)]
    assert y_msg, msg
    assert k * h <= t_msg < (k + 1) * h, msg
    # The last good state is kept: finite, inside the stroke, at that time,
    # and it is the state the message describes.
    y, v, P1, P2 = (c.get(n) for n in ("y", "v", "P1", "P2"))
    assert all(math.isfinite(x) for x in (y, v, P1, P2))
    assert -V0 / S1 < y < V0 / S2, (y, -V0 / S1, V0 / S2)
    assert y in y_msg, (y, msg)
    assert parse(blob_of(c))["time"] == t_msg
    # Nothing steps on from there ...
    m = mark(c)
    assert_error(c, CALLS["fmi2DoStep"](c), m, "fmi2DoStep: not allowed in state Error")
    # ... but the master can go back to the last good communication point,
    # and the same step fails the same way, bit for bit.
    c.slave.setFMUstate(good)
    m = mark(c)
    again = raw(c, "fmi2DoStep", c.slave.component, k * h, h, 1)
    assert assert_error(c, again, m, "fmi2DoStep") == msg
    c.slave.freeFMUstate(good)


# ------------------------ row 10: fmi2FreeInstance(NULL), double free of a state


def test_free_instance_null_does_not_crash(make, key):
    c = make(key)
    raw(c, "fmi2FreeInstance", None)
    assert c.messages == []
    # The real instance is unaffected.
    c.init()
    c.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)


def test_a_double_free_of_an_fmu_state_is_refused(make, key):
    c = ready(make, key)
    s = c.slave.getFMUstate()
    stale = fmi2FMUstate(s.value)  # a copy of the pointer value
    assert raw(c, "fmi2FreeFMUstate", c.slave.component, byref(s)) == OK
    assert not s, "fmi2FreeFMUstate sets the state to NULL"
    m = mark(c)
    st = raw(c, "fmi2FreeFMUstate", c.slave.component, byref(stale))
    assert_error(c, st, m, "fmi2FreeFMUstate", "not a live state of this instance (already freed?)", "nothing freed")
    # Freeing a NULL state is a no-op, a NULL pointer to one an error.
    c.slave.reset()
    assert raw(c, "fmi2FreeFMUstate", c.slave.component, byref(fmi2FMUstate())) == OK
    m = mark(c)
    st = raw(c, "fmi2FreeFMUstate", c.slave.component, None)
    assert_error(c, st, m, "fmi2FreeFMUstate", "FMUstate is NULL")


def test_a_state_of_another_instance_is_refused(make, key):
    a = ready(make, key, instance_name="a")
    b = ready(make, key, instance_name="b")
    s = a.slave.getFMUstate()
    for fname, args in [("fmi2SetFMUstate", (s,)), ("fmi2FreeFMUstate", (byref(s),))]:
        b.slave.reset()
        b.init()
        m = mark(b)
        st = raw(b, fname, b.slave.component, *args)
        assert_error(b, st, m, fname, "not a live state of this instance")
    assert s, "b did not free a's state"
    a.slave.setFMUstate(s)
    a.slave.freeFMUstate(s)


# ---------------------------------- row 11: fmi2SetDebugLogging, bad category


def test_set_debug_logging_with_an_unknown_category_is_an_error(make, key):
    c = make(key)
    cats = (ctypes.c_char_p * 2)(b"logEvents", b"logNoSuchThing")
    m = mark(c)
    st = raw(c, "fmi2SetDebugLogging", c.slave.component, 1, 2, cats)
    declared = ", ".join(x.name for x in c.md.logCategories)
    assert_error(
        c, st, m, "fmi2SetDebugLogging", f"unknown log category 'logNoSuchThing'; this FMU declares: {declared}"
    )


def test_set_debug_logging_with_declared_categories_works(make, key):
    """The refusal above could fail: every declared category is accepted."""
    c = make(key)
    names = [x.name for x in c.md.logCategories]
    assert {"logEvents", "logStatusWarning", "logStatusError", "logAll"} <= set(names)
    c.slave.setDebugLogging(True, names)
    c.slave.setDebugLogging(False, [])
