"""The one FMU wrapper of the co-simulation runner, the tests and the benchmarks.

`FMU` is an fmpy `FMU2Slave` (or, for an FMI 3.0 FMU, an `FMU3Slave`) with
its model description, its variables by name, typed `set`/`get` by name
(Enumerations by item name, through `enum_value`, which honours the declared
item values), initialization, and the log messages of this instance. The
FMI version is the model description's: the same calls serve both, and
`set_real`, `get_real` and `do_step` take FMI 2.0's C arguments for both.

fmpy's native logger proxy (it formats the variadic arguments C passes)
forwards to one Python logger per process: the one registered last. So this
module owns the process's only set of callbacks and its only logger, which
files every message of every instance in `MESSAGES`, tagged with the instance
name; each instantiation registers it again, in case other code (fmpy's
`simulate_fmu`, for example) registered its own in between.
"""

from __future__ import annotations

import ctypes
import itertools
import pathlib
import shutil
from ctypes import byref, c_uint

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.fmi2 import (
    FMU2Model,
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

STATUS = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}
LOG_TAIL = 40  # log messages quoted in an error report

# Every log message of every instance, in arrival order:
# (instance name, status, category, message). Only ever changed in place.
MESSAGES: list[tuple[str, int, str, str]] = []


class CosimError(RuntimeError):
    """An FMU returned Discard/Error/Fatal, or produced non-finite outputs."""


class UnknownName(CosimError, KeyError, ValueError):
    """A variable or Enumeration item that the model description does not declare."""

    def __str__(self):
        return str(self.args[0])


def _text(b) -> str:
    return "" if b is None else b.decode(errors="replace")


def _logger(env, name, status, category, message):
    MESSAGES.append((_text(name), status, _text(category), _text(message)))


_CALLBACKS: list = []


def callbacks() -> fmi2CallbackFunctions:
    """The process's one set of FMI callbacks, registered with fmpy's logger
    proxy (again, so that it is the proxy's current logger)."""
    if not _CALLBACKS:
        from fmpy import calloc, free

        cb = fmi2CallbackFunctions()
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        _CALLBACKS.extend([cb, fmi2CallbackLoggerTYPE(_logger)])  # kept alive for the process
    from fmpy.logging import addLoggerProxy

    cb, logger = _CALLBACKS
    cb.logger = logger  # the proxy replaces it with its own function and calls this one
    addLoggerProxy(byref(cb))
    return cb


def forget(name: str):
    """Drops the stored messages of instance `name`."""
    MESSAGES[:] = [m for m in MESSAGES if m[0] != name]


def enum_value(var, item: str) -> int:
    """The value of Enumeration item `item` of `var`'s declared type: the
    item's declared `value`, else its 1-based position."""
    items = var.declaredType.items
    for i, it in enumerate(items, start=1):
        if it.name == item:
            return int(it.value) if getattr(it, "value", None) not in (None, "") else i
    raise UnknownName(f"{var.name}: no item {item!r} in {[it.name for it in items]}")


_SERIAL = itertools.count(1)


