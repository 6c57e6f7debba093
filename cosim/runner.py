"""Fixed-step co-simulation of the plant and controller FMUs through fmpy.

Master algorithm, at each communication point t_k = k*h (Gauss-Seidel):

1. set the controller's inputs y_ref, y, v, P1, P2 from the plant's outputs at t_k
   (with `measured = true`: y, P1, P2 from the plant's sensors y_meas, P1_meas,
   P2_meas, and y_ref once before the loop, as it is constant);
2. read u_k (the controller's output is direct feedthrough);
3. set the plant's u = u_k (d and F_load are constant inputs set once);
4. doStep both FMUs from t_k to t_k + h.

With `coupling="jacobi"` the same exchange starts one call later (2, 3, 1):
the plant receives the u the controller computed from the previous inputs,
y_{k-1}, as in libcosim's fixed-step algorithm (see `cosim.ssp`). One loop
serves both orders (`exchange_order`). Time is k*h, never accumulated.

The loop calls the FMUs' fmi2SetReal/fmi2GetReal/fmi2DoStep directly through
the ctypes functions fmpy loaded (`FMU2Slave.dll`), with value references
resolved once from modelDescription.xml and one preallocated buffer shared by
all calls (offsets from its layout, `BUFFER`), so a step costs six foreign
calls and one row copy.
"""

from __future__ import annotations

import concurrent.futures
import ctypes
import multiprocessing
import os
import pathlib
import sys
import time
from ctypes import c_double
from dataclasses import dataclass, field

import numpy as np
from fmpy import read_model_description

from . import csvfile, locate, metrics
from .fmu import FMU, STATUS, CosimError, enum_value  # noqa: F401  (part of this module's API)
from .scenarios import Scenario

ROOT = pathlib.Path(__file__).resolve().parent.parent
DIST = locate.default_dist()  # the checkout's dist/, else the installed wheel's FMUs
FMUS = {"plant": DIST / "HydraulicServo.fmu", "controller": DIST / "IntegralSMC.fmu"}
DIST_ENV = "HYDRAULIC_SERVO_DIST"


def fmus_in(dist, fmi: int = 2) -> dict:
    """role -> FMU path: in `dist`, else in $HYDRAULIC_SERVO_DIST, else the checkout's dist/
    or the installed wheel's FMUs (`locate.default_dist`);
    with `fmi` = 3, the FMI 3.0 FMUs, in its subdirectory fmi3/."""
    dist = dist or os.environ.get(DIST_ENV)
    base = pathlib.Path(dist).expanduser().resolve() if dist else DIST
    if fmi == 3:
        base = base / "fmi3"
    elif fmi != 2:
        raise ValueError(f"--fmi {fmi}: the FMUs are FMI 2.0 (2) and FMI 3.0 (3)")
    return {k: base / p.name for k, p in FMUS.items()}

# The shared buffer, one slot per recorded signal: the controller's inputs,
# the plant's outputs (F_hyd is recorded as E), the controller's outputs.
BUFFER = ["y_ref", "y", "v", "P1", "P2", "E", "u", "sigma", "y_hat", "v_hat", "E_hat",
          "y_meas", "v_meas", "P1_meas", "P2_meas"]
SLOT = {"F_hyd": "E"}  # FMU variable -> its BUFFER slot, where the names differ
CTRL_IN = ["y_ref", "y", "v", "P1", "P2"]
PLANT_OUT = ["y", "v", "P1", "P2", "F_hyd"]
CTRL_OUT = ["u", "sigma", "y_hat", "v_hat", "E_hat"]
# With `measured`: the plant's sensor outputs (v_meas is the plant's v) and
# the controller inputs they feed.
PLANT_MEAS = ["y_meas", "v", "P1_meas", "P2_meas"]
MEAS_SLOTS = ["y_meas", "v_meas", "P1_meas", "P2_meas"]
CTRL_MEAS_IN = ["y", "v", "P1", "P2"]
CSV_COLUMNS = ["t", "y", "v", "P1", "P2", "u", "sigma", "y_hat", "v_hat", "E_hat", "E"]

# The data exchange of one communication step, in Gauss-Seidel order; Jacobi
# starts the same cycle one call later (see `exchange_order`).
EXCHANGE = ["controller inputs", "controller outputs", "plant input u"]
COUPLINGS = {"gauss_seidel": 0, "jacobi": 1}


