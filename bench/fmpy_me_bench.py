"""The plant's open-loop second through fmpy: Model Exchange with CVode
against Co-Simulation, wall time per run and the agreement of y, P1, P2.

    .venv/bin/python bench/fmpy_me_bench.py [--runs N] [--out FILE.md]

The input is the open-loop reference: u_k = 0.02*sin(2*pi*5*t_k) held on a
1 ms grid, d = 0, F_load = 0, for 1 s. Both interfaces see the same
piecewise-constant input (fmpy's `input` argument with a step at every grid
point); Co-Simulation communicates every 1 ms, Model Exchange restarts CVode
at each input step. Prints a markdown section.
"""

import argparse
import math
import pathlib
import statistics
import time

import numpy as np
from fmpy import simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parent.parent
PLANT = str(ROOT / "dist" / "HydraulicServo.fmu")
N = 1000


def signal():
    rows = []
    for k in range(N):
        u = 0.02 * math.sin(2 * math.pi * 5 * k * 1e-3)
        rows += [(k * 1e-3, u), ((k + 1) * 1e-3, u)]
    return np.array(rows, dtype=[("time", float), ("u", float)])


def run(kind, rtol):
    kw = dict(stop_time=1.0, input=signal(), output=["y", "P1", "P2"], output_interval=1e-3)
    if kind == "ME":
        kw.update(fmi_type="ModelExchange", solver="CVode", relative_tolerance=rtol)
    else:
        kw.update(fmi_type="CoSimulation")
    t0 = time.perf_counter()
    res = simulate_fmu(PLANT, **kw)
    return time.perf_counter() - t0, res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    rows = []
    _, ref = run("CS", None)
    for kind, rtol in [("CS", None), ("ME", 1e-6), ("ME", 1e-10)]:
        times, res = [], None
        for _ in range(a.runs):
            dt, res = run(kind, rtol)
            times.append(dt)
        # The states are continuous at the input steps, so the value at a
        # grid time does not depend on which of a duplicated row is taken.
        dev = {n: float(np.max(np.abs(np.interp(ref["time"], res["time"], res[n]) - ref[n]))
                        / np.max(np.abs(ref[n])))
               for n in ("y", "P1", "P2")}
        rows.append((kind, rtol, times, dev))
    out = ["## 7. fmpy: the open-loop second as Model Exchange (CVode) and Co-Simulation", "",
           f"`simulate_fmu` on dist/HydraulicServo.fmu, u on the open-loop sine held on a 1 ms grid "
           f"(an input step every 1 ms), 1 s; wall time per run, median [min–max] of {a.runs} runs; "
           "largest deviation from the Co-Simulation run over the 1 ms output grid, relative to "
           "each signal's largest magnitude. Measured by `bench/fmpy_me_bench.py`.", "",
           "| interface | tolerance | wall time [s] | y dev | P1 dev | P2 dev |", "|---|---|---|---|---|---|"]
    for kind, rtol, times, dev in rows:
        tol = "plant rtol 1e-8 (internal)" if kind == "CS" else f"CVode rtol {rtol:g}"
        d = dev
        out.append(f"| {kind} | {tol} | {statistics.median(times):.2f} "
                   f"[{min(times):.2f}–{max(times):.2f}] | {d['y']:.1e} | {d['P1']:.1e} | {d['P2']:.1e} |")
    text = "\n".join(out) + "\n"
    if a.out:
        pathlib.Path(a.out).write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
