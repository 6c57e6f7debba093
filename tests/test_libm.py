"""One set of results on every platform: the shipped binaries compute their
elementary functions (pow, exp, expm1, log, log10, tanh, sin, cos) with the
libm crate compiled into them (fmi-layer/src/math.rs), so none links the
system's libm, whose results differ between glibc versions, mingw-w64 and
other C libraries (docs/libm.md).

A call of an `f64` method such as `x.exp()` in code that runs inside an FMU
imports that function from libm.so.6 again, and fails here."""

import re
import subprocess
import zipfile

import pytest

from conftest import PACKED, PLATFORMS, X86_64_WINDOWS

# The elementary functions a Rust f64 method can import from the C library.
LIBM_FUNCTIONS = {"pow", "exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "sin", "cos",
                  "sincos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
                  "asinh", "acosh", "atanh", "cbrt", "hypot", "fma", "fmod"}


def libm_use(path):
    """What of the system's libm the ELF file `path` uses: its NEEDED entries
    naming libm, the libraries its symbol versions are required from that are
    libm, and its undefined symbols that are libm's functions."""
    p = subprocess.run(["objdump", "-p", str(path)], capture_output=True, text=True, check=True,
                       timeout=60).stdout
    t = subprocess.run(["objdump", "-T", str(path)], capture_output=True, text=True, check=True,
                       timeout=60).stdout
    needed = re.findall(r"NEEDED\s+(libm\.so\S*)", p)
    required = re.findall(r"required from (libm\.so\S*):", p)
    undefined = {line.split()[-1] for line in t.splitlines() if "*UND*" in line}
    return needed, required, sorted(undefined & LIBM_FUNCTIONS)


@pytest.mark.parametrize("ident", sorted(PACKED))
def test_shipped_binary_uses_nothing_of_the_system_libm(ident, tmp_path):
    with zipfile.ZipFile(PACKED[ident][1]) as z:
        so = tmp_path / f"{ident}.so"
        so.write_bytes(z.read(f"binaries/linux64/{ident}.so"))
    needed, required, functions = libm_use(so)
    assert (needed, required, functions) == ([], [], []), (
        f"{ident}.so uses the system's libm: NEEDED {needed}, versions required from "
        f"{required}, functions {functions}; call fmi_layer::math instead of the f64 methods")


def pe_imports(path):
    """The functions the Windows DLL `path` imports, by DLL (objdump -p)."""
    text = subprocess.run(["objdump", "-p", str(path)], capture_output=True, text=True,
                          check=True, timeout=60).stdout
    imports = {}
    for block in text.split("DLL Name: ")[1:]:
        dll, _, rest = block.partition("\n")
        names = re.findall(r"^\s+[0-9a-f]+\s+\d+\s+(\S+)", rest.split("\n\n")[0], flags=re.M)
        imports[dll.strip().lower()] = set(names)
    return imports


@pytest.mark.parametrize("platform", PLATFORMS[1:], ids=lambda p: p.triple)
@pytest.mark.parametrize("ident", sorted(PACKED))
def test_the_other_platforms_binaries_import_no_elementary_function(platform, ident):
    # scripts/cross.sh's aarch64 Linux and x86-64 Windows binaries (as root).
    path = platform.binary(ident)
    if platform is X86_64_WINDOWS:
        imports = pe_imports(path)
        assert "kernel32.dll" in imports and imports["kernel32.dll"], imports
        found = {d: sorted(f & LIBM_FUNCTIONS) for d, f in imports.items() if f & LIBM_FUNCTIONS}
        assert not found, f"{path.name} imports {found}; call fmi_layer::math"
    else:
        assert libm_use(path) == ([], [], []), f"{path.name}: {libm_use(path)}"


def test_the_reader_sees_a_binary_that_uses_libm(tmp_path):
    # A C program calling pow and tanh, linked the ordinary way against libm.
    src = tmp_path / "uses_libm.c"
    src.write_text("#include <math.h>\n#include <stdio.h>\nvolatile double x = 2.5;\n"
                   "int main(void) { printf(\"%g\\n\", pow(x, x) + tanh(x)); return 0; }\n")
    exe = tmp_path / "uses_libm"
    subprocess.run(["gcc", "-O2", "-fno-builtin", str(src), "-o", str(exe), "-lm"], check=True,
                   timeout=120)
    needed, required, functions = libm_use(exe)
    assert needed == ["libm.so.6"] and required == ["libm.so.6"], (needed, required)
    assert functions == ["pow", "tanh"]
