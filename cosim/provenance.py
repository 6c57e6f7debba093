"""Where a set of results comes from: the date, the source commit and the
GUIDs of the two FMUs that produced them."""

from __future__ import annotations

import datetime
import pathlib
import subprocess

from fmpy import read_model_description

SOURCE = pathlib.Path(__file__).resolve().parent.parent


def commit(where: pathlib.Path = SOURCE) -> str:
    """`git rev-parse HEAD` of the source tree (with a note if it has
    uncommitted changes), or "unknown" outside git."""
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True,
                              text=True, timeout=10)
        if head.returncode != 0:
            return "unknown"
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=where,
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head.stdout.strip() + (" (with uncommitted changes)" if dirty else "")


def guid(fmu: str | pathlib.Path) -> str:
    """The guid attribute of the FMU's modelDescription.xml."""
    return read_model_description(str(fmu)).guid


def lines(fmus: dict) -> list[str]:
    """Markdown list items: date, commit, and each FMU's file name and GUID."""
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    out = [f"- Date: {now}", f"- Source commit: {commit()}"]
    for key, path in fmus.items():
        path = pathlib.Path(path)
        try:
            g = guid(path)
        except Exception as e:  # a missing FMU leaves the runs failed, reported above
            g = f"unreadable ({type(e).__name__})"
        out.append(f"- {key} FMU: `{path.name}`, GUID `{g}`")
    return out
