"""The co-simulation runner of the hydraulic servo FMUs.

Subcommands: run (the scenarios of the scenario file, in parallel), sweep
(one scenario many times on Dask), ssp (the SSP archive of the loop), limits
(end stops, cavitation, the still start) and linearize (trim and linear model
of the plant). "python -m cosim COMMAND" from the repository is the same as
the installed "hydraulic-servo COMMAND".

The FMUs are taken from --dist DIR, else from the directory in the
environment variable HYDRAULIC_SERVO_DIST, else from the repository's dist/,
else from the installed package (hydraulic_servo.dist_dir()).
--set NAME=VALUE takes plant.NAME, controller.NAME or a NAME that only one
FMU can set; values are read by the variable's declared type (Booleans
true/false/1/0, Enumerations by item name or number)."""

from __future__ import annotations

import argparse
import dataclasses
import os
import pathlib
import shlex
import sys
import time

from . import fmucheck, limits, report, runner, scenarios, settings, ssp

DIST_ENV = runner.DIST_ENV
fmus_in = runner.fmus_in
DIST_HELP = (f"directory holding the two FMUs (default: ${DIST_ENV}, else the repository's dist/, "
             "else the installed package's FMUs)")
FILE_HELP = "scenario file (TOML; default: the runner's scenarios.toml)"


def _parser(prog: str) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    run = sub.add_parser("run", help="run scenarios; write CSV, figures and summary.md")
    run.add_argument("--scenario", action="append", metavar="NAME",
                     help="scenario to run (repeatable; default: all; --list shows them)")
    run.add_argument("--list", action="store_true", help="list the scenarios with their titles, and exit")
    run.add_argument("--jobs", type=int, default=os.cpu_count(), help="parallel processes (default: cores)")
    run.add_argument("--out", metavar="DIR", help="output directory (default: results/, or with "
                     "--set or --step results/<the --scenario names>+<the overrides>/)")
    run.add_argument("--file", default=str(scenarios.DEFAULT_FILE), help=FILE_HELP)
    run.add_argument("--quiet", action="store_true", help="no progress lines")
    run.add_argument("--dist", help=DIST_HELP)
    run.add_argument("--set", action="append", default=[], metavar="[COMPONENT.]NAME=VALUE",
                     help="set a plant or controller variable on top of the scenario, or the master's "
                     "step or stop_time (repeatable)")
    run.add_argument("--step", metavar="H", help="communication step h [s] (the same as --set step=H)")
    run.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                     help="FMI version of the FMUs to run: 2 (dist/*.fmu, the default) or 3 "
                          "(dist/fmi3/*.fmu); the same model code and tables, the same numbers")
    sw = sub.add_parser("sweep", help="robustness sweep of one scenario on Dask; write sweep.csv/png, summary.md")
    sw.add_argument("scenario", metavar="SCENARIO", help="scenario name in the scenario file")
    sw.add_argument("--vary", action="append", required=True, metavar="COMPONENT.NAME=LO:HI",
                    help="parameter range (repeatable); with --grid COMPONENT.NAME=LO:HI:COUNT")
    sw.add_argument("--samples", type=int, help="number of samples (Latin hypercube; not with --grid)")
    sw.add_argument("--seed", type=int, default=0, help="seed of the sampling (default: 0)")
    sw.add_argument("--grid", action="store_true", help="full-factorial grid instead of random samples")
    sw.add_argument("--scheduler", metavar="ADDRESS",
                    help="Dask scheduler, e.g. tcp://HOST:8786 (default: a LocalCluster on this machine)")
    sw.add_argument("--out", metavar="DIR", help="output directory (default: results/sweep-SCENARIO/)")
    sw.add_argument("--file", default=str(scenarios.DEFAULT_FILE), help=FILE_HELP)
    sw.add_argument("--dist", help=DIST_HELP)
    sw.add_argument("--quiet", action="store_true", help="no progress bar")
    s = sub.add_parser("ssp", help=f"write results/{ssp.ARCHIVE}")
    s.add_argument("--scenario", default=ssp.SSP_SCENARIO, help=f"bound scenario (default: {ssp.SSP_SCENARIO})")
    s.add_argument("--out", default="results", metavar="DIR", help="output directory (default: results/)")
    s.add_argument("--file", default=str(scenarios.DEFAULT_FILE), help=FILE_HELP)
    s.add_argument("--dist", help=DIST_HELP)
    lim = sub.add_parser("limits", help="figures of end stops, cavitation and the still start")
    lim.add_argument("--out", default="results", metavar="DIR", help="output directory (default: results/)")
    lim.add_argument("--dist", help=DIST_HELP)
    lin = sub.add_parser("linearize", help="trim the plant at a rod position; write its linear model "
                         "(linearization.json) and the Bode plot of y/u (bode.png)")
    lin.add_argument("--y", type=float, default=0.2, help="rod position of the trim point [m] (default: 0.2)")
    lin.add_argument("--set", action="append", default=[], metavar="[plant.]NAME=VALUE",
                     help="set plant parameter NAME (repeatable; true/false for Booleans)")
    lin.add_argument("--out", default="results/linearize", metavar="DIR",
                     help="output directory (default: results/linearize/)")
    lin.add_argument("--dist", help=DIST_HELP)
    return ap


