"""Fuzz target py-scenario: a scenario file (TOML) of any bytes, through
what `python -m cosim run --file FILE` does before it runs anything
(scenarios.load, select, and the overrides step: the FMU tables checked
against the model descriptions, the step count). A hostile file gets a
ValueError or OSError, which the command line prints as a message; anything
else is a traceback, and a failure. An accepted scenario has the types the
runner computes with."""

import argparse
import os
import tempfile

from common import FMUS, MESSAGES, cli, run, scenarios

PATH = os.path.join(tempfile.mkdtemp(prefix="fuzz-scenario-"), "scenarios.toml")
NUMBERS = ("stop_time", "step", "y_ref", "d")
TEXTS = ("name", "title", "figure", "likely_reason", "compare")
TABLES = ("plant", "controller", "paper")


def check(sc):
    for k in NUMBERS:
        v = getattr(sc, k)
        assert isinstance(v, (int, float)) and not isinstance(v, bool), (k, v)
    for k in TEXTS:
        assert isinstance(getattr(sc, k), str), (k, getattr(sc, k))
    for k in TABLES:
        assert isinstance(getattr(sc, k), dict), (k, getattr(sc, k))
    assert isinstance(sc.observer, bool), sc.observer
    assert isinstance(sc.csv_every, int) and not isinstance(sc.csv_every, bool)
    assert sc.csv_every >= 1 and sc.step > 0 and sc.stop_time > 0, sc
    assert sc.n_steps >= 1


def test(data: bytes):
    with open(PATH, "wb") as f:
        f.write(data)
    args = argparse.Namespace(set=[], step=None, dist=None, out="results", command="fuzz")
    try:
        found = scenarios.load(PATH)
        chosen = cli._overridden(scenarios.select(found, None), args)
    except MESSAGES:
        return
    for sc in chosen:
        check(sc)
        # The stem names result files inside --out.
        assert sc.stem and "/" not in sc.stem and not sc.stem.startswith("."), sc.stem
        assert sc.label is not None


if __name__ == "__main__":
    assert FMUS
    run(test)
