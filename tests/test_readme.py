"""The README as a new user meets it: short, its quickstart blocks run as
pasted from an empty temporary folder (with dist/ built), its two commands
are there as `.ci/run` and the tests know them, and every file it links
exists. The guide's blocks and links are tests/test_docs.py's."""

import os
import re
import subprocess

from conftest import ROOT

README = (ROOT / "README.md").read_text()
BLOCKS = re.findall(r"^```(\w*)\n(.*?)^```", README, flags=re.S | re.M)
QUICKSTARTS = [code for lang, code in BLOCKS if lang == "sh" and 'cd "$(mktemp -d)"' in code]


def test_readme_is_at_most_300_lines():
    assert len(README.splitlines()) <= 300


def test_readme_gives_a_quickstart_for_each_reader():
    heads = re.findall(r"^## (Quickstart: .*)$", README, flags=re.M)
    assert heads == ["Quickstart: the FMUs in fmpy", "Quickstart: the runner",
                     "Quickstart: export your own model"], heads
    # The FMU user and the runner user each get a block that leaves the checkout;
    # the Rust developer the chapter that tests/test_cargo_fmu.py runs.
    assert len(QUICKSTARTS) == 2
    assert 'hydraulic_servo.fmu("HydraulicServo"' in QUICKSTARTS[0] and "fmpy" in QUICKSTARTS[0]
    assert "dist/python/hydraulic_servo_cosim-" in QUICKSTARTS[0]  # from the wheel
    assert "hydraulic-servo" in QUICKSTARTS[1]
    assert "](docs/guide/export-your-model.md)" in README


def run_from_an_empty_folder(code, tmp_path):
    """The block in bash from the checkout, as pasted: it moves itself to a new
    folder of mktemp's, here under tmp_path, which holds nothing before."""
    env = dict(os.environ, TMPDIR=str(tmp_path))
    env.pop("HYDRAULIC_SERVO_DIST", None)
    out = subprocess.run(["bash", "-c", "set -euo pipefail\n" + code + "\npwd\n"], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, f"stdout:\n{out.stdout}\nstderr:\n{out.stderr}"
    where = out.stdout.strip().splitlines()[-1]
    assert where.startswith(str(tmp_path)) and not where.startswith(str(ROOT)), where
    return out.stdout, where


def test_the_fmu_quickstart_runs_from_an_empty_folder(tmp_path):
    stdout, _ = run_from_an_empty_folder(QUICKSTARTS[0], tmp_path)
    assert re.search(r"y\(0\.5 s\) = -?\d+\.\d{4} m", stdout), stdout


def test_the_runner_quickstart_runs_from_an_empty_folder(tmp_path):
    from cosim import scenarios

    stdout, where = run_from_an_empty_folder(QUICKSTARTS[1], tmp_path)
    listed = [ln.split()[0] for ln in stdout.splitlines()[1:] if ln.split()]
    assert [s.name for s in scenarios.load()] == listed[:len(scenarios.load())], stdout
    summary = (tmp_path / where / "results" / "summary.md").read_text()
    assert "realizable_sign_1ms_implicit" in summary and "realizable_sign_1ms_implicit" in stdout


def test_readme_keeps_the_two_commands_for_a_fresh_machine():
    # .ci/run runs ./test.sh; tests/test_cli_values.py reads the ./paper.sh line.
    block = next(code for lang, code in BLOCKS if lang == "sh" and code.startswith("./paper.sh"))
    lines = [ln.split("#")[0].strip() for ln in block.splitlines()]
    assert lines == ["./paper.sh", "./test.sh"], block
    assert "./test.sh" in (ROOT / ".ci" / "run").read_text()


def test_readme_links_point_to_files_in_the_repository():
    links = re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", README)
    assert links
    missing = [link for link in links if not (ROOT / link).exists()]
    assert not missing, missing


def test_readme_links_every_chapter_of_the_guide():
    chapters = sorted(p.name for p in (ROOT / "docs" / "guide").glob("*.md"))
    missing = [c for c in chapters if f"](docs/guide/{c})" not in README]
    assert not missing, missing


def test_readme_names_the_notes_by_their_path_in_the_repository():
    assert "docs/paper-notes.md" in README and (ROOT / "docs" / "paper-notes.md").is_file()
