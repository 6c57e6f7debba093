"""The controller's instructions per communication step, under callgrind:
scenario 5 with the sensors wired (realistic_01ms, its _observer twin
without the hand-set y filter) through the native master cosim-loop, the
controller's own FMI calls (the inclusive counts of its fmi2* functions),
the difference of a 0.2 s and a 0.1 s run over the steps between them.

    .venv/bin/python scripts/controller_counts.py [--dist DIR] [--step H] [--told]

--told tells the controller its sensor (y_resolution = 1 um, y_noise = 5 um).
"""

import argparse
import copy
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim import native, runner, scenarios  # noqa: E402


def command(fb, h, told, stop, dist):
    base = "realistic_01ms" + ("_observer" if fb == "observer" else "")
    (sc,) = scenarios.select(scenarios.load(), [base])
    sc = copy.deepcopy(sc)
    sc.step, sc.stop_time = h, stop
    sc.controller.pop("y_filter", None)
    if told:
        sc.controller.update(y_resolution=1e-6, y_noise=5e-6)
    return native.command(sc, fmus=runner.fmus_in(dist))


def controller_ir(cmd):
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "callgrind.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", *cmd],
                       capture_output=True, check=True)
        ann = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(out)],
                             capture_output=True, text=True, check=True).stdout
    pattern = re.compile(r"\s*([\d,]+) .*:(fmi2\w+) \[.*IntegralSMC")
    return sum(int(m.group(1).replace(",", "")) for m in map(pattern.match, ann.splitlines()) if m)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dist", default=None, help="the FMUs (default: as the runner finds them)")
    ap.add_argument("--step", type=float, default=1e-5)
    ap.add_argument("--told", action="store_true")
    a = ap.parse_args()
    for fb in ("full_state", "observer"):
        ir = [controller_ir(command(fb, a.step, a.told, stop, a.dist)) for stop in (0.1, 0.2)]
        print(f"{fb}, h = {a.step:g} s, {'told' if a.told else 'not told'} its sensor: "
              f"{(ir[1] - ir[0]) / (0.1 / a.step):.0f} instructions per step")


if __name__ == "__main__":
    main()
