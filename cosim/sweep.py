"""Robustness sweeps of the closed loop on Dask: `python -m cosim sweep`.

A sweep varies plant and controller parameters (or the master's constant
sources plant.d and controller.y_ref) on top of one scenario of
`scenarios.toml`, and runs one closed loop per sample as a Dask task. The task
(`run_sample`) runs in a worker: the native master `cosim-loop` over the FMUs'
C ABI (`cosim.native`), then the metrics of `summary.md` (`cosim.metrics`).

Samples: a Latin hypercube over the box of `--vary NAME=LO:HI` ranges (each
range cut into N equal strata, one uniform draw per stratum, strata paired by
random permutations) from numpy's PCG64 seeded with `--seed`, so the same
command gives the same table; or, with `--grid` and `NAME=LO:HI:COUNT`, the
full factorial of evenly spaced values (LO and HI included).

Without `--scheduler` the sweep starts a `distributed.LocalCluster` in this
process, one worker thread per core; with one, it connects to that
scheduler. A failed run becomes a row whose `status` is the error
message; a task lost with its worker is run again by Dask.

Outputs in DIR: `sweep.csv` (one row per sample, SI units, full precision),
`sweep.png` (Ts5 and overshoot against each varied parameter, the paper's
values marked; for two parameters also heat maps) and `summary.md`.
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
import math
import os
import pathlib
import re
import shlex
import sys
import time
import uuid

import numpy as np

from . import fmucheck, native, runner, scenarios, settings
from .fmu import CosimError
from .scenarios import Scenario

PACKAGE = "hydraulic-servo-cosim"  # pyproject.toml's name, whose extra [sweep] brings Dask and tqdm
METRICS = ["Ts5", "overshoot", "SSE", "v_ripple", "P_min", "P_max", "u_std", "P_min_50ms", "P_max_50ms"]
# What a plant or controller input is connected to; such inputs cannot be varied.
CONNECTED = {"plant": {"u"}, "controller": {"y", "v", "P1", "P2"}}
BAR = 1e5


@dataclasses.dataclass(frozen=True)
class Axis:
    """One varied parameter: `key` is "plant.NAME" or "controller.NAME"."""

    key: str
    lo: float
    hi: float
    count: int | None = None  # grid points, with --grid

    def values(self) -> np.ndarray:
        return np.linspace(self.lo, self.hi, self.count)


def parse_vary(text: str, grid: bool) -> Axis:
    """An Axis from "plant.kl=120000:180000" (or "...:COUNT" with --grid)."""
    key, eq, rng = text.partition("=")
    parts = rng.split(":")
    want = "LO:HI:COUNT" if grid else "LO:HI"
    if not eq or len(parts) != (3 if grid else 2):
        raise ValueError(f"--vary {text!r}: expected COMPONENT.NAME={want}")
    scenarios.split_key(key)
    try:
        lo, hi = float(parts[0]), float(parts[1])
        count = int(parts[2]) if grid else None
    except ValueError:
        raise ValueError(f"--vary {text!r}: {want} must be numbers") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise ValueError(f"--vary {text!r}: need finite LO <= HI")
    if grid and count < 1:
        raise ValueError(f"--vary {text!r}: COUNT must be >= 1")
    return Axis(key, lo, hi, count)


def check_axes(axes: list[Axis], fmus=None):
    """ValueError unless each axis is a Real parameter or unconnected input of its FMU."""
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys):
        raise ValueError(f"a parameter is varied twice: {keys}")
    files = {**native.FMUS, **(fmus or {})}
    for a in axes:
        comp, name = scenarios.split_key(a.key)
        every = native.fmu_file(files[comp]).variables
        var = every.get(name)
        if var is None:
            names = [f"{comp}.{n}" for n, v in settings.settable(comp, every, settings.CONNECTED).items()
                     if v.type == "Real"]
            raise ValueError(f"--vary {a.key}: the {comp} FMU has no variable {name!r}"
                             + settings.closest(a.key, names))
        if var.causality not in ("parameter", "input") or name in CONNECTED[comp]:
            raise ValueError(f"{a.key}: only parameters and unconnected inputs can be varied "
                             f"({name} is {'connected' if name in CONNECTED[comp] else var.causality})")
        if var.type != "Real":
            raise ValueError(f"{a.key}: only Real variables can be varied ({name} is {var.type})")


def latin_hypercube(n: int, dims: int, seed: int) -> np.ndarray:
    """n points in [0, 1)^dims, one in each of the n strata of every axis."""
    rng = np.random.default_rng(seed)
    u = np.empty((n, dims))
    for j in range(dims):
        u[:, j] = (rng.permutation(n) + rng.random(n)) / n
    return u


def draw(axes: list[Axis], samples: int | None, seed: int, grid: bool) -> list[dict]:
    """The parameter values of every sample, in sample order."""
    if grid:
        combos = itertools.product(*(a.values() for a in axes))
        return [{a.key: float(x) for a, x in zip(axes, c)} for c in combos]
    if not samples or samples < 1:
        raise ValueError("--samples N (N >= 1) is needed without --grid")
    u = latin_hypercube(samples, len(axes), seed)
    return [{a.key: float(a.lo + (a.hi - a.lo) * x) for a, x in zip(axes, row)} for row in u]


def run_sample(task: dict) -> dict:
    """One sample, in a Dask worker: the row of sweep.csv. Never raises."""
    t0, cpu0 = time.perf_counter(), time.thread_time()
    row = {"sample": task["sample"], **task["values"]}
    run = None
    try:
        fmus = task["fmus"]
        for comp, sha in task["sha256"].items():
            here = native.fmu_file({**native.FMUS, **(fmus or {})}[comp]).sha256
            if here != sha:
                raise CosimError(f"this worker's {comp} FMU ({here[:12]}) is not the client's "
                                 f"({sha[:12]}); build the same FMUs on every machine")
        run = native.simulate(task["scenario"], fmus)
        row["status"] = run.status
        row["warnings"] = run.warnings
        if run.status == "ok":
            m = run.metrics
            row.update(Ts5=m["ts5"], overshoot=m["overshoot"], SSE=m["sse"], v_ripple=m["v_ripple"],
                       P_min=min(m["P1_min"], m["P2_min"]), P_max=max(m["P1_max"], m["P2_max"]),
                       settled=m["settled"], u_std=m["u_std"], P_min_50ms=m["P_min_50ms"],
                       P_max_50ms=m["P_max_50ms"])
    except Exception as e:  # noqa: BLE001  (a status, by design)
        row["status"] = f"{type(e).__name__}: {e}"
    row["wall_s"] = time.perf_counter() - t0
    # CPU of this sample: its cosim-loop process and this worker thread (not in sweep.csv).
    row["cpu_s"] = (run.child_cpu_s if run else 0.0) + time.thread_time() - cpu0
    row["loop_cpu_s"] = run.loop_cpu_s if run else float("nan")
    row["worker"] = os.getpid()
    return row


@dataclasses.dataclass
class Sweep:
    """A finished sweep: rows in sample order, and how it ran."""

    scenario: Scenario
    axes: list[Axis]
    rows: list[dict]
    grid: bool
    seed: int
    scheduler: str  # address, or "LocalCluster (...)"
    wall: float  # command start-up (cluster included) to the last result [s]
    run_wall: float  # first submission to the last result [s]
    command: str = ""
    master: str = ""  # what ran each closed loop: cosim-loop, or fmpy without it


def _local_cluster():
    """A LocalCluster with one thread per core. Threads, not worker processes:
    each sample runs in its own `cosim-loop` process anyway, and threads start
    in milliseconds where worker processes take about a second each."""
    from distributed import LocalCluster

    n = os.cpu_count() or 1
    cluster = LocalCluster(n_workers=1, threads_per_worker=n, processes=False, dashboard_address=None)
    return cluster, f"LocalCluster (1 worker, {n} threads, in process)"


def run(sc: Scenario, axes: list[Axis], *, samples=None, seed=0, grid=False, scheduler=None,
        fmus=None, progress=True, t_start=None) -> Sweep:
    """Runs the sweep on Dask and returns its rows (one per sample, in order)."""
    try:
        from distributed import Client, as_completed
        from tqdm import tqdm
    except ImportError as e:
        raise CosimError(f"sweep needs {e.name}, part of the extra [sweep]: "
                         f"pip install '{PACKAGE}[sweep]' (Dask, distributed, tqdm)") from None

    t_start = time.perf_counter() if t_start is None else t_start
    if sc.n_steps < 1:  # (n_steps raises for a step that does not divide the stop time)
        raise ValueError(f"{sc.name}: no communication step to run")
    check_axes(axes, fmus)
    points = draw(axes, samples, seed, grid)
    files = {**native.FMUS, **(fmus or {})}
    sha = {comp: native.fmu_file(files[comp]).sha256 for comp in files}
    loop = native.binary()  # None: fmpy runs each sample (an installed runner)
    if loop is not None and not loop.is_file():
        raise CosimError(f"{loop} is missing; run ./build-fmu.sh")
    if fmus:
        fmus = {k: str(pathlib.Path(v).resolve()) for k, v in fmus.items()}
    tasks = [{"sample": i, "values": p, "scenario": scenarios.override(sc, p), "fmus": fmus,
              "sha256": sha} for i, p in enumerate(points)]
    cluster = None
    if scheduler:
        client, where = Client(scheduler, timeout="30s"), scheduler
    else:
        cluster, where = _local_cluster()
        client = Client(cluster)
    try:
        tag = uuid.uuid4().hex[:8]
        t0 = time.perf_counter()
        futures = client.map(run_sample, tasks, key=[f"{sc.name}-{tag}-{i}" for i in range(len(tasks))],
                             pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        rows: list[dict | None] = [None] * len(tasks)
        with tqdm(total=len(tasks), desc=f"sweep {sc.name}", unit="run", file=sys.stderr,
                  disable=not progress, smoothing=0.1) as bar:
            for f in as_completed(futures):
                i = index[f.key]
                if f.status == "finished":
                    rows[i] = f.result()
                else:  # the task itself failed (e.g. lost with its worker too often)
                    e = f.exception()
                    rows[i] = {"sample": i, **points[i], "status": f"{type(e).__name__}: {e}",
                               "wall_s": float("nan")}
                bar.update()
        run_wall = time.perf_counter() - t0
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    master = f"cosim-loop ({loop})" if loop is not None else "fmpy (no cosim-loop: an installed runner)"
    return Sweep(sc, axes, rows, grid, seed, where, time.perf_counter() - t_start, run_wall, master=master)


# -- outputs -----------------------------------------------------------------

def columns(axes: list[Axis]) -> list[str]:
    return ["sample", *(a.key for a in axes), *METRICS, "status", "wall_s"]


def _cell(x) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    return repr(float(x)) if isinstance(x, float) else str(x)


def write_csv(sw: Sweep, path: pathlib.Path):
    cols = columns(sw.axes)
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in sw.rows:
            w.writerow([_cell(r.get(c)) if c != "wall_s" else f"{r['wall_s']:.4f}" for c in cols])
    os.replace(tmp, path)


def read_csv(path) -> list[dict]:
    """sweep.csv as dicts of strings."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _ok(rows):
    return [r for r in rows if r["status"] == "ok"]


