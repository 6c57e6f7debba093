"""Fixed-step co-simulation of the plant and controller FMUs through fmpy.

Master algorithm (issue 5), at each communication point t_k = k*h:

1. set the controller's inputs y_ref, y, v, P1, P2 from the plant's outputs at t_k;
2. read u_k (the controller's output is direct feedthrough);
3. set the plant's u = u_k (d and F_load are constant inputs set once);
4. doStep both FMUs from t_k to t_k + h.

With `coupling="jacobi"` steps 1 and 2 swap: the plant receives the u the
controller computed from the previous inputs, y_{k-1}, as in libcosim's
fixed-step algorithm (see `cosim.ssp`). Time is k*h, never accumulated.

The loop calls the FMUs' fmi2SetReal/fmi2GetReal/fmi2DoStep directly through
the ctypes functions fmpy loaded (`FMU2Slave.dll`), with value references
resolved once from modelDescription.xml and one preallocated buffer shared by
all calls, so a step costs six foreign calls and one row copy.
"""

from __future__ import annotations

import collections
import concurrent.futures
import ctypes
import multiprocessing
import os
import pathlib
import shutil
import sys
import time
from ctypes import byref, c_double, c_uint
from dataclasses import dataclass, field

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

from . import csvfile, metrics
from .scenarios import Scenario

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMUS = {"plant": ROOT / "dist" / "HydraulicServo.fmu", "controller": ROOT / "dist" / "IntegralSMC.fmu"}
STATUS = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}

# The shared buffer: controller inputs | plant outputs | controller outputs.
BUFFER = ["y_ref", "y", "v", "P1", "P2", "E", "u", "sigma", "y_hat", "v_hat", "E_hat"]
CTRL_IN = ["y_ref", "y", "v", "P1", "P2"]  # buffer[0:5]
PLANT_OUT = ["y", "v", "P1", "P2", "F_hyd"]  # buffer[1:6]
CTRL_OUT = ["u", "sigma", "y_hat", "v_hat", "E_hat"]  # buffer[6:11]
CSV_COLUMNS = ["t", "y", "v", "P1", "P2", "u", "sigma", "y_hat", "v_hat", "E_hat", "E"]


class CosimError(RuntimeError):
    """An FMU returned Discard/Error/Fatal, or produced non-finite outputs."""


_LOGS: dict[str, collections.deque] = {}  # instance name -> its last log messages
_CALLBACKS = []


def _callbacks() -> fmi2CallbackFunctions:
    """The process's one set of FMI callbacks. fmpy's variadic logger proxy keeps
    a single global Python logger, so one logger serves every instance and
    files each message under its instance name (roles are unique per run)."""
    if not _CALLBACKS:
        from fmpy import calloc, free
        from fmpy.logging import addLoggerProxy

        def logger(env, name, status, category, message):
            text = (f"[{STATUS.get(status, status)}] {category.decode(errors='replace')}: "
                    f"{message.decode(errors='replace')}")
            _LOGS.setdefault(name.decode(errors="replace"), collections.deque(maxlen=40)).append(text)

        cb = fmi2CallbackFunctions()
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        _CALLBACKS.extend([cb, fmi2CallbackLoggerTYPE(logger), addLoggerProxy])  # keep alive
    cb, logger, add_proxy = _CALLBACKS
    cb.logger = logger  # (re)claim the proxy's global logger, in case others took it
    add_proxy(byref(cb))
    return cb


