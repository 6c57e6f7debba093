"""Command line: `python -m cosim run [...]`, `python -m cosim ssp [...]` and
`python -m cosim limits [...]`."""

from __future__ import annotations

import argparse
import os
import pathlib
import sys

from . import limits, report, runner, scenarios, ssp


def main(argv=None) -> int:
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
    s = sub.add_parser("ssp", help=f"write results/{ssp.ARCHIVE}")
    s.add_argument("--scenario", default=ssp.SSP_SCENARIO, help=f"bound scenario (default: {ssp.SSP_SCENARIO})")
    s.add_argument("--out", default="results")
    s.add_argument("--file", default=str(scenarios.DEFAULT_FILE))
    lim = sub.add_parser("limits", help="figures of end stops, cavitation and the still start")
    lim.add_argument("--out", default="results")
    lim.add_argument("--dist", help="directory holding the two FMUs (default: dist/)")
    args = ap.parse_args(argv)

    if args.cmd == "limits":
        fmus = None
        if args.dist:
            fmus = {k: os.path.join(args.dist, p.name) for k, p in runner.FMUS.items()}
        for name in limits.write_all(args.out, fmus):
            print(f"wrote {args.out}/{name}")
        print((pathlib.Path(args.out) / "limits.md").read_text())
        return 0

    try:
        chosen = scenarios.select(scenarios.load(args.file), args.scenario if args.cmd == "run" else [args.scenario])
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
    from . import plots

    plots.plot_comparisons(rows, args.out)
    report.write_summary(rows, args.out, args.jobs)
    print(report.table(rows))
    dis = report.disagreements(rows)
    if dis:
        print("\nWhere the model disagrees with the paper:\n" + "\n".join(dis))
    print(f"\nwrote {args.out}/summary.md")
    return 1 if any(r["error"] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
