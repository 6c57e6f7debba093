"""`cargo fmu build --target ...` for the three platforms, as a user of a
model crate runs it: in the Debian 13 folder (scripts/debian13.sh), with its
Rust 1.85.1 (the workspace's oldest) and its cross tools, cargo-fmu is
built, `cargo-fmu new` scaffolds the mass-spring-damper crate, whose own
`cargo test` passes, and `cargo-fmu build` exports it for
x86_64-unknown-linux-gnu and aarch64-unknown-linux-gnu, then for
x86_64-pc-windows-gnu, then packs the three binaries together
(tests/cargo_fmu/build_targets.sh). Then, outside:

- `cargo fmu check` passes the three archives, and each holds its
  platforms' binaries, of the right machine; the Windows DLL imports system
  DLLs only;
- each binary, run on its platform, follows the exact solution of the free
  damped oscillator (the model's defaults) within 1e-9 at 10 ms
  communication steps, as tests/test_cargo_fmu.py asks of the host build:
  the x86-64 Linux ones through the host's fmpy, the aarch64 ones through
  fmpy in the arm64 Debian 13 folder (scripts/debian13-arm64.sh, qemu-user),
  the Windows DLL through a C master (tests/cargo_fmu/msd_cs.c) compiled by
  mingw-w64 and run under wine.

About 55 s with the folder's cargo caches warm, about 5 min cold (costs in
docs/platforms.md). Only as root, where the Debian folders can be built;
otherwise skipped."""

import fcntl
import json
import math
import pathlib
import re
import shutil
import subprocess
import tempfile
import xml.etree.ElementTree as ET
import zipfile

import pytest
from fmpy import simulate_fmu

from conftest import CARGO_FMU, CROSS, ROOT

pytestmark = pytest.mark.skipif(not CROSS, reason="the Debian 13 folders with the cross tools, "
                                "qemu-user and wine are built as root only; "
                                "HYDRAULIC_SERVO_CROSS=0 or not root")

HERE = ROOT / "tests" / "cargo_fmu"
DEBIAN13 = ROOT / "scripts" / "debian13.sh"
# Where build_targets.sh leaves the FMUs, inside the folder.
OUT = "build/cargo-fmu-targets/out"
ARCHIVES = {"fmi2": "Msd.fmu", "fmi2-aarch64": "aarch64-linux/Msd.fmu", "fmi3": "fmi3/Msd.fmu"}
STOP, STEP = 5.0, 0.01
# ELF e_machine, PE machine.
X86_64, AARCH64, AMD64 = 0x3E, 0xB7, 0x8664


def exact_x(t, m=1.0, c=0.4, k=4.0, x0=0.1, v0=0.0):
    """The free under-damped oscillator, analytically."""
    w0 = math.sqrt(k / m)
    z = c / (2 * math.sqrt(k * m))
    wd = w0 * math.sqrt(1 - z * z)
    return math.exp(-z * w0 * t) * (x0 * math.cos(wd * t) + (v0 + z * w0 * x0) / wd * math.sin(wd * t))


def max_error(times, xs):
    assert len(times) == len(xs) == round(STOP / STEP) + 1, len(times)
    assert math.isclose(times[-1], STOP), times[-1]
    return max(abs(x - exact_x(t)) for t, x in zip(times, xs))