def view(buf: ctypes.Array, variables: list[str]) -> ctypes.Array:
    """The slots of `variables` in `buf` (laid out as BUFFER), as one c_double
    array; the slots must be contiguous and in this order."""
    slots = [SLOT.get(v, v) for v in variables]
    start = BUFFER.index(slots[0])
    if BUFFER[start:start + len(slots)] != slots:
        raise ValueError(f"{variables} are not contiguous in the buffer {BUFFER}")
    return (c_double * len(slots)).from_buffer(buf, start * ctypes.sizeof(c_double))


def exchange_order(coupling: str) -> tuple[list[int], list[int]]:
    """(before the loop, each step) as indices into EXCHANGE.

    Gauss-Seidel: the controller gets y_k, then gives u_k to the plant.
    Jacobi: the plant gets the u the controller computed from the previous
    inputs, then the controller gets y_k; the first u sees y_0, as after
    libcosim's initialization, so the cycle's first call also runs once
    before the loop.
    """
    if coupling not in COUPLINGS:
        raise ValueError(f"coupling must be {' or '.join(COUPLINGS)}, not {coupling!r}")
    o = COUPLINGS[coupling]
    cycle = list(range(len(EXCHANGE)))
    return cycle[:o], cycle[o:] + cycle[:o]


def parameter(sc: Scenario, comp: str, name: str, fmus=None) -> float:
    """The value `sc` gives `comp`'s variable `name`, else its start value in the FMU."""
    if name in getattr(sc, comp):
        return getattr(sc, comp)[name]
    md = read_model_description(str({**FMUS, **(fmus or {})}[comp]))
    var = next(v for v in md.modelVariables if v.name == name)
    return float(var.start)


@dataclass
class Run:
    """The full-rate record of one scenario."""

    scenario: Scenario
    t: np.ndarray
    data: dict = field(repr=False)  # BUFFER name -> array of len(t)
    wall: float = 0.0
    metrics: dict = field(default_factory=dict)
    # The FMUs' messages of status Warning or worse: (role, status, category, message).
    warnings: list = field(default_factory=list)
    cavitation_events: int | None = None  # the plant's n_cavitation_events at the end
    fmus: dict | None = None  # role -> the FMU file that ran

    def __getitem__(self, name):
        return self.t if name == "t" else self.data[name]


def _stderr_progress(msg):
    print(msg, file=sys.stderr, flush=True)


