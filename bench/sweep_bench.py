"""Throughput of `python -m cosim sweep` on this machine.

    .venv/bin/python bench/sweep_bench.py [--samples 40 ...] [--runs 3] [--out results/bench_sweep.md]

For each sample count, runs

    python -m cosim sweep realizable_sign --vary plant.kl=120000:180000 --samples N --quiet --out TMP

`--runs` times as a fresh process and reports its wall time end to end
(interpreter start-up, imports, the LocalCluster, every sample, the CSV,
figure and summary), per sample, and the median per-sample wall time inside
the workers (`wall_s`: the `cosim-loop` process, its 300 000 steps, the
metrics). As a baseline it also times one `cosim.native.simulate` of scenario
5 alone, sequentially. The load average is recorded before and after: other
processes on the same cores slow every figure down.

Then one sweep of the same samples in this process (`cosim.sweep.run`), for
two ratios per sample against the native loop's own clocks (as `cosim-loop`
reports them): the sweep's CPU per sample (its `cosim-loop` process, wait4,
plus the worker thread's, against the loop's CPU in that sample; target
<= 1.2) and its wall per sample, first submission to last result divided by
the samples, against the baseline's loop wall alone (target <= 0.6 on 2
cores). The end-to-end table divides every process's CPU, start-up included,
by the samples.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim import native, scenarios, sweep  # noqa: E402

SCENARIO = "realizable_sign"


def loadavg() -> str:
    try:
        return " ".join(pathlib.Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "n/a"


def one_sweep(n: int) -> tuple[float, float, int, float]:
    """(wall end to end, median worker wall_s, failures, CPU of all its processes) of one sweep of n samples."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "cosim", "sweep", SCENARIO, "--vary", "plant.kl=120000:180000",
               "--samples", str(n), "--quiet", "--out", tmp]
        c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        rows = sweep.read_csv(pathlib.Path(tmp) / "sweep.csv")
    cpu = c1.ru_utime - c0.ru_utime + c1.ru_stime - c0.ru_stime
    return (wall, statistics.median(float(r["wall_s"]) for r in rows), sum(r["status"] != "ok" for r in rows),
            cpu)


def in_process_sweep(sc, n: int, loop_wall: float) -> list[str]:
    """The per-sample ratios of one sweep of n samples run in this process."""
    sw = sweep.run(sc, [sweep.parse_vary("plant.kl=120000:180000", False)], samples=n, progress=False)
    ok = [r for r in sw.rows if r["status"] == "ok"]
    cpu = [r["cpu_s"] / r["loop_cpu_s"] for r in ok]
    return [
        f"Per sample, one sweep of {n} samples in this process (`cosim.sweep.run`, LocalCluster, "
        f"load after {loadavg()}): CPU (its cosim-loop process and worker thread) / the native loop's CPU "
        f"in that sample {statistics.median(cpu):.3f} [{min(cpu):.3f}–{max(cpu):.3f}] (target <= 1.2); "
        f"wall per sample (first submission to last result, {sw.run_wall:.2f} s / {n}) / the native loop "
        f"of one sample alone ({loop_wall:.3f} s) {sw.run_wall / n / loop_wall:.3f} (target <= 0.6 on 2 cores).",
    ]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--samples", type=int, nargs="+", default=[40])
    ap.add_argument("--runs", type=int, default=3, help="repetitions of each sweep (default 3)")
    ap.add_argument("--out", default=None, help="Markdown file (default: stdout)")
    args = ap.parse_args()

    (sc,) = scenarios.select(scenarios.load(), [SCENARIO])
    load0 = loadavg()
    native.simulate(sc)  # warm-up: extracts the FMU binaries, page cache
    base, cpu_child, cpu_self = [], [], []
    for _ in range(3):
        c0, s0 = resource.getrusage(resource.RUSAGE_CHILDREN), resource.getrusage(resource.RUSAGE_SELF)
        base.append(native.simulate(sc))
        c1, s1 = resource.getrusage(resource.RUSAGE_CHILDREN), resource.getrusage(resource.RUSAGE_SELF)
        cpu_child.append(c1.ru_utime - c0.ru_utime + c1.ru_stime - c0.ru_stime)
        cpu_self.append(s1.ru_utime - s0.ru_utime + s1.ru_stime - s0.ru_stime)
    lines = [
        "## Sweep throughput (`python -m cosim sweep`)",
        "",
        f"Written by `bench/sweep_bench.py` on {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; "
        f"{platform.processor() or platform.machine()}, `nproc` = {os.cpu_count()}; "
        f"load average (1, 5, 15 min) at the start: {load0}.",
        "",
        f"Baseline, one sample alone (`cosim.native.simulate`, scenario 5, 300 000 steps, 3 runs): "
        f"{statistics.median(r.wall for r in base):.3f} s median "
        f"(native loop {statistics.median(r.loop_s for r in base):.3f} s wall, "
        f"{statistics.median(r.loop_cpu_s for r in base):.3f} s CPU); CPU time "
        f"{statistics.median(cpu_child):.3f} s in `cosim-loop` + {statistics.median(cpu_self):.3f} s in Python.",
        "",
        f"Sweep of `{SCENARIO}` over `plant.kl`, LocalCluster, end to end as a fresh process, "
        f"{args.runs} runs each: median [min–max].",
        "",
        "| samples | wall [s] | per sample [s] | worker wall_s per sample (median) [s] | CPU per sample [s] "
        "| CPU per sample / native loop CPU (target <= 1.2) | wall per sample / native loop wall (target <= 0.6) "
        "| failed | load after |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    loop_wall = statistics.median(r.loop_s for r in base)
    loop_cpu = statistics.median(r.loop_cpu_s for r in base)
    per_sample = in_process_sweep(sc, args.samples[0], loop_wall)
    for n in args.samples:
        res = [one_sweep(n) for _ in range(args.runs)]
        walls = [r[0] for r in res]
        med = statistics.median(walls)
        cpus = [r[3] / n for r in res]
        cpu = statistics.median(cpus)
        lines.append(f"| {n} | {med:.2f} [{min(walls):.2f}–{max(walls):.2f}] | {med / n:.3f} "
                     f"[{min(walls) / n:.3f}–{max(walls) / n:.3f}] | "
                     f"{statistics.median(r[1] for r in res):.3f} | {cpu:.3f} [{min(cpus):.3f}–{max(cpus):.3f}] | "
                     f"{cpu / loop_cpu:.2f} [{min(cpus) / loop_cpu:.2f}–{max(cpus) / loop_cpu:.2f}] | "
                     f"{med / n / loop_wall:.2f} [{min(walls) / n / loop_wall:.2f}–{max(walls) / n / loop_wall:.2f}] | "
                     f"{max(r[2] for r in res)} | {loadavg()} |")
    text = "\n".join(lines + ["", *per_sample]) + "\n"
    if args.out:
        pathlib.Path(args.out).write_text(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
