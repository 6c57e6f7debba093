"""The installed `hydraulic-servo` command given a damaged, truncated or
incomplete FMU (through --dist or HYDRAULIC_SERVO_DIST): every subcommand
that reads one says in one line which file and what is wrong with it, exits
2 and writes nothing (`cosim.fmucheck`)."""

import os
import pathlib
import re
import shutil
import struct
import subprocess
import sys
import zipfile

import pytest

from conftest import CONTROLLER, PLANT

SCRIPT = pathlib.Path(sys.executable).with_name("hydraulic-servo")


def hs(args, cwd, env=None):
    full = {k: v for k, v in os.environ.items() if k != "HYDRAULIC_SERVO_DIST"}
    full.update(env or {})
    return subprocess.run([str(SCRIPT), *args], cwd=cwd, env=full, capture_output=True, text=True,
                          timeout=300)


def _rezip(src, dst, skip=lambda n: False, change=lambda data: data):
    with zipfile.ZipFile(src) as zi, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zo:
        for n in zi.namelist():
            if not skip(n):
                data = zi.read(n)
                zo.writestr(n, change(data) if n == "modelDescription.xml" else data)


def _truncated(src, dst):
    shutil.copy(src, dst)
    os.truncate(dst, 200_000)


def _flipped(src, dst):
    """One byte flipped in the middle of the linux64 binary's compressed bytes."""
    data = bytearray(pathlib.Path(src).read_bytes())
    with zipfile.ZipFile(src) as z:
        info = z.getinfo("binaries/linux64/HydraulicServo.so")
    # The local header: 30 bytes, then the name and the extra field.
    name_len, extra_len = struct.unpack_from("<HH", data, info.header_offset + 26)
    start = info.header_offset + 30 + name_len + extra_len
    data[start + info.compress_size // 2] ^= 0xFF
    pathlib.Path(dst).write_bytes(bytes(data))


DAMAGE = {  # kind -> (how the plant FMU is damaged, what the message says)
    "truncated": (_truncated, "not a zip archive, or a truncated one"),
    "flipped byte": (_flipped, "the archive is damaged: binaries/linux64/HydraulicServo.so does not read back"),
    "no model description": (lambda s, d: _rezip(s, d, skip=lambda n: n == "modelDescription.xml"),
                             "the archive holds no modelDescription.xml"),
    "model description cut": (lambda s, d: _rezip(s, d, change=lambda x: x[:len(x) // 2]),
                              "its modelDescription.xml does not parse"),
    "no binary": (lambda s, d: _rezip(s, d, skip=lambda n: n.endswith(".so")),
                  "no binary for this platform (binaries/linux64/HydraulicServo.so)"),
    "other GUID": (lambda s, d: _rezip(s, d, change=lambda x: re.sub(rb'guid="\{.', b'guid="{f', x, count=1)
                                       if b'guid="{f' not in x else re.sub(rb'guid="\{.', b'guid="{0', x, count=1)),
                   "does not match its binary's"),
}


@pytest.fixture(scope="module")
def damaged(tmp_path_factory):
    """kind -> a directory with that damaged plant FMU and a whole controller FMU."""
    base = tmp_path_factory.mktemp("damaged")
    out = {}
    for i, (kind, (make, _)) in enumerate(DAMAGE.items()):
        d = base / f"d{i}"
        d.mkdir()
        shutil.copy(CONTROLLER, d / CONTROLLER.name)
        make(PLANT, d / PLANT.name)
        out[kind] = d
    return out


def check_refused(out, fmu, needle, tmp_path):
    assert out.returncode == 2, (out.returncode, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    assert str(fmu) in lines[0] and needle in lines[0], lines[0]
    assert not (tmp_path / "res").exists()


@pytest.mark.parametrize("kind", DAMAGE)
def test_run_names_the_damaged_fmu_and_what_is_wrong(damaged, kind, tmp_path):
    out = hs(["run", "--scenario", "realizable_sign", "--quiet", "--out", "res", "--dist", str(damaged[kind])],
             tmp_path)
    check_refused(out, damaged[kind] / PLANT.name, DAMAGE[kind][1], tmp_path)


COMMANDS = {
    "sweep": ["sweep", "realizable_sign", "--vary", "plant.kl=1e5:2e5", "--samples", "2", "--quiet"],
    "linearize": ["linearize"],
    "ssp": ["ssp"],
    "limits": ["limits"],
}


@pytest.mark.parametrize("kind", ["truncated", "no binary", "other GUID"])
@pytest.mark.parametrize("cmd", COMMANDS)
def test_every_subcommand_refuses_a_damaged_fmu(damaged, kind, cmd, tmp_path):
    out = hs([*COMMANDS[cmd], "--out", "res"], tmp_path, env={"HYDRAULIC_SERVO_DIST": str(damaged[kind])})
    check_refused(out, damaged[kind] / PLANT.name, DAMAGE[kind][1], tmp_path)


def test_the_native_master_refuses_a_damaged_fmu(damaged):
    from cosim import fmucheck, native

    with pytest.raises(fmucheck.BadFMU, match="no binary for this platform"):
        native.fmu_file(damaged["no binary"] / PLANT.name)