def simulate(sc: Scenario, fmus=None, coupling="gauss_seidel", progress=_stderr_progress) -> Run:
    """Runs scenario `sc` and returns its full-rate record and metrics."""
    prologue, order = exchange_order(coupling)
    fmus = {**FMUS, **(fmus or {})}
    n, h = sc.n_steps, sc.step
    wall0 = time.perf_counter()
    plant = ctrl = None
    try:
        plant = FMU(fmus["plant"], "plant").instantiate()
        ctrl = FMU(fmus["controller"], "controller").instantiate()
        plant.init({**sc.plant, "d": sc.d}, stop=sc.stop_time)
        ctrl.init({**sc.controller, "y_ref": sc.y_ref}, stop=sc.stop_time)

        buf = (c_double * len(BUFFER))()
        c_in, p_out, c_out = view(buf, CTRL_IN), view(buf, PLANT_OUT), view(buf, CTRL_OUT)
        c_in_vr, p_out_vr, c_out_vr = ctrl.vrs(CTRL_IN), plant.vrs(PLANT_OUT), ctrl.vrs(CTRL_OUT)
        n_in = len(CTRL_IN)
        row = np.ctypeslib.as_array(buf)
        rec = np.zeros((n + 1, len(BUFFER)))
        pc, cc = plant.slave.component, ctrl.slave.component
        p_get, p_step, c_step = plant.get_real, plant.do_step, ctrl.do_step
        n_out = len(PLANT_OUT)
        if sc.measured:
            # The controller reads the sensors; the record keeps the truth too.
            c_in, c_in_vr, n_in = view(buf, MEAS_SLOTS), ctrl.vrs(CTRL_MEAS_IN), len(CTRL_MEAS_IN)
            m_out, m_vr, get_real = view(buf, MEAS_SLOTS), plant.vrs(PLANT_MEAS), plant.get_real
            buf[BUFFER.index("y_ref")] = sc.y_ref
            s = ctrl.set_real(cc, ctrl.vrs(["y_ref"]), 1, view(buf, ["y_ref"]))
            if s > 1:
                raise ctrl.error("fmi2SetReal(y_ref)", s, 0.0)

            def p_get(c, vr, k, out):
                return get_real(c, vr, k, out) | get_real(c, m_vr, len(PLANT_MEAS), m_out)
        # EXCHANGE as calls (function, instance, value references, count, values) and their names.
        calls = [(ctrl.set_real, cc, c_in_vr, n_in, c_in),
                 (ctrl.get_real, cc, c_out_vr, len(CTRL_OUT), c_out),
                 (plant.set_real, pc, plant.vrs(["u"]), 1, view(buf, ["u"]))]
        who = [(ctrl, "fmi2SetReal(y_ref, y, v, P1, P2)"), (ctrl, "fmi2GetReal(u, ...)"),
               (plant, "fmi2SetReal(u)")]
        (f1, a1, b1, n1, x1), (f2, a2, b2, n2, x2), (f3, a3, b3, n3, x3) = (calls[i] for i in order)
        step_calls = [who[i] for i in order] + [(plant, "fmi2DoStep"), (ctrl, "fmi2DoStep"),
                                                (plant, "fmi2GetReal(y, v, P1, P2, F_hyd)")]
        buf[BUFFER.index("y_ref")] = sc.y_ref

        def fail(k, statuses):
            i = next(i for i, s in enumerate(statuses) if s > 1)
            slave, what = step_calls[i]
            raise slave.error(what, statuses[i], k * h)

        s = p_get(pc, p_out_vr, n_out, p_out)
        if s > 1:
            raise plant.error("fmi2GetReal after initialization", s, 0.0)
        for i in prologue:
            f, a, b, m, x = calls[i]
            s = f(a, b, m, x)
            if s > 1:
                raise who[i][0].error(who[i][1], s, 0.0)
        chunks = np.linspace(0, n, 11).round().astype(int)
        for k0, k1 in zip(chunks[:-1], chunks[1:]):
            for k in range(k0, k1):
                t = k * h
                s1 = f1(a1, b1, n1, x1)
                s2 = f2(a2, b2, n2, x2)
                s3 = f3(a3, b3, n3, x3)
                rec[k] = row
                s4 = p_step(pc, t, h, 1)
                s5 = c_step(cc, t, h, 1)
                s6 = p_get(pc, p_out_vr, n_out, p_out)
                if s1 | s2 | s3 | s4 | s5 | s6 > 1:
                    fail(k, (s1, s2, s3, s4, s5, s6))
            bad = ~np.isfinite(rec[k0:k1]).all(axis=1)
            if bad.any():
                k = k0 + int(np.argmax(bad))
                cols = [c for c, ok in zip(BUFFER, np.isfinite(rec[k])) if not ok]
                raise CosimError(f"non-finite {cols} at t = {k * h:.6g} s\n"
                                 f"  plant log:\n{plant.log_text()}\n  controller log:\n{ctrl.log_text()}")
            if progress and n >= 10_000:
                progress(f"[{sc.stem}] {round(100 * k1 / n):3d} %  t = {k1 * h:.3f} s  "
                         f"({time.perf_counter() - wall0:.1f} s)")
        # The record at t_n: the controller's side of the exchange, in the same order.
        s = 0
        for i in order:
            if calls[i][1] is cc:
                f, a, b, m, x = calls[i]
                s |= f(a, b, m, x)
        if s > 1:
            raise ctrl.error("final fmi2SetReal/fmi2GetReal", s, n * h)
        rec[n] = row
        wall = time.perf_counter() - wall0
        # The plant's solver statistics (cumulative since initialization).
        stats = (plant.get("n_steps"), plant.get("n_rhs"))
        cavitation = plant.get("n_cavitation_events") if "n_cavitation_events" in plant.var else None
        warnings = [(slave.role, *m) for slave in (plant, ctrl) for m in slave.warnings()]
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
    return Run(sc, t, data, wall, m, warnings, cavitation, fmus)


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
    row = {"name": sc.name, "scenario": sc, "error": None, "warnings": [], "cavitation_events": None}
    try:
        run = simulate(sc, fmus, coupling, _stderr_progress if progress else None)
        row["metrics"] = run.metrics
        row["t_band"] = metrics.first_in_band(run.t, run["y"], sc.y_ref)  # for report.too_short
        row["warnings"], row["cavitation_events"] = run.warnings, run.cavitation_events
        if out_dir is not None:
            say = _stderr_progress if progress else None
            if say:
                say(f"[{sc.stem}] writing {sc.stem}.csv and the figures")
            from . import plots

            out = pathlib.Path(out_dir)
            out.mkdir(parents=True, exist_ok=True)
            write_csv(run, out / f"{sc.stem}.csv")
            row["figures"] = plots.plot_run(run, out, say)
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
