"""Reproducers of what the fuzz target py-scenario (fuzz/python/, run by
scripts/fuzz.sh) found in the scenario file reader, through the command
line: a hostile file gets `cosim: <message>` and exit status 2, never a
traceback. The fuzzer's own inputs are in fuzz/regressions/ and replayed on
every fuzz run."""

import subprocess
import sys

import pytest

from conftest import ROOT

CASES = {
    # Found by the fuzzer: `scenario` as a table instead of an array of
    # tables was an AttributeError traceback.
    "scenario-table": ("[defaults]\nstep = 1e-5\n[scenario.plant]\nkl = 150000.0\n",
                       "scenarios must be tables [[scenario]]"),
    "defaults-not-a-table": ('defaults = 3\n[[scenario]]\nname = "a"\n', "[defaults] must be a table"),
    # Values of the wrong type reached the arithmetic (TypeError) or ran.
    "step-text": ('[[scenario]]\nname = "a"\nstep = "fast"\n', "step = 'fast' is not a finite number"),
    "observer-number": ('[[scenario]]\nname = "a"\nobserver = 1\n', "observer = 1 is not true or false"),
    "csv-every-zero": ('[[scenario]]\nname = "a"\ncsv_every = 0\n', "csv_every = 0 is not an integer >= 1"),
    "plant-not-a-table": ('[[scenario]]\nname = "a"\nplant = 5\n', "plant = 5 is not a table"),
    "negative-step": ('[[scenario]]\nname = "a"\nstep = -1e-5\n', "step = -1e-05 is not > 0"),
    # Found by the fuzzer: an empty name ran, with result files named ".csv";
    # a name is the stem of the result files, so "../x" wrote outside --out.
    "empty-name": ('[[scenario]]\nname = ""\nstop_time = 0.01\n', "name = '': a name is a file name"),
    "path-name": ('[[scenario]]\nname = "../x"\nstop_time = 0.01\n', "name = '../x': a name is"),
    # round() of an infinite step count was an OverflowError traceback.
    "steps-overflow": ('[[scenario]]\nname = "a"\nstop_time = 1e300\nstep = 1e-300\n',
                       "is not a step count from 1 to"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_hostile_scenario_file_gets_a_message(tmp_path, case):
    text, needle = CASES[case]
    path = tmp_path / "s.toml"
    path.write_text(text)
    r = subprocess.run([sys.executable, "-m", "cosim", "run", "--file", str(path), "--out",
                        str(tmp_path / "out")], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr, r.stderr
    assert r.stderr.startswith("cosim: ") and needle in r.stderr, r.stderr
