"""Shared by the atheris targets: the import of the runner with coverage
instrumentation, the FMUs of dist/, and the check that an exception is one
the command line turns into an error message."""

import functools
import sys
from pathlib import Path

import atheris

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
with atheris.instrument_imports(include=["cosim"]):
    from cosim import runner, scenarios, settings, sweep
    from cosim import __main__ as cli

# The model descriptions do not change during a run: read each once.
settings.read_model_description = functools.lru_cache(maxsize=8)(settings.read_model_description)
FMUS = runner.fmus_in(None)
for path in FMUS.values():
    if not path.is_file():
        sys.exit(f"fuzz: {path} is missing: run ./build-fmu.sh")

# What `python -m cosim` catches and prints as "cosim: <message>". TypeError
# is among them, but its messages are Python's, not the runner's: a reader
# that raises one has not checked its input, so here it is a failure.
MESSAGES = (ValueError, OSError)


def run(test):
    atheris.Setup(sys.argv, test)
    atheris.Fuzz()


__all__ = ["FMUS", "MESSAGES", "cli", "run", "scenarios", "settings", "sweep"]
