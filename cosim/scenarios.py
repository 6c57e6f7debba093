"""Scenario loading: `scenarios.toml` entries merged over its [defaults]."""

from __future__ import annotations

import dataclasses
import math
import pathlib
import re
from dataclasses import dataclass, field

try:
    import tomllib
except ImportError:  # Python < 3.11: the same parser as the package tomli
    import tomli as tomllib

DEFAULT_FILE = pathlib.Path(__file__).with_name("scenarios.toml")
# More communication steps than any run could take (a year at 1e-5 s is 3e12).
MAX_STEPS = 1e13

# The value types of a scenario's keys (the dataclass below), as the file
# must give them.
_NUMBERS = ("stop_time", "step", "y_ref", "d")
_TEXTS = ("name", "title", "figure", "likely_reason", "compare")
_TABLES = ("plant", "controller", "paper")
# A scenario's name is the stem of its result files.
_NAME = re.compile(r"[\w+=-][\w.+=-]*")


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
    # Wire the plant's sensors (y_meas, P1_meas, P2_meas) to the controller's
    # y, P1, P2 instead of the true y, P1, P2; v stays the plant's v (there is
    # no velocity sensor; the observer ignores v anyway).
    measured: bool = False
    plant: dict = field(default_factory=dict)
    controller: dict = field(default_factory=dict)
    paper: dict = field(default_factory=dict)
    likely_reason: str = ""
    compare: str = ""  # another scenario's name: draw <name>_vs_<compare>.png (y, u, sigma)
    # Set on the command line: "COMPONENT.NAME" or "step" -> the value's text as given.
    overrides: dict = field(default_factory=dict)
    command: str = ""  # the command line that ran it

    @property
    def stem(self) -> str:
        """File stem of this run's CSV and figures: the name, and each override."""
        return self.name + (f"+{overrides_slug(self.overrides)}" if self.overrides else "")

    @property
    def label(self) -> str:
        """The title with the paper's figure; for an overridden run, the name
        and the law's settings as they ran (`effective`), with the overrides,
        as the file's title may state values that the overrides replaced."""
        if self.overrides:
            return f"{self.name}: {self.effective}, with {overrides_text(self.overrides)}"
        return self.title + (f" (paper {self.figure})" if self.figure else "")

    @property
    def effective(self) -> str:
        """"law = ISMC_realizable, lambda = 60, switching = sat, ..., h = 0.001 s":
        the controller table's law and the parameters that law reads, and the
        step, with the values this run uses."""
        c = self.controller
        law = c.get("law")
        parts = [f"law = {law}"] if law is not None else []
        for key in LAW_KEYS:
            if key not in c:
                continue
            laws, needs = LAW_PARAMETERS.get(key, (None, None))
            if law is not None and laws is not None and law not in laws:
                continue
            if needs and c.get(needs[0], needs[1]) != needs[1]:
                continue
            parts.append(f"{key} = {_value_text(c[key])}")
        return ", ".join(parts + [f"h = {self.step:g} s"])

    @property
    def compared(self) -> bool:
        """Whether it is compared with the paper: only as the scenario file has it."""
        return bool(self.paper) and not self.overrides

    @property
    def n_steps(self) -> int:
        """Number of communication steps; stop_time must be a multiple of step."""
        ratio = self.stop_time / self.step
        if not (math.isfinite(ratio) and 1 <= ratio <= MAX_STEPS):
            raise ValueError(f"{self.name}: stop_time {self.stop_time} / step {self.step} is not a "
                             f"step count from 1 to {MAX_STEPS:.0e}")
        n = round(ratio)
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


def _check_types(values: dict) -> str:
    """Why the merged keys of one scenario do not have the types of
    `Scenario`, or "" if they do (numbers finite, step and stop_time > 0,
    csv_every an integer >= 1)."""
    for k, v in values.items():
        if k in _NUMBERS and (isinstance(v, bool) or not isinstance(v, (int, float))
                              or not math.isfinite(v)):
            return f"{k} = {v!r} is not a finite number"
        if k in _TEXTS and not isinstance(v, str):
            return f"{k} = {v!r} is not a string"
        if k == "name" and not _NAME.fullmatch(v):
            return (f"name = {v!r}: a name is a file name part of results (letters, digits, "
                    f"_ . + = -, not starting with a dot)")
        if k in _TABLES and not isinstance(v, dict):
            return f"{k} = {v!r} is not a table"
        if k == "observer" and not isinstance(v, bool):
            return f"observer = {v!r} is not true or false"
        if k == "csv_every" and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
            return f"csv_every = {v!r} is not an integer >= 1"
        if k in ("step", "stop_time") and v <= 0:
            return f"{k} = {v!r} is not > 0"
    return ""