class FMU:
    """One FMU2Slave instance of the Co-Simulation FMU at `path` (with
    `interface="ModelExchange"`, one FMU2Model instance of its Model Exchange
    half; `slave` is then that FMU2Model).

    `name` is the instance name (with `unique`, a serial number is appended,
    so that instances are told apart in `MESSAGES`); `role` names the FMU in
    error messages. With `raw_errors` fmpy's exceptions (FMICallException,
    "Failed to instantiate model") propagate as they are; without, they become
    CosimError with the call, the status and the instance's last messages.
    """

    def __init__(self, path, name: str, *, role: str | None = None, guid: str | None = None,
                 unique: bool = False, raw_errors: bool = False, interface: str = "CoSimulation"):
        self.path = pathlib.Path(path)
        self.role = role or name
        self.raw_errors = raw_errors
        if not self.path.is_file():
            raise CosimError(f"{self.role}: {self.path} is missing; run ./build-fmu.sh")
        self.md = read_model_description(str(self.path))
        self.fmi3 = self.md.fmiVersion.startswith("3")
        self.var = {v.name: v for v in self.md.modelVariables}
        self.vr = {name: v.valueReference for name, v in self.var.items()}
        self.name = f"{name}-{next(_SERIAL)}" if unique else name
        forget(self.name)  # an earlier instance's messages under the same name
        slave, model = (FMU3Slave, FMU3Model) if self.fmi3 else (FMU2Slave, FMU2Model)
        kinds = {"CoSimulation": (slave, self.md.coSimulation),
                 "ModelExchange": (model, self.md.modelExchange)}
        if interface not in kinds:
            raise ValueError(f"interface {interface!r} is not one of {', '.join(kinds)}")
        cls, kind = kinds[interface]
        if kind is None:
            raise CosimError(f"{self.role}: {self.path} does not declare <{interface}>; "
                             "rebuild it (./build-fmu.sh)")
        self.unzip = extract(str(self.path))
        try:
            self.slave = cls(guid=guid or self.md.guid, unzipDirectory=self.unzip,
                             modelIdentifier=kind.modelIdentifier, instanceName=self.name)
        except BaseException:
            shutil.rmtree(self.unzip, ignore_errors=True)
            raise
        self.instantiated = False

    # -- log ----------------------------------------------------------------

    @property
    def messages(self) -> list[tuple[int, str, str]]:
        """This instance's log messages: (status, category, message)."""
        return [(s, c, m) for n, s, c, m in MESSAGES if n == self.name]

    def warnings(self) -> list[tuple[int, str, str]]:
        """This instance's messages of status Warning or worse."""
        return [m for m in self.messages if m[0] >= 1]

    def logged(self, needle: str) -> bool:
        return any(needle in m for _, _, m in self.messages)

    def text(self) -> str:
        return "\n".join(f"[{s}] {c}: {m}" for s, c, m in self.messages)

    def log_text(self) -> str:
        """The last LOG_TAIL messages, indented, for an error report."""
        lines = [f"    [{STATUS.get(s, s)}] {c}: {m}" for s, c, m in self.messages[-LOG_TAIL:]]
        return "\n".join(lines) or "    (no log messages)"

    # -- errors -------------------------------------------------------------

    def error(self, what: str, status=None, t=None) -> CosimError:
        at = "" if t is None else f" at t = {t:.6g} s"
        st = "" if status is None else f" returned {STATUS.get(status, status)}"
        return CosimError(f"{self.role} FMU ({self.path.name}): {what}{st}{at}\n"
                          f"  log messages:\n{self.log_text()}")

    def call(self, what: str, fn, *args, **kw):
        """Calls an fmpy wrapper; see `raw_errors` for what a failure raises."""
        if self.raw_errors:
            return fn(*args, **kw)
        try:
            return fn(*args, **kw)
        except FMICallException as e:
            raise self.error(what, e.status) from None
        except Exception as e:  # e.g. "Failed to instantiate model"
            raise self.error(f"{what}: {e}") from None

    # -- life cycle ---------------------------------------------------------

    def instantiate(self, logging_on: bool = False) -> FMU:
        if self.fmi3:
            return self._instantiate3(logging_on)
        self.call("instantiate", self.slave.instantiate, callbacks=callbacks(), loggingOn=logging_on)
        self.instantiated = True
        dll = self.slave.dll
        self.set_real, self.get_real = dll.fmi2SetReal, dll.fmi2GetReal
        self.do_step = getattr(dll, "fmi2DoStep", None)  # absent from a Model-Exchange-only binary
        return self

    def _instantiate3(self, logging_on: bool) -> FMU:
        """FMI 3.0: this instance's own logger (FMI 3.0's is not variadic, so
        no proxy is needed), and FMI 2.0-shaped `set_real`, `get_real` and
        `do_step` over fmi3SetFloat64, fmi3GetFloat64 and fmi3DoStep."""
        name = self.name

        def log(env, status, category, message):
            MESSAGES.append((name, status, _text(category), _text(message)))

        self.call("instantiate", self.slave.instantiate, loggingOn=logging_on, logMessage=log)
        self.instantiated = True
        dll = self.slave.dll
        set64, get64 = dll.fmi3SetFloat64, dll.fmi3GetFloat64
        self.set_real = lambda c, vr, n, x: set64(c, vr, n, x, n)
        self.get_real = lambda c, vr, n, x: get64(c, vr, n, x, n)
        step = getattr(dll, "fmi3DoStep", None)
        if step is not None:
            # The outputs (no event, no termination, no early return: the FMU
            # offers none of them; a failed step shows in the status).
            e, s, r = (ctypes.pointer(ctypes.c_bool()) for _ in range(3))
            last = ctypes.pointer(ctypes.c_double())
            self.do_step = lambda c, t, h, keep: step(c, t, h, bool(keep), e, s, r, last)
        else:
            self.do_step = None
        return self

    def init(self, params: dict | None = None, start: float = 0.0, stop: float | None = None) -> FMU:
        """setupExperiment, enterInitializationMode, `params` by name, exitInitializationMode
        (FMI 3.0: enterInitializationMode with the experiment)."""
        if self.fmi3:
            self.call("enterInitializationMode", self.slave.enterInitializationMode,
                      startTime=start, stopTime=stop)
        else:
            self.call("setupExperiment", self.slave.setupExperiment, startTime=start, stopTime=stop)
            self.call("enterInitializationMode", self.slave.enterInitializationMode)
        for name, value in (params or {}).items():
            self.set(name, value)
        self.call("exitInitializationMode", self.slave.exitInitializationMode)
        return self

    def close(self, terminate: bool = True):
        """fmi2Terminate (if instantiated and `terminate`), fmi2FreeInstance, and
        removes the extracted files. Never raises."""
        if terminate and self.instantiated:
            try:
                self.slave.terminate()
            except Exception:
                pass
        try:
            self.slave.freeInstance()
        except Exception:
            pass
        shutil.rmtree(self.unzip, ignore_errors=True)

    # -- variables ----------------------------------------------------------

    def variable(self, name: str):
        if name not in self.var:
            raise UnknownName(f"{self.role} FMU has no variable {name!r} "
                              f"(known: {', '.join(sorted(self.var))})")
        return self.var[name]

    def vrs(self, names) -> ctypes.Array:
        """A c_uint array of the value references of `names`."""
        missing = [n for n in names if n not in self.var]
        if missing:
            raise UnknownName(f"{self.role} FMU has no variable(s) {missing}")
        return (c_uint * len(names))(*(self.vr[n] for n in names))

    def set(self, name: str, value):
        """Sets a variable by name; Enumerations by item name or number."""
        v = self.variable(name)
        vr = [v.valueReference]
        kind = self._kind(v)
        if kind == "real":
            self._call("setReal", "setFloat64", name, vr, [float(value)])
        elif kind in ("integer", "enumeration"):
            if isinstance(value, str):
                value = enum_value(v, value)
            self._call("setInteger", "setInt64" if kind == "enumeration" else "setInt32", name, vr,
                       [int(value)])
        elif kind == "boolean":
            if isinstance(value, str):  # "false" is not bool("false")
                if value.strip().lower() not in ("true", "false", "1", "0"):
                    raise ValueError(f"{name} is Boolean: {value!r} is not true, false, 1 or 0")
                value = value.strip().lower() in ("true", "1")
            self._call("setBoolean", "setBoolean", name, vr, [bool(value)])
        else:
            self._call("setString", "setString", name, vr, [str(value)])

    def get(self, name: str):
        v = self.variable(name)
        vr = [v.valueReference]
        kind = self._kind(v)
        if kind == "real":
            return self._call("getReal", "getFloat64", name, vr)[0]
        if kind in ("integer", "enumeration"):
            fn3 = "getInt64" if kind == "enumeration" else "getInt32"
            return int(self._call("getInteger", fn3, name, vr)[0])
        if kind == "boolean":
            return self._call("getBoolean", "getBoolean", name, vr)[0]
        return self._call("getString", "getString", name, vr)[0]

    @staticmethod
    def _kind(v) -> str:
        """A variable's kind, by FMI 2.0's or FMI 3.0's type name."""
        return {"Real": "real", "Float64": "real", "Integer": "integer", "Int32": "integer",
                "Enumeration": "enumeration", "Boolean": "boolean"}.get(v.type, "string")

    def _call(self, fmi2: str, fmi3: str, name: str, *args):
        """fmpy's method `fmi2` or `fmi3`, by this FMU's version, on `args`."""
        fn = fmi3 if self.fmi3 else fmi2
        return self.call(f"{fn}({name})", getattr(self.slave, fn), *args)
