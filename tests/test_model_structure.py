"""ModelStructure against the FMUs' behaviour, through fmpy: every declared
dependency (Outputs and InitialUnknowns) is a real one, and none is missing.

Method: for several operating points (configurations), perturb each known
alone and record which unknowns change (bit for bit). The union over the
configurations must equal the declared dependencies exactly.
- InitialUnknowns: in Initialization Mode; knowns are the inputs and the
  parameters with initial="exact".
- Outputs: at a communication point after one step; knowns are the inputs.
Perturbations are x(1 + 1e-3), 10x and -x (0.01 and 1 for x = 0) for Reals,
every other item for Enumerations: large ones too, so that a Boolean output
(the controller's `saturated`) can flip.
"""

import math
import xml.etree.ElementTree as ET
import zipfile

import pytest

from conftest import FMUS


def declared(which):
    """{"Outputs" | "InitialUnknowns": {unknown: set(knowns)}} from the XML;
    a missing dependencies attribute fails (it would mean "everything")."""
    with zipfile.ZipFile(FMUS[which]) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    names = [v.get("name") for v in root.iter("ScalarVariable")]
    out = {}
    for section in ("Outputs", "InitialUnknowns"):
        out[section] = {}
        for u in root.find("ModelStructure").find(section):
            name = names[int(u.get("index")) - 1]
            deps = u.get("dependencies")
            assert deps is not None, f"{which} {section} {name}: no dependencies attribute"
            out[section][name] = {names[int(i) - 1] for i in deps.split()}
    return out


def perturbations(var, x):
    if var.type in ("Integer", "Enumeration") and var.declaredType is not None:
        return [i + 1 for i in range(len(var.declaredType.items)) if i + 1 != x]
    if var.type == "Boolean":
        return [not x]
    if x == 0:
        return [0.01, 1.0]
    return [x * (1 + 1e-3), 10 * x, -x]


INIT_ONLY = "init_only"


def same(a, b):
    return a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))


def observe(make, which, configs, section):
    """{unknown: set(knowns seen to change it)}, union over `configs`."""
    dec = declared(which)[section]
    seen = {n: set() for n in dec}
    for cfg in configs:
        if section == "Outputs" and cfg.get(INIT_ONLY):
            continue
        cfg = {n: v for n, v in cfg.items() if n != INIT_ONLY}
        c = make(which)
        md_vars = c.var
        if section == "InitialUnknowns":
            knowns = [n for n, v in md_vars.items()
                      if v.causality == "input" or v.initial == "exact"]
        else:
            knowns = [n for n, v in md_vars.items() if v.causality == "input"]
        c.slave.setupExperiment(startTime=0.0)
        c.slave.enterInitializationMode()
        fixed = {n: v for n, v in cfg.items() if not callable(v)}
        for n, v in fixed.items():
            c.set(n, v)
        if section == "Outputs":
            c.slave.exitInitializationMode()
            assert c.slave.fmi2DoStep(c.slave.component, 0.0, 1e-5, 1) == 0, c.text()
        # Values computed at the operating point (tunable ones, for Outputs).
        for n, f in cfg.items():
            if callable(f):
                c.set(n, f(c))
        read = lambda: {n: c.get(n) for n in dec}
        base = read()
        for k in knowns:
            x0 = c.get(k)
            for x1 in perturbations(md_vars[k], x0):
                c.set(k, x1)
                now = read()
                c.set(k, x0)
                seen.update({n: seen[n] | {k} for n in dec if not same(now[n], base[n])})
        assert read() == base or all(same(read()[n], base[n]) for n in dec)
    return seen


PLANT_CONFIGS = [
    {"u": 0.01},
    {"u": -0.01},
    # Pressures outside [Pr, Ps], where the two orifice models differ.
    {"u": 0.01, "P1_start": 3.5e7, "P2_start": 5e4},
    {"u": -0.01, "P1_start": 5e4, "P2_start": 3.5e7},
    # The rod starting just beyond the upper end stop, moving: the contact
    # force shows. Initialization refuses such a start, so this point serves
    # the InitialUnknowns only.
    {"u": 0.01, "y_start": 0.271, "v_start": 0.01, INIT_ONLY: True},
    # The same with a perturbation d: beyond a stop the chambers see the rod
    # speed v + d, so the pressure derivatives depend on the stops.
    {"u": 0.01, "y_start": 0.271, "v_start": 0.01, "d": 0.05, INIT_ONLY: True},
    {"u": -0.01, "y_start": -0.051, "v_start": -0.01, "d": -0.05, INIT_ONLY: True},
    # Low pressures with cavitation: the bulk modulus depends on the air.
    {"u": 0.01, "cavitation": True, "P1_start": 1e6, "P2_start": 2e5},
    # The servo valve's spool: the opening is the spool's, not u; beyond the
    # rated current the command is clamped (u_rated shows).
    {"u": 0.01, "valve_bandwidth": 100.0},
    {"u": -0.03, "valve_bandwidth": 100.0},
    # The sensors: noise (its seed shows) and the quantizer, off the origin.
    {"u": 0.01, "y_start": 0.1, "y_noise": 1e-6, "P_noise": 5e4, "y_resolution": 1e-6, "noise_seed": 3},
]