def debian13(*args, timeout=1800):
    return subprocess.run(["bash", str(DEBIAN13), *args], capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def folder():
    out = debian13()
    assert out.returncode == 0, out.stderr
    return pathlib.Path(out.stdout.strip())


@pytest.fixture(scope="module")
def fmus(folder, tmp_path_factory):
    """The three archives of build_targets.sh, copied out of the folder."""
    # The folder's /build/src is this checkout's until the lock is let go
    # (scripts/cross.sh takes the same lock).
    with open(folder / ".build.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        out = debian13("sync")
        assert out.returncode == 0, out.stderr
        out = debian13("run", "sh /build/src/tests/cargo_fmu/build_targets.sh")
        assert out.returncode == 0, out.stderr[-5000:]
        here = tmp_path_factory.mktemp("cargo-fmu-targets")
        for name in ARCHIVES.values():
            (here / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(folder / OUT / name, here / name)
    return {key: here / name for key, name in ARCHIVES.items()}


def test_cargo_fmu_check_passes_the_three_archives(fmus):
    out = subprocess.run([str(CARGO_FMU), "fmu", "check", *map(str, fmus.values())],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.count(": ok") == 3, out.stdout


def machine(data: bytes) -> int:
    if data[:4] == b"\x7fELF":
        return int.from_bytes(data[18:20], "little")
    assert data[:2] == b"MZ", data[:4]
    pe = int.from_bytes(data[0x3C:0x40], "little")
    assert data[pe:pe + 4] == b"PE\0\0"
    return int.from_bytes(data[pe + 4:pe + 6], "little")


def binaries(path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as z:
        return {n: z.read(n) for n in z.namelist() if n.startswith("binaries/")}


def test_each_archive_holds_its_platforms_binaries_built_by_rust_1_85(fmus):
    fmi2, fmi2_arm, fmi3 = (binaries(fmus[k]) for k in ARCHIVES)
    assert {n: machine(b) for n, b in fmi2.items()} == {
        "binaries/linux64/Msd.so": X86_64, "binaries/win64/Msd.dll": AMD64}
    assert {n: machine(b) for n, b in fmi2_arm.items()} == {"binaries/linux64/Msd.so": AARCH64}
    assert {n: machine(b) for n, b in fmi3.items()} == {
        "binaries/x86_64-linux/Msd.so": X86_64, "binaries/aarch64-linux/Msd.so": AARCH64,
        "binaries/x86_64-windows/Msd.dll": AMD64}
    # The same three files in both versions' archives.
    assert fmi3["binaries/x86_64-linux/Msd.so"] == fmi2["binaries/linux64/Msd.so"]
    assert fmi3["binaries/aarch64-linux/Msd.so"] == fmi2_arm["binaries/linux64/Msd.so"]
    assert fmi3["binaries/x86_64-windows/Msd.dll"] == fmi2["binaries/win64/Msd.dll"]
    with zipfile.ZipFile(fmus["fmi3"]) as z:
        built = z.read("documentation/binaries.md").decode()
    for triple in ("x86_64-unknown-linux-gnu", "aarch64-unknown-linux-gnu", "x86_64-pc-windows-gnu"):
        assert f"target: {triple}\ncompiler: rustc 1.85.1" in built, built


def test_the_windows_dll_imports_only_system_dlls(fmus, tmp_path):
    """No MinGW runtime DLL to ship beside it (libgcc is linked statically)."""
    dll = tmp_path / "Msd.dll"
    dll.write_bytes(binaries(fmus["fmi2"])["binaries/win64/Msd.dll"])
    text = subprocess.run(["objdump", "-p", str(dll)], capture_output=True, text=True,
                          check=True).stdout
    dlls = {d.lower() for d in re.findall(r"DLL Name: (\S+)", text)}
    system = {"kernel32.dll", "msvcrt.dll", "ntdll.dll", "bcryptprimitives.dll", "ws2_32.dll",
              "userenv.dll", "advapi32.dll"}
    assert "kernel32.dll" in dlls, text
    assert all(d in system or d.startswith("api-ms-win-core-") for d in dlls), dlls


@pytest.mark.parametrize("key", ["fmi2", "fmi3"])
def test_the_x86_64_linux_binaries_follow_the_exact_solution(fmus, key):
    r = simulate_fmu(str(fmus[key]), fmi_type="CoSimulation", stop_time=STOP, output_interval=STEP)
    err = max_error(r["time"], r["x"])
    print(f"x86_64 Linux, {key}: max |x - exact| = {err:.3g}")
    assert err < 1e-9, err


def test_the_aarch64_binaries_follow_the_exact_solution_through_fmpy_on_arm64(fmus):
    out = subprocess.run(["bash", str(ROOT / "scripts" / "debian13-arm64.sh")],
                         capture_output=True, text=True, timeout=3000)
    assert out.returncode == 0, out.stderr
    root = pathlib.Path(out.stdout.strip().splitlines()[-1])
    here = pathlib.Path(tempfile.mkdtemp(prefix="cargo-fmu-targets-", dir=root / "tmp"))
    try:
        there = "/tmp/" + here.name
        shutil.copy(HERE / "simulate.py", here)
        shutil.copy(fmus["fmi2-aarch64"], here / "Msd2.fmu")
        shutil.copy(fmus["fmi3"], here / "Msd3.fmu")
        chroot = shutil.which("chroot") or "/usr/sbin/chroot"
        arm = subprocess.run([chroot, str(root), "/opt/venv/bin/python", f"{there}/simulate.py",
                              f"{there}/Msd2.fmu", f"{there}/Msd3.fmu"], capture_output=True,
                             text=True, env={"PATH": "/usr/bin:/bin", "LANG": "C.UTF-8",
                                             "HOME": "/root"}, timeout=900)
    finally:
        shutil.rmtree(here, ignore_errors=True)
    assert arm.returncode == 0, f"fmpy failed on arm64:\n{arm.stderr}"
    # The last line: fmpy prints a note of its own before it (its logger
    # proxy is an x86-64 library).
    result = json.loads(arm.stdout.strip().splitlines()[-1])
    assert result["machine"] == "aarch64", result["machine"]
    for version in ("2", "3"):
        run = result["runs"][f"{there}/Msd{version}.fmu"]
        err = max_error(run["time"], run["x"])
        print(f"aarch64 Linux (fmpy {result['fmpy']}), FMI {version}.0: max |x - exact| = {err:.3g}")
        assert err < 1e-9, (version, err)


def test_the_windows_dll_follows_the_exact_solution_under_wine(fmus, folder):
    headers = pathlib.Path(__import__("fmpy").__file__).parent / "c-code"
    with zipfile.ZipFile(fmus["fmi2"]) as z:
        dll = z.read("binaries/win64/Msd.dll")
        md = ET.fromstring(z.read("modelDescription.xml"))
    guid = md.get("guid")
    vr = next(v.get("valueReference") for v in md.iter("ScalarVariable") if v.get("name") == "x")
    here = pathlib.Path(tempfile.mkdtemp(prefix="cargo-fmu-targets-", dir=folder / "build"))
    try:
        shutil.copy(HERE / "msd_cs.c", here)
        for h in ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"):
            shutil.copy(headers / h, here / h)
        (here / "Msd.dll").write_bytes(dll)
        out = debian13("run", f"cd {here.name} && x86_64-w64-mingw32-gcc -std=c99 -Wall -Werror "
                       f"-I. -o msd_cs.exe msd_cs.c && "
                       f"wine ./msd_cs.exe 'Z:\\build\\{here.name}\\Msd.dll' '{guid}' {vr} {STOP} {STEP}",
                       timeout=600)
    finally:
        shutil.rmtree(here, ignore_errors=True)
    assert out.returncode == 0, out.stderr[-3000:]
    rows = [line.split() for line in out.stdout.replace("\r\n", "\n").splitlines() if line.strip()]
    times = [float.fromhex(t) for t, _ in rows]
    xs = [float.fromhex(x) for _, x in rows]
    err = max_error(times, xs)
    print(f"x86-64 Windows (wine), FMI 2.0: max |x - exact| = {err:.3g}, "
          f"x(5 s) = {xs[-1]!r} vs {exact_x(STOP)!r}")
    assert err < 1e-9, err
    assert abs(xs[-1] - exact_x(STOP)) < 1e-9
