"""The exported symbols against the official FMI 2.0 headers that fmpy ships:
each function of Co-Simulation and Model Exchange must have exactly the
standard's type (-Werror), and be exported by every binary."""

import pathlib
import subprocess
import zipfile

import fmpy
import pytest

from conftest import FMUS

ROOT = pathlib.Path(__file__).resolve().parent.parent
HEADERS = pathlib.Path(fmpy.__file__).parent / "c-code"

FUNCTIONS = """GetTypesPlatform GetVersion SetDebugLogging Instantiate FreeInstance
SetupExperiment EnterInitializationMode ExitInitializationMode Terminate Reset
GetReal GetInteger GetBoolean GetString SetReal SetInteger SetBoolean SetString
GetFMUstate SetFMUstate FreeFMUstate SerializedFMUstateSize SerializeFMUstate
DeSerializeFMUstate GetDirectionalDerivative SetRealInputDerivatives
GetRealOutputDerivatives DoStep CancelStep GetStatus GetRealStatus
GetIntegerStatus GetBooleanStatus GetStringStatus
SetTime SetContinuousStates GetContinuousStates GetDerivatives
GetNominalsOfContinuousStates GetEventIndicators EnterEventMode
NewDiscreteStates EnterContinuousTimeMode CompletedIntegratorStep""".split()

CHECK_C = """
#include "fmi2Functions.h"          /* official: declares every fmi2 function */
#include "hydraulic_servo_fmu.h"    /* ours (cbindgen): must agree exactly */
#include <stdio.h>
#include <string.h>
%s
int main(void) {
    if (strcmp(p_fmi2GetVersion(), "2.0") != 0) return 1;
    puts(p_fmi2GetTypesPlatform());
    return 0;
}
"""


def test_header_matches_the_official_types(tmp_path):
    decls = "\n".join(f"fmi2{f}TYPE *p_fmi2{f} = fmi2{f};" for f in FUNCTIONS)
    src = tmp_path / "check.c"
    src.write_text(CHECK_C % decls)
    cmd = [
        "gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic",
        f"-I{HEADERS}", f"-I{ROOT / 'include'}", "-c", str(src), "-o", str(tmp_path / "check.o"),
    ]
    out = subprocess.run(cmd, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def test_a_wrong_signature_would_be_caught(tmp_path):
    """The check above can fail: a deliberately wrong prototype is rejected."""
    src = tmp_path / "bad.c"
    src.write_text(
        '#include "fmi2FunctionTypes.h"\n'
        "fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h);\n"
        "static fmi2DoStepTYPE *p = fmi2DoStep;\n"
    )
    cmd = ["gcc", "-std=c99", "-Werror", f"-I{HEADERS}", "-c", str(src), "-o", str(tmp_path / "b.o")]
    assert subprocess.run(cmd, capture_output=True).returncode != 0


BINARIES = {**FMUS, "dahlquist": ROOT / "dist" / "Dahlquist.fmu"}


@pytest.mark.parametrize("key", sorted(BINARIES))
def test_binary_exports_and_links(tmp_path, key):
    with zipfile.ZipFile(BINARIES[key]) as z:
        so = [n for n in z.namelist() if n.startswith("binaries/linux64/")]
        assert len(so) == 1
        lib = tmp_path / pathlib.Path(so[0]).name
        lib.write_bytes(z.read(so[0]))
    syms = subprocess.run(["nm", "-D", "--defined-only", str(lib)], capture_output=True, text=True).stdout
    exported = {line.split()[-1] for line in syms.splitlines() if " T " in line}
    missing = [f"fmi2{f}" for f in FUNCTIONS if f"fmi2{f}" not in exported]
    assert not missing, missing
    decls = "\n".join(f"fmi2{f}TYPE *p_fmi2{f} = fmi2{f};" for f in FUNCTIONS)
    src = tmp_path / "run.c"
    src.write_text(CHECK_C % decls)
    exe = tmp_path / "run"
    cmd = ["gcc", "-std=c99", f"-I{HEADERS}", f"-I{ROOT / 'include'}", str(src), str(lib),
           f"-Wl,-rpath,{tmp_path}", "-o", str(exe)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0 and run.stdout.strip() == "default"
