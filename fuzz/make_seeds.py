"""Writes the seed corpora of the Rust fuzz targets (fuzz/corpus/<target>/):
serialized FMU states of the shipped FMUs (dist/*.fmu, through fmpy) in each
state of their life cycles, and a few call programs. Run from the repository
root after ./build-fmu.sh: .venv/bin/python fuzz/make_seeds.py
"""

import shutil
import sys
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave

ROOT = Path(__file__).resolve().parent.parent
FMUS = {"plant": "HydraulicServo", "controller": "IntegralSMC", "dahlquist": "Dahlquist"}
HEADER = 8 + 4 + 8


def write(target, name, data):
    d = ROOT / "fuzz" / "corpus" / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(bytes(data))


def states(fmu, me):
    """Serialized states along the life cycle of one instance."""
    md = read_model_description(fmu)
    unzipped = extract(fmu)
    cls = FMU2Model if me else FMU2Slave
    kind = md.modelExchange if me else md.coSimulation
    if kind is None:
        return md, []
    f = cls(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=kind.modelIdentifier,
            instanceName="seed")
    f.instantiate()
    out = []

    def save(label):
        s = f.getFMUstate()
        out.append((label, bytes(f.serializeFMUstate(s))))
        f.freeFMUstate(s)

    save("instantiated")
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    save("init")
    f.exitInitializationMode()
    if me:
        save("event")
        f.newDiscreteStates()
        f.enterContinuousTimeMode()
        save("continuous")
        f.setTime(1e-3)
        save("continuous-later")
    else:
        save("step0")
        t = 0.0
        for h in (1e-3, 1e-3, 1e-2):
            f.doStep(t, h)
            t += h
        save("steps")
        f.terminate()
        save("terminated")
    f.freeInstance()
    shutil.rmtree(unzipped, ignore_errors=True)
    return md, out


def main():
    for short, ident in FMUS.items():
        fmu = str(ROOT / "dist" / f"{ident}.fmu")
        for me in (False, True):
            md, blobs = states(fmu, me)
            guid = md.guid.encode()
            for label, b in blobs:
                tag = f"{'me' if me else 'cs'}-{label}"
                # Mode 0 (raw bytes) and mode 2 (the body after the header and
                # the GUID: the harness puts both back, with the checksum).
                write(f"state-{short}", f"raw-{tag}", bytes([0x81 if me else 0x00]) + b)
                write(f"state-{short}", f"body-{tag}",
                      bytes([0x83 if me else 0x02]) + b[HEADER + 8 + len(guid):])
        # Call programs: byte 0 picks the interface (odd: Model Exchange),
        # then op codes (40: the next life-cycle call, with a step size tag).
        life = [40, 0, 40, 0, 40, 2, 40, 2, 40, 2, 6, 0, 14, 0, 18, 0, 19, 0, 15, 0, 40, 3, 40, 3]
        write(f"calls-{short}", "cs-life", [0] + life)
        write(f"calls-{short}", "me-life", [1] + life)
        write(f"calls-{short}", "cs-states", [0, 40, 0, 40, 0, 14, 0, 40, 1, 14, 0, 15, 0, 16, 1, 17, 1])
    # fmi2Instantiate: flags, name, GUID (own), resourceLocation (own),
    # visible, loggingOn.
    write("instantiate", "valid-cs", [1, 0, 2, ord("a"), ord("b"), 0, 0, 0, 1])
    write("instantiate", "valid-me", [0, 0, 2, ord("a"), ord("b"), 0, 0, 0, 1])
    write("instantiate", "bad-guid", [1, 0, 2, ord("a"), ord("b"), 0x80, 3, 1, 2, 3, 4, 5, 6, 7, 0, 0, 0])
    write("instantiate", "bad-uri", [1, 0, 2, ord("a"), ord("b"), 0, 0x80, 4] + list(b"file://%zz%") + [0, 0])


if __name__ == "__main__":
    sys.exit(main())
