"""The whole grid of "the observer with a real encoder and an uncertain
valve": scenario 5's implicit law (realistic_* of cosim/scenarios.toml) at
h = 0.1, 0.2, 0.5, 1 and 2 ms, both feedbacks, for a true valve of 50 to
300 Hz with damping 0.5, 0.7 and 0.9 while the controller is told 100 Hz /
0.7, encoder noise 0 to 5 um rms at 1 um resolution, pressure noise 0, 0.5
and 1 bar rms; through the native master (cosim-loop, cosim.native), one
process per run, in parallel.

    .venv/bin/python scripts/encoder_grid.py OUT_DIR [--untold] [--jobs N]

The controller is told its sensor as a data sheet gives it: y_resolution =
1 um, y_noise = 5 um (the largest noise of the grid); no y_filter is set.
With --untold it is told nothing (y_resolution = y_noise = 0, the
controller before these parameters; realistic_01ms_observer's y_filter =
1 ms kept, as the scenario has it). Writes OUT_DIR/grid.csv (one row per
run) and OUT_DIR/summary.md (per feedback and step: runs meeting the
targets, the worst std(u), the valves that miss). With --map PNG also the
robustness map of both feedbacks at 0.1 ms and 1 ms (--map-only: from an
OUT_DIR/grid.csv already written).
"""

import argparse
import copy
import csv
import itertools
import multiprocessing
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim import native, scenarios  # noqa: E402

BAR = 1e5
STEPS = [1e-4, 2e-4, 5e-4, 1e-3, 2e-3]
VALVES = [50.0, 75.0, 100.0, 125.0, 150.0, 200.0, 250.0, 300.0]
DAMPINGS = [0.5, 0.7, 0.9]
NOISES = [0.0, 0.5e-6, 1e-6, 2e-6, 3.5e-6, 5e-6]
P_NOISES = [0.0, 0.5 * BAR, 1.0 * BAR]
FEEDBACKS = ["full_state", "observer"]


def case(fb, h, f, zeta, noise, p_noise, told=True):
    base = "realistic_1ms" + ("_observer" if fb == "observer" else "")
    if h < 5e-4:
        base = base.replace("1ms", "01ms")
    (sc,) = scenarios.select(scenarios.load(), [base])
    sc = copy.deepcopy(sc)
    sc.step = h
    sc.name = f"{fb}_{h:g}_{f:g}_{zeta:g}_{noise:g}_{p_noise:g}"
    sc.plant.update(valve_bandwidth=f, valve_damping=zeta, y_resolution=1e-6, y_noise=noise, P_noise=p_noise)
    sc.controller.update(valve_bandwidth=100.0, valve_damping=0.7)
    if told:
        sc.controller.pop("y_filter", None)
        sc.controller.update(y_resolution=1e-6, y_noise=5e-6)
    return sc


def targets(h):
    """(Ts5% limit, overshoot limit) at the step h."""
    return (0.5, 0.06) if h >= 2e-3 else (0.45, 0.05)


def misses(h, m):
    ts, ov = targets(h)
    out = []
    if not (m["ts5"] <= ts and m["settled"]):
        out.append("Ts5")
    if m["overshoot"] > ov:
        out.append("overshoot")
    if abs(m["sse"]) > 0.005:
        out.append("SSE")
    if m["u_std"] > 2e-3:
        out.append("std(u)")
    if not (m["P_min_50ms"] >= 0.0 and m["P_max_50ms"] <= 301 * BAR):
        out.append("pressure")
    return out


def run(args):
    told, c = args
    run = native.simulate(case(*c, told=told))
    row = dict(zip(["feedback", "h", "valve_bandwidth", "valve_damping", "y_noise", "P_noise"], c))
    if run.status != "ok":
        return {**row, "status": run.status, "misses": "failed"}
    m = run.metrics
    return {**row, "status": "ok", "ts5": m["ts5"], "overshoot": m["overshoot"], "sse": m["sse"],
            "u_std": m["u_std"], "P_min_50ms": m["P_min_50ms"], "P_max_50ms": m["P_max_50ms"],
            "misses": " ".join(misses(c[1], m))}


