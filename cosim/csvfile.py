"""The per-scenario CSV files: one column per signal, headed `name [unit]`."""

from __future__ import annotations

import pathlib
import re

import numpy as np

# The unit of each column written by `cosim.runner.write_csv`.
UNITS = {"t": "s", "y": "m", "v": "m/s", "P1": "Pa", "P2": "Pa", "u": "A", "sigma": "Pa",
         "y_hat": "m", "v_hat": "m/s", "E_hat": "N", "E": "N"}

_HEAD = re.compile(r"^\s*(\S+)\s*\[(.*)\]\s*$")


def header(columns) -> str:
    """The CSV header line for `columns`, e.g. `t [s],y [m],...`."""
    return ",".join(f"{c} [{UNITS[c]}]" for c in columns)


def parse_header(line: str) -> list[tuple[str, str]]:
    """[(name, unit), ...] of a header written by `header`."""
    out = []
    for cell in line.strip().split(","):
        m = _HEAD.match(cell)
        if not m:
            raise ValueError(f"CSV header cell {cell!r} is not 'name [unit]'")
        out.append((m[1], m[2]))
    return out


def read(path: str | pathlib.Path) -> tuple[dict, dict]:
    """(columns, units): name -> array, and name -> unit, of a scenario CSV."""
    path = pathlib.Path(path)
    with open(path) as f:
        head = parse_header(f.readline())
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if table.shape[1] != len(head):
        raise ValueError(f"{path}: {table.shape[1]} columns, header names {len(head)}")
    return ({n: table[:, i] for i, (n, _) in enumerate(head)}, dict(head))
