"""The installed `hydraulic-servo` command as a new user meets it, run from
another directory: values on the command line read by the variable's
declared type and refused before any run, overrides recorded wherever the
results go, the FMUs' warnings shown and counted, runs that do not settle
said to, and exit codes."""

import json
import math
import os
import pathlib
import subprocess
import sys
import types

import pytest
from PIL import Image

from cosim import csvfile, linearize, settings, sweep

SCRIPT = pathlib.Path(sys.executable).with_name("hydraulic-servo")

# A 50 ms start of the paper's scenario 5 at h = 0.1 ms: fast, and long enough
# for the plant's P1 excursion below 0 Pa at t ≈ 4 ms. No `figure` key.
SHORT = """
[defaults]
stop_time = 0.05
step = 1e-4
csv_every = 1
y_ref = 0.2
d = 0.1

[defaults.plant]
kl = 150000.0

[defaults.controller]
u_max = 0.02
kl = 125000.0

[[scenario]]
name = "short"
title = "Scenario 5's first 50 ms"
paper = { ts5 = 0.35, overshoot = 0.015 }
controller = { law = "ISMC_realizable", switching = "sign", lambda = 90.0, discretization = "implicit" }
"""


def hs(args, cwd, timeout=600):
    env = {k: v for k, v in os.environ.items() if k != "HYDRAULIC_SERVO_DIST"}
    return subprocess.run([str(SCRIPT), *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture
def short(tmp_path):
    (tmp_path / "short.toml").write_text(SHORT)
    return tmp_path


def run_short(cwd, *args):
    return hs(["run", "--file", "short.toml", "--jobs", "1", "--quiet", *args], cwd)


def png_text(path) -> dict:
    with Image.open(path) as im:
        return dict(im.text)


# --- values by declared type ----------------------------------------------------

def min_p1(out_dir):
    (csv,) = pathlib.Path(out_dir).glob("short*.csv")
    return min(csvfile.read(csv)[0]["P1"])


def test_boolean_false_means_false(short):
    """cavitation=false and =0 are the default run; =true is the other model."""
    lows = {}
    for value in (None, "false", "0", "FALSE", "true"):
        args = ["--out", f"r-{value}"] + ([] if value is None else ["--set", f"plant.cavitation={value}"])
        out = run_short(short, *args)
        assert out.returncode == 0, out.stderr
        lows[value] = min_p1(short / f"r-{value}")
    assert lows[None] < 0, lows  # the excursion below 0 Pa of eq. (1)
    assert lows["false"] == lows["0"] == lows["FALSE"] == lows[None]
    assert lows["true"] > 0, lows


@pytest.mark.parametrize("assignment, needles", [
    ("plant.cavitation=maybe", ["plant.cavitation is Boolean", "true, false, 1 or 0"]),
    ("plant.end_stops=no", ["plant.end_stops is Boolean", "true, false, 1 or 0"]),
    ("controller.lambda=abc", ["controller.lambda is Real", "not a number", "finite number"]),
    ("controller.lambda=inf", ["controller.lambda is Real", "not finite"]),
    ("plant.d=abc", ["plant.d is Real", "not a number"]),
    ("plant.B=-2e9", ["plant.B is Real", "outside the declared range", "[1000000, inf]"]),
    ("controller.law=PID", ["controller.law is Enumeration LawType", "ISMC_realizable (5)"]),
    ("plant.orifice=3", ["plant.orifice is Enumeration Orifice", "paper (1), two_way (2)"]),
    ("controller.lamda=60", ["no variable 'lamda'", "did you mean controller.lambda?"]),
    ("controller.sigma=1", ["controller.sigma is an output"]),
    ("controller.C1=1", ["controller.C1 is a calculated parameter"]),
    ("controller.y=0.1", ["controller.y is an input connected to the plant's y", "controller.y_ref"]),
    ("plant.u=0.01", ["plant.u is an input connected to the controller's u"]),
    ("kl=130000", ["variable of both FMUs", "plant.kl or controller.kl"]),
    ("step=0", ["step", "must be > 0"]),
    ("valve.k=1", ["COMPONENT one of plant, controller"]),
])
def test_bad_value_or_name_is_refused_before_any_run(short, assignment, needles):
    out = run_short(short, "--set", assignment, "--out", "res")
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    assert assignment in lines[0]
    for needle in needles:
        assert needle in lines[0], lines[0]
    assert not (short / "res").exists()


@pytest.mark.parametrize("text, value", [("true", True), ("0", False), ("two_way", "two_way"),
                                         ("2", "two_way"), ("-3", -3), ("1.5e3", 1500.0)])
def test_convert_by_declared_type(text, value):
    item = types.SimpleNamespace
    kinds = {bool: item(type="Boolean"), int: item(type="Integer"), float: item(type="Real"),
             str: item(name="orifice", type="Enumeration", declaredType=item(
                 name="Orifice", items=[item(name="paper", value="1"), item(name="two_way", value="2")]))}
    assert settings.convert(kinds[type(value)], text) == value


def test_integer_takes_only_integers():
    with pytest.raises(settings.BadSetting, match="not an integer"):
        settings.convert(types.SimpleNamespace(type="Integer"), "2.5")


def test_unprefixed_name_that_one_fmu_has_is_accepted(short):
    out = run_short(short, "--set", "lambda=60", "--set", "cavitation=1", "--out", "res")
    assert out.returncode == 0, out.stderr
    text = (short / "res" / "summary.md").read_text()
    assert "controller.lambda = 60, plant.cavitation = 1" in text


def test_linearize_reads_values_by_type_and_takes_both_forms(tmp_path):
    bad = hs(["linearize", "--set", "end_stops=maybe"], tmp_path)
    assert bad.returncode == 2 and "plant.end_stops is Boolean" in bad.stderr, bad.stderr
    assert not (tmp_path / "results").exists()
    trim = hs(["linearize", "--set", "u=0.01"], tmp_path)
    assert trim.returncode == 2 and "plant.u is an input that the trim sets" in trim.stderr, trim.stderr
    ok = hs(["linearize", "--y", "0.1", "--set", "plant.end_stops=false", "--set", "kl=150000"], tmp_path)
    assert ok.returncode == 0, ok.stderr
    res = json.loads((tmp_path / "results" / "linearize" / "linearization.json").read_text())
    assert res["set"] == {"end_stops": False, "kl": 150000.0}
    assert not res["parameters"]["end_stops"] and res["parameters"]["kl"] == 150000.0
    title = png_text(tmp_path / "results" / "linearize" / "bode.png")["Title"]
    assert "end_stops = false" in title and "kl = 150000" in title


def test_bode_axis_starts_a_decade_below_the_slowest_pole():
    w = linearize.frequencies([complex(-0.0094, 0), complex(-8.4, 854.1), complex(-8.4, -854.1)], 854.14)
    assert w[0] <= 0.00094 * 1.0001 and w[-1] >= 854.14 * 10


# --- overrides leave a trace ----------------------------------------------------

def test_overridden_run_records_command_and_overrides_and_is_not_compared(short):
    out = run_short(short, "--set", "controller.lambda=60", "--set", "controller.switching=sat")
    assert out.returncode == 0, out.stderr
    res = short / "results" / "short+controller.lambda=60+controller.switching=sat"
    stem = "short+controller.lambda=60+controller.switching=sat"
    assert {f"{stem}.csv", f"{stem}_states.png", f"{stem}_control.png", "summary.md"} <= {
        p.name for p in res.iterdir()}
    text = (res / "summary.md").read_text()
    assert ("Command: `hydraulic-servo run --file short.toml --jobs 1 --quiet --set controller.lambda=60 "
            "--set controller.switching=sat`") in text
    assert "with controller.lambda = 60, controller.switching = sat" in text
    assert "is not compared with the paper" in text and "--scenario NAME" not in text
    row = next(ln for ln in text.splitlines() if ln.startswith("| 1 |"))
    assert "0.35" not in row  # the paper's Ts5% is not in the row
    for png in res.glob("*.png"):
        meta = png_text(png)
        assert "--set controller.lambda=60" in meta["Description"], png.name
        assert "controller.lambda = 60" in meta["Description"], png.name
        assert "(paper" not in meta["Title"], (png.name, meta["Title"])


def test_a_second_tuned_run_does_not_overwrite_the_first(short):
    for value in ("60", "70"):
        assert run_short(short, "--set", f"controller.lambda={value}").returncode == 0
    first = short / "results" / "short+controller.lambda=60" / "summary.md"
    second = short / "results" / "short+controller.lambda=70" / "summary.md"
    assert "controller.lambda = 60" in first.read_text() and "controller.lambda = 70" in second.read_text()


def test_tuned_runs_of_two_scenario_files_do_not_share_a_folder(short):
    (short / "other.toml").write_text(SHORT)
    assert run_short(short, "--set", "controller.lambda=60").returncode == 0
    other = hs(["run", "--file", "other.toml", "--jobs", "1", "--quiet", "--set", "controller.lambda=60"],
               short)
    assert other.returncode == 0, other.stderr
    for stem in ("short", "other"):
        summary = short / "results" / f"{stem}+controller.lambda=60" / "summary.md"
        assert summary.is_file(), stem


def test_scenario_without_figure_key_has_no_empty_paper_reference(short):
    out = run_short(short, "--out", "res")
    assert out.returncode == 0, out.stderr
    assert "(paper )" not in (short / "res" / "summary.md").read_text()
    for png in (short / "res").glob("*.png"):
        assert "(paper" not in png_text(png)["Title"], png.name
        assert "hydraulic-servo run --file short.toml" in png_text(png)["Description"], png.name


# --- the step and the scenario list ----------------------------------------------

@pytest.mark.parametrize("how", [["--step", "5e-4"], ["--set", "step=5e-4"]])
def test_step_from_the_command_line(short, how):
    out = run_short(short, *how, "--out", "res")
    assert out.returncode == 0, out.stderr
    t = csvfile.read(short / "res" / "short+step=5e-4.csv")[0]["t"]
    assert len(t) == 101 and math.isclose(t[1] - t[0], 5e-4, rel_tol=1e-9)
    assert "| 0.0005 |" in (short / "res" / "summary.md").read_text()


def test_step_that_does_not_divide_the_stop_time_is_refused(short):
    out = run_short(short, "--step", "3e-3", "--out", "res")
    assert out.returncode == 2 and "not a multiple of step 0.003" in out.stderr, out.stderr
    assert not (short / "res").exists()


def test_list_prints_scenarios_with_titles(tmp_path):
    out = hs(["run", "--list"], tmp_path)
    assert out.returncode == 0, out.stderr
    line = next(ln for ln in out.stdout.splitlines() if ln.startswith("realizable_sign "))
    assert "Integral SMC + realizable reference, lambda = 90, sign" in line
    from cosim import scenarios

    assert len(out.stdout.splitlines()) == 1 + len(scenarios.load())
    assert not (tmp_path / "results").exists()


# --- warnings, settling ----------------------------------------------------------

def test_fmu_warnings_reach_the_terminal_once_per_kind_and_are_counted(short):
    out = run_short(short, "--out", "res")
    assert out.returncode == 0, out.stderr
    shown = [ln for ln in out.stderr.splitlines() if "plant FMU Warning" in ln]
    assert len(shown) == 1 and shown[0].startswith("cosim: [short] plant FMU Warning: P1 = "), out.stderr
    assert "below 0 Pa absolute" in shown[0]
    text = (short / "res" / "summary.md").read_text()
    head = [c.strip() for c in next(ln for ln in text.splitlines() if ln.startswith("| # |")).split("|")]
    row = [c.strip() for c in next(ln for ln in text.splitlines() if ln.startswith("| 1 |")).split("|")]
    assert int(row[head.index("FMU warnings")]) >= 1 and int(row[head.index("cavitation events")]) >= 1
    assert "## FMU warnings" in text and "plant FMU, Warning ×1: P1 = " in text


def test_run_that_does_not_settle_says_so(tmp_path):
    """The observer with the implicit law at h = 5 ms oscillates."""
    out = hs(["run", "--scenario", "observer_1ms_implicit", "--step", "5e-3", "--jobs", "1", "--quiet",
              "--out", "res"], tmp_path)
    assert out.returncode == 0, out.stderr
    text = (tmp_path / "res" / "summary.md").read_text()
    assert "(did not settle)" in text and "did not settle: y " in text and "did not settle: y " in out.stdout


def test_run_that_settles_does_not_say_it_did_not(tmp_path):
    out = hs(["run", "--scenario", "realizable_sign_1ms_implicit", "--jobs", "1", "--quiet", "--out", "res"],
             tmp_path)
    assert out.returncode == 0, out.stderr
    text = (tmp_path / "res" / "summary.md").read_text()
    assert "(did not settle)" not in text and "did not settle: " not in text


# --- exit codes and help -----------------------------------------------------------

def test_sweep_in_which_every_sample_fails_exits_1(short):
    out = hs(["sweep", "short", "--file", "short.toml", "--vary", "plant.B=-2e9:-1e9", "--samples", "2",
              "--quiet"], short)
    assert out.returncode == 1, out.stderr
    assert "every sample failed" in out.stderr and "below its minimum" in out.stderr
    assert (short / "results" / "sweep-short" / "summary.md").is_file()  # --out's default


def test_limits_with_missing_fmus_is_one_line_and_exit_2(tmp_path):
    out = hs(["limits", "--dist", str(tmp_path / "none")], tmp_path)
    assert out.returncode == 2 and "Traceback" not in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "HydraulicServo.fmu" in out.stderr


def test_one_scenario_is_one_parallel_job(short):
    out = hs(["run", "--file", "short.toml", "--jobs", "4", "--quiet", "--out", "res"], short)
    assert out.returncode == 0, out.stderr
    assert "1 parallel job(s)" in (short / "res" / "summary.md").read_text()


@pytest.mark.parametrize("cmd", ["ssp", "limits", "sweep", "linearize"])
def test_every_out_option_has_help(tmp_path, cmd):
    out = hs([cmd, "--help"], tmp_path)
    assert out.returncode == 0
    text = " ".join(out.stdout.split())
    assert "--out DIR output directory (default: results" in text, text


def test_top_level_help_has_no_markdown(tmp_path):
    out = hs(["--help"], tmp_path)
    assert out.returncode == 0 and "`" not in out.stdout and "run" in out.stdout


def test_sweep_axes_carry_units():
    assert sweep.axis_label("plant.kl") == "plant.kl [N/m]"
    assert sweep.axis_label("controller.lambda") == "controller.lambda [1/s]"


# --- the README on the runner ----------------------------------------------------

README = (pathlib.Path(__file__).resolve().parent.parent / "README.md").read_text()


def test_readme_gives_the_number_of_scenarios_paper_sh_runs():
    from cosim import scenarios

    line = next(ln for ln in README.splitlines() if ln.startswith("./paper.sh"))
    assert f"run the {len(scenarios.load())} closed-loop scenarios" in line, line


def test_readme_shell_blocks_use_the_venv_python():
    import re

    blocks = re.findall(r"^```sh\n(.*?)^```", README, flags=re.S | re.M)
    bare = [ln for b in blocks for ln in b.splitlines() if re.match(r"\s*python3? -m cosim", ln)]
    assert not bare, bare


def test_sweep_shows_and_lists_the_fmus_warnings(short):
    out = hs(["sweep", "short", "--file", "short.toml", "--vary", "plant.kl=140000:160000", "--samples", "2",
              "--quiet", "--out", "sw"], short)
    assert out.returncode == 0, out.stderr
    shown = [ln for ln in out.stderr.splitlines() if "plant FMU Warning" in ln]
    assert len(shown) == 1 and shown[0].startswith("cosim sweep: [short] plant FMU Warning in 2 of 2 samples: P1 = ")
    assert "- plant FMU, Warning, in 2 of 2 samples: P1 = " in (short / "sw" / "summary.md").read_text()


@pytest.mark.parametrize("table, needle", [
    ('plant = { cavitation = "maybe" }', "plant.cavitation is Boolean; 'maybe' is not a Boolean"),
    ("controller = { lamda = 60.0 }", "did you mean controller.lambda?"),
    ("plant = { n_steps = 3 }", "plant.n_steps is an output"),
])
def test_scenario_file_values_are_checked_before_any_run(tmp_path, table, needle):
    (tmp_path / "bad.toml").write_text(SHORT + '\n[[scenario]]\nname = "other"\n' + table + "\n")
    out = hs(["run", "--file", "bad.toml", "--quiet", "--out", "res"], tmp_path)
    assert out.returncode == 2 and needle in out.stderr and "scenario 'other'" in out.stderr, out.stderr
    assert not (tmp_path / "res").exists()


def test_scenario_file_with_an_unknown_key_is_one_line_and_exit_2(tmp_path):
    (tmp_path / "bad.toml").write_text(SHORT + 'colour = "red"\n')
    out = hs(["run", "--file", "bad.toml", "--list"], tmp_path)
    assert out.returncode == 2 and "unknown key(s) ['colour']" in out.stderr, out.stderr


def test_stop_time_from_the_command_line(short):
    out = run_short(short, "--set", "stop_time=0.02", "--out", "res")
    assert out.returncode == 0, out.stderr
    assert len(csvfile.read(short / "res" / "short+stop_time=0.02.csv")[0]["t"]) == 201


# --- values that start with "-" ------------------------------------------------------

@pytest.mark.parametrize("args, needle", [
    (["--step", "-1e-5"], "step=-1e-5: step (communication step h [s]) must be > 0"),
    (["--step", "-.5e-3"], "step=-.5e-3: step (communication step h [s]) must be > 0"),
    (["--set", "-kl=1"], "--set -kl=1: "),
])
def test_a_value_that_starts_with_a_minus_is_a_value(short, args, needle):
    out = run_short(short, *args, "--out", "res")
    assert out.returncode == 2 and "Traceback" not in out.stderr, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "expected one argument" not in lines[0], out.stderr
    assert not (short / "res").exists()


def test_a_negative_value_is_set(short):
    out = run_short(short, "--set", "plant.F_load=-2000", "--set", "stop_time=0.01", "--out", "res")
    assert out.returncode == 0, out.stderr
    assert "plant.F_load = -2000" in (short / "res" / "summary.md").read_text()


def test_linearize_takes_a_value_that_starts_with_a_minus(tmp_path):
    out = hs(["linearize", "--set", "-kl=1"], tmp_path)
    assert out.returncode == 2 and "expected one argument" not in out.stderr, out.stderr
    assert "--set -kl=1: " in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert not (tmp_path / "results").exists()


# --- names: suggestions, and what linearize uses -------------------------------------

def test_sweep_suggests_the_name_meant(short):
    out = hs(["sweep", "short", "--file", "short.toml", "--vary", "plant.kll=140000:160000", "--samples", "2",
              "--quiet", "--out", "sw"], short)
    assert out.returncode == 2 and "Traceback" not in out.stderr, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "plant.kll" in lines[0] and "did you mean plant.kl?" in lines[0], out.stderr
    assert not (short / "sw").exists()


@pytest.mark.parametrize("assignment", ["lambda=3", "controller.lambda=3"])
def test_linearize_says_it_uses_only_the_plant(tmp_path, assignment):
    out = hs(["linearize", "--set", assignment], tmp_path)
    assert out.returncode == 2 and "Traceback" not in out.stderr, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and f"--set {assignment}" in lines[0], out.stderr
    assert "plant FMU alone" in lines[0] and "controller FMU" in lines[0], lines[0]
    assert not (tmp_path / "results").exists()


# --- tuned runs of different scenarios keep their own folders ------------------------

TWO = SHORT + """
[[scenario]]
name = "other"
title = "The same start with lambda = 60"
controller = { law = "ISMC_realizable", switching = "sign", lambda = 60.0, discretization = "implicit" }
"""


def test_tuned_runs_of_two_scenarios_do_not_overwrite_each_other(tmp_path):
    (tmp_path / "two.toml").write_text(TWO)
    for name in ("short", "other"):
        out = hs(["run", "--file", "two.toml", "--jobs", "1", "--quiet", "--scenario", name,
                  "--step", "5e-4", "--set", "stop_time=0.01"], tmp_path)
        assert out.returncode == 0, out.stderr
    slug = "stop_time=0.01+step=5e-4"  # --set first, then --step
    for name in ("short", "other"):
        res = tmp_path / "results" / f"{name}+{slug}"
        assert (res / f"{name}+{slug}.csv").is_file(), sorted(p.name for p in (tmp_path / "results").iterdir())
        text = (res / "summary.md").read_text()
        assert f"--scenario {name} " in text and f"`{name}`" in text, text
    assert not (tmp_path / "results" / slug).exists()


def test_a_folder_named_by_out_is_not_written_over_by_another_command(short):
    assert run_short(short, "--set", "controller.lambda=60", "--out", "res").returncode == 0
    first = (short / "res" / "summary.md").read_text()
    again = run_short(short, "--set", "controller.lambda=60", "--out", "res")
    assert again.returncode == 0, again.stderr  # the same command replaces its own results
    other = run_short(short, "--set", "controller.lambda=70", "--out", "res")
    assert other.returncode == 2
    assert "--out res holds the results of another command" in other.stderr
    assert "controller.lambda=60" in other.stderr
    kept = (short / "res" / "summary.md").read_text()
    command = next(ln for ln in first.splitlines() if ln.startswith("Command:"))
    assert "controller.lambda=60" in command and command in kept
