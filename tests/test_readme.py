"""The README as a new user meets it: every python block runs as pasted from
the repository root (with dist/ built), and every file it links exists."""

import pathlib
import re
import subprocess
import sys

import pytest

from conftest import ROOT

README = (ROOT / "README.md").read_text()
BLOCKS = re.findall(r"^```python\n(.*?)^```", README, flags=re.S | re.M)


def test_readme_has_python_examples():
    # The open-loop run, the closed loop by hand, and the Error-state recovery.
    assert len(BLOCKS) >= 3


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{i + 1}" for i in range(len(BLOCKS))])
def test_readme_python_block_runs_as_pasted(code):
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, f"stdout:\n{out.stdout}\nstderr:\n{out.stderr}"


def test_readme_links_point_to_files_in_the_repository():
    links = re.findall(r"\]\(([^)#:]+)\)", README)
    assert links
    missing = [link for link in links if not (ROOT / link).exists()]
    assert not missing, missing


def test_readme_names_the_notes_by_their_path_in_the_repository():
    assert "docs/paper-notes.md" in README and (ROOT / "docs" / "paper-notes.md").is_file()
