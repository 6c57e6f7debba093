"""Shared fixtures: the built FMUs, and FMU2Slave instances whose log
messages are captured so tests can check their text."""

import math
import pathlib
import shutil
import tempfile
from ctypes import byref

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi1 import FMICallException  # noqa: F401  (re-exported for tests)

ROOT = pathlib.Path(__file__).resolve().parent.parent
DIST = ROOT / "dist"
PLANT = DIST / "HydraulicServo.fmu"
CONTROLLER = DIST / "IntegralSMC.fmu"
FMUS = {"plant": PLANT, "controller": CONTROLLER}


def pytest_configure(config):
    missing = [str(p) for p in FMUS.values() if not p.is_file()]
    if missing:
        raise pytest.UsageError(f"missing {missing}: run ./build-fmu.sh first")


# fmpy's native logger proxy (it formats the variadic arguments) forwards to
# one Python logger per process: the one registered last. So every instance
# logs into this one list, tagged with its instance name, and each
# instantiation registers it again in case other code (the cosim runner)
# registered its own in between.
MESSAGES = []
_ALIVE = []


def _global_logger(env, name, status, category, message):
    MESSAGES.append(
        (name.decode(), status, category.decode(), message.decode(errors="replace"))
    )


def _callbacks():
    from fmpy import calloc, free
    from fmpy.logging import addLoggerProxy

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(_global_logger)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(cb))
    _ALIVE.append(cb)  # ctypes callbacks must outlive every instance using them
    return cb


_COUNTER = [0]


class Captured:
    """An FMU2Slave whose log messages (status, category, message) are kept.
    Each instance gets a unique instance name, by which messages are told apart."""

    def __init__(self, path, instance_name="inst", guid=None, logging_on=False):
        self.path = pathlib.Path(path)
        self.md = read_model_description(str(self.path))
        self.unzip = extract(str(self.path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        _COUNTER[0] += 1
        self.name = f"{instance_name}-{_COUNTER[0]}"
        self.slave = FMU2Slave(
            guid=guid or self.md.guid,
            unzipDirectory=self.unzip,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=self.name,
        )
        self.logging_on = logging_on

    @property
    def messages(self):
        return [(s, c, m) for n, s, c, m in MESSAGES if n == self.name]

    def instantiate(self):
        self._cb = _callbacks()
        self.slave.instantiate(callbacks=self._cb, loggingOn=self.logging_on)
        return self

    def init(self, params=None, start=0.0, stop=None):
        s = self.slave
        s.setupExperiment(startTime=start, stopTime=stop)
        s.enterInitializationMode()
        for name, value in (params or {}).items():
            self.set(name, value)
        s.exitInitializationMode()
        return self

    def set(self, name, value):
        v = self.var[name]
        if v.type == "Real":
            self.slave.setReal([v.valueReference], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            if isinstance(value, str):
                items = [i.name for i in v.declaredType.items]
                value = items.index(value) + 1
            self.slave.setInteger([v.valueReference], [int(value)])
        elif v.type == "Boolean":
            self.slave.setBoolean([v.valueReference], [bool(value)])

    def get(self, name):
        v = self.var[name]
        if v.type == "Real":
            return self.slave.getReal([v.valueReference])[0]
        if v.type in ("Integer", "Enumeration"):
            return self.slave.getInteger([v.valueReference])[0]
        return self.slave.getBoolean([v.valueReference])[0]

    def logged(self, needle):
        return any(needle in m for _, _, m in self.messages)

    def text(self):
        return "\n".join(f"[{s}] {c}: {m}" for s, c, m in self.messages)

    def free(self):
        try:
            self.slave.freeInstance()
        except Exception:
            pass
        shutil.rmtree(self.unzip, ignore_errors=True)


@pytest.fixture
def make():
    """make(key_or_path, **kw) -> instantiated Captured; freed at teardown."""
    made = []

    def _make(which, instantiate=True, **kw):
        c = Captured(FMUS.get(which, which), **kw)
        made.append(c)
        return c.instantiate() if instantiate else c

    yield _make
    for c in made:
        c.free()


def drive_inputs(key, k):
    """Deterministic, physically sensible inputs for step k of a test run."""
    t = k * 1e-4
    if key == "plant":
        return {"u": 0.02 * math.sin(2 * math.pi * 5 * t), "d": 0.1}
    y = 0.2 * (1 - math.exp(-10 * t))
    return {
        "y": y,
        "v": 2.0 * math.exp(-10 * t) - 0.1,
        "P1": 15.05e6 + 1e6 * math.sin(30 * t),
        "P2": 15.05e6 - 1e6 * math.sin(30 * t),
    }


def real_outputs(c):
    return [v.name for v in c.md.modelVariables if v.causality == "output" and v.type == "Real"]


def run_steps(c, key, k0, k1, h=1e-4):
    """Steps k0..k1-1 with drive_inputs; returns the Real outputs after each step."""
    outs = real_outputs(c)
    vrs = [c.vr[n] for n in outs]
    rows = []
    for k in range(k0, k1):
        for name, value in drive_inputs(key, k).items():
            c.set(name, value)
        c.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        rows.append(tuple(c.slave.getReal(vrs)))
    return rows


@pytest.fixture(params=["plant", "controller"])
def key(request):
    return request.param


@pytest.fixture
def tmpdir_path():
    d = pathlib.Path(tempfile.mkdtemp())
    yield d
    shutil.rmtree(d, ignore_errors=True)
