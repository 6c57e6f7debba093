"""Times scenario 5 (`realizable_sign`) through fmpy in the project's runner.

    .venv/bin/python bench/fmpy_bench.py [--runs N] [--out FILE.json] [--cli]

Calls `cosim.runner.simulate` (the runner's own code path, unmodified; no CSV
or figures written) `--runs` times after one warm-up and reports, as a flat
JSON object read by `fmu-bench --fmpy`:

- `wall_*`: the runner's own wall time (`Run.wall`: FMU extraction, model
  description, instantiation, initialization and the 300 000-step loop);
- `setup_*`: the same setup alone (two `cosim.fmu.FMU`s, the runner's
  wrapper: instantiate, init, close), timed separately;
- `loop_*`: wall - median setup, the loop's share (an estimate);
- `ctypes_call_ns`: one fmi2GetReal(5 values) through fmpy's ctypes function
  from a Python loop, the per-call floor of the runner's loop (6 calls/step);
- `cli_*` (with `--cli`): `python -m cosim run --scenario realizable_sign
  --jobs 1 --quiet --out <tmp>` end to end (interpreter start, imports, CSV
  and figures included).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time
from ctypes import c_double, c_uint

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim import runner, scenarios  # noqa: E402
from cosim.fmu import FMU  # noqa: E402

SCENARIO = "realizable_sign"


def summary(prefix: str, xs: list[float]) -> dict:
    return {f"{prefix}_median": statistics.median(xs), f"{prefix}_min": min(xs), f"{prefix}_max": max(xs)}


def setup_time(sc) -> float:
    t0 = time.perf_counter()
    plant = FMU(runner.FMUS["plant"], "plant").instantiate()
    ctrl = FMU(runner.FMUS["controller"], "controller").instantiate()
    plant.init({**sc.plant, "d": sc.d}, stop=sc.stop_time)
    ctrl.init({**sc.controller, "y_ref": sc.y_ref}, stop=sc.stop_time)
    ctrl.close()
    plant.close()
    return time.perf_counter() - t0


def ctypes_call_ns(sc, calls: int = 300_000) -> float:
    plant = FMU(runner.FMUS["plant"], "plant").instantiate()
    try:
        plant.init({**sc.plant, "d": sc.d}, stop=sc.stop_time)
        vr = plant.vrs(runner.PLANT_OUT)
        buf = (c_double * 5)()
        get, c = plant.get_real, plant.slave.component
        t0 = time.perf_counter()
        for _ in range(calls):
            get(c, vr, 5, buf)
        return (time.perf_counter() - t0) / calls * 1e9
    finally:
        plant.close()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", default=None, help="JSON file (default: stdout)")
    ap.add_argument("--cli", action="store_true", help="also time the command line end to end")
    args = ap.parse_args()

    sc = scenarios.select(scenarios.load(), [SCENARIO])[0]
    runner.simulate(sc, progress=None)  # warm-up (page cache, imports)
    walls, setups, y_final = [], [], None
    for _ in range(args.runs):
        run = runner.simulate(sc, progress=None)
        walls.append(run.wall)
        y_final = float(run.data["y"][-1])
        setups.append(setup_time(sc))
    setup = statistics.median(setups)
    res = {"runs": args.runs, "n_steps": sc.n_steps, "y_final": repr(y_final)}
    res.update(summary("wall", walls))
    res.update(summary("setup", setups))
    res.update(summary("loop", [w - setup for w in walls]))
    res["ctypes_call_ns"] = ctypes_call_ns(sc)
    if args.cli:
        clis = []
        with tempfile.TemporaryDirectory() as tmp:
            for _ in range(max(1, args.runs // 2)):
                t0 = time.perf_counter()
                subprocess.run(
                    [sys.executable, "-m", "cosim", "run", "--scenario", SCENARIO, "--jobs", "1",
                     "--quiet", "--out", tmp],
                    cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
                )
                clis.append(time.perf_counter() - t0)
        res.update(summary("cli", clis))
    import fmpy

    res["python"] = sys.version.split()[0]
    res["fmpy"] = fmpy.__version__
    text = json.dumps(res, indent=1)
    if args.out:
        pathlib.Path(args.out).write_text(text + "\n")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
