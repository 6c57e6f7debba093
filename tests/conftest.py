"""Shared fixtures: the built FMUs, and FMU instances (`cosim.fmu.FMU`, the
project's one wrapper) whose log messages tests can check by their text."""

import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

import pytest
from fmpy.fmi1 import FMICallException  # noqa: F401  (re-exported for tests)

from cosim import fmu
from cosim.fmu import MESSAGES  # noqa: F401  (every instance's messages: name, status, category, text)

ROOT = pathlib.Path(__file__).resolve().parent.parent
DIST = ROOT / "dist"
PLANT = DIST / "HydraulicServo.fmu"
CONTROLLER = DIST / "IntegralSMC.fmu"
FMUS = {"plant": PLANT, "controller": CONTROLLER}
# The shipped binaries, as ./build-fmu.sh links them (zig, old glibc symbol
# versions) and packs them into dist/*.fmu; the host tools stay in target/release.
BINARIES = ROOT / "target" / "x86_64-unknown-linux-gnu" / "release"


def _model_list():
    """The workspace's model list as `fmu-pack list` prints it:
    (cdylib package, cdylib file, model identifier) per FMU."""
    pack = ROOT / "target" / "release" / "fmu-pack"
    if not pack.is_file():
        raise pytest.UsageError(f"missing {pack}: run ./build-fmu.sh first")
    out = subprocess.run([str(pack), "list"], capture_output=True, text=True, check=True,
                         timeout=60).stdout
    return [tuple(line.split()) for line in out.splitlines() if line.strip()]


# Every FMU the build packs: model identifier -> (cdylib package, dist/<id>.fmu).
PACKED = {ident: (package, DIST / f"{ident}.fmu") for package, _, ident in _model_list()}
# And its FMI 3.0 archive, dist/fmi3/<id>.fmu.
PACKED3 = {ident: DIST / "fmi3" / f"{ident}.fmu" for _, _, ident in _model_list()}
# And its shipped binary, the file in binaries/linux64/ of that .fmu.
SHIPPED = {ident: BINARIES / lib for _, lib, ident in _model_list()}


class Platform:
    """A platform of the binaries (model_description::platforms): its Rust
    target, the file of a model's binary, and its folders in the archives."""

    def __init__(self, triple, prefix, ext, fmi2, fmi2_dir, fmi3):
        self.triple, self.prefix, self.ext = triple, prefix, ext
        self.fmi2, self.fmi2_dir, self.fmi3 = fmi2, fmi2_dir, fmi3
        self.dir = ROOT / "target" / triple / "release"

    def binary(self, ident):
        """The built binary of model `ident`."""
        lib = next(lib for _, lib, i in _model_list() if i == ident)
        return self.dir / (self.prefix + lib.removeprefix("lib").removesuffix(".so") + self.ext)


X86_64_LINUX = Platform("x86_64-unknown-linux-gnu", "lib", ".so", "linux64", "", "x86_64-linux")
AARCH64_LINUX = Platform("aarch64-unknown-linux-gnu", "lib", ".so", "linux64", "aarch64-linux",
                         "aarch64-linux")
X86_64_WINDOWS = Platform("x86_64-pc-windows-gnu", "", ".dll", "win64", "", "x86_64-windows")
# What ./build-fmu.sh builds here: the other platforms too as root
# (scripts/cross.sh, in the Debian 13 folder), unless HYDRAULIC_SERVO_CROSS=0.
CROSS = os.geteuid() == 0 and os.environ.get("HYDRAULIC_SERVO_CROSS", "1") != "0"
PLATFORMS = [X86_64_LINUX] + ([AARCH64_LINUX, X86_64_WINDOWS] if CROSS else [])
# The exporter (cargo-fmu, built by ./build-fmu.sh), and its options that
# pack the binaries built here as build-fmu.sh does, without building.
CARGO_FMU = ROOT / "target" / "release" / "cargo-fmu"
PACK_BUILT = [a for p in PLATFORMS for a in ("--binaries", f"{p.triple}={p.dir}")]


