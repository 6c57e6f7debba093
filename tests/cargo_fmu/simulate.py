"""`python simulate.py FMU...`: each FMU's Co-Simulation through fmpy, 0 to
5 s at 10 ms output steps, defaults kept; prints one JSON line, the
machine, fmpy's version and per FMU the times and the values of x (floats
as JSON writes them: every bit). Run by tests/test_cargo_fmu_targets.py in
the arm64 Debian 13 folder (scripts/debian13-arm64.sh)."""

import json
import platform
import sys

import fmpy
from fmpy import simulate_fmu

runs = {}
for path in sys.argv[1:]:
    r = simulate_fmu(path, fmi_type="CoSimulation", stop_time=5.0, output_interval=0.01)
    runs[path] = {"time": r["time"].tolist(), "x": r["x"].tolist()}
print(json.dumps({"machine": platform.machine(), "fmpy": fmpy.__version__, "runs": runs}))
