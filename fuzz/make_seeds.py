"""Writes the seed corpora of the Rust fuzz targets (fuzz/corpus/<target>/):
serialized FMU states of the shipped FMUs (dist/*.fmu, through fmpy) in each
state of their life cycles, and a few call programs. Run from the repository
root after ./build-fmu.sh: .venv/bin/python fuzz/make_seeds.py
The FMI 3.0 targets' seeds (calls3-*, instantiate3) are call programs and
arguments only, which need neither the FMUs nor fmpy:
python3 fuzz/make_seeds.py fmi3 writes just those.
"""

import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FMUS = {"plant": "HydraulicServo", "controller": "IntegralSMC", "dahlquist": "Dahlquist"}
HEADER = 8 + 4 + 8


def write(target, name, data):
    d = ROOT / "fuzz" / "corpus" / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(bytes(data))


def states(fmu, me):
    """Serialized states along the life cycle of one instance."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Model, FMU2Slave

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


# The FMI 3.0 functions in the order of fmi_host::shadow3::ALL_F3: a call
# program's op code is the position (mod 64); 63 is the next life-cycle call
# (Harness3::advance), with a step size tag.
F3 = """SetDebugLogging EnterInitializationMode ExitInitializationMode EnterEventMode
Terminate Reset GetFloat32 GetFloat64 GetInt8 GetUInt8 GetInt16 GetUInt16 GetInt32
GetUInt32 GetInt64 GetUInt64 GetBoolean GetString GetBinary GetClock SetFloat32
SetFloat64 SetInt8 SetUInt8 SetInt16 SetUInt16 SetInt32 SetUInt32 SetInt64 SetUInt64
SetBoolean SetString SetBinary SetClock GetNumberOfVariableDependencies GetFMUState
SetFMUState FreeFMUState SerializedFMUStateSize SerializeFMUState DeserializeFMUState
GetDirectionalDerivative GetAdjointDerivative EnterConfigurationMode
ExitConfigurationMode GetIntervalDecimal SetIntervalDecimal EvaluateDiscreteStates
UpdateDiscreteStates EnterContinuousTimeMode CompletedIntegratorStep SetTime
SetContinuousStates GetContinuousStateDerivatives GetEventIndicators
GetContinuousStates GetNominalsOfContinuousStates GetNumberOfEventIndicators
GetNumberOfContinuousStates EnterStepMode GetOutputDerivatives DoStep
ActivateModelPartition""".split()
assert len(F3) == 63
NEXT = 63


def op(name, *args):
    return [F3.index(name), *args]


def fmi3_seeds():
    """Call programs of calls3-* (byte 0: the interface, odd for Model
    Exchange) and arguments of instantiate3."""
    # Life cycles: init, exit, three steps (step size tags 2, 2, 4), the
    # outputs read (GetFloat64 of 3 references by position, nValues as
    # given), terminate, reset, and once more to a step.
    read = op("GetFloat64", 3, 0, 1, 2, 0)
    cs = [NEXT, 0, NEXT, 0, NEXT, 2, NEXT, 2, NEXT, 4] + read + op("Terminate") + read
    cs += [NEXT, 0, NEXT, 0, NEXT, 0, NEXT, 3]
    # Model Exchange: init, exit, Event Mode to Continuous-Time Mode, two
    # integrator steps, an event (update, back), the vectors, terminate.
    me = [NEXT, 0, NEXT, 0, NEXT, 0, NEXT, 2, NEXT, 2] + op("EnterEventMode")
    me += op("UpdateDiscreteStates", 0) + op("EnterContinuousTimeMode")
    me += op("GetContinuousStateDerivatives", 0) + op("GetEventIndicators", 0)
    me += op("GetNominalsOfContinuousStates", 0) + op("CompletedIntegratorStep", 1, 0)
    me += read + op("Terminate") + [NEXT, 0]
    # FMU states: saved after a step, serialized, restored, read back (as
    # written, and with a changed machine state behind a correct checksum),
    # freed.
    states = [NEXT, 0, NEXT, 0, NEXT, 2] + op("GetFMUState", 0) + [NEXT, 2]
    states += op("SerializeFMUState", 0) + op("SetFMUState", 0)
    states += op("DeserializeFMUState", 0, 0) + op("SetFMUState", 1) + [NEXT, 2]
    states += op("DeserializeFMUState", 0, 224, 6) + op("FreeFMUState", 0)
    # Derivatives and setters with odd arguments: NaN, a wrong nValues, the
    # time's reference (0xe0), an unknown one (0xf0 + u32).
    args = [NEXT, 0] + op("SetFloat64", 2, 0, 0xe0, 0xc2, 10, 11, 12)
    args += [NEXT, 0] + op("GetDirectionalDerivative", 1, 0, 1, 1, 0, 2, 0)
    args += op("GetAdjointDerivative", 1, 0, 1, 0xf0, 1, 2, 3, 0, 2, 0)
    args += op("SetInt64", 1, 0, 0, 7) + op("SetBoolean", 1, 0, 0, 0xc5)
    args += op("GetFloat64", 2, 0xe0, 0xf0, 9, 9, 9, 9, 0)
    for short in FMUS:
        target = f"calls3-{short}"
        write(target, "cs-life", [0] + cs)
        write(target, "cs-states", [0] + states)
        write(target, "cs-args", [0] + args)
        if short != "controller":
            write(target, "me-life", [1] + me)
            write(target, "me-states", [1] + states[:6] + [NEXT, 0] + states[6:])
    # instantiate3: flags (bits 0-2: 0-3 Co-Simulation, 4-6 Model Exchange,
    # 7 Scheduled Execution; 0x10 no logger; 0x20 requiredIntermediate-
    # Variables NULL), name (1, 1: the next 3 bytes), token and
    # resourcePath (0: the right one), visible, loggingOn, eventModeUsed,
    # earlyReturnAllowed, the count of required variables (0: none).
    name = [1, 1, *b"abc"]
    tail = [0, 1, 0, 0, 0]
    write("instantiate3", "valid-cs", [0] + name + [0, 0] + tail)
    write("instantiate3", "valid-me", [4] + name + [0, 0] + tail)
    write("instantiate3", "scheduled", [7] + name + [0, 0] + tail)
    write("instantiate3", "no-logger", [0x10] + name + [0, 0] + tail)
    write("instantiate3", "bad-token", [0] + name + [0x80, 2, *b"{x}!", 0] + tail)
    write("instantiate3", "null-name", [0, 0xff, 0, 0] + tail)
    write("instantiate3", "event-mode", [0] + name + [0, 0, 0, 1, 1, 0, 0])
    write("instantiate3", "required", [0] + name + [0, 0, 0, 1, 0, 0, 0xc0, 2] + [0] * 8)


def main():
    fmi3_seeds()
    if sys.argv[1:] == ["fmi3"]:
        return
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
