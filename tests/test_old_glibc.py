"""The shipped binaries load on older Linux.

1. Every binary in dist/*.fmu imports glibc symbol versions up to
   GLIBC_2.17 only (`objdump -p`, its "Version References"), and is the file
   the C-ABI tests load (target/x86_64-unknown-linux-gnu/release/).
2. In a Debian 11 folder (glibc 2.31, its own python3 3.9 and fmpy 0.3.21;
   scripts/debian11.sh builds it once), scenario 5 for 0.1 s through fmpy
   gives the host's record bit for bit, and the example FMU the host's x(1 s);
   the same example FMU with its binary linked the ordinary way on this host
   (cargo build, the host's glibc) does not load there.

Part 2 needs root (debootstrap, chroot). As another user it is skipped,
saying so; under CI (CI=true) it fails instead, so that CI cannot pass it
by skipping.
"""

import base64
import dataclasses
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description

from conftest import CONTROLLER, DIST, PACKED, PLANT, ROOT, SHIPPED
from cosim import scenarios
from cosim.fmu import enum_value

BASELINE = (2, 17)  # manylinux2014's glibc; build-fmu.sh links against it
DEBIAN11_GLIBC = "glibc 2.31"
DRIVER = ROOT / "tests" / "debian11" / "closed_loop.py"
SCENARIO = "realizable_sign"  # scenario 5
STOP = 0.1  # s


def glibc_versions(path):
    """The GLIBC_x.y versions `path` requires (objdump -p), as tuples."""
    out = subprocess.run(["objdump", "-p", str(path)], capture_output=True, text=True,
                         check=True, timeout=60).stdout
    refs = out.partition("Version References:")[2]
    assert refs, f"{path}: objdump -p shows no version references:\n{out}"
    names = re.findall(r"\s0x[0-9a-f]+ 0x[0-9a-f]+ \d+ (\S+)", refs)
    assert names, f"{path}: no versions parsed from:\n{refs}"
    assert "GLIBC_PRIVATE" not in names, path
    return {tuple(int(p) for p in n[len("GLIBC_"):].split("."))
            for n in names if n.startswith("GLIBC_")}


def dotted(v):
    return ".".join(map(str, v))


@pytest.mark.parametrize("ident", sorted(PACKED))
def test_shipped_binary_needs_at_most_glibc_2_17(ident, tmp_path):
    with zipfile.ZipFile(PACKED[ident][1]) as z:
        data = z.read(f"binaries/linux64/{ident}.so")
    assert data == SHIPPED[ident].read_bytes(), \
        f"dist/{ident}.fmu does not hold {SHIPPED[ident]}: run ./build-fmu.sh"
    so = tmp_path / f"{ident}.so"
    so.write_bytes(data)
    needs = glibc_versions(so)
    assert needs, f"{ident}.so requires no glibc version at all?"
    newest = max(needs)
    assert newest <= BASELINE, (f"{ident}.so requires GLIBC_{dotted(newest)}, above the "
                                f"GLIBC_{dotted(BASELINE)} baseline: {sorted(map(dotted, needs))}")


def test_the_reader_sees_a_host_linked_binary_above_the_baseline():
    # target/release/cosim-loop is linked the ordinary way against this
    # host's glibc: the reader must find what that pulls in.
    host = tuple(int(p) for p in os.confstr("CS_GNU_LIBC_VERSION").split()[1].split("."))
    if host < (2, 34):
        pytest.skip(f"this host's glibc {dotted(host)} is too old for a host link to show it")
    needs = glibc_versions(ROOT / "target" / "release" / "cosim-loop")
    assert max(needs) > BASELINE, sorted(map(dotted, needs))


# -- Debian 11 ---------------------------------------------------------------

def _unavailable(reason):
    msg = f"NOT RUN: the Debian 11 load test needs {reason}"
    if os.environ.get("CI"):
        pytest.fail(msg + " (CI=true: it must run)")
    pytest.skip(msg)