def _nominal(sc: Scenario, key: str, fmus=None):
    """The scenario's value of `key`, else the FMU's start value, or None."""
    comp, name = scenarios.split_key(key)
    if key in scenarios.MASTER_SOURCES:
        return getattr(sc, scenarios.MASTER_SOURCES[key])
    table = getattr(sc, comp)
    if name in table:
        return float(table[name])
    var = native.fmu_file({**native.FMUS, **(fmus or {})}[comp]).variables.get(name)
    return float(var.start) if var is not None and var.start not in (None, "") else None


def axis_label(key: str, fmus=None) -> str:
    """"plant.kl [N/m]": the key with its variable's unit from the modelDescription."""
    comp, name = scenarios.split_key(key)
    var = native.fmu_file({**native.FMUS, **(fmus or {})}[comp]).variables.get(name)
    unit = getattr(var, "unit", None) or (getattr(var.declaredType, "unit", None) if var is not None
                                          and var.declaredType is not None else None)
    return f"{key} [{unit}]" if unit else key


# Below this many successful samples, a random sweep's maps are the samples
# themselves, coloured by the metric: hexagonal cells of the mean would be
# mostly empty.
SCATTER_BELOW = 200
MAP_TITLE = {"grid": "", "scatter": " (each sample)", "hexbin": " (mean per cell)"}


