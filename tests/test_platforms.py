"""The aarch64 Linux and x86-64 Windows binaries (scripts/cross.sh), checked
as built and run on their platforms, emulated in the Debian 13 folder
(scripts/debian13.sh): aarch64 under qemu-user, Windows under wine.

- what each binary exports (exactly the FMI 2.0 and 3.0 functions) and
  imports (aarch64: glibc 2.17 symbol versions at most; Windows: system DLLs
  only, so no MinGW runtime DLL to ship);
- the closed loop of scenario 5 (realizable_sign), of the paper's
  observer run (observer), and of observer_1ms_implicit and realistic_1ms,
  which lean on the elementary functions (fmi_layer::math, docs/libm.md),
  through the native master cosim-loop built for
  the platform, with the binaries as packed in dist/fmi3/: the record must
  equal, bit for bit, that of the x86-64 Linux binaries through the host's
  cosim-loop;
- the aarch64 FMI 2.0 FMUs (dist/aarch64-linux/) through fmpy, in an arm64
  Debian 13 folder with its own python3 (scripts/debian13-arm64.sh):
  scenario 5 over 0.1 s gives the x86-64 FMUs' record through the host's
  fmpy bit for bit;
- the C-ABI probes of tests/platforms/probe.c (wrong arguments, wrong call
  order, non-finite inputs, a short run), compiled for each platform: the
  same transcript everywhere.

Only as root, where build-fmu.sh builds those binaries; otherwise skipped."""

import json
import pathlib
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import zipfile

import numpy as np
import pytest

from conftest import (AARCH64_LINUX, CROSS, PACKED, PACKED3, PACKED_AARCH64, PLATFORMS, ROOT,
                      X86_64_LINUX, X86_64_WINDOWS)
from cosim import native, scenarios
from test_c_abi import FUNCTIONS

pytestmark = pytest.mark.skipif(not CROSS, reason="the other platforms are built as root only "
                                "(scripts/cross.sh); HYDRAULIC_SERVO_CROSS=0 or not root")

FOLDER = pathlib.Path("/var/cache/hydraulic-servo/debian13")
FMI2 = FUNCTIONS  # every FMI 2.0 function, as tests/test_c_abi.py lists them
RUNNER = {AARCH64_LINUX.triple: "qemu-aarch64 -L /usr/aarch64-linux-gnu", X86_64_WINDOWS.triple: "wine"}
IDS = sorted(PACKED3)


def folder() -> pathlib.Path:
    out = subprocess.run(["bash", str(ROOT / "scripts" / "debian13.sh")], capture_output=True,
                         text=True, timeout=1800)
    assert out.returncode == 0, out.stderr
    return pathlib.Path(out.stdout.strip())


@pytest.fixture(scope="module")
def run_dir():
    """A folder inside the Debian 13 folder, for the emulated runs."""
    root = folder()
    here = pathlib.Path(tempfile.mkdtemp(prefix="platforms-", dir=root / "build"))
    yield here
    shutil.rmtree(here, ignore_errors=True)


def inside(command: str, timeout=900) -> subprocess.CompletedProcess:
    """Runs a shell command inside the Debian 13 folder (bytes out)."""
    return subprocess.run(["bash", str(ROOT / "scripts" / "debian13.sh"), "run", command],
                          capture_output=True, timeout=timeout)


def fmi_exports(platform, path) -> set[str]:
    """The exported functions of one binary, from binutils' objdump."""
    if platform is X86_64_WINDOWS:
        text = subprocess.run(["objdump", "-p", str(path)], capture_output=True, text=True,
                              check=True).stdout
        table = text.split("[Ordinal/Name Pointer] Table", 1)[1].split("\n\n", 1)[0]
        return {m.group(1) for m in re.finditer(r"\]\s+(\S+)\s*$", table, re.M)}
    text = subprocess.run(["objdump", "-T", str(path)], capture_output=True, text=True,
                          check=True).stdout
    return {line.split()[-1] for line in text.splitlines()
            if re.search(r"\s(DF|DO)\s", line) and "*UND*" not in line}


@pytest.mark.parametrize("platform", PLATFORMS, ids=lambda p: p.triple)
@pytest.mark.parametrize("ident", IDS)
def test_each_binary_exports_exactly_the_fmi_functions(platform, ident):
    expected = {f"fmi2{f}" for f in FMI2}
    header3 = (ROOT / "include" / "hydraulic_servo_fmu3.h").read_text()
    expected |= set(re.findall(r"\b(fmi3[A-Z]\w*)\s*\(", header3))
    assert len(expected) == 119, sorted(expected)
    assert fmi_exports(platform, platform.binary(ident)) == expected