# Options whose value may start with "-": argparse takes "--step -1e-5" for
# two options ("-1e-5" is not one of the negative numbers it recognises), so
# such a value is joined to its option ("--step=-1e-5") before parsing.
VALUE_OPTIONS = ("--step", "--set")


def _join_dash_values(argv: list[str]) -> list[str]:
    """argv with "--step -X" and "--set -X" written "--step=-X", "--set=-X"
    when -X is a value: a number, or any "-..." that is not an option ("--...", -h)."""
    out, i = [], 0
    while i < len(argv):
        tok = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else None
        if tok in VALUE_OPTIONS and nxt is not None and nxt.startswith("-") and nxt != "-h" and (
                not nxt.startswith("--") or _is_number(nxt)):
            out.append(f"{tok}={nxt}")
            i += 2
            continue
        if tok == "--":
            out += argv[i:]
            break
        out.append(tok)
        i += 1
    return out


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def main(argv=None, prog="python -m cosim") -> int:
    t_start = time.perf_counter()
    given = sys.argv[1:] if argv is None else list(argv)
    args = _parser(prog).parse_args(_join_dash_values(given))
    args.command = f"{prog} " + shlex.join(given)
    if args.cmd == "linearize":
        return _linearize(args)
    if args.cmd == "sweep":
        from . import sweep

        args.argv, args.prog = argv, prog
        args.out = args.out or f"results/sweep-{args.scenario}"
        return sweep.main(args, t_start)
    if args.cmd == "run" and args.list:
        return _list(args.file)
    fmi = getattr(args, "fmi", 2)
    missing = _missing(fmus_in(args.dist, fmi), ("plant", "controller"))
    if missing:
        print(missing, file=sys.stderr)
        return 2
    try:
        fmucheck.check_all(fmus_in(args.dist, fmi))
    except fmucheck.BadFMU as e:
        print(f"cosim: {e}", file=sys.stderr)
        return 2
    if args.cmd == "limits":
        for name in limits.write_all(args.out, fmus_in(args.dist), args.command):
            print(f"wrote {args.out}/{name}")
        print((pathlib.Path(args.out) / "limits.md").read_text())
        return 0
    out_named = getattr(args, "out", None) is not None
    try:
        chosen = scenarios.select(scenarios.load(args.file), args.scenario if args.cmd == "run" else [args.scenario])
        if args.cmd == "run":
            chosen = _overridden(chosen, args)
            if out_named:
                _refuse_another_commands_folder(args.out, args.command)
    except (ValueError, OSError, TypeError) as e:
        print(f"cosim: {e}", file=sys.stderr)
        return 2
    fmus = fmus_in(args.dist, fmi)
    if args.cmd == "ssp":
        print(f"wrote {ssp.build(chosen[0], args.out, fmus)}")
        return 0
    return _run(chosen, args, fmus)