def repack(package, out, keep, *extra, env=None):
    """`cargo fmu build` of one workspace model from the binaries built
    already, into `out` (and the kept copy into `keep`)."""
    cmd = [str(CARGO_FMU), "fmu", "build", "--manifest-path", str(ROOT / "Cargo.toml"),
           "--package", package, *(extra or PACK_BUILT), "--out", str(out), "--keep", str(keep)]
    return subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=900)
# The aarch64 FMI 2.0 archives, dist/aarch64-linux/<id>.fmu.
PACKED_AARCH64 = {ident: DIST / "aarch64-linux" / f"{ident}.fmu" for _, _, ident in _model_list()}


def assert_fmutool_check_passes(path):
    """fmutool's `-check` of the FMU at `path`: compliant with FMI 2.0, no
    semantic error, and no line of an error or a warning."""
    fmutool = pathlib.Path(sys.executable).parent / "fmutool"
    out = subprocess.run([str(fmutool), "-input", str(path), "-check"],
                         capture_output=True, text=True, timeout=120)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert "seems to be compliant with FMI-2.0" in text, text
    assert "No semantic error" in text, text
    assert not any(line.startswith(("ERROR", "WARNING")) for line in text.splitlines()), text


def pytest_configure(config):
    missing = [str(p) for p in FMUS.values() if not p.is_file()]
    missing += [str(p) for _, p in PACKED.values() if not p.is_file()]
    missing += [str(p) for p in PACKED3.values() if not p.is_file()]
    if CROSS:
        missing += [str(p) for p in PACKED_AARCH64.values() if not p.is_file()]
    if missing:
        raise pytest.UsageError(f"missing {missing}: run ./build-fmu.sh first")


def _callbacks():
    """The process's callbacks, registered anew with fmpy's logger proxy."""
    return fmu.callbacks()


class Captured(fmu.FMU):
    """An FMU instance for tests: a unique instance name (by which its
    messages are told apart), fmpy's exceptions as they are, and no
    fmi2Terminate before fmi2FreeInstance."""

    def __init__(self, path, instance_name="inst", guid=None, logging_on=False):
        super().__init__(path, instance_name, guid=guid, unique=True, raw_errors=True)
        self.logging_on = logging_on

    def instantiate(self):
        self._cb = _callbacks()
        return super().instantiate(logging_on=self.logging_on)

    def free(self):
        self.close(terminate=False)


@pytest.fixture
def make():
    """make(key_or_path, **kw) -> instantiated Captured; freed at teardown."""
    made = []

    def _make(which, instantiate=True, **kw):
        c = Captured(FMUS.get(which, which), **kw)
        made.append(c)
        return c.instantiate() if instantiate else c

    yield _make
    for c in made:
        c.free()


def drive_inputs(key, k):
    """Deterministic, physically sensible inputs for step k of a test run."""
    t = k * 1e-4
    if key == "plant":
        return {"u": 0.02 * math.sin(2 * math.pi * 5 * t), "d": 0.1}
    y = 0.2 * (1 - math.exp(-10 * t))
    return {
        "y": y,
        "v": 2.0 * math.exp(-10 * t) - 0.1,
        "P1": 15.05e6 + 1e6 * math.sin(30 * t),
        "P2": 15.05e6 - 1e6 * math.sin(30 * t),
    }


def real_outputs(c):
    return [v.name for v in c.md.modelVariables if v.causality == "output" and v.type == "Real"]


def run_steps(c, key, k0, k1, h=1e-4):
    """Steps k0..k1-1 with drive_inputs; returns the Real outputs after each step."""
    outs = real_outputs(c)
    vrs = [c.vr[n] for n in outs]
    rows = []
    for k in range(k0, k1):
        for name, value in drive_inputs(key, k).items():
            c.set(name, value)
        c.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        rows.append(tuple(c.slave.getReal(vrs)))
    return rows


@pytest.fixture(params=["plant", "controller"])
def key(request):
    return request.param


@pytest.fixture
def tmpdir_path():
    d = pathlib.Path(tempfile.mkdtemp())
    yield d
    shutil.rmtree(d, ignore_errors=True)
