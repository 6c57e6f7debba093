"""The closed loop of a scenario through `cosim-loop`, the native master of
`fmi-host` (Rust, dlopen, the FMUs' C ABI), instead of fmpy's ctypes calls.

Same FMU binaries (extracted from the same `.fmu` files), same parameters,
same coupling (Gauss-Seidel, as `cosim.runner.simulate`), the same record of
y, v, P1, P2, u at every communication point. `cosim-loop` computes the
metrics of `cosim.metrics` as it runs, so by default only they come back over
the pipe; with `record=True` the record comes too, and the metrics are then
`cosim.metrics.compute` of it (bit-identical to the fmpy runner's), with
cosim-loop's own in `native_metrics` (equal to 1e-12:
`tests/test_native_metrics.py`). One process per run; a failed run (an FMU
error, the rod leaving the stroke) comes back as a status, not an exception.

Without `cosim-loop` (the installed wheel does not carry it: `cosim.locate`),
`simulate` runs the scenario through fmpy (`cosim.runner.simulate`) instead,
with the same metrics and the same statuses; only slower.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import pathlib
import subprocess
import time
import zipfile
from dataclasses import dataclass, field

import numpy as np
from fmpy import read_model_description

from . import fmucheck, locate, metrics
from .fmu import CosimError, enum_value
from .runner import FMUS
from .scenarios import Scenario

PLANT_VRS = ["u", "d", "y", "v", "P1", "P2", "n_steps", "n_rhs"]  # cosim-loop's --plant-vrs
CONTROLLER_VRS = ["y_ref", "y", "v", "P1", "P2", "u"]  # and --controller-vrs
COLUMNS = ["y", "v", "P1", "P2", "u"]  # the record, one row per communication point
MEAS_VRS = ["y_meas", "P1_meas", "P2_meas"]  # --plant-meas-vrs, with `measured`


def binary() -> pathlib.Path | None:
    """The `cosim-loop` executable: $COSIM_LOOP, else this checkout's release
    build; None outside a checkout without $COSIM_LOOP (then fmpy runs the loop)."""
    return locate.cosim_loop()


@dataclass(frozen=True)
class FmuFile:
    """What the native master needs of one `.fmu`: its variables, GUID, the
    extracted linux64 binary, and the archive's SHA-256 (to tell builds apart)."""

    path: str
    guid: str
    sha256: str
    library: str
    variables: dict = field(repr=False, hash=False, compare=False)


@functools.lru_cache(maxsize=16)
def _fmu_file(path: str, mtime_ns: int, size: int) -> FmuFile:
    fmucheck.check(path)
    data = pathlib.Path(path).read_bytes()
    sha = hashlib.sha256(data).hexdigest()
    md = read_model_description(path)
    ident = md.coSimulation.modelIdentifier
    lib = locate.cache_dir() / sha[:16] / f"{ident}.so"
    if not lib.is_file():
        lib.parent.mkdir(parents=True, exist_ok=True)
        with zipfile.ZipFile(path) as z:
            blob = z.read(f"binaries/linux64/{ident}.so")
        tmp = lib.with_name(f"{lib.name}.{os.getpid()}.part")
        tmp.write_bytes(blob)
        os.replace(tmp, lib)  # atomic: concurrent workers may extract the same file
    return FmuFile(path, md.guid, sha, str(lib), {v.name: v for v in md.modelVariables})


def fmu_file(path) -> FmuFile:
    """The FmuFile of `path` (cached per process while the file is unchanged)."""
    p = pathlib.Path(path).resolve()
    if not p.is_file():
        raise CosimError(f"{p} is missing; run ./build-fmu.sh")
    st = p.stat()
    return _fmu_file(str(p), st.st_mtime_ns, st.st_size)


def _fmt(x: float) -> str:
    return repr(float(x))  # shortest round-trip form: Rust reads back the same double


def _settings(f: FmuFile, side: str, values: dict) -> list[str]:
    """--real/--int arguments setting `values` (by variable name) on `side`."""
    args = []
    for name, value in values.items():
        v = f.variables.get(name)
        if v is None:
            raise CosimError(f"{side} FMU has no variable {name!r} (known: {', '.join(sorted(f.variables))})")
        if v.type == "Real":
            args += ["--real", side, str(v.valueReference), _fmt(value)]
        elif v.type in ("Integer", "Enumeration"):
            value = enum_value(v, value) if isinstance(value, str) else int(value)
            args += ["--int", side, str(v.valueReference), str(value)]
        elif v.type == "Boolean":
            args += ["--bool", side, str(v.valueReference), "1" if value else "0"]
        else:
            raise CosimError(f"{side}.{name}: {v.type} variables are not supported by the native loop")
    return args


def command(sc: Scenario, fmus=None, record=False) -> list[str]:
    """The `cosim-loop` command line of scenario `sc` (with `--record` if `record`)."""
    fmus = {**FMUS, **(fmus or {})}
    plant, ctrl = fmu_file(fmus["plant"]), fmu_file(fmus["controller"])

    def vrs(f, names):
        return ",".join(str(f.variables[n].valueReference) for n in names)

    return [str(binary()),
            "--plant", plant.library, plant.guid, "--controller", ctrl.library, ctrl.guid,
            "--plant-vrs", vrs(plant, PLANT_VRS), "--controller-vrs", vrs(ctrl, CONTROLLER_VRS),
            "--step", _fmt(sc.step), "--steps", str(sc.n_steps), "--y-ref", _fmt(sc.y_ref),
            "--d", _fmt(sc.d), "--stop", _fmt(sc.stop_time),
            *(["--plant-meas-vrs", vrs(plant, MEAS_VRS)] if sc.measured else []),
            *(["--record"] if record else []),
            *_settings(plant, "plant", {**sc.plant, "d": sc.d}),
            *_settings(ctrl, "controller", {**sc.controller, "y_ref": sc.y_ref})]