def _missing(fmus: dict, roles) -> str:
    """The message for FMUs that are not there, or ""."""
    missing = [str(fmus[r]) for r in roles if not fmus[r].is_file()]
    if not missing:
        return ""
    return (f"cosim: missing {', '.join(missing)}: build them (./build-fmu.sh), or give "
            f"their directory with --dist or ${DIST_ENV}")


def _list(path) -> int:
    try:
        found = scenarios.load(path)
    except (ValueError, OSError, TypeError) as e:
        print(f"cosim: {e}", file=sys.stderr)
        return 2
    width = max((len(sc.name) for sc in found), default=4)
    print(f"{'name':<{width}}  {'h [s]':<7} title")
    for sc in found:
        print(f"{sc.name:<{width}}  {sc.step:<7g} {sc.title}")
    return 0


def _overridden(chosen, args) -> list:
    """The scenarios with --set and --step applied, each recording them and
    the command line; BadSetting (a ValueError) before anything runs."""
    values, given = settings.parse(list(args.set), fmus_in(args.dist))
    if args.step is not None:
        try:
            v, g = settings.parse([f"step={args.step}"], fmus_in(args.dist))
        except settings.BadSetting as e:  # named as the user gave it, then as what it sets
            raise settings.BadSetting(str(e).replace(f"--set step={args.step}:",
                                                     f"--step {args.step} is --set step={args.step}:", 1)) from None
        given.pop("step", None)  # --step after --set step=...: --step's value, last, as before
        values.update(v)
        given.update(g)
    out = []
    for sc in chosen:
        settings.check_tables(sc, fmus_in(args.dist))
        sc = dataclasses.replace(scenarios.override(sc, values), overrides=given, command=args.command)
        sc.n_steps  # noqa: B018  (ValueError for a step that does not divide the stop time)
        out.append(sc)
    args.notes = settings.unread_notes(out, given, fmus_in(args.dist))
    for line in args.notes:
        print(f"cosim: {line}", file=sys.stderr)
    if args.out is None:
        args.out = "results" + (f"/{_tuned_folder(args.scenario, given, args.file)}" if given else "")
    return out


def _arguments(command: str) -> str:
    """A command line without its program (`hydraulic-servo` or `python -m cosim`)."""
    for prog in ("hydraulic-servo ", "python -m cosim "):
        if command.startswith(prog):
            return command[len(prog):]
    return command


def _refuse_another_commands_folder(out, command: str) -> None:
    """A folder named by --out that holds another command's results is not
    written over (ValueError naming that command): the runner's own folders
    are one per command, and one the user names is kept the same way."""
    summary = pathlib.Path(out) / "summary.md"
    if not summary.is_file():
        return
    earlier = next((line.split("`")[1] for line in summary.read_text().splitlines()
                    if line.startswith("Command: `") and line.count("`") >= 2), None)
    if earlier is not None and _arguments(earlier) != _arguments(command):
        raise ValueError(f"--out {out} holds the results of another command (`{earlier}`); this one "
                         f"would overwrite its summary.md and figures: give another --out, or remove "
                         f"{summary} to replace them")


def _tuned_folder(names, given: dict, file=None) -> str:
    """The folder of a tuned run under results/: the scenarios chosen with
    --scenario (none: all of the file, named by the file's stem unless it is
    the project's own) and the overrides, so that two tuned runs of different
    scenarios, or of two scenario files, never share one."""
    slug = scenarios.overrides_slug(given)
    if not names:
        own = file is None or pathlib.Path(file).resolve() == pathlib.Path(scenarios.DEFAULT_FILE).resolve()
        if own:
            return slug
        stem = "".join(c if c.isalnum() or c in "._-" else "_" for c in pathlib.Path(file).stem)
        return f"{stem}+{slug}"
    prefix = "+".join(dict.fromkeys(names))  # in command-line order, each once
    if len(prefix) > 120:  # a name a file system takes
        import hashlib

        prefix = f"{len(set(names))}-scenarios-{hashlib.sha1(prefix.encode()).hexdigest()[:10]}"
    return f"{prefix}+{slug}"