def summary(rows, told):
    lines = [f"# The encoder grid ({'controller told 1 um, 5 um rms' if told else 'controller told nothing'})", "",
             "| feedback | h | meet the targets | worst std(u) of those | misses (true valve Hz/damping) |",
             "|---|---|---|---|---|"]
    for fb, h in itertools.product(FEEDBACKS, STEPS):
        sel = [r for r in rows if r["feedback"] == fb and r["h"] == h]
        ok = [r for r in sel if not r["misses"]]
        worst = max((r["u_std"] for r in ok), default=float("nan"))
        bad = sorted({(r["valve_bandwidth"], r["valve_damping"]) for r in sel if r["misses"]})
        where = ", ".join(f"{f:g}/{z:g}" for f, z in bad) or "none"
        lines.append(f"| {fb} | {1e3 * h:g} ms | {len(ok)} of {len(sel)} | {1e3 * worst:.2f} mA | {where} |")
    return "\n".join(lines) + "\n"


def draw_map(rows, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.colors import LogNorm

    fig, ax = plt.subplots(2, 2, figsize=(10.5, 7.8), squeeze=False)
    for i, fb in enumerate(FEEDBACKS):
        for j, h in enumerate([1e-4, 1e-3]):
            a = ax[i][j]
            sel = [r for r in rows if r["feedback"] == fb and r["h"] == h]
            cells = {}
            for r in sel:
                key = (r["valve_bandwidth"], 1e6 * r["y_noise"])
                worst, missed = cells.get(key, (0.0, False))
                u = r["u_std"] if r["status"] == "ok" else 0.02
                cells[key] = (max(worst, u), missed or bool(r["misses"]))
            f = np.array([k[0] for k in cells])
            n = np.array([k[1] for k in cells])
            us = np.array([1e3 * max(v[0], 1e-6) for v in cells.values()])
            bad = np.array([v[1] for v in cells.values()])
            sc = a.scatter(f, n, c=np.maximum(us, 1e-2), norm=LogNorm(0.05, 20.0), cmap="magma", s=70,
                           edgecolors="k", linewidths=0.3)
            a.scatter(f[bad], n[bad], marker="x", color="C2", s=40, linewidths=1.2,
                      label="a target missed at some damping / P_noise")
            a.axvline(100.0, color="0.4", ls="--", lw=0.8, label="controller's nominal 100 Hz")
            fig.colorbar(sc, ax=a, label="worst std(u), last 1 s [mA]")
            a.set_xlabel("true valve bandwidth [Hz]")
            a.set_ylabel("position noise [um rms]")
            a.set_title(f"{fb}, h = {1e3 * h:g} ms: worst over damping 0.5-0.9, P_noise 0-1 bar", fontsize=9)
            a.set_ylim(-0.4, 5.6)
    handles, labels = ax[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8)
    fig.suptitle("Scenario 5, implicit, sensors wired; the controller told 100 Hz / 0.7 and a 1 um, "
                 "5 um rms encoder (scripts/encoder_grid.py)", fontsize=9)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(out, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--untold", action="store_true")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--map", metavar="PNG")
    ap.add_argument("--map-only", action="store_true", help="draw --map from OUT_DIR/grid.csv, run nothing")
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    if a.map_only:
        rows = []
        for r in csv.DictReader(open(out / "grid.csv")):
            for k in ("h", "valve_bandwidth", "valve_damping", "y_noise", "P_noise", "u_std"):
                r[k] = float(r[k]) if r[k] else 0.0
            rows.append(r)
        draw_map(rows, a.map)
        return
    out.mkdir(parents=True, exist_ok=True)
    grid = list(itertools.product(FEEDBACKS, STEPS, VALVES, DAMPINGS, NOISES, P_NOISES))
    with multiprocessing.get_context("spawn").Pool(a.jobs) as pool:
        rows = pool.map(run, [(not a.untold, c) for c in grid], chunksize=8)
    with open(out / "grid.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, restval="", fieldnames=[
            "feedback", "h", "valve_bandwidth", "valve_damping", "y_noise", "P_noise", "status", "ts5",
            "overshoot", "sse", "u_std", "P_min_50ms", "P_max_50ms", "misses"])
        w.writeheader()
        w.writerows(rows)
    (out / "summary.md").write_text(summary(rows, not a.untold))
    print((out / "summary.md").read_text())
    if a.map:
        draw_map(rows, a.map)
        print(f"wrote {a.map}")


if __name__ == "__main__":
    main()