@dataclass
class NativeRun:
    """One run: `status` is "ok" or the error; on success the metrics (and
    the record, if asked for)."""

    scenario: Scenario
    status: str
    t: np.ndarray | None = None
    data: dict = field(default_factory=dict, repr=False)  # COLUMNS name -> array, with record=True
    metrics: dict = field(default_factory=dict)
    native_metrics: dict = field(default_factory=dict)  # cosim-loop's, as it ran
    wall: float = 0.0  # process start to metrics, [s]
    loop_s: float = 0.0  # the native loop alone, [s]
    loop_cpu_s: float = 0.0  # its CPU time, [s]
    child_cpu_s: float = 0.0  # CPU time of the whole cosim-loop process, [s]
    # The FMUs' messages of status Warning or worse: (side, status, category, message).
    warnings: list = field(default_factory=list)


def _run(cmd: list[str]) -> tuple[int, bytes, bytes, float]:
    """(exit code, stdout, stderr, CPU time [s]) of the process `cmd`: its own
    CPU time from wait4, exact even when other threads run processes too."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    with proc:
        stdout = proc.stdout.read()  # cosim-loop writes stderr only on wrong arguments: a few lines
        stderr = proc.stderr.read()
        _, status, ru = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
    return proc.returncode, stdout, stderr, ru.ru_utime + ru.ru_stime


def _native_metrics(head: dict) -> dict:
    """cosim-loop's metrics in the types of `cosim.metrics.compute` (null is NaN)."""
    m = {k: float("nan") if v is None else float(v) for k, v in head["metrics"].items()}
    m["settled"] = bool(m["settled"])
    return m


def simulate(sc: Scenario, fmus=None, record=False) -> NativeRun:
    """Runs `sc` through `cosim-loop`; never raises for a failed run. With
    `record`, also the record, and the metrics computed from it in Python."""
    wall0 = time.perf_counter()
    run = NativeRun(sc, "ok")
    if binary() is None:
        return _simulate_fmpy(sc, fmus, record, run, wall0)
    try:
        cmd = command(sc, fmus, record)
        if not pathlib.Path(cmd[0]).is_file():
            raise CosimError(f"{cmd[0]} is missing; run ./build-fmu.sh")
        code, stdout, stderr, run.child_cpu_s = _run(cmd)
        if code != 0:
            how = f"killed by signal {-code}" if code < 0 else f"exit code {code}"
            raise CosimError(f"cosim-loop failed ({how}): {stderr.decode(errors='replace').strip()}")
        line, _, body = stdout.partition(b"\n")
        head = json.loads(line)
        run.loop_s = head["loop_s"] or 0.0
        run.loop_cpu_s = head.get("loop_cpu_s") or 0.0
        run.warnings = [tuple(w) for w in head.get("warnings", [])]
        if head["status"] != "ok":
            run.status = head["status"]
            return run
        n, h = sc.n_steps, sc.step
        if head["samples"] != n + 1:
            raise CosimError(f"cosim-loop returned {head['samples']} samples, not {n + 1}")
        run.native_metrics = _native_metrics(head)
        stats = {"plant_steps_per_s": head["plant_steps"] / (n * h),
                 "plant_rhs_per_s": head["plant_rhs"] / (n * h)}
        if not record:
            run.metrics = {**run.native_metrics, **stats}
            return run
        rec = np.frombuffer(body, dtype="<f8")
        if head["samples"] != n + 1 or rec.size != (n + 1) * len(COLUMNS):
            raise CosimError(f"cosim-loop returned {rec.size} values for {n + 1} samples")
        rec = rec.reshape(n + 1, len(COLUMNS))
        bad = ~np.isfinite(rec).all(axis=1)
        if bad.any():
            k = int(np.argmax(bad))
            raise CosimError(f"non-finite {[c for c, ok in zip(COLUMNS, np.isfinite(rec[k])) if not ok]} "
                             f"at t = {k * h:.6g} s")
        run.t = np.arange(n + 1) * h
        run.data = {c: rec[:, i] for i, c in enumerate(COLUMNS)}
        d = run.data
        run.metrics = metrics.compute(run.t, d["y"], d["v"], d["P1"], d["P2"], sc.y_ref, sc.d, d["u"])
        run.metrics.update(stats)
    except Exception as e:  # noqa: BLE001  (a status, by design)
        run.status = str(e) if isinstance(e, CosimError) else f"{type(e).__name__}: {e}"
    finally:
        run.wall = time.perf_counter() - wall0
    return run


def _simulate_fmpy(sc: Scenario, fmus, record: bool, run: NativeRun, wall0: float) -> NativeRun:
    """`simulate` through fmpy (`cosim.runner.simulate`), for want of cosim-loop."""
    from . import runner

    try:
        res = runner.simulate(sc, fmus, progress=None)
        run.warnings = list(res.warnings)
        run.metrics = res.metrics
        if record:
            run.t = res.t
            run.data = {c: res.data[c] for c in COLUMNS}
    except Exception as e:  # noqa: BLE001  (a status, by design)
        run.status = str(e) if isinstance(e, CosimError) else f"{type(e).__name__}: {e}"
    finally:
        run.wall = time.perf_counter() - wall0
    return run