class Slave:
    """One FMU2Slave instance with a logger that keeps the last messages."""

    def __init__(self, path, role: str):
        self.role = role
        self.path = pathlib.Path(path)
        if not self.path.is_file():
            raise CosimError(f"{role}: {self.path} is missing; run ./build-fmu.sh")
        self.md = read_model_description(str(self.path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages = _LOGS[role] = collections.deque(maxlen=40)
        self.unzip = extract(str(self.path))
        try:
            self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip,
                                 modelIdentifier=self.md.coSimulation.modelIdentifier,
                                 instanceName=role)
            self.call("instantiate", self.fmu.instantiate, callbacks=_callbacks(), loggingOn=False)
        except BaseException:
            shutil.rmtree(self.unzip, ignore_errors=True)
            raise
        dll = self.fmu.dll
        self.set_real, self.get_real, self.do_step = dll.fmi2SetReal, dll.fmi2GetReal, dll.fmi2DoStep

    def log_text(self) -> str:
        return "\n".join("    " + m for m in self.messages) or "    (no log messages)"

    def error(self, what: str, status=None, t=None) -> CosimError:
        at = "" if t is None else f" at t = {t:.6g} s"
        st = "" if status is None else f" returned {STATUS.get(status, status)}"
        return CosimError(f"{self.role} FMU ({self.path.name}): {what}{st}{at}\n"
                          f"  log messages:\n{self.log_text()}")

    def call(self, what, fn, *args, **kw):
        """Calls an fmpy wrapper, turning its exceptions into CosimError with the log."""
        try:
            return fn(*args, **kw)
        except FMICallException as e:
            raise self.error(what, e.status) from None
        except Exception as e:  # e.g. "Failed to instantiate model"
            raise self.error(f"{what}: {e}") from None

    def vrs(self, names) -> ctypes.Array:
        """A c_uint array of the value references of `names`."""
        missing = [n for n in names if n not in self.vars]
        if missing:
            raise CosimError(f"{self.role} FMU has no variable(s) {missing}")
        return (c_uint * len(names))(*(self.vars[n].valueReference for n in names))

    def set(self, name, value):
        """Sets a variable by name; Enumerations by item name or 1-based number."""
        if name not in self.vars:
            raise CosimError(f"{self.role} FMU has no variable {name!r} "
                             f"(known: {', '.join(sorted(self.vars))})")
        v = self.vars[name]
        vr = [v.valueReference]
        if v.type == "Real":
            self.call(f"setReal({name})", self.fmu.setReal, vr, [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            if isinstance(value, str):
                value = enum_value(v, value)
            self.call(f"setInteger({name})", self.fmu.setInteger, vr, [int(value)])
        elif v.type == "Boolean":
            self.call(f"setBoolean({name})", self.fmu.setBoolean, vr, [bool(value)])
        else:
            self.call(f"setString({name})", self.fmu.setString, vr, [str(value)])

    def initialize(self, values: dict, stop_time: float):
        self.call("setupExperiment", self.fmu.setupExperiment, startTime=0.0, stopTime=stop_time)
        self.call("enterInitializationMode", self.fmu.enterInitializationMode)
        for name, value in values.items():
            self.set(name, value)
        self.call("exitInitializationMode", self.fmu.exitInitializationMode)

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:
            pass
        try:
            self.fmu.freeInstance()
        except Exception:
            pass
        shutil.rmtree(self.unzip, ignore_errors=True)


def parameter(sc: Scenario, comp: str, name: str, fmus=None) -> float:
    """The value `sc` gives `comp`'s variable `name`, else its start value in the FMU."""
    if name in getattr(sc, comp):
        return getattr(sc, comp)[name]
    md = read_model_description(str({**FMUS, **(fmus or {})}[comp]))
    var = next(v for v in md.modelVariables if v.name == name)
    return float(var.start)


def enum_value(var, item: str) -> int:
    """The 1-based value of Enumeration item `item` of `var`'s declared type."""
    items = var.declaredType.items
    for i, it in enumerate(items, start=1):
        if it.name == item:
            return int(it.value) if getattr(it, "value", None) not in (None, "") else i
    raise CosimError(f"{var.name}: no item {item!r} in {[it.name for it in items]}")


@dataclass
class Run:
    """The full-rate record of one scenario."""

    scenario: Scenario
    t: np.ndarray
    data: dict = field(repr=False)  # BUFFER name -> array of len(t)
    wall: float = 0.0
    metrics: dict = field(default_factory=dict)

    def __getitem__(self, name):
        return self.t if name == "t" else self.data[name]


def _stderr_progress(msg):
    print(msg, file=sys.stderr, flush=True)


def simulate(sc: Scenario, fmus=None, coupling="gauss_seidel", progress=_stderr_progress) -> Run:
    """Runs scenario `sc` and returns its full-rate record and metrics."""
    if coupling not in ("gauss_seidel", "jacobi"):
        raise ValueError(f"coupling must be gauss_seidel or jacobi, not {coupling!r}")
    fmus = {**FMUS, **(fmus or {})}
    n, h = sc.n_steps, sc.step
    wall0 = time.perf_counter()
    plant = ctrl = None
    try:
        plant = Slave(fmus["plant"], "plant")
        ctrl = Slave(fmus["controller"], "controller")
        plant.initialize({**sc.plant, "d": sc.d}, sc.stop_time)
        ctrl.initialize({**sc.controller, "y_ref": sc.y_ref}, sc.stop_time)

        buf = (c_double * len(BUFFER))()
        c_in = (c_double * 5).from_buffer(buf, 0)
        p_out = (c_double * 5).from_buffer(buf, 8)
        c_out = (c_double * 5).from_buffer(buf, 48)
        c_in_vr, p_out_vr, c_out_vr = ctrl.vrs(CTRL_IN), plant.vrs(PLANT_OUT), ctrl.vrs(CTRL_OUT)
        p_u_vr = plant.vrs(["u"])
        row = np.ctypeslib.as_array(buf)
        rec = np.empty((n + 1, len(BUFFER)))
        pc, cc = plant.fmu.component, ctrl.fmu.component
        p_set, p_get, p_step = plant.set_real, plant.get_real, plant.do_step
        c_set, c_get, c_step = ctrl.set_real, ctrl.get_real, ctrl.do_step
        buf[0] = sc.y_ref

        def fail(k, statuses):
            calls = [(ctrl, "fmi2SetReal(y_ref, y, v, P1, P2)"), (ctrl, "fmi2GetReal(u, ...)"),
                     (plant, "fmi2SetReal(u)"), (plant, "fmi2DoStep"), (ctrl, "fmi2DoStep"),
                     (plant, "fmi2GetReal(y, v, P1, P2, F_hyd)")]
            i = next(i for i, s in enumerate(statuses) if s > 1)
            slave, what = calls[i]
            raise slave.error(what, statuses[i], k * h)

        s = p_get(pc, p_out_vr, 5, p_out)
        if s > 1:
            raise plant.error("fmi2GetReal after initialization", s, 0.0)
        if coupling == "jacobi":  # the initial u sees y_0, as after libcosim's initialization
            c_set(cc, c_in_vr, 5, c_in)
        chunks = np.linspace(0, n, 11).round().astype(int)
        for k0, k1 in zip(chunks[:-1], chunks[1:]):
            if coupling == "gauss_seidel":
                for k in range(k0, k1):
                    t = k * h
                    s1 = c_set(cc, c_in_vr, 5, c_in)
                    s2 = c_get(cc, c_out_vr, 5, c_out)
                    rec[k] = row
                    s3 = p_set(pc, p_u_vr, 1, c_out)
                    s4 = p_step(pc, t, h, 1)
                    s5 = c_step(cc, t, h, 1)
                    s6 = p_get(pc, p_out_vr, 5, p_out)
                    if s1 | s2 | s3 | s4 | s5 | s6 > 1:
                        fail(k, (s1, s2, s3, s4, s5, s6))
            else:
                for k in range(k0, k1):
                    t = k * h
                    s2 = c_get(cc, c_out_vr, 5, c_out)
                    s3 = p_set(pc, p_u_vr, 1, c_out)
                    s1 = c_set(cc, c_in_vr, 5, c_in)
                    rec[k] = row
                    s4 = p_step(pc, t, h, 1)
                    s5 = c_step(cc, t, h, 1)
                    s6 = p_get(pc, p_out_vr, 5, p_out)
                    if s1 | s2 | s3 | s4 | s5 | s6 > 1:
                        fail(k, (s1, s2, s3, s4, s5, s6))
            bad = ~np.isfinite(rec[k0:k1]).all(axis=1)
            if bad.any():
                k = k0 + int(np.argmax(bad))
                cols = [c for c, ok in zip(BUFFER, np.isfinite(rec[k])) if not ok]
                raise CosimError(f"non-finite {cols} at t = {k * h:.6g} s\n"
                                 f"  plant log:\n{plant.log_text()}\n  controller log:\n{ctrl.log_text()}")
            if progress and n >= 10_000:
                progress(f"[{sc.name}] {round(100 * k1 / n):3d} %  t = {k1 * h:.3f} s  "
                         f"({time.perf_counter() - wall0:.1f} s)")
        if coupling == "jacobi":
            s = c_get(cc, c_out_vr, 5, c_out) | c_set(cc, c_in_vr, 5, c_in)
        else:
            s = c_set(cc, c_in_vr, 5, c_in) | c_get(cc, c_out_vr, 5, c_out)
        if s > 1:
            raise ctrl.error("final fmi2SetReal/fmi2GetReal", s, n * h)
        rec[n] = row
        wall = time.perf_counter() - wall0
        # The plant's solver statistics (cumulative since initialization).
        stats = (c_double * 2)()
        if p_get(pc, plant.vrs(["n_steps", "n_rhs"]), 2, stats) > 1:
            raise plant.error("fmi2GetReal(n_steps, n_rhs)", None, n * h)
    except CosimError as e:
        raise CosimError(f"scenario {sc.name!r}: {e}") from None
    finally:
        for slave in (ctrl, plant):
            if slave is not None:
                slave.close()
    t = np.arange(n + 1) * h
    data = {name: rec[:, i] for i, name in enumerate(BUFFER)}
    m = metrics.compute(t, data["y"], data["v"], data["P1"], data["P2"], sc.y_ref, sc.d, data["u"])
    m["wall"] = wall
    m["plant_steps_per_s"] = stats[0] / (n * h)
    m["plant_rhs_per_s"] = stats[1] / (n * h)
    return Run(sc, t, data, wall, m)


def write_csv(run: Run, path: pathlib.Path):
    """Writes every csv_every-th row (and the last) atomically: temp file, then rename."""
    idx = np.unique(np.r_[np.arange(0, len(run.t), max(1, run.scenario.csv_every)), len(run.t) - 1])
    table = np.column_stack([run[c] if c != "E" else run.data["E"] for c in CSV_COLUMNS])[idx]
    tmp = path.with_name(path.name + ".part")
    np.savetxt(tmp, table, delimiter=",", header=csvfile.header(CSV_COLUMNS), comments="", fmt="%.10g")
    os.replace(tmp, path)


def run_one(sc: Scenario, out_dir=None, fmus=None, keep_data=False, progress=True,
            coupling="gauss_seidel") -> dict:
    """Worker: simulates `sc`, writes its CSV and figures to `out_dir` (if given).

    Returns a row dict (name, metrics, ...) with key "error" set instead of
    raising, so one failing scenario does not stop the others; with
    `keep_data` the row also carries the full-rate Run under "run".
    """
    row = {"name": sc.name, "scenario": sc, "error": None}
    try:
        run = simulate(sc, fmus, coupling, _stderr_progress if progress else None)
        row["metrics"] = run.metrics
        if out_dir is not None:
            from . import plots

            out = pathlib.Path(out_dir)
            out.mkdir(parents=True, exist_ok=True)
            write_csv(run, out / f"{sc.name}.csv")
            row["figures"] = plots.plot_run(run, out)
        if keep_data:
            row["run"] = run
    except Exception as e:  # reported by the caller
        row["error"] = f"{type(e).__name__}: {e}" if not isinstance(e, CosimError) else str(e)
    return row


def run_many(scenarios, jobs=None, out_dir=None, fmus=None, keep_data=False, progress=True,
             coupling="gauss_seidel") -> list[dict]:
    """Runs `scenarios` in `jobs` processes (default: all cores); rows in input order."""
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(scenarios)))
    args = [(sc, out_dir, fmus, keep_data, progress, coupling) for sc in scenarios]
    if jobs == 1:
        return [run_one(*a) for a in args]
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(jobs, mp_context=ctx) as pool:
        futures = [pool.submit(run_one, *a) for a in args]
        return [f.result() for f in futures]
