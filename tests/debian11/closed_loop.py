"""The closed loop of the two FMUs with fmpy's FMU2Slave alone (numpy and the
standard library otherwise), so that the same file runs under the host's
Python, under the Debian 11 folder's python3 (tests/test_old_glibc.py) and
under the arm64 Debian 13 folder's (tests/test_platforms.py).

    python closed_loop.py SETUP.json

SETUP.json: {"plant": FILE.fmu, "controller": FILE.fmu, "step": h, "steps": N,
"settings": {"plant": [[type, vr, value], ...], "controller": [...]},
"y_ref": value, "vrs": {"ctrl_in": [y_ref, y, v, P1, P2], "u": [u],
"plant_u": [u], "plant_out": [y, v, P1, P2]}}, the settings set in
initialization mode, in that order. The coupling is the
runner's Gauss-Seidel order: the controller gets y_k, then gives u_k to the
plant, then both step.

Prints one line of JSON: the C library (`glibc 2.31`), the machine
(`x86_64`, `aarch64`), the Python and fmpy versions, and the record (y, v, P1, P2, u at t_k = k*h, k = 0..N) as the
base64 of its little-endian float64 bytes.
"""

import base64
import json
import os
import platform
import sys
import tempfile

import fmpy
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def load(path, name, scratch):
    md = read_model_description(path)
    unzip = extract(path, unzipdir=os.path.join(scratch, name))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    return fmu


def init(fmu, settings, stop):
    fmu.setupExperiment(startTime=0.0, stopTime=stop)
    fmu.enterInitializationMode()
    for kind, vr, value in settings:
        if kind == "Real":
            fmu.setReal([vr], [float(value)])
        elif kind == "Boolean":
            fmu.setBoolean([vr], [bool(value)])
        else:  # Integer, Enumeration
            fmu.setInteger([vr], [int(value)])
    fmu.exitInitializationMode()


def main():
    with open(sys.argv[1]) as f:
        setup = json.load(f)
    h, n = setup["step"], setup["steps"]
    vrs = setup["vrs"]
    with tempfile.TemporaryDirectory() as scratch:
        plant = load(setup["plant"], "plant", scratch)
        ctrl = load(setup["controller"], "controller", scratch)
        init(plant, setup["settings"]["plant"], n * h)
        init(ctrl, setup["settings"]["controller"], n * h)
        rec = np.empty((n + 1, 5))
        y_ref = setup["y_ref"]
        out = plant.getReal(vrs["plant_out"])
        for k in range(n + 1):
            ctrl.setReal(vrs["ctrl_in"], [y_ref] + list(out))
            u = ctrl.getReal(vrs["u"])[0]
            rec[k] = list(out) + [u]
            if k == n:
                break
            plant.setReal(vrs["plant_u"], [u])
            plant.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            ctrl.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            out = plant.getReal(vrs["plant_out"])
        for fmu in (ctrl, plant):
            fmu.terminate()
            fmu.freeInstance()
    print(json.dumps({
        "glibc": os.confstr("CS_GNU_LIBC_VERSION"),
        "machine": platform.machine(),
        "python": platform.python_version(),
        "fmpy": fmpy.__version__,
        "record": base64.b64encode(rec.astype("<f8").tobytes()).decode(),
    }))


if __name__ == "__main__":
    main()
