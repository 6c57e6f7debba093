"""The packed FMUs and C headers of the hydraulic servo, as files.

    import hydraulic_servo
    path = hydraulic_servo.fmu("HydraulicServo", fmi=2)   # a pathlib.Path to the .fmu
    fmpy.simulate_fmu(str(path), ...)

In the installed wheel the files are in this package: `fmus/` (laid out as
the checkout's `dist/`) and `include/`. In a checkout, where this package
holds none, they are the checkout's `dist/` (as ./build-fmu.sh writes it)
and `include/`. Nothing here imports
fmpy or loads a binary: the FMUs' binaries are loaded by whatever simulates
them.
"""

from __future__ import annotations

import pathlib
import platform as _platform

__all__ = ["MODELS", "dist_dir", "fmu", "fmus", "header", "include_dir"]

HERE = pathlib.Path(__file__).resolve().parent
CHECKOUT = HERE.parent
# The FMUs, by model identifier (fmu-pack list, modelDescription/src/models.rs).
MODELS = ("HydraulicServo", "IntegralSMC", "Dahlquist")
# FMI 2.0 has one Linux folder (binaries/linux64/) for every CPU: the FMI 2.0
# archives with the aarch64 binary are separate files, in this subfolder.
AARCH64 = "aarch64-linux"


def dist_dir() -> pathlib.Path:
    """The folder of the FMUs (FMI 2.0; fmi3/, aarch64-linux/ under it): this
    package's fmus/ (the wheel), else the checkout's dist/."""
    packed = HERE / "fmus"
    return packed if packed.is_dir() else CHECKOUT / "dist"


def include_dir() -> pathlib.Path:
    """The folder of the C headers: this package's include/ (the wheel), else the checkout's."""
    packed = HERE / "include"
    return packed if packed.is_dir() else CHECKOUT / "include"


def _this_machine() -> str:
    machine = _platform.machine().lower()
    return AARCH64 if _platform.system() == "Linux" and machine in ("aarch64", "arm64") else ""


def fmu(name: str, fmi: int = 2, platform: str | None = None) -> pathlib.Path:
    """The path of the packed FMU `name` (a model identifier, e.g. "HydraulicServo").

    fmi=2: the FMI 2.0 archive (binaries linux64/ and win64/ for x86-64; on
    aarch64 Linux the archive with the aarch64 binary in linux64/); fmi=3: the
    FMI 3.0 archive, which holds every platform's binary. `platform` picks an
    FMI 2.0 archive by hand: "x86_64" or "aarch64-linux" (default: this machine's).
    FileNotFoundError if that file is not there (a checkout that was not built)."""
    if name not in MODELS:
        raise ValueError(f"no FMU {name!r}; the FMUs are {', '.join(MODELS)}")
    base = dist_dir()
    if fmi == 3:
        if platform is not None:
            raise ValueError("platform= picks among the FMI 2.0 archives; the FMI 3.0 one holds every binary")
        path = base / "fmi3" / f"{name}.fmu"
    elif fmi == 2:
        where = _this_machine() if platform is None else platform
        if where not in ("", "x86_64", AARCH64):
            raise ValueError(f"platform={platform!r}: the FMI 2.0 archives are 'x86_64' and {AARCH64!r}")
        path = base / (AARCH64 if where == AARCH64 else "") / f"{name}.fmu"
    else:
        raise ValueError(f"fmi={fmi!r}: the FMUs are FMI 2.0 (2) and FMI 3.0 (3)")
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: build the FMUs (./build-fmu.sh)")
    return path


def fmus(fmi: int = 2) -> dict:
    """model identifier -> path of each FMU there is for this machine and `fmi`."""
    out = {}
    for name in MODELS:
        try:
            out[name] = fmu(name, fmi)
        except FileNotFoundError:
            pass
    return out


def header(name: str) -> pathlib.Path:
    """The path of the C header `name` (e.g. "hydraulic_servo_fmu.h")."""
    path = include_dir() / name
    if not path.is_file():
        raise FileNotFoundError(f"no C header {name!r} in {include_dir()}")
    return path