@pytest.fixture(scope="module")
def debian11():
    """The Debian 11 root folder (scripts/debian11.sh, cached)."""
    if os.geteuid() != 0:
        _unavailable("root (debootstrap, chroot); run the tests as root")
    out = subprocess.run(["bash", str(ROOT / "scripts" / "debian11.sh")], capture_output=True,
                         text=True, timeout=1800)
    assert out.returncode == 0, f"scripts/debian11.sh failed:\n{out.stderr}"
    return out.stdout.strip().splitlines()[-1]


@pytest.fixture
def inside(debian11):
    """A scratch folder inside the Debian 11 folder: (path here, path there)."""
    here = tempfile.mkdtemp(prefix="hydraulic-servo-", dir=os.path.join(debian11, "tmp"))
    try:
        yield here, "/tmp/" + os.path.basename(here)
    finally:
        shutil.rmtree(here, ignore_errors=True)


def in_debian11(root, argv, timeout=600):
    env = {"PATH": "/usr/bin:/bin", "LANG": "C.UTF-8", "HOME": "/root"}
    chroot = shutil.which("chroot") or "/usr/sbin/chroot"
    return subprocess.run([chroot, root, *argv], capture_output=True, text=True, env=env,
                          timeout=timeout)


def scenario_setup(plant, controller):
    """closed_loop.py's SETUP for scenario 5 over STOP seconds, as the
    runner sets it up (cosim/scenarios.toml, its defaults merged)."""
    sc = next(s for s in scenarios.load() if s.name == SCENARIO)
    sc = dataclasses.replace(sc, stop_time=STOP)
    settings = {}
    vrs = {}
    for role, path, values in [("plant", PLANT, {**sc.plant, "d": sc.d}),
                               ("controller", CONTROLLER, {**sc.controller, "y_ref": sc.y_ref})]:
        var = {v.name: v for v in read_model_description(str(path)).modelVariables}
        rows = []
        for name, value in values.items():
            v = var[name]
            if v.type == "Enumeration" and isinstance(value, str):
                value = enum_value(v, value)
            rows.append([v.type, v.valueReference, value])
        settings[role] = rows
        vrs[role] = {n: v.valueReference for n, v in var.items()}
    p, c = vrs["plant"], vrs["controller"]
    return {"plant": plant, "controller": controller, "step": sc.step, "steps": sc.n_steps,
            "y_ref": sc.y_ref, "settings": settings,
            "vrs": {"ctrl_in": [c[n] for n in ["y_ref", "y", "v", "P1", "P2"]], "u": [c["u"]],
                    "plant_u": [p["u"]], "plant_out": [p[n] for n in ["y", "v", "P1", "P2"]]}}


def record(stdout):
    info = json.loads(stdout.strip().splitlines()[-1])
    rec = np.frombuffer(base64.b64decode(info["record"]), dtype="<f8").reshape(-1, 5)
    return info, rec


def test_scenario_5_in_debian_11_gives_the_hosts_record_bit_for_bit(debian11, inside, tmp_path):
    here, there = inside
    for path in (PLANT, CONTROLLER, DRIVER):
        shutil.copy(path, here)
    with open(os.path.join(here, "setup.json"), "w") as f:
        json.dump(scenario_setup(f"{there}/{PLANT.name}", f"{there}/{CONTROLLER.name}"), f)
    old = in_debian11(debian11, ["/opt/venv/bin/python", f"{there}/{DRIVER.name}",
                                 f"{there}/setup.json"])
    assert old.returncode == 0, f"the closed loop failed in Debian 11:\n{old.stderr}"
    (tmp_path / "setup.json").write_text(json.dumps(scenario_setup(str(PLANT), str(CONTROLLER))))
    new = subprocess.run([sys.executable, str(DRIVER), str(tmp_path / "setup.json")],
                         capture_output=True, text=True, timeout=600)
    assert new.returncode == 0, new.stderr

    old_info, old_rec = record(old.stdout)
    host_info, host_rec = record(new.stdout)
    assert old_info["glibc"] == DEBIAN11_GLIBC, old_info
    assert old_info["python"].startswith("3.9."), old_info
    assert old_info["fmpy"] == "0.3.21", old_info
    assert host_info["glibc"] != DEBIAN11_GLIBC, host_info
    n = round(STOP / 1e-5)
    assert host_rec.shape == old_rec.shape == (n + 1, 5)
    assert np.isfinite(host_rec).all()
    assert 0.0 < host_rec[-1, 0] < 0.2  # y(0.1 s) on its way to y_ref
    same = host_rec.tobytes() == old_rec.tobytes()
    if not same:
        k = int(np.argmax((host_rec != old_rec).any(axis=1)))
        pytest.fail(f"Debian 11 ({old_info}) and the host ({host_info}) differ from step {k} "
                    f"on: max |diff| per column {np.abs(host_rec - old_rec).max(axis=0)}")