# Operating points away from saturation, so each gain shows: y_ref = 0.01 m
# keeps the P/PI command inside +-u_max; a wide sat boundary layer and a small
# tanh slope keep the sliding-mode command linear in sigma; v != 0 so that the
# velocity terms of sigma show, y != 0 so that kl does (at y = 0 its two
# terms in sigma cancel). And points at the limit (u_max or phi 1e-9
# relative on either side of the command; tanh(A*|sigma|) = tanh(10)), where
# the Boolean `saturated` flips.
def at_limit(name, ref, factor):
    return lambda c: abs(c.get(ref)) * factor


def tanh_slope(c):
    return 10.0 / abs(c.get("sigma"))


EDGES = (1 + 1e-9, 1 - 1e-9)

CONTROLLER_CONFIGS_ONE = [{"law": law, "y_ref": 0.01} for law in (1, 2, 3)] + [
    {"law": law, "y_ref": 0.01, "u_max": at_limit("u_max", "u", f)} for law in (1, 2, 3) for f in EDGES
] + [
    {"law": law, "feedback": fb, "y": 0.05, "v": 0.05, "v_hat_start": 0.05, **sw}
    for law in (4, 5)
    for fb in (1, 2)
    for sw in ({"switching": 1}, {"switching": 2, "A": 1e-9}, {"switching": 2, "A": tanh_slope},
               {"switching": 3, "phi": 1e9},
               *({"switching": 3, "phi": at_limit("phi", "sigma", f)} for f in EDGES))
]
# Each point with both discretizations of the sliding-mode laws (1 = explicit,
# 2 = implicit: its u also depends on the nominal hydraulics B, Ps, Pr, V0, k).
CONTROLLER_CONFIGS = [{**c, "discretization": d} for c in CONTROLLER_CONFIGS_ONE for d in (1, 2)] + [
    # The implicit law at its limit: y 1 um either side of y_ref keeps its
    # one-step command below u_max, in both valve directions, and u_max set
    # at |u| makes `saturated` flip with the nominal hydraulics.
    {"law": 5, "discretization": 2, "y": 0.2, "v": 0.0, "y_ref": 0.2 + dy,
     "u_max": at_limit("u_max", "u", f)}
    for dy in (1e-6, -1e-6) for f in EDGES
] + [
    # The same with the observer (E_hat_start at the nominal rest force
    # kl*y_ref keeps sigma small): its command also depends on the law's
    # horizon, observer_horizon, which `saturated` shows at the limit.
    {"law": 5, "discretization": 2, "feedback": 2, "y": 0.2, "y_ref": 0.2 + dy,
     "E_hat_start": 25000.0, "u_max": at_limit("u_max", "u", f)}
    for dy in (1e-6, -1e-6) for f in EDGES] + [
    # The implicit law with the nominal spool in its model: its command also
    # depends on the spool's bandwidth, damping and the law's valve horizon.
    {"law": 5, "discretization": 2, "feedback": fb, "y": 0.2, "y_ref": 0.2 + dy, "E_hat_start": 25000.0,
     "valve_bandwidth": 100.0, "y_filter": 1e-3, "u_max": at_limit("u_max", "u", f)}
    for fb in (1, 2) for dy in (1e-5, -1e-5) for f in EDGES
]


@pytest.mark.parametrize("section", ["InitialUnknowns", "Outputs"])
@pytest.mark.parametrize("which,configs", [("plant", PLANT_CONFIGS),
                                           ("controller", CONTROLLER_CONFIGS)],
                         ids=["plant", "controller"])
def test_declared_dependencies_are_exact(make, which, configs, section):
    seen = observe(make, which, configs, section)
    dec = declared(which)[section]
    wrong = {n: {"declared, not real": sorted(dec[n] - seen[n]),
                 "real, not declared": sorted(seen[n] - dec[n])}
             for n in dec if dec[n] != seen[n]}
    assert not wrong, wrong


def test_plant_states_at_initialization_depend_on_their_starts_not_on_u():
    dec = declared("plant")["InitialUnknowns"]
    for n in ("y", "v", "P1", "P2"):
        assert dec[n] == {f"{n}_start"}, (n, dec[n])
