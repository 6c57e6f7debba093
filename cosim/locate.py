"""Where the runner finds the FMUs and the native master when it is not told.

The FMUs: --dist DIR, else $HYDRAULIC_SERVO_DIST (both in `runner.fmus_in`),
else `default_dist()`: the checkout's dist/ when the runner runs from a
checkout that has one (what ./build-fmu.sh writes), else the FMUs packed in
the installed wheel (`hydraulic_servo.dist_dir()`), else the checkout's
dist/ again (so that the message says to build it).

The native master `cosim-loop` (the sweep's): $COSIM_LOOP, else the
checkout's target/release/cosim-loop; the wheel does not carry it (it is a
host-linked executable; see docs/wheel.md), and without it the sweep runs
each sample through fmpy (`cosim.native.simulate`).
"""

from __future__ import annotations

import os
import pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent
CHECKOUT = (ROOT / "build-fmu.sh").is_file()


def default_dist() -> pathlib.Path:
    here = ROOT / "dist"
    if CHECKOUT and here.is_dir():
        return here
    try:
        import hydraulic_servo
    except ImportError:
        return here
    packed = hydraulic_servo.dist_dir()
    return packed if packed.is_dir() else here


def cosim_loop() -> pathlib.Path | None:
    """The cosim-loop executable: $COSIM_LOOP, else the checkout's build (which
    ./build-fmu.sh makes; a missing one is an error the sweep reports), else
    None: an installed runner without it."""
    given = os.environ.get("COSIM_LOOP")
    if given:
        return pathlib.Path(given)
    return ROOT / "target" / "release" / "cosim-loop" if CHECKOUT else None


def cache_dir() -> pathlib.Path:
    """Where the native master's extracted FMU binaries go: the checkout's
    target/cosim-native/, else $XDG_CACHE_HOME (~/.cache)/hydraulic-servo/cosim-native/
    (never into the installed package)."""
    if CHECKOUT:
        return ROOT / "target" / "cosim-native"
    base = os.environ.get("XDG_CACHE_HOME") or pathlib.Path.home() / ".cache"
    return pathlib.Path(base) / "hydraulic-servo" / "cosim-native"