# x(1 s) of the example FMU in 100 Co-Simulation steps, through FMU2Slave
# alone (simulate_fmu's defaults differ between fmpy 0.3.21 and 0.3.32).
DAHLQUIST_RUN = """
import sys, tempfile
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
md = read_model_description(sys.argv[1])
x = next(v.valueReference for v in md.modelVariables if v.name == "x")
with tempfile.TemporaryDirectory() as unzip:
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(sys.argv[1], unzipdir=unzip),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="dahlquist")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0, stopTime=1.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    for k in range(100):
        fmu.doStep(currentCommunicationPoint=k * 0.01, communicationStepSize=0.01)
    print(float(fmu.getReal([x])[0]).hex())
    fmu.terminate()
    fmu.freeInstance()
"""


@pytest.fixture(scope="module")
def host_linked_dahlquist(tmp_path_factory):
    """dist/Dahlquist.fmu with its binary linked the ordinary way: cargo
    build against this host's glibc (a target dir of its own, so that the
    shipped binaries stay as build-fmu.sh made them)."""
    ident = "Dahlquist"
    package = PACKED[ident][0]
    target = ROOT / "target" / "host-linked"
    out = subprocess.run(["cargo", "build", "--release", "--quiet", "-p", package,
                          "--target-dir", str(target)], cwd=ROOT, capture_output=True, text=True,
                         timeout=1200)
    assert out.returncode == 0, out.stderr
    so = (target / "release" / SHIPPED[ident].name).read_bytes()
    fmu = tmp_path_factory.mktemp("host-linked") / f"{ident}.fmu"
    with zipfile.ZipFile(DIST / f"{ident}.fmu") as src, zipfile.ZipFile(fmu, "w") as dst:
        for info in src.infolist():
            data = so if info.filename == f"binaries/linux64/{ident}.so" else src.read(info)
            dst.writestr(info, data)
    return fmu


def test_example_fmu_in_debian_11_shipped_loads_host_linked_does_not(debian11, inside,
                                                                      host_linked_dahlquist):
    here, there = inside
    shipped = DIST / "Dahlquist.fmu"
    os.mkdir(os.path.join(here, "host-linked"))
    shutil.copy(shipped, here)
    shutil.copy(host_linked_dahlquist, os.path.join(here, "host-linked"))
    host = subprocess.run([sys.executable, "-c", DAHLQUIST_RUN, str(shipped)], capture_output=True,
                          text=True, timeout=300)
    assert host.returncode == 0, host.stderr
    host_linked_here = subprocess.run([sys.executable, "-c", DAHLQUIST_RUN,
                                       str(host_linked_dahlquist)], capture_output=True, text=True,
                                      timeout=300)
    assert host_linked_here.returncode == 0, host_linked_here.stderr
    # Same code, other linker: the same bits on this host.
    assert host_linked_here.stdout == host.stdout

    old = in_debian11(debian11, ["/opt/venv/bin/python", "-c", DAHLQUIST_RUN,
                                 f"{there}/Dahlquist.fmu"])
    assert old.returncode == 0, f"the shipped Dahlquist.fmu failed in Debian 11:\n{old.stderr}"
    assert old.stdout == host.stdout, (old.stdout, host.stdout)

    refused = in_debian11(debian11, ["/opt/venv/bin/python", "-c", DAHLQUIST_RUN,
                                     f"{there}/host-linked/Dahlquist.fmu"])
    assert refused.returncode != 0, refused.stdout
    # e.g. "libc.so.6: version `GLIBC_2.33' not found"
    assert re.search(r"version .GLIBC_2\.(3[2-9]|[4-9]\d)' not found", refused.stderr), \
        refused.stderr[-2000:]
