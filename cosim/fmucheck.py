"""The one check of an `.fmu` file that every entry point of the runner makes
before it runs anything (`run`, `sweep`, `ssp`, `limits`, `linearize`, and
the native master `cosim.native`): a damaged, truncated or incomplete FMU is
refused with one line naming the file and what is wrong with it, instead of
a traceback from deep inside zipfile, fmpy or ctypes.

In order: the file is there; it is a zip archive whose members read back
with their CRCs (a truncated or damaged copy is not); it holds
`modelDescription.xml`, which parses; it holds the binary of each interface
it declares for this platform; and that binary instantiates with the model
description's GUID (FMI 3.0: instantiation token). The FMUs compute their
GUID from their variable table, so a binary and a model description from
different builds do not agree; the binary refuses to instantiate, and the
check says so. The result is cached per process while the file is unchanged.
"""

from __future__ import annotations

import functools
import pathlib
import re
import zipfile
import zlib

import fmpy
from fmpy import read_model_description

from .fmu import FMU, CosimError

REBUILD = "rebuild it (./build-fmu.sh)"
FMPY_FMI3 = (0, 3, 24)  # the oldest fmpy that reads these FMUs' FMI 3.0 model descriptions


class BadFMU(CosimError, ValueError):
    """An FMU file that cannot be used: its one-line message says why."""


def binary_dir(fmi3: bool) -> str:
    """The archive folder of this platform's binaries."""
    return f"binaries/{fmpy.platform_tuple if fmi3 else fmpy.platform}"


def check(path, role: str | None = None) -> None:
    """BadFMU unless the FMU at `path` is whole and its binary for this platform
    instantiates with its GUID; `role` ("plant", "controller") names it."""
    p = pathlib.Path(path).expanduser().resolve()
    if not p.is_file():
        raise BadFMU(f"{p} is missing; build it (./build-fmu.sh), or give its directory with --dist "
                     "or $HYDRAULIC_SERVO_DIST")
    st = p.stat()
    _check(str(p), st.st_mtime_ns, st.st_size, role or "")


def check_all(fmus: dict, roles=None) -> None:
    """`check` of each FMU of `fmus` (role -> path) in `roles` (default: all)."""
    for role in roles or fmus:
        check(fmus[role], role)


@functools.lru_cache(maxsize=32)
def _check(path: str, mtime_ns: int, size: int, role: str) -> None:
    what = f"{role} FMU {path}" if role else f"FMU {path}"
    try:
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
            try:
                damaged = z.testzip()
            except (zipfile.BadZipFile, zlib.error, EOFError, OSError, NotImplementedError) as e:
                damaged = f"a member ({e})"
    except (zipfile.BadZipFile, OSError) as e:
        raise BadFMU(f"{what}: not a zip archive, or a truncated one ({e}); {REBUILD}") from None
    if damaged:
        raise BadFMU(f"{what}: the archive is damaged: {damaged} does not read back; {REBUILD}")
    if "modelDescription.xml" not in names:
        raise BadFMU(f"{what}: the archive holds no modelDescription.xml; {REBUILD}")
    try:
        md = read_model_description(path)
    except Exception as e:  # noqa: BLE001  (lxml's, fmpy's: any of them means it does not parse)
        first = (str(e).strip().splitlines() or [type(e).__name__])[0]
        if _fmi3_too_new(path):
            oldest = ".".join(map(str, FMPY_FMI3))
            raise BadFMU(f"{what}: fmpy {fmpy.__version__} does not read this FMI 3.0 model description "
                         f"({first}); FMI 3.0 needs fmpy {oldest} or newer, which needs Python 3.10 "
                         "or newer; the FMI 2.0 FMUs (without --fmi 3) run with this fmpy") from None
        raise BadFMU(f"{what}: its modelDescription.xml does not parse: {first}; {REBUILD}") from None
    fmi3 = md.fmiVersion.startswith("3")
    kinds = [(k, getattr(md, attr)) for k, attr in (("CoSimulation", "coSimulation"),
                                                     ("ModelExchange", "modelExchange"))]
    kinds = [(k, i) for k, i in kinds if i is not None]
    if not kinds:
        raise BadFMU(f"{what}: its modelDescription.xml declares neither <CoSimulation> nor "
                     f"<ModelExchange>; {REBUILD}")
    folder = binary_dir(fmi3)
    for _, interface in kinds:
        member = f"{folder}/{interface.modelIdentifier}{fmpy.sharedLibraryExtension}"
        if member not in names:
            held = sorted(n for n in names if n.startswith("binaries/") and not n.endswith("/"))
            raise BadFMU(f"{what}: no binary for this platform ({member}); the archive holds "
                         f"{', '.join(held) if held else 'no binaries'}; {REBUILD}")
    kind = kinds[0][0]
    try:
        fmu = FMU(path, "fmucheck", role=role or "the", unique=True, raw_errors=True, interface=kind)
    except Exception as e:  # noqa: BLE001  (dlopen: a damaged or foreign binary)
        first = (str(e).strip().splitlines() or [type(e).__name__])[0]
        raise BadFMU(f"{what}: its binary does not load: {first}; {REBUILD}") from None
    try:
        try:
            fmu.instantiate()
        except Exception:  # noqa: BLE001  (fmpy: "Failed to instantiate model")
            log = " ".join(m for _, _, m in fmu.messages)
            token = "instantiation token" if fmi3 else "GUID"
            if "guid" in log.lower() or "token" in log.lower():
                found = re.search(r"this binary is '([^']+)'", log)
                theirs = f" ({found.group(1)})" if found else ""
                raise BadFMU(f"{what}: the {token} of its modelDescription.xml ({md.guid}) does not "
                             f"match its binary's{theirs}: the two come from different builds; "
                             f"{REBUILD}") from None
            raise BadFMU(f"{what}: its binary does not instantiate"
                         + (f" ({log.strip()})" if log.strip() else "") + f"; {REBUILD}") from None
    finally:
        fmu.close()


def _fmi3_too_new(path: str) -> bool:
    """An FMI 3.0 archive and an fmpy older than FMPY_FMI3 (Python 3.9's newest is 0.3.21)."""
    try:
        version = tuple(int(x) for x in fmpy.__version__.split(".")[:3])
        with zipfile.ZipFile(path) as z:
            head = z.read("modelDescription.xml")[:500]
    except (ValueError, KeyError, OSError, zipfile.BadZipFile):
        return False
    return version < FMPY_FMI3 and re.search(rb'fmiVersion="3\.', head) is not None