def map_kind(n_ok: int, grid: bool) -> str:
    """How sweep.png maps a metric over two parameters: "grid" (the full
    factorial's cells), "scatter" (each sample) or "hexbin" (mean per cell)."""
    if grid:
        return "grid"
    return "scatter" if n_ok < SCATTER_BELOW else "hexbin"


def plot(sw: Sweep, path: pathlib.Path):
    """sweep.png: Ts5 and overshoot against each varied parameter; heat maps for two."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok, failed = _ok(sw.rows), [r for r in sw.rows if r["status"] != "ok"]
    paper = sw.scenario.paper
    n = len(sw.axes)
    heat = n == 2 and ok
    ncols = n + (1 if heat else 0)
    fig, ax = plt.subplots(2, ncols, figsize=(4.2 * ncols, 7.6), squeeze=False)
    specs = [("Ts5", "Ts5% [s]", 1.0, paper.get("ts5")),
             ("overshoot", "overshoot [%]", 100.0, None if "overshoot" not in paper else 100 * paper["overshoot"])]
    for j, a in enumerate(sw.axes):
        x = [r[a.key] for r in ok]
        for i, (col, label, scale, ref) in enumerate(specs):
            axis = ax[i][j]
            axis.scatter(x, [scale * r[col] for r in ok], s=14, color="C0", label="runs")
            if failed:
                axis.scatter([r[a.key] for r in failed], [0.03] * len(failed), marker="x", color="C3",
                             transform=axis.get_xaxis_transform(), label=f"failed ({len(failed)}, no value)")
            if ref is not None:
                axis.axhline(ref, color="C1", ls="--", label=f"paper: {ref:g}")
            nominal = _nominal(sw.scenario, a.key)
            if nominal is not None and a.lo <= nominal <= a.hi:
                axis.axvline(nominal, color="0.5", ls=":", label=f"scenario: {nominal:g}")
            pad = 0.04 * (a.hi - a.lo) or 0.04 * max(1.0, abs(a.lo))
            axis.set_xlim(a.lo - pad, a.hi + pad)
            axis.set_xlabel(axis_label(a.key))
            axis.set_ylabel(label)
            axis.grid(alpha=0.3)
            # Below the axes, where it covers no point.
            axis.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2,
                        frameon=False)
    if heat:
        a0, a1 = sw.axes
        kind = map_kind(len(ok), sw.grid)
        for i, (col, label, scale, _) in enumerate(specs):
            axis = ax[i][n]
            x = np.array([r[a0.key] for r in ok])
            y = np.array([r[a1.key] for r in ok])
            z = np.array([scale * r[col] for r in ok])
            if sw.grid:
                xs, ys = a0.values(), a1.values()
                grid = np.full((len(ys), len(xs)), np.nan)
                for xi, yi, zi in zip(x, y, z):
                    grid[np.argmin(abs(ys - yi)), np.argmin(abs(xs - xi))] = zi
                im = axis.pcolormesh(xs, ys, grid, shading="nearest", cmap="viridis")
            elif kind == "scatter":
                im = axis.scatter(x, y, c=z, s=36, cmap="viridis", edgecolors="0.3", linewidths=0.4)
                for a, setlim in ((a0, axis.set_xlim), (a1, axis.set_ylim)):
                    pad = 0.04 * (a.hi - a.lo) or 0.04 * max(1.0, abs(a.lo))
                    setlim(a.lo - pad, a.hi + pad)
            else:
                im = axis.hexbin(x, y, C=z, gridsize=max(3, int(math.sqrt(len(ok)) / 1.5)),
                                 reduce_C_function=np.mean, cmap="viridis")
            fig.colorbar(im, ax=axis, label=label)
            axis.set_xlabel(axis_label(a0.key))
            axis.set_ylabel(axis_label(a1.key))
            axis.set_title(f"{label.split(' [')[0]}" + MAP_TITLE[kind], fontsize=9)
    fig.suptitle(f"sweep of {sw.scenario.name}: {len(sw.rows)} runs, {len(failed)} failed", fontsize=10)
    from .plots import caption, metadata

    caption(fig, command=sw.command)
    tmp = path.with_name(path.stem + ".part.png")
    fig.savefig(tmp, dpi=100, metadata=metadata(fig))
    plt.close(fig)
    os.replace(tmp, path)


SHOW = {  # metric -> (heading, scale, format)
    "Ts5": ("Ts5% [s]", 1.0, "{:.3f}"),
    "overshoot": ("overshoot [%]", 100.0, "{:.1f}"),
    "SSE": ("SSE [%]", 100.0, "{:.2f}"),
    "v_ripple": ("v ripple [mm/s]", 1e3, "{:.2f}"),
    "P_min": ("P min [bar]", 1 / BAR, "{:.1f}"),
    "P_max": ("P max [bar]", 1 / BAR, "{:.1f}"),
    "u_std": ("std(u), last 1 s [mA]", 1e3, "{:.3f}"),
    "P_min_50ms": ("P min after 50 ms [bar]", 1 / BAR, "{:.1f}"),
    "P_max_50ms": ("P max after 50 ms [bar]", 1 / BAR, "{:.1f}"),
}


def _show(metric, x):
    _, scale, fmt = SHOW[metric]
    return fmt.format(scale * x)


def summary_markdown(sw: Sweep) -> str:
    sc, rows = sw.scenario, sw.rows
    ok = _ok(rows)
    failed = [r for r in rows if r["status"] != "ok"]
    unsettled = [r for r in ok if not r.get("settled", True)]
    how = ("full-factorial grid" if sw.grid
           else f"Latin hypercube, numpy PCG64 seeded with {sw.seed}")
    lines = [f"# Sweep of scenario `{sc.name}`", "", sc.title, ""]
    if sw.command:
        lines += [f"Command: `{sw.command}`", ""]
    lines += [f"- samples: {len(rows)} ({how})"]
    for a in sw.axes:
        nominal = _nominal(sc, a.key)
        extra = f", {a.count} values" if sw.grid else ""
        lines.append(f"- `{a.key}` in [{a.lo:g}, {a.hi:g}]{extra}"
                     + (f" (scenario: {nominal:g})" if nominal is not None else ""))
    lines += [f"- failed runs: {len(failed)}; not settled within {sc.stop_time:g} s: {len(unsettled)}",
              f"- scheduler: {sw.scheduler}",
              *([f"- closed loop: {sw.master}"] if sw.master else []),
              f"- wall time: {sw.wall:.2f} s in all ({sw.wall / max(1, len(rows)):.3f} s per sample, "
              f"start-up included); {sw.run_wall:.2f} s from the first submission to the last result",
              "", "Metrics as in `results/summary.md`; P min/max over both chambers.", ""]
    if ok:
        head = "| quantile | " + " | ".join(SHOW[m][0] for m in METRICS) + " |"
        lines += ["## Quantiles of the successful runs", "", head, "|" + "---|" * (len(METRICS) + 1)]
        for q in (0.05, 0.5, 0.95):
            vals = [_show(m, float(np.quantile([r[m] for r in ok], q))) for m in METRICS]
            lines.append(f"| {round(100 * q)} % | " + " | ".join(vals) + " |")
        paper = {"Ts5": "ts5", "overshoot": "overshoot", "SSE": "sse"}  # what the paper reports
        vals = [_show(m, sc.paper[paper[m]]) if paper.get(m) in sc.paper else "–" for m in METRICS]
        lines += ["| paper | " + " | ".join(vals) + " |", ""]
        worst = max(ok, key=lambda r: (r["Ts5"], r["overshoot"]))
        params = ", ".join(f"`{a.key}` = {worst[a.key]:.6g}" for a in sw.axes)
        lines += ["## Worst sample (largest Ts5%, then largest overshoot)", "",
                  f"Sample {worst['sample']}: {params}: "
                  + ", ".join(f"{SHOW[m][0]} {_show(m, worst[m])}" for m in METRICS) + ".", ""]
    lines += warning_lines(rows)
    lines += [f"## Failures: {len(failed)}", ""]
    for r in failed:
        params = ", ".join(f"`{a.key}` = {r[a.key]:.6g}" for a in sw.axes)
        lines.append(f"- sample {r['sample']} ({params}): {r['status'].splitlines()[0]}")
    return "\n".join(lines).rstrip() + "\n"


def warning_kinds(rows) -> list[tuple[str, str, int, str]]:
    """(side, status, samples, first message) per kind of FMU message over the
    samples (a kind: the message with its numbers blanked)."""
    from .report import kinds

    seen: dict = {}
    for r in rows:
        for side, status, _, text in kinds(r.get("warnings", [])):
            key = (side, status, re.sub(r"[-+]?\d[\d.]*(e[-+]?\d+)?", "#", text))
            seen.setdefault(key, [side, status, 0, text])[2] += 1
    return [tuple(v) for v in seen.values()]


def warning_lines(rows) -> list[str]:
    out = ["## FMU warnings", "",
           "Messages the FMUs logged with status Warning or worse, once per kind, with the number "
           "of samples that logged it.", ""]
    found = warning_kinds(rows)
    out += [f"- {side} FMU, {status}, in {n} of {len(rows)} samples: {text}" for side, status, n, text in found]
    return out + ([] if found else ["None."]) + [""]


def write_outputs(sw: Sweep, out_dir) -> pathlib.Path:
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(sw, out / "sweep.csv")
    plot(sw, out / "sweep.png")
    tmp = out / "summary.md.part"
    tmp.write_text(summary_markdown(sw))
    os.replace(tmp, out / "summary.md")
    return out


def main(args, t_start: float) -> int:
    """`python -m cosim sweep` (arguments parsed by `cosim.__main__`)."""
    try:
        (sc,) = scenarios.select(scenarios.load(args.file), [args.scenario])
        axes = [parse_vary(v, args.grid) for v in args.vary]
        if args.grid and args.samples is not None:
            n = math.prod(a.count for a in axes)
            if args.samples != n:
                raise ValueError(f"--grid runs the full factorial ({n} samples); drop --samples {args.samples}")
        fmus = runner.fmus_in(args.dist)
        fmucheck.check_all(fmus)
        ranges = {a.key: v.partition("=")[2] for a, v in zip(axes, args.vary)}
        for line in settings.unread_notes([sc], ranges, fmus, option="--vary"):
            print(f"cosim sweep: {line}", file=sys.stderr)
        sw = run(sc, axes, samples=args.samples, seed=args.seed, grid=args.grid, scheduler=args.scheduler,
                 fmus=fmus, progress=not args.quiet, t_start=t_start)
    except (ValueError, OSError, CosimError) as e:
        print(f"cosim sweep: {e}", file=sys.stderr)
        return 2
    prog = getattr(args, "prog", "python -m cosim")
    sw.command = f"{prog} " + shlex.join(sys.argv[1:] if args.argv is None else args.argv)
    out = write_outputs(sw, args.out)
    failed = sum(r["status"] != "ok" for r in sw.rows)
    print(f"{len(sw.rows)} runs ({failed} failed) in {sw.wall:.2f} s "
          f"({sw.wall / max(1, len(sw.rows)):.3f} s per sample, start-up included); "
          f"wrote {out}/sweep.csv, sweep.png, summary.md")
    for side, status, n, text in warning_kinds(sw.rows):
        print(f"cosim sweep: [{sw.scenario.name}] {side} FMU {status} in {n} of {len(sw.rows)} samples: {text}",
              file=sys.stderr)
    if sw.rows and failed == len(sw.rows):
        first = sw.rows[0]["status"].splitlines()[0]
        print(f"cosim sweep: every sample failed; the first: {first}", file=sys.stderr)
        return 1
    return 0
