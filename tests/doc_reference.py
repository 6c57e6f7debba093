"""The reference results shipped in each FMU's documentation/reference/ (the
FMI Cross-Check's <id>_in.csv / <id>_ref.csv / <id>_ref.opt), and the replay
that makes and checks them: Co-Simulation with every parameter at its
default and the step StepSize; at each row's time t_k the inputs of the row
are set, the outputs read, then fmi2DoStep(t_k, StepSize).

scripts/doc-figures.py writes the files; tests/test_doc_reference.py replays
the packed FMU on its own _in.csv and compares with its _ref.csv.
"""

from __future__ import annotations

import csv
import io
import math

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def _slave(path, name):
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    return fmu, vr


def plant_inputs(dist):
    """u = 0.02 A · sin(2π · 5 Hz · t) on the 1 ms grid, d = 0.1 m/s, F_load = 0."""
    t = np.arange(501) * 1e-3
    return t, {"u": 0.02 * np.sin(2 * math.pi * 5 * t), "d": np.full(t.size, 0.1),
               "F_load": np.zeros(t.size)}


def controller_inputs(dist):
    """The closed loop with the plant FMU, both at their defaults but for the
    plant's spring kl = 150 000 N/m (1.2 × the controller's nominal) and
    d = 0.1 m/s: y_ref = 0.2 m, and the plant's y, v, P1, P2 at each t_k."""
    ref = REFERENCES["IntegralSMC"]
    h, n = ref["step"], round(ref["stop"] / ref["step"])
    plant, pv = _slave(dist / "HydraulicServo.fmu", "plant")
    ctrl, cv = _slave(dist / "IntegralSMC.fmu", "controller")
    for f, tol in ((plant, 1e-8), (ctrl, 1e-8)):
        f.setupExperiment(tolerance=tol, startTime=0.0)
        f.enterInitializationMode()
    plant.setReal([pv["kl"]], [150000.0])
    plant.setReal([pv["d"]], [0.1])
    for f in (plant, ctrl):
        f.exitInitializationMode()
    names = ref["inputs"]
    rec = {x: np.empty(n + 1) for x in names}
    for k in range(n + 1):
        y, v, p1, p2 = plant.getReal([pv["y"], pv["v"], pv["P1"], pv["P2"]])
        values = {"y_ref": 0.2, "y": y, "v": v, "P1": p1, "P2": p2}
        ctrl.setReal([cv[x] for x in names], [values[x] for x in names])
        for x in names:
            rec[x][k] = values[x]
        (u,) = ctrl.getReal([cv["u"]])
        plant.setReal([pv["u"]], [u])
        if k < n:
            plant.doStep(k * h, h)
            ctrl.doStep(k * h, h)
    for f in (plant, ctrl):
        f.terminate()
        f.freeInstance()
    return np.arange(n + 1) * h, rec


# Per FMU: where its files live, the inputs and outputs of the CSVs, the
# experiment, and RelTol: the tolerance given to fmi2SetupExperiment (the
# DefaultExperiment's). The comparison tolerance is CompareRelTol (below).
REFERENCES = {
    "HydraulicServo": {
        "crate": "fmu-plant", "inputs": ["u", "d", "F_load"],
        "outputs": ["y", "v", "P1", "P2", "F_hyd"],
        "step": 1e-3, "stop": 0.5, "rel_tol": 1e-8, "make_inputs": plant_inputs,
    },
    "IntegralSMC": {
        "crate": "fmu-controller", "inputs": ["y_ref", "y", "v", "P1", "P2"],
        "outputs": ["u", "sigma", "y_int", "y_hat", "v_hat", "E_hat"],
        "step": 1e-3, "stop": 0.5, "rel_tol": 1e-8, "make_inputs": controller_inputs,
    },
    "Dahlquist": {
        "crate": "fmu-dahlquist", "inputs": [], "outputs": ["x"],
        "step": 0.1, "stop": 5.0, "rel_tol": 1e-6, "make_inputs": None,
    },
}

# The comparison: a column passes when every |x - x_ref| <= CompareRelTol
# times the largest |x_ref| of that column (a tolerance relative to the
# column's range, so that a zero crossing does not need an absolute one).
COMPARE_REL_TOL = 1e-6


def read_csv(text: str) -> tuple[list[str], np.ndarray]:
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


def replay(path, ref, in_csv: str | None = None):
    """(t, {output: values}) of the FMU at `path` on the reference input
    (`in_csv`'s text, else the committed <id>_in.csv)."""
    import pathlib

    ident = pathlib.Path(path).stem
    if ref["inputs"]:
        if in_csv is None:
            root = pathlib.Path(__file__).resolve().parent.parent
            in_csv = (root / ref["crate"] / "documentation" / "reference" / f"{ident}_in.csv").read_text()
        head, data = read_csv(in_csv)
        if head != ["time", *ref["inputs"]]:
            raise ValueError(f"{ident}_in.csv: columns {head}")
        t = data[:, 0]
    else:
        data = None
        t = np.arange(round(ref["stop"] / ref["step"]) + 1) * ref["step"]
    fmu, vr = _slave(path, "reference")
    fmu.setupExperiment(tolerance=ref["rel_tol"], startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    h = ref["step"]
    out = {n: np.empty(t.size) for n in ref["outputs"]}
    for k in range(t.size):
        if data is not None:
            fmu.setReal([vr[n] for n in ref["inputs"]], list(data[k, 1:]))
        for n, x in zip(ref["outputs"], fmu.getReal([vr[n] for n in ref["outputs"]])):
            out[n][k] = x
        if k + 1 < t.size:
            fmu.doStep(t[k], h)
    fmu.terminate()
    fmu.freeInstance()
    return t, out
