"""Command line: `python -m cosim run [...]`, `python -m cosim ssp [...]` and
`python -m cosim limits [...]`; installed (`pip install -e .`), the same as
`hydraulic-servo run [...]`.

The FMUs are taken from `--dist DIR`, else from the directory in the
environment variable HYDRAULIC_SERVO_DIST, else from the repository's dist/."""

from __future__ import annotations

import argparse
import os
import pathlib
import sys

from . import limits, report, runner, scenarios, ssp


DIST_ENV = "HYDRAULIC_SERVO_DIST"


def fmus_in(dist) -> dict:
    """role -> FMU path: in `dist`, else in $HYDRAULIC_SERVO_DIST, else the repository's dist/."""
    dist = dist or os.environ.get(DIST_ENV)
    if not dist:
        return dict(runner.FMUS)
    return {k: pathlib.Path(dist).expanduser().resolve() / p.name for k, p in runner.FMUS.items()}


def main(argv=None, prog="python -m cosim") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    run = sub.add_parser("run", help="run scenarios; write CSV, figures and summary.md")
    run.add_argument("--scenario", action="append", metavar="NAME",
                     help="scenario to run (repeatable; default: all)")
    run.add_argument("--jobs", type=int, default=os.cpu_count(), help="parallel processes (default: cores)")
    run.add_argument("--out", default="results", help="output directory (default: results/)")
    run.add_argument("--file", default=str(scenarios.DEFAULT_FILE), help="scenario file (TOML)")
    run.add_argument("--quiet", action="store_true", help="no progress lines")
    run.add_argument("--dist", help=f"directory holding the two FMUs (default: ${DIST_ENV}, "
                     "else the repository's dist/)")
    s = sub.add_parser("ssp", help=f"write results/{ssp.ARCHIVE}")
    s.add_argument("--scenario", default=ssp.SSP_SCENARIO, help=f"bound scenario (default: {ssp.SSP_SCENARIO})")
    s.add_argument("--out", default="results")
    s.add_argument("--file", default=str(scenarios.DEFAULT_FILE))
    s.add_argument("--dist", help=f"directory holding the two FMUs (default: ${DIST_ENV}, "
                   "else the repository's dist/)")
    lim = sub.add_parser("limits", help="figures of end stops, cavitation and the still start")
    lim.add_argument("--out", default="results")
    lim.add_argument("--dist", help=f"directory holding the two FMUs (default: ${DIST_ENV}, "
                     "else the repository's dist/)")
    args = ap.parse_args(argv)

    if args.cmd == "limits":
        for name in limits.write_all(args.out, fmus_in(args.dist)):
            print(f"wrote {args.out}/{name}")
        print((pathlib.Path(args.out) / "limits.md").read_text())
        return 0

    try:
        chosen = scenarios.select(scenarios.load(args.file), args.scenario if args.cmd == "run" else [args.scenario])
    except (ValueError, OSError) as e:
        print(f"cosim: {e}", file=sys.stderr)
        return 2
    fmus = fmus_in(args.dist)
    missing = [str(p) for p in fmus.values() if not p.is_file()]
    if missing:
        print(f"cosim: missing {', '.join(missing)}: build them (./build-fmu.sh), or give "
              f"their directory with --dist or ${DIST_ENV}", file=sys.stderr)
        return 2
    if args.cmd == "ssp":
        print(f"wrote {ssp.build(chosen[0], args.out, fmus)}")
        return 0

    rows = runner.run_many(chosen, jobs=args.jobs, out_dir=args.out, fmus=fmus, progress=not args.quiet)
    for r in rows:
        if r["error"]:
            print(f"cosim: scenario {r['name']!r} failed:\n{r['error']}", file=sys.stderr)
    from . import plots

    plots.plot_comparisons(rows, args.out)
    plots.plot_overlay(args.out, rows)
    report.write_summary(rows, args.out, args.jobs, fmus)
    print(report.table(rows))
    dis = report.disagreements(rows)
    if dis:
        print("\nWhere the model disagrees with the paper:\n" + "\n".join(dis))
    print(f"\nwrote {args.out}/summary.md")
    return 1 if any(r["error"] for r in rows) else 0


def cli():
    """The `hydraulic-servo` console script."""
    sys.exit(main(prog="hydraulic-servo"))


if __name__ == "__main__":
    sys.exit(main())
