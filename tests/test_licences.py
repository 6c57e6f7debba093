"""Each FMU ships its licences: the project's two texts, the licence files of
every crate linked into its binary, and the copyright and license attributes
of modelDescription.xml."""

import re
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import pytest

from conftest import PACKED, ROOT


def linked_crates(package):
    """name-version of the crates outside the workspace that `package` links,
    by `cargo tree` (normal edges; proc-macros run at build time, not linked)."""
    out = subprocess.run(
        ["cargo", "tree", "-p", package, "-e", "normal", "--prefix", "none",
         "--target", "x86_64-unknown-linux-gnu"],
        cwd=ROOT, capture_output=True, text=True, timeout=300, check=True).stdout
    crates = set()
    for line in out.splitlines():
        m = re.match(r"(\S+) v(\S+)(.*)", line)
        if m and "(proc-macro)" not in m[3] and f"({ROOT}" not in m[3]:
            crates.add(f"{m[1]}-{m[2]}")
    return crates


def test_every_fmu_of_the_model_list_is_checked():
    assert {"HydraulicServo", "IntegralSMC", "Dahlquist"} <= set(PACKED)


@pytest.mark.parametrize("ident", sorted(PACKED))
def test_fmu_ships_the_project_licences_and_attributes(ident):
    with zipfile.ZipFile(PACKED[ident][1]) as z:
        names = set(z.namelist())
        for lic in ("LICENSE-MIT", "LICENSE-APACHE"):
            assert z.read(f"documentation/licenses/{lic}") == (ROOT / lic).read_bytes()
        root = ET.fromstring(z.read("modelDescription.xml"))
    assert "documentation/licenses/README.md" in names
    assert root.get("license").startswith("MIT OR Apache-2.0")
    assert "documentation/licenses/" in root.get("license")
    mit_copyright = next(line for line in (ROOT / "LICENSE-MIT").read_text().splitlines()
                         if line.startswith("Copyright"))
    assert root.get("copyright") == mit_copyright


@pytest.mark.parametrize("ident", sorted(PACKED))
def test_fmu_ships_a_licence_for_every_linked_crate(ident):
    package, path = PACKED[ident]
    expected = linked_crates(package)
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        index = z.read("documentation/licenses/README.md").decode()
    dirs = {n.split("/")[2] for n in names
            if n.startswith("documentation/licenses/") and n.count("/") == 3}
    assert dirs == expected
    for crate in expected:
        assert f"`{crate}/" in index, crate
        files = [n for n in names if n.startswith(f"documentation/licenses/{crate}/")]
        assert files, crate