def load(path: str | pathlib.Path = DEFAULT_FILE) -> list[Scenario]:
    """All scenarios of `path`, in file order, with defaults applied;
    ValueError (or OSError) naming what is wrong with the file."""
    data = tomllib.loads(pathlib.Path(path).read_text())
    defaults = data.get("defaults", {})
    entries = data.get("scenario", [])
    if not isinstance(defaults, dict):
        raise ValueError(f"{path}: [defaults] must be a table")
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise ValueError(f"{path}: scenarios must be tables [[scenario]]")
    keys = {f.name for f in dataclasses.fields(Scenario)} - {"overrides", "command"}
    scenarios = []
    for entry in entries:
        merged = _merge(defaults, entry)
        unknown = sorted(set(merged) - keys)
        if unknown or "name" not in entry:
            raise ValueError(f"{path}: scenario {entry.get('name', '(no name)')!r}: "
                             + (f"unknown key(s) {unknown}; known: {sorted(keys)}" if unknown
                                else "no name"))
        why = _check_types(merged)
        if why:
            raise ValueError(f"{path}: scenario {entry['name']!r}: {why}")
        scenarios.append(Scenario(**merged))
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


def overrides_text(overrides: dict) -> str:
    """"controller.lambda = 60, step = 0.001" from {"controller.lambda": "60", "step": "0.001"}."""
    return ", ".join(f"{k} = {v}" for k, v in overrides.items())


def overrides_slug(overrides: dict) -> str:
    """A directory or file name part naming the overrides."""
    return re.sub(r"[^\w.=+-]", "_", "+".join(f"{k}={v}" for k, v in overrides.items()))


# The controller parameters that only some laws read: parameter -> (the laws
# that read it, and the other parameter's item it also needs, or None). As
# the controller FMU computes u (fmu-controller/src/laws.rs): the P laws read
# k0 and ki, the sliding-mode laws their switching function, discretization
# and the switching function's own A or phi.
SLIDING = ("ISMC", "ISMC_realizable")
LAW_PARAMETERS = {
    "k0": (("P", "PI", "PI_antiwindup"), None),
    "ki": (("PI", "PI_antiwindup"), None),
    "antiwindup": (("PI_antiwindup",), None),
    "Tt": (("PI_antiwindup",), ("antiwindup", "back_calculation")),
    "lambda": (SLIDING, None),
    "switching": (SLIDING, None),
    "A": (SLIDING, ("switching", "tanh")),
    "phi": (SLIDING, ("switching", "sat")),
    "discretization": (SLIDING, None),
}
# The controller settings a title of an overridden run shows, in this order.
LAW_KEYS = ("k0", "ki", "antiwindup", "Tt", "lambda", "switching", "A", "phi", "discretization",
            "feedback", "y_hat_start")


def _value_text(value) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)


COMPONENTS = ("plant", "controller")
# Variables that are the master's constant sources rather than FMU settings.
MASTER_SOURCES = {"plant.d": "d", "controller.y_ref": "y_ref"}


def split_key(key: str) -> tuple[str, str]:
    """("plant", "kl") from "plant.kl"; ValueError for another component."""
    comp, dot, name = key.partition(".")
    if not dot or comp not in COMPONENTS or not name:
        raise ValueError(f"{key!r}: expected plant.NAME or controller.NAME")
    return comp, name


def parse_assignment(text: str) -> tuple[str, float | str]:
    """("plant.kl", 150000.0) from "plant.kl=150000"; a value that is not a
    number stays a string (an Enumeration item name)."""
    key, eq, value = text.partition("=")
    if not eq or not value:
        raise ValueError(f"{text!r}: expected COMPONENT.NAME=VALUE")
    split_key(key)
    try:
        return key, float(value)
    except ValueError:
        return key, value


def override(sc: Scenario, values: dict) -> Scenario:
    """A copy of `sc` with each "COMPONENT.NAME" of `values` set on top of its
    tables; plant.d and controller.y_ref set the master's sources d and y_ref,
    "step" and "stop_time" the master's own."""
    plant, controller = dict(sc.plant), dict(sc.controller)
    fields = {}
    for key, value in values.items():
        if key in ("step", "stop_time"):
            fields[key] = float(value)
            continue
        comp, name = split_key(key)
        if key in MASTER_SOURCES:
            fields[MASTER_SOURCES[key]] = float(value)
        else:
            (plant if comp == "plant" else controller)[name] = value
    return dataclasses.replace(sc, plant=plant, controller=controller, **fields)