@pytest.mark.parametrize("ident", IDS)
def test_the_windows_dlls_import_only_system_dlls(ident):
    text = subprocess.run(["objdump", "-p", str(X86_64_WINDOWS.binary(ident))],
                          capture_output=True, text=True, check=True).stdout
    dlls = {d.lower() for d in re.findall(r"DLL Name: (\S+)", text)}
    system = {"kernel32.dll", "msvcrt.dll", "ntdll.dll", "bcryptprimitives.dll", "ws2_32.dll",
              "userenv.dll", "advapi32.dll"}
    assert dlls, text
    assert all(d in system or d.startswith("api-ms-win-core-") for d in dlls), dlls
    assert "libgcc_s_seh-1.dll" not in dlls and "libwinpthread-1.dll" not in dlls


@pytest.mark.parametrize("ident", IDS)
def test_the_aarch64_binaries_need_glibc_2_17_at_most(ident):
    text = subprocess.run(["objdump", "-T", str(AARCH64_LINUX.binary(ident))],
                          capture_output=True, text=True, check=True).stdout
    versions = {tuple(map(int, v.split("."))) for v in re.findall(r"GLIBC_(\d+\.\d+)", text)}
    assert versions and max(versions) <= (2, 17), sorted(versions)


def _fmi3_binary(platform, ident) -> bytes:
    """The binary of `platform` as packed in dist/fmi3/<ident>.fmu."""
    with zipfile.ZipFile(PACKED3[ident]) as z:
        return z.read(f"binaries/{platform.fmi3}/{ident}{platform.ext}")


def _record(stdout: bytes) -> tuple[dict, bytes]:
    line, _, body = stdout.partition(b"\n")
    return json.loads(line), body


@pytest.mark.parametrize("platform", [AARCH64_LINUX, X86_64_WINDOWS], ids=lambda p: p.triple)
# The last two lean on the elementary functions (the plant's step-size
# control at 1 ms; with realistic_1ms also the sensors' noise and the
# spool's transition): with glibc's libm in place of fmi_layer::math their
# records differ, by up to 1e-10 relative (docs/libm.md).
@pytest.mark.parametrize("name", ["realizable_sign", "observer", "observer_1ms_implicit",
                                  "realistic_1ms"])
def test_the_closed_loop_gives_the_x86_64_linux_record_bit_for_bit(platform, name, run_dir):
    (sc,) = scenarios.select(scenarios.load(), [name])
    cmd = native.command(sc, record=True)
    host = subprocess.run(cmd, capture_output=True, timeout=600)
    assert host.returncode == 0, host.stderr
    head, rec = _record(host.stdout)
    assert head["status"] == "ok" and len(rec) == head["samples"] * 8 * len(native.COLUMNS)

    here = run_dir / platform.fmi3
    here.mkdir(exist_ok=True)
    exe = "cosim-loop" + (".exe" if platform is X86_64_WINDOWS else "")
    shutil.copy(platform.dir / exe, here / exe)
    path = f"/build/{run_dir.name}/{platform.fmi3}"
    libs = {}
    for ident in ("HydraulicServo", "IntegralSMC"):
        (here / f"{ident}{platform.ext}").write_bytes(_fmi3_binary(platform, ident))
        libs[ident] = (f"Z:{path}/{ident}{platform.ext}".replace("/", "\\")
                       if platform is X86_64_WINDOWS else f"{path}/{ident}{platform.ext}")
    args = list(cmd)
    args[0] = f"{path}/{exe}"
    args[args.index("--plant") + 1] = libs["HydraulicServo"]
    args[args.index("--controller") + 1] = libs["IntegralSMC"]
    out = inside(f"{RUNNER[platform.triple]} {shlex.join(args)}")
    assert out.returncode == 0, out.stderr.decode(errors="replace")[-3000:]
    head2, rec2 = _record(out.stdout)
    assert head2["status"] == "ok", head2
    assert head2["samples"] == head["samples"]
    assert rec2 == rec, "the record differs from x86-64 Linux's"
    for key in ("plant_steps", "plant_rhs", "metrics"):
        assert head2[key] == head[key], key


DRIVER = ROOT / "tests" / "debian11" / "closed_loop.py"


