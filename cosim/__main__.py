"""Command line: `python -m cosim run [...]`, `python -m cosim sweep [...]`,
`python -m cosim ssp [...]`, `python -m cosim limits [...]` and
`python -m cosim linearize [...]`; installed
(`pip install -e .`), the same as `hydraulic-servo run [...]` and so on.

The FMUs are taken from `--dist DIR`, else from the directory in the
environment variable HYDRAULIC_SERVO_DIST, else from the repository's dist/."""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time

from . import limits, report, runner, scenarios, ssp


DIST_ENV = runner.DIST_ENV
fmus_in = runner.fmus_in


def main(argv=None, prog="python -m cosim") -> int:
    t_start = time.perf_counter()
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
    sw.add_argument("--dist", help=f"directory holding the two FMUs (default: ${DIST_ENV}, "
                    "else the repository's dist/)")
    sw.add_argument("--quiet", action="store_true", help="no progress bar")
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
    lin = sub.add_parser("linearize", help="trim the plant at a rod position; write its linear model "
                         "(linearization.json) and the Bode plot of y/u (bode.png)")
    lin.add_argument("--y", type=float, default=0.2, help="rod position of the trim point [m] (default: 0.2)")
    lin.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                     help="set plant parameter NAME (repeatable; true/false for Booleans)")
    lin.add_argument("--out", required=True, metavar="DIR", help="output directory")
    lin.add_argument("--dist", help=f"directory holding the two FMUs (default: ${DIST_ENV}, "
                     "else the repository's dist/)")
    args = ap.parse_args(argv)
    if args.cmd == "linearize":
        return _linearize(args)
    if args.cmd == "sweep":
        from . import sweep

        args.argv = argv
        return sweep.main(args, t_start)

    if args.cmd == "limits":
        for name in limits.write_all(args.out, fmus_in(args.dist)):
            print(f"wrote {args.out}/{name}")
        print((pathlib.Path(args.out) / "limits.md").read_text())
        return 0

    try:
        chosen = scenarios.select(scenarios.load(args.file), args.scenario if args.cmd == "run" else [args.scenario])
        if args.cmd == "run" and args.set:
            values = dict(scenarios.parse_assignment(a) for a in args.set)
            chosen = [scenarios.override(sc, values) for sc in chosen]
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


def _parameter(text: str) -> tuple[str, object]:
    """("kl", 150000.0) from "kl=150000" (or "plant.kl=150000"); true/false
    become Booleans, other non-numbers stay strings (Enumeration items)."""
    key, eq, value = text.partition("=")
    key = key.removeprefix("plant.")
    if not eq or not key or not value:
        raise ValueError(f"--set {text!r}: expected NAME=VALUE")
    if value.lower() in ("true", "false"):
        return key, value.lower() == "true"
    try:
        return key, float(value)
    except ValueError:
        return key, value


def _linearize(args) -> int:
    from . import linearize
    from .fmu import CosimError

    plant = fmus_in(args.dist)["plant"]
    try:
        params = dict(_parameter(a) for a in args.set)
        res = linearize.run(plant, args.y, params, args.out)
    except (CosimError, ValueError, OSError) as e:
        print(f"cosim linearize: {e}", file=sys.stderr)
        return 2
    print(linearize.describe(res))
    print(f"wrote {args.out}/linearization.json and {args.out}/bode.png")
    return 0


def cli():
    """The `hydraulic-servo` console script."""
    sys.exit(main(prog="hydraulic-servo"))


if __name__ == "__main__":
    sys.exit(main())
