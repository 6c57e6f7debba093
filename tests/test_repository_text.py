"""The repository speaks to its users: no tracked text file points at the
project's issue tracker by number, or at the paper notes under their old,
out-of-repository file name (the notes live in docs/paper-notes.md)."""

import re
import subprocess

from conftest import ROOT

# Built from pieces so that this file does not match itself.
ISSUE_NUMBER = re.compile(r"\b[Ii]ssues?" + r"\s*#?\s*\d+")
OLD_NOTES = "READING" + "-NOTES"
BINARY = (".png", ".fmu", ".ssp", ".so", ".zip")


def tracked_text_files():
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    for name in out.stdout.splitlines():
        path = ROOT / name
        if name.endswith(BINARY) or not path.is_file():
            continue
        try:
            yield name, path.read_text()
        except UnicodeDecodeError:
            continue


def test_no_tracked_file_cites_an_issue_number_or_the_old_notes():
    hits = []
    for name, text in tracked_text_files():
        for k, line in enumerate(text.splitlines(), 1):
            if ISSUE_NUMBER.search(line) or OLD_NOTES in line:
                hits.append(f"{name}:{k}: {line.strip()[:100]}")
    assert not hits, "\n".join(hits)


def test_the_pattern_finds_what_it_must():
    assert ISSUE_NUMBER.search("as issue" + " 12 asks") and ISSUE_NUMBER.search("Issues" + " #3")
    assert not ISSUE_NUMBER.search("an issue with 3 parts")