def test_the_aarch64_fmi2_fmus_give_the_hosts_record_through_fmpy_on_arm64(tmp_path):
    from test_old_glibc import record, scenario_setup

    out = subprocess.run(["bash", str(ROOT / "scripts" / "debian13-arm64.sh")],
                         capture_output=True, text=True, timeout=3000)
    assert out.returncode == 0, out.stderr
    root = out.stdout.strip().splitlines()[-1]
    here = pathlib.Path(tempfile.mkdtemp(prefix="hydraulic-servo-", dir=pathlib.Path(root) / "tmp"))
    try:
        there = "/tmp/" + here.name
        for path in (PACKED_AARCH64["HydraulicServo"], PACKED_AARCH64["IntegralSMC"], DRIVER):
            shutil.copy(path, here)
        (here / "setup.json").write_text(json.dumps(scenario_setup(
            f"{there}/HydraulicServo.fmu", f"{there}/IntegralSMC.fmu")))
        chroot = shutil.which("chroot") or "/usr/sbin/chroot"
        arm = subprocess.run([chroot, root, "/opt/venv/bin/python", f"{there}/{DRIVER.name}",
                              f"{there}/setup.json"], capture_output=True, text=True,
                             env={"PATH": "/usr/bin:/bin", "LANG": "C.UTF-8", "HOME": "/root"},
                             timeout=900)
        assert arm.returncode == 0, f"the closed loop failed on arm64:\n{arm.stderr}"
    finally:
        shutil.rmtree(here, ignore_errors=True)
    (tmp_path / "setup.json").write_text(json.dumps(scenario_setup(
        str(PACKED["HydraulicServo"][1]), str(PACKED["IntegralSMC"][1]))))
    host = subprocess.run([sys.executable, str(DRIVER), str(tmp_path / "setup.json")],
                          capture_output=True, text=True, timeout=600)
    assert host.returncode == 0, host.stderr
    arm_info, arm_rec = record(arm.stdout)
    host_info, host_rec = record(host.stdout)
    assert arm_info["machine"] == "aarch64" and host_info["machine"] == "x86_64"
    assert arm_info["fmpy"] == "0.3.32", arm_info
    assert arm_rec.shape == host_rec.shape and np.isfinite(host_rec).all()
    assert 0.0 < host_rec[-1, 0] < 0.2  # y(0.1 s) on its way to y_ref
    assert arm_rec.tobytes() == host_rec.tobytes(), (
        f"max |diff| per column {np.abs(arm_rec - host_rec).max(axis=0)}")


PROBE = ROOT / "tests" / "platforms" / "probe.c"
COMPILE = {
    X86_64_LINUX.triple: "gcc",
    AARCH64_LINUX.triple: "aarch64-linux-gnu-gcc",
    X86_64_WINDOWS.triple: "x86_64-w64-mingw32-gcc",
}


def test_the_c_abi_probes_give_the_same_transcript_on_every_platform(run_dir):
    headers = pathlib.Path(__import__("fmpy").__file__).parent / "c-code"
    here = run_dir / "probe"
    here.mkdir(exist_ok=True)
    shutil.copy(PROBE, here / "probe.c")
    for h in ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"):
        shutil.copy(headers / h, here / h)
    transcripts = {}
    for platform in PLATFORMS:
        exe = f"probe-{platform.fmi3}" + (".exe" if platform is X86_64_WINDOWS else "")
        libs = []
        for ident in IDS:
            name = f"{platform.fmi3}-{ident}{platform.ext}"
            (here / name).write_bytes(_fmi3_binary(platform, ident))
            libs.append(f"./{name} '{native.fmu_file(PACKED[ident][1]).guid}'")
        libdl = "" if platform is X86_64_WINDOWS else "-ldl"
        runner = RUNNER.get(platform.triple, "")
        out = inside(f"cd {run_dir.name}/probe && {COMPILE[platform.triple]} -std=c99 -Wall -Werror "
                     f"-I. -o {exe} probe.c {libdl} && "
                     + " && ".join(f"{runner} ./{exe} {lib}" for lib in libs))
        assert out.returncode == 0, (platform.triple, out.stderr.decode(errors="replace")[-3000:])
        transcripts[platform.triple] = out.stdout.decode().replace("\r\n", "\n")
    host = transcripts[X86_64_LINUX.triple]
    # The probes ran, and each found what it looked for.
    assert host.count("ok ") >= 10 * len(IDS) and "FAIL" not in host, host
    for triple, text in transcripts.items():
        assert text == host, triple
