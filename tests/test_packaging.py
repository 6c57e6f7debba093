"""The .fmu archives: layout, fixed entry order and timestamps, and a
rebuild from the same binaries gives the same bytes (the FMI 3.0 archives'
layout: test_fmi3_xml.py)."""

import pathlib
import re
import subprocess
import zipfile

import pytest

from conftest import CROSS, PACKED, PACKED3, PACKED_AARCH64, PLATFORMS, ROOT, repack

EXPECTED = [
    "modelDescription.xml",
    *[f"binaries/{p.fmi2}/{{id}}{p.ext}" for p in PLATFORMS if p.fmi2_dir == ""],
    "documentation/index.html",
    "documentation/variables.md",
    "documentation/model.md",
    "documentation/binaries.md",
]
# After the figures and the reference result of documentation/:
LICENCES = [
    "documentation/licenses/LICENSE-MIT",
    "documentation/licenses/LICENSE-APACHE",
    "documentation/licenses/README.md",
]
ATTACHMENTS = ("documentation/figures/", "documentation/reference/")


@pytest.mark.parametrize("ident", sorted(PACKED))
def test_layout_order_and_timestamps(ident):
    with zipfile.ZipFile(PACKED[ident][1]) as z:
        infos = z.infolist()
        names = [i.filename for i in infos]
        assert names[:len(EXPECTED)] == [e.format(id=ident) for e in EXPECTED]
        k = len(EXPECTED)
        while names[k].startswith(ATTACHMENTS):
            k += 1
        # The figures (PNG) and the reference result (_ref.csv, _ref.opt).
        attachments = names[len(EXPECTED):k]
        assert any(n.endswith(".png") for n in attachments), attachments
        assert f"documentation/reference/{ident}_ref.csv" in attachments
        assert f"documentation/reference/{ident}_ref.opt" in attachments
        assert names[k:k + len(LICENCES)] == LICENCES
        # Then the linked crates' licence files, nothing else.
        assert all(n.startswith("documentation/licenses/") for n in names[k + len(LICENCES):])
        assert {i.date_time for i in infos} == {(1980, 1, 1, 0, 0, 0)}
        xml = z.read("modelDescription.xml").decode()
        assert f'modelIdentifier="{ident}"' in xml
        # The shipped XML is the generated copy kept in git, but for the
        # generation date (the copy keeps the fixed 1980-01-01T00:00:00Z).
        kept = ROOT / "modelDescription" / "generated" / ident / "modelDescription.xml"
        date = re.search(r'generationDateAndTime="([^"]*)"', xml).group(1)
        fixed = 'generationDateAndTime="1980-01-01T00:00:00Z"'
        assert xml.replace(f'generationDateAndTime="{date}"', fixed, 1) == kept.read_text()


def test_repacking_gives_identical_bytes(tmp_path):
    for package, _ in PACKED.values():
        out = repack(package, tmp_path / "dist", tmp_path / "gen")
        assert out.returncode == 0, out.stderr
    for _, path in PACKED.values():
        assert (tmp_path / "dist" / path.name).read_bytes() == path.read_bytes(), path.name
    for path in PACKED3.values():
        assert (tmp_path / "dist" / "fmi3" / path.name).read_bytes() == path.read_bytes(), path.name
    for path in PACKED_AARCH64.values() if CROSS else []:
        again = tmp_path / "dist" / "aarch64-linux" / path.name
        assert again.read_bytes() == path.read_bytes(), path.name


def test_packer_fails_loudly_on_a_missing_binary(tmp_path):
    package = next(iter(PACKED.values()))[0]
    out = repack(package, tmp_path / "dist", tmp_path / "gen",
                 "--binaries", f"x86_64-unknown-linux-gnu={tmp_path / 'nothing'}")
    assert out.returncode != 0
    assert "is missing: build it first" in out.stderr
    assert not (tmp_path / "dist").exists()
