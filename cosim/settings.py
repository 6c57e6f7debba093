"""Values given on the command line (`--set NAME=VALUE`, `--step H`),
checked and converted by the declared type of the FMU variable they set,
before anything runs.

A name is `plant.NAME` or `controller.NAME`, or a bare `NAME` that only one
of the two FMUs can set; `step` and `stop_time` are the master's. Settable are
the parameters and the inputs that no connection overwrites; outputs,
calculated parameters, locals and connected inputs are refused, with the
closest settable names. Values: Real a finite number within the declared
range, Integer an integer, Boolean true/false/1/0, Enumeration an item name
or its number.
"""

from __future__ import annotations

import difflib
import math

from fmpy import read_model_description

from . import scenarios
from .fmu import enum_value

# Inputs that the closed loop connects: what the master writes over a value
# set on them.
_EVERY_STEP = "which overwrites it every communication step"
CONNECTED = {"plant": {"u": f"connected to the controller's u, {_EVERY_STEP}"},
             "controller": {n: f"connected to the plant's {n}, {_EVERY_STEP}"
                            for n in ("y", "v", "P1", "P2")}}
# The inputs that the trim of `linearize` sets itself.
TRIMMED = {"plant": {n: "that the trim sets (u = u0, d = 0, F_load = 0)" for n in ("u", "d", "F_load")}}
MASTER = {"step": "communication step h [s]", "stop_time": "stop time [s]"}
BOOLEAN = {"true": True, "false": False, "1": True, "0": False}


class BadSetting(ValueError):
    """A --set that names nothing settable, or a value its variable does not take."""


def variables(fmus: dict, components) -> dict:
    """component -> {name: fmpy ScalarVariable} from each FMU's modelDescription."""
    return {c: {v.name: v for v in read_model_description(str(fmus[c])).modelVariables}
            for c in components}


def settable(comp: str, vars_: dict, connected: dict) -> dict:
    """The variables of `comp` a user may set: parameters, and inputs that
    are not in `connected` (component -> {input: what sets it})."""
    skip = connected.get(comp, {})
    return {n: v for n, v in vars_.items()
            if v.causality == "parameter" or (v.causality == "input" and n not in skip)}


def _why_not(comp: str, name: str, var, connected: dict) -> str:
    if var is None:
        return f"the {comp} FMU has no variable {name!r}"
    if var.causality == "input":
        return f"{comp}.{name} is an input {connected[comp][name]}"
    kind = {"calculatedParameter": "a calculated parameter", "local": "a local variable"}.get(
        var.causality, f"an {var.causality}")
    return f"{comp}.{name} is {kind} of the {comp} FMU, not settable"


def closest(word: str, names) -> str:
    """"; did you mean ...?" with the settable names (COMPONENT.NAME) closest
    to `word` by their NAME: difflib's, then those that start with it."""
    bare = word.rpartition(".")[2]
    by_name = {}
    for n in names:
        by_name.setdefault(n.rpartition(".")[2], []).append(n)
    near = difflib.get_close_matches(bare, list(by_name), n=3, cutoff=0.6)
    near += [n for n in by_name if n.startswith(bare) and n not in near]
    hits = [full for n in near[:3] for full in by_name[n]]
    return f"; did you mean {' or '.join(hits)}?" if hits else ""


def resolve(key: str, allowed: dict, connected: dict) -> tuple[str, str]:
    """(component, name) of `key`; `allowed` is {component: (its settable
    variables, all its variables)}."""
    comp, dot, name = key.rpartition(".")
    if dot:
        if comp not in allowed:
            raise BadSetting(f"{key!r}: expected NAME or COMPONENT.NAME with COMPONENT one of "
                             f"{', '.join(allowed)}")
        ok, every = allowed[comp]
        if name not in ok:
            names = [f"{comp}.{n}" for n in ok]
            raise BadSetting(_why_not(comp, name, every.get(name), connected) + closest(key, names))
        return comp, name
    names = [f"{c}.{n}" for c, (ok, _) in allowed.items() for n in ok]
    hits = [c for c, (ok, _) in allowed.items() if name in ok]
    if len(hits) == 1:
        return hits[0], name
    if hits:
        raise BadSetting(f"{name!r} is a variable of both FMUs: write "
                         f"{' or '.join(f'{c}.{name}' for c in hits)}")
    for c, (_, every) in allowed.items():
        if name in every:
            raise BadSetting(_why_not(c, name, every[name], connected) + closest(name, names))
    raise BadSetting(f"no FMU has a settable variable {name!r}" + closest(name, names))


