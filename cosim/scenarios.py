"""Scenario loading: `scenarios.toml` entries merged over its [defaults]."""

from __future__ import annotations

import pathlib
import tomllib
from dataclasses import dataclass, field

DEFAULT_FILE = pathlib.Path(__file__).with_name("scenarios.toml")


@dataclass
class Scenario:
    """One closed-loop experiment: parameters for both FMUs and the master."""

    name: str
    title: str = ""
    figure: str = ""
    stop_time: float = 3.0
    step: float = 1e-5
    csv_every: int = 10
    y_ref: float = 0.2
    d: float = 0.0
    observer: bool = False
    plant: dict = field(default_factory=dict)
    controller: dict = field(default_factory=dict)
    paper: dict = field(default_factory=dict)
    likely_reason: str = ""
    compare: str = ""  # another scenario's name: draw <name>_vs_<compare>.png (y, u, sigma)

    @property
    def n_steps(self) -> int:
        """Number of communication steps; stop_time must be a multiple of step."""
        n = round(self.stop_time / self.step)
        if abs(n * self.step - self.stop_time) > 1e-9 * self.stop_time:
            raise ValueError(f"{self.name}: stop_time {self.stop_time} is not a multiple of step {self.step}")
        return n


def _merge(defaults: dict, entry: dict) -> dict:
    out = dict(defaults)
    for key, value in entry.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = {**out[key], **value}
        else:
            out[key] = value
    return out


def load(path: str | pathlib.Path = DEFAULT_FILE) -> list[Scenario]:
    """All scenarios of `path`, in file order, with defaults applied."""
    data = tomllib.loads(pathlib.Path(path).read_text())
    defaults = data.get("defaults", {})
    scenarios = [Scenario(**_merge(defaults, entry)) for entry in data.get("scenario", [])]
    names = [s.name for s in scenarios]
    if len(set(names)) != len(names):
        raise ValueError(f"{path}: duplicate scenario names in {names}")
    return scenarios


def select(scenarios: list[Scenario], names: list[str] | None) -> list[Scenario]:
    """The scenarios called `names` (all if None), or ValueError naming the unknown ones."""
    if not names:
        return scenarios
    by_name = {s.name: s for s in scenarios}
    unknown = [n for n in names if n not in by_name]
    if unknown:
        raise ValueError(f"unknown scenario(s) {unknown}; known: {list(by_name)}")
    return [by_name[n] for n in names]