def _run(chosen, args, fmus) -> int:
    jobs = max(1, min(args.jobs or os.cpu_count() or 1, len(chosen)))
    rows = runner.run_many(chosen, jobs=jobs, out_dir=args.out, fmus=fmus, progress=not args.quiet)
    for r in rows:
        if r["error"]:
            print(f"cosim: scenario {r['scenario'].stem!r} failed:\n{r['error']}", file=sys.stderr)
        for role, status, count, text in report.kinds(r["warnings"]):
            times = f" ({count} messages of this kind)" if count > 1 else ""
            print(f"cosim: [{r['scenario'].stem}] {role} FMU {status}{times}: {text}", file=sys.stderr)
    if not args.quiet:
        print(f"cosim: writing the figures across scenarios and {args.out}/summary.md", file=sys.stderr,
              flush=True)
    from . import plots

    plots.plot_comparisons(rows, args.out)
    plots.plot_overlay(args.out, rows)
    report.write_summary(rows, args.out, jobs, fmus, args.command, getattr(args, "notes", ()))
    print(report.table(rows))
    dis = report.disagreements(rows)
    if dis:
        print("\nWhere the model disagrees with the paper, and runs that did not settle:\n" + "\n".join(dis))
    print(f"\nwrote {args.out}/summary.md")
    return 1 if any(r["error"] for r in rows) else 0


def _linearize(args) -> int:
    from . import linearize
    from .fmu import CosimError

    plant = fmus_in(args.dist)["plant"]
    missing = _missing({"plant": plant}, ["plant"])
    if missing:
        print(missing.replace("cosim:", "cosim linearize:", 1), file=sys.stderr)
        return 2
    try:
        fmucheck.check(plant, "plant")
        values, given = settings.parse(args.set, {"plant": plant}, components=("plant",), master=False,
                                       connected=settings.TRIMMED)
        params = {k.removeprefix("plant."): v for k, v in values.items()}
        res = linearize.run(plant, args.y, params, args.out,
                            given={k.removeprefix("plant."): v for k, v in given.items()},
                            command=args.command)
    except settings.BadSetting as e:
        print(f"cosim linearize: {_controller_setting(args.set, args.dist, str(e)) or e}", file=sys.stderr)
        return 2
    except (CosimError, ValueError, OSError) as e:
        print(f"cosim linearize: {e}", file=sys.stderr)
        return 2
    print(linearize.describe(res))
    print(f"wrote {args.out}/linearization.json and {args.out}/bode.png")
    return 0


def _controller_setting(texts, dist, error: str) -> str:
    """For linearize's --set refused with `error`: if the setting refused is
    NAME or controller.NAME of the controller FMU, the message that says
    linearize uses the plant FMU alone; else ""."""
    fmus = fmus_in(dist)
    try:
        every = settings.variables(fmus, ("plant", "controller"))
    except Exception:  # noqa: BLE001  (then the plain message)
        return ""
    for text in texts:
        if not error.startswith(f"--set {text}:"):
            continue
        key = text.partition("=")[0].strip()
        comp, dot, name = key.rpartition(".")
        if (comp == "controller" or not dot) and name in every["controller"] and name not in every["plant"]:
            return (f"--set {text}: linearize trims and linearizes the plant FMU alone "
                    f"({fmus['plant'].name}); {name!r} is a variable of the controller FMU "
                    f"({fmus['controller'].name}), which linearize does not use")
        if comp == "controller":
            return (f"--set {text}: linearize trims and linearizes the plant FMU alone "
                    f"({fmus['plant'].name}); it takes NAME or plant.NAME")
    return ""


def cli():
    """The `hydraulic-servo` console script."""
    sys.exit(main(prog="hydraulic-servo"))


if __name__ == "__main__":
    sys.exit(main())