def _number(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise BadSetting("not a number") from None
    if not math.isfinite(x):
        raise BadSetting("not finite")
    return x


def accepted(var) -> str:
    """What `var` takes, in words."""
    if var.type == "Boolean":
        return "true, false, 1 or 0"
    if var.type == "Enumeration":
        items = var.declaredType.items
        return ", ".join(f"{it.name} ({enum_value(var, it.name)})" for it in items)
    if var.type == "Integer":
        return "an integer"
    lo, hi = getattr(var, "min", None), getattr(var, "max", None)
    if lo is None and hi is None:
        return "a finite number"
    return f"a finite number in [{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}]"


def convert(var, text: str):
    """`text` as a value of `var`'s declared type: bool, int, float, an
    Enumeration item's name, or the string; BadSetting otherwise."""
    t = text.strip()
    if var.type == "Boolean":
        if t.lower() not in BOOLEAN:
            raise BadSetting("not a Boolean")
        return BOOLEAN[t.lower()]
    if var.type == "Enumeration":
        names = [it.name for it in var.declaredType.items]
        if t in names:
            return t
        by_value = {enum_value(var, n): n for n in names}
        try:
            return by_value[int(t)]
        except (ValueError, KeyError):
            raise BadSetting("no such item") from None
    if var.type == "Integer":
        try:
            return int(t)
        except ValueError:
            raise BadSetting("not an integer") from None
    if var.type == "Real":
        x = _number(t)
        lo, hi = getattr(var, "min", None), getattr(var, "max", None)
        if (lo is not None and x < float(lo)) or (hi is not None and x > float(hi)):
            raise BadSetting("outside the declared range")
        return x
    return text


def split(text: str) -> tuple[str, str]:
    """("controller.lambda", "60") from "controller.lambda=60"."""
    key, eq, value = text.partition("=")
    key, value = key.strip(), value.strip()
    if not eq or not key or not value:
        raise BadSetting(f"--set {text!r}: expected NAME=VALUE or COMPONENT.NAME=VALUE")
    return key, value


def master_value(key: str, text: str) -> float:
    try:
        x = _number(text)
    except BadSetting as e:
        raise BadSetting(f"--set {key}={text}: {key} ({MASTER[key]}) takes a finite number "
                         f"> 0, and {text!r} is {e}") from None
    if x <= 0:
        raise BadSetting(f"--set {key}={text}: {key} ({MASTER[key]}) must be > 0")
    return x


def parse(texts: list[str], fmus: dict, components=("plant", "controller"), master=True,
          connected: dict = CONNECTED) -> tuple[dict, dict]:
    """(values, given): values {"plant.NAME"/"step": typed value} and given
    {the same keys: the text as given}, in command-line order; BadSetting
    naming the variable, its type and the accepted values. `connected` are
    the inputs that cannot be set (component -> {input: what sets it})."""
    every = variables(fmus, components)
    allowed = {c: (settable(c, every[c], connected), every[c]) for c in components}
    values, given = {}, {}
    for text in texts:
        key, raw = split(text)
        if master and key in MASTER:
            values[key], given[key] = master_value(key, raw), raw
            continue
        try:
            comp, name = resolve(key, allowed, connected)
        except BadSetting as e:
            raise BadSetting(f"--set {text}: {e}") from None
        var = every[comp][name]
        try:
            value = convert(var, raw)
        except BadSetting as e:
            kind = var.type + (f" {var.declaredType.name}" if var.type == "Enumeration" else "")
            raise BadSetting(f"--set {text}: {comp}.{name} is {kind}; {raw!r} is {e}; "
                             f"accepted: {accepted(var)}") from None
        values[f"{comp}.{name}"], given[f"{comp}.{name}"] = value, raw
    return values, given


def _text(value) -> str:
    """A scenario file's value as the command line would give it."""
    return str(value).lower() if isinstance(value, bool) else str(value)


def check_tables(sc, fmus: dict):
    """BadSetting unless every entry of the scenario's plant and controller
    tables names a settable variable and has a value of its type."""
    every = variables(fmus, ("plant", "controller"))
    for comp in ("plant", "controller"):
        allowed = {comp: (settable(comp, every[comp], CONNECTED), every[comp])}
        for name, value in getattr(sc, comp).items():
            try:
                resolve(f"{comp}.{name}", allowed, CONNECTED)
            except BadSetting as e:
                raise BadSetting(f"scenario {sc.name!r}: {e}") from None
            var = every[comp][name]
            try:
                convert(var, _text(value))
            except BadSetting as e:
                raise BadSetting(f"scenario {sc.name!r}: {comp}.{name} is {var.type}; {value!r} is {e}; "
                                 f"accepted: {accepted(var)}") from None


# The controller parameters that only some laws read (cosim.scenarios).
# lambda is left out: every law computes the output sigma with it.
LAW_PARAMETERS = {k: v for k, v in scenarios.LAW_PARAMETERS.items() if k != "lambda"}


def item(sc, name: str, every: dict) -> str:
    """The item name of the controller's Enumeration `name` in scenario
    `sc`: its table's value (item name or number), else the FMU's start."""
    var = every["controller"][name]
    value = sc.controller.get(name, var.start)
    names = [it.name for it in var.declaredType.items]
    if isinstance(value, str) and value in names:
        return value
    by_value = {enum_value(var, n): n for n in names}
    try:
        return by_value.get(int(value), str(value))
    except (TypeError, ValueError):
        return str(value)


def unread(sc, keys, fmus: dict) -> list[tuple[str, str, str]]:
    """(key, context, readers) for each controller parameter among `keys`
    ("controller.NAME") that the control law of scenario `sc` does not read,
    e.g. ("controller.k0", "law = ISMC", "law = P, PI, PI_antiwindup")."""
    every = variables(fmus, ("controller",))
    out = []
    for key in keys:
        comp, _, name = key.partition(".")
        if comp != "controller" or name not in LAW_PARAMETERS:
            continue
        laws, needs = LAW_PARAMETERS[name]
        law = item(sc, "law", every)
        readers = f"law = {', '.join(laws)}" + (f" with {needs[0]} = {needs[1]}" if needs else "")
        if law not in laws:
            out.append((key, f"law = {law}", readers))
        elif needs and item(sc, needs[0], every) != needs[1]:
            out.append((key, f"law = {law}, {needs[0]} = {item(sc, needs[0], every)}", readers))
    return out


def unread_notes(chosen, given: dict, fmus: dict, option: str = "--set") -> list[str]:
    """One line per --set (or `option`) parameter that the law of some chosen
    scenario does not read, naming those scenarios and the laws that do read
    it; the runs go on."""
    by_key: dict = {}
    for sc in chosen:
        for key, context, readers in unread(sc, given, fmus):
            by_key.setdefault(key, ([], readers))[0].append(f"{sc.name} ({context})")
    lines = []
    for key, (where, readers) in by_key.items():
        name = key.partition(".")[2]
        many = len(where) > 1
        lines.append(f"note: {option} {key}={given[key]}: scenario{'s' if many else ''} {', '.join(where)} "
                     f"{'do' if many else 'does'} not read {name} (read only by {readers}); "
                     f"{'they run' if many else 'it runs'}, unchanged by it")
    return lines
