"""The installed `hydraulic-servo` command: it runs from any directory, finds
the FMUs through --dist or HYDRAULIC_SERVO_DIST, and its results say where
they come from (date, commit, FMU GUIDs) and carry units."""

import os
import pathlib
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import pytest

from conftest import FMUS, ROOT
from cosim import csvfile

SCRIPT = pathlib.Path(sys.executable).with_name("hydraulic-servo")


def guid(fmu):
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml")).get("guid")


def run(args, cwd, env=None):
    full_env = {k: v for k, v in os.environ.items() if k != "HYDRAULIC_SERVO_DIST"}
    full_env.update(env or {})
    return subprocess.run([str(SCRIPT), *args], cwd=cwd, env=full_env, capture_output=True,
                          text=True, timeout=600)


@pytest.fixture(scope="module")
def scenario_run(tmp_path_factory):
    """realizable_sign run from a directory outside the repository, with the
    FMUs copied elsewhere and found through HYDRAULIC_SERVO_DIST."""
    assert SCRIPT.is_file(), f"{SCRIPT} is missing: run scripts/setup.sh (pip install -e .)"
    tmp = tmp_path_factory.mktemp("elsewhere")
    fmus = tmp / "fmus"
    fmus.mkdir()
    for p in FMUS.values():
        shutil.copy(p, fmus / p.name)
    out = run(["run", "--scenario", "realizable_sign", "--jobs", "1", "--quiet", "--out", "res"],
              cwd=tmp, env={"HYDRAULIC_SERVO_DIST": str(fmus)})
    assert out.returncode == 0, out.stderr
    return tmp / "res", fmus


def test_console_script_runs_a_scenario_from_another_directory(scenario_run):
    res, _ = scenario_run
    assert {"summary.md", "realizable_sign.csv", "realizable_sign_states.png",
            "realizable_sign_control.png", "laws_y.png"} <= {p.name for p in res.iterdir()}
    cols, units = csvfile.read(res / "realizable_sign.csv")
    # Scenario 5 settles at y_ref = 0.2 m (the paper's step).
    assert abs(cols["y"][-1] - 0.2) < 0.002
    assert units == csvfile.UNITS


def test_csv_header_carries_units(scenario_run):
    res, _ = scenario_run
    head = (res / "realizable_sign.csv").read_text().splitlines()[0]
    assert head.startswith("t [s],y [m],v [m/s],P1 [Pa],P2 [Pa],u [A],")


def test_summary_records_date_commit_guids_and_names(scenario_run):
    res, fmus = scenario_run
    text = (res / "summary.md").read_text()
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                          text=True).stdout.strip()
    assert f"Source commit: {head}" in text
    for p in FMUS.values():
        assert guid(fmus / p.name) in text, p.name
    assert "- Date: 20" in text and " UTC" in text
    assert "`realizable_sign`" in text
    assert "docs/paper-notes.md" in text


@pytest.mark.parametrize("how", ["option", "environment"])
def test_missing_fmus_are_named_with_the_way_to_fix_it(tmp_path, how):
    empty = tmp_path / "empty"
    empty.mkdir()
    args = ["run", "--scenario", "realizable_sign", "--out", "res"]
    if how == "option":
        out = run([*args, "--dist", str(empty)], cwd=tmp_path)
    else:
        out = run(args, cwd=tmp_path, env={"HYDRAULIC_SERVO_DIST": str(empty)})
    assert out.returncode == 2
    assert str(empty / "HydraulicServo.fmu") in out.stderr
    assert "--dist" in out.stderr and "HYDRAULIC_SERVO_DIST" in out.stderr
    assert not (tmp_path / "res").exists()


def test_csv_reader_refuses_a_header_without_units(tmp_path):
    p = tmp_path / "old.csv"
    p.write_text("t,y\n0,0\n")
    with pytest.raises(ValueError, match="name \\[unit\\]"):
        csvfile.read(p)


def test_default_fmus_are_the_repositorys_dist_from_any_directory(tmp_path):
    out = run(["ssp", "--out", "res"], cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    with zipfile.ZipFile(tmp_path / "res" / "hydraulic_servo_loop.ssp") as z:
        packed = {pathlib.PurePosixPath(n).name: z.read(n) for n in z.namelist() if n.endswith(".fmu")}
    assert packed == {p.name: p.read_bytes() for p in FMUS.values()}


def test_a_scenario_with_a_comparison_writes_its_figure(tmp_path):
    """Two scenarios where one names the other in `compare` (the 1 ms pair):
    the run ends with the comparison figure read back from the CSVs, whose
    headers carry units."""
    out = run(["run", "--scenario", "realizable_sign_1ms_implicit", "--scenario",
               "realizable_sign_1ms_explicit", "--jobs", "1", "--quiet", "--out", "res"], cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    figure = tmp_path / "res" / "realizable_sign_1ms_implicit_vs_realizable_sign_1ms_explicit.png"
    assert figure.is_file() and figure.stat().st_size > 10_000
