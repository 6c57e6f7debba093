"""Writes dist/python/<name>-<version>-py3-none-any.whl: the runner (cosim/),
its scenario file, the Python API (hydraulic_servo/), the FMUs ./build-fmu.sh
made (dist/*.fmu, dist/fmi3/*.fmu, dist/aarch64-linux/*.fmu, as
hydraulic_servo/fmus/) and the C headers (include/*.h, as
hydraulic_servo/include/). The last step of ./build-fmu.sh; docs/wheel.md.

Reproducible: the same files give the same bytes. Entries in sorted order
(the .dist-info folder last, RECORD last of all), every timestamp the
commit's date (SOURCE_DATE_EPOCH if set, else `git log -1 --format=%ct`,
else 1980-01-01, as modelDescription/src/date.rs), fixed permissions and
compression level; the metadata come from pyproject.toml.

    .venv/bin/python scripts/wheel.py [--out DIR]   (default: dist/python/)
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import io
import os
import pathlib
import subprocess
import sys
import time
import tomllib
import zipfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
ZIP_EPOCH = 315532800  # 1980-01-01T00:00:00Z, the earliest a zip entry can say


def source_date() -> int:
    text = os.environ.get("SOURCE_DATE_EPOCH")
    if text is not None:
        return int(text.strip())
    try:
        out = subprocess.run(["git", "log", "-1", "--format=%ct"], cwd=ROOT, capture_output=True,
                             text=True, timeout=60)
        return int(out.stdout.strip()) if out.returncode == 0 else ZIP_EPOCH
    except (OSError, ValueError):
        return ZIP_EPOCH


def files() -> list[tuple[str, pathlib.Path]]:
    """(path in the wheel, file here) of the packages and their data."""
    out = [(f"cosim/{p.name}", p) for p in sorted((ROOT / "cosim").glob("*.py"))]
    out.append(("cosim/scenarios.toml", ROOT / "cosim" / "scenarios.toml"))
    out += [(f"hydraulic_servo/{p.name}", p) for p in sorted((ROOT / "hydraulic_servo").glob("*.py"))]
    dist = ROOT / "dist"
    fmus = [p for sub in ("", "fmi3", "aarch64-linux") for p in sorted((dist / sub).glob("*.fmu"))]
    if not any(p.parent == dist for p in fmus) or not (dist / "fmi3").is_dir():
        sys.exit("wheel.py: dist/*.fmu or dist/fmi3/ is missing: run ./build-fmu.sh first")
    out += [(f"hydraulic_servo/fmus/{p.relative_to(dist).as_posix()}", p) for p in fmus]
    out += [(f"hydraulic_servo/include/{p.name}", p) for p in sorted((ROOT / "include").glob("*.h"))]
    return out


def metadata(project: dict) -> str:
    """METADATA (core metadata 2.1, which every pip since 2018 reads)."""
    lines = ["Metadata-Version: 2.1", f"Name: {project['name']}", f"Version: {project['version']}",
             f"Summary: {project['description']}", f"License: {project['license']['text']}",
             f"Requires-Python: {project['requires-python']}"]
    lines += [f"Requires-Dist: {d}" for d in project.get("dependencies", [])]
    for extra, deps in sorted(project.get("optional-dependencies", {}).items()):
        lines.append(f"Provides-Extra: {extra}")
        for d in deps:
            name, sep, marker = d.partition(";")
            cond = f'({marker.strip()}) and extra == "{extra}"' if sep else f'extra == "{extra}"'
            lines.append(f"Requires-Dist: {name.strip()}; {cond}")
    readme = project.get("readme")
    if readme:
        lines.append("Description-Content-Type: text/markdown")
        return "\n".join(lines) + "\n\n" + (ROOT / readme).read_text(encoding="utf-8")
    return "\n".join(lines) + "\n"


def _record_hash(data: bytes) -> str:
    return "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()


def build(out_dir: pathlib.Path) -> pathlib.Path:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    name, version = project["name"], project["version"]
    stem = f"{name.replace('-', '_')}-{version}"
    info = f"{stem}.dist-info"
    entries = [(arc, path.read_bytes()) for arc, path in files()]
    entries.sort(key=lambda e: e[0])
    scripts = project.get("scripts", {})
    meta = [
        (f"{info}/METADATA", metadata(project).encode()),
        (f"{info}/WHEEL", ("Wheel-Version: 1.0\nGenerator: scripts/wheel.py\nRoot-Is-Purelib: true\n"
                           "Tag: py3-none-any\n").encode()),
        (f"{info}/entry_points.txt", ("[console_scripts]\n" + "".join(
            f"{k} = {v}\n" for k, v in sorted(scripts.items()))).encode()),
        (f"{info}/top_level.txt", b"cosim\nhydraulic_servo\n"),
        *[(f"{info}/licenses/{n}", (ROOT / n).read_bytes()) for n in ("LICENSE-APACHE", "LICENSE-MIT")],
    ]
    meta.sort(key=lambda e: e[0])
    entries += meta
    record = "".join(f"{arc},{_record_hash(data)},{len(data)}\n" for arc, data in entries)
    entries.append((f"{info}/RECORD", (record + f"{info}/RECORD,,\n").encode()))

    when = time.gmtime(max(source_date(), ZIP_EPOCH))[:6]
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for arc, data in entries:
            zi = zipfile.ZipInfo(arc, date_time=when)
            zi.compress_type = zipfile.ZIP_DEFLATED
            zi.create_system = 3  # Unix, whatever builds it
            zi.external_attr = 0o100644 << 16
            z.writestr(zi, data, compresslevel=9)
    out_dir.mkdir(parents=True, exist_ok=True)
    for old in out_dir.glob("*.whl"):  # one wheel: this build's
        old.unlink()
    path = out_dir / f"{stem}-py3-none-any.whl"
    tmp = path.with_name(path.name + ".part")
    tmp.write_bytes(buf.getvalue())
    os.replace(tmp, path)
    return path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "dist" / "python"), help="output folder (default: dist/python/)")
    path = build(pathlib.Path(ap.parse_args().out))
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
