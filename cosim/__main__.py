"""Command line: `python -m cosim run [...]`, `python -m cosim sweep [...]` and `python -m cosim ssp [...]`."""

from __future__ import annotations

import argparse
import os
import sys
import time

from . import report, runner, scenarios, ssp


def main(argv=None) -> int:
    t_start = time.perf_counter()
    ap = argparse.ArgumentParser(prog="python -m cosim", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    run = sub.add_parser("run", help="run scenarios; write CSV, figures and summary.md")
    run.add_argument("--scenario", action="append", metavar="NAME",
                     help="scenario to run (repeatable; default: all)")
    run.add_argument("--jobs", type=int, default=os.cpu_count(), help="parallel processes (default: cores)")
    run.add_argument("--out", default="results", help="output directory (default: results/)")
    run.add_argument("--file", default=str(scenarios.DEFAULT_FILE), help="scenario file (TOML)")
    run.add_argument("--quiet", action="store_true", help="no progress lines")
    run.add_argument("--dist", help="directory holding the two FMUs (default: dist/)")
    run.add_argument("--set", action="append", default=[], metavar="COMPONENT.NAME=VALUE",
                     help="set plant.NAME or controller.NAME on top of the scenario (repeatable)")
    sw = sub.add_parser("sweep", help="robustness sweep of one scenario on Dask; write sweep.csv/png, summary.md")
    sw.add_argument("scenario", metavar="SCENARIO", help="scenario name in the scenario file")
    sw.add_argument("--vary", action="append", required=True, metavar="COMPONENT.NAME=LO:HI",
                    help="parameter range (repeatable); with --grid COMPONENT.NAME=LO:HI:COUNT")
    sw.add_argument("--samples", type=int, help="number of samples (Latin hypercube; not with --grid)")
    sw.add_argument("--seed", type=int, default=0, help="seed of the sampling (default: 0)")
    sw.add_argument("--grid", action="store_true", help="full-factorial grid instead of random samples")
    sw.add_argument("--scheduler", metavar="ADDRESS",
                    help="Dask scheduler, e.g. tcp://HOST:8786 (default: a LocalCluster on this machine)")
    sw.add_argument("--out", required=True, metavar="DIR", help="output directory")
    sw.add_argument("--file", default=str(scenarios.DEFAULT_FILE), help="scenario file (TOML)")
    sw.add_argument("--dist", help="directory holding the two FMUs (default: dist/)")
    sw.add_argument("--quiet", action="store_true", help="no progress bar")
    s = sub.add_parser("ssp", help=f"write results/{ssp.ARCHIVE}")
    s.add_argument("--scenario", default=ssp.SSP_SCENARIO, help=f"bound scenario (default: {ssp.SSP_SCENARIO})")
    s.add_argument("--out", default="results")
    s.add_argument("--file", default=str(scenarios.DEFAULT_FILE))
    args = ap.parse_args(argv)
    if args.cmd == "sweep":
        from . import sweep

        args.argv = argv
        return sweep.main(args, t_start)

    try:
        chosen = scenarios.select(scenarios.load(args.file), args.scenario if args.cmd == "run" else [args.scenario])
        if args.cmd == "run" and args.set:
            values = dict(scenarios.parse_assignment(a) for a in args.set)
            chosen = [scenarios.override(sc, values) for sc in chosen]
    except (ValueError, OSError) as e:
        print(f"cosim: {e}", file=sys.stderr)
        return 2
    if args.cmd == "ssp":
        print(f"wrote {ssp.build(chosen[0], args.out)}")
        return 0

    fmus = None
    if args.dist:
        fmus = {k: os.path.join(args.dist, p.name) for k, p in runner.FMUS.items()}
    rows = runner.run_many(chosen, jobs=args.jobs, out_dir=args.out, fmus=fmus, progress=not args.quiet)
    for r in rows:
        if r["error"]:
            print(f"cosim: scenario {r['name']!r} failed:\n{r['error']}", file=sys.stderr)
    report.write_summary(rows, args.out, args.jobs)
    print(report.table(rows))
    dis = report.disagreements(rows)
    if dis:
        print("\nWhere the model disagrees with the paper:\n" + "\n".join(dis))
    print(f"\nwrote {args.out}/summary.md")
    return 1 if any(r["error"] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
