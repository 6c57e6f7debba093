"""`cargo fmu new | build | check` on a model crate outside this repository,
as the guide's chapter "Export your own model" runs it: its commands, run as
written, give FMUs that fmpy validates and simulates, with the crate's own
identity; `cargo fmu check` passes them and refuses damaged copies; a table
fault is named by the crate's own `cargo test`; and building one of this
workspace's models leaves the others untouched."""

import math
import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import DIST, PACKED, ROOT

GUIDE = ROOT / "docs" / "guide" / "export-your-model.md"
ENV = dict(os.environ, PATH=os.pathsep.join(
    [str(ROOT / ".venv" / "bin"), os.path.expanduser("~/.cargo/bin"),
     os.environ.get("PATH", "")]))
AUTHOR = "Ada Lovelace <ada@example.org>"


def sh(script, cwd, timeout=1200):
    return subprocess.run(["bash", "-c", "set -euo pipefail\n" + script], cwd=cwd, env=ENV,
                          capture_output=True, text=True, timeout=timeout)


def guide_blocks():
    return re.findall(r"```sh\n(.*?)```", GUIDE.read_text(), re.S)


@pytest.fixture(scope="module")
def guide(tmp_path_factory):
    """The chapter's commands, in order, in one shell, in a folder outside
    the repository."""
    where = tmp_path_factory.mktemp("guide")
    assert not str(where).startswith(str(ROOT))
    out = sh("\n".join(guide_blocks()), where)
    assert out.returncode == 0, out.stdout + out.stderr
    return where / "msd", out.stdout


def exact_x(t, m=1.0, c=0.4, k=4.0, x0=0.1, v0=0.0):
    """The free under-damped oscillator, analytically."""
    w0 = math.sqrt(k / m)
    z = c / (2 * math.sqrt(k * m))
    wd = w0 * math.sqrt(1 - z * z)
    return math.exp(-z * w0 * t) * (x0 * math.cos(wd * t) + (v0 + z * w0 * x0) / wd * math.sin(wd * t))


def fmus(crate):
    return [crate / "target" / "fmu" / "Msd.fmu", crate / "target" / "fmu" / "fmi3" / "Msd.fmu"]


def test_the_chapter_has_the_steps_from_new_to_fmpy():
    text = "\n".join(guide_blocks())
    for step in ["cargo fmu new", "cargo test", "cargo fmu build", "cargo fmu check", "simulate_fmu"]:
        assert step in text, step


def test_the_chapter_runs_and_prints_both_versions_and_interfaces(guide):
    _, stdout = guide
    runs = re.findall(r"x\(5 s\) = (-?[\d.]+)", stdout)
    assert len(runs) == 4, stdout
    assert "ok" in stdout


def test_both_fmus_validate_in_fmpy(guide):
    crate, _ = guide
    for f in fmus(crate):
        assert f.is_file(), f
        assert validate_fmu(str(f)) == [], f


@pytest.mark.parametrize("version", [0, 1], ids=["fmi2", "fmi3"])
def test_co_simulation_and_model_exchange_follow_the_exact_solution(guide, version):
    crate, _ = guide
    f = fmus(crate)[version]
    cs = simulate_fmu(str(f), fmi_type="CoSimulation", stop_time=5.0, output_interval=0.01)
    me = simulate_fmu(str(f), fmi_type="ModelExchange", stop_time=5.0, output_interval=0.01)
    cs_err = max(abs(x - exact_x(t)) for t, x in zip(cs["time"], cs["x"]))
    me_err = max(abs(x - exact_x(t)) for t, x in zip(me["time"], me["x"]))
    # RK4 on 1 ms sub-steps: local error ~h^5; CVode at fmpy's tolerance.
    assert cs_err < 1e-9, cs_err
    assert me_err < 2e-5, me_err


def test_the_fmus_carry_the_crates_author_and_licence_not_ours(guide):
    crate, _ = guide
    for f in fmus(crate):
        with zipfile.ZipFile(f) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
            licences = {n: z.read(n) for n in z.namelist() if n.startswith("documentation/licenses/")}
            page = z.read("documentation/index.html").decode()
        assert root.get("author") == AUTHOR
        assert root.get("copyright") == f"Copyright (c) {AUTHOR}"
        assert root.get("license").startswith("GPL-3.0-only")
        ours = [k for k, v in root.attrib.items() if "hydraulic-servo-fmu" in v]
        assert ours == ["generationTool"], ours
        assert licences["documentation/licenses/LICENSE"].startswith(b"GNU GENERAL PUBLIC LICENSE")
        listing = licences["documentation/licenses/README.md"].decode()
        assert "GPL-3.0-only" in listing and "| fmi-layer |" in listing
        assert "documentation/licenses/LICENSE-MIT" not in licences
        assert "Ada Lovelace" in page and "hydraulic-servo-fmu authors" not in page


def check(*files):
    return subprocess.run(["cargo", "fmu", "check", *map(str, files)], env=ENV,
                          capture_output=True, text=True, timeout=120)


def rezip(src, dst, drop=(), change=None):
    with zipfile.ZipFile(src) as a, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as b:
        for n in a.namelist():
            if any(n.startswith(d) for d in drop):
                continue
            data = a.read(n)
            b.writestr(n, change(n, data) if change else data)


def test_check_passes_the_built_fmus_and_ours(guide):
    crate, _ = guide
    out = check(*fmus(crate), *(p for _, p in PACKED.values()))
    assert out.returncode == 0, out.stderr
    assert out.stdout.count(": ok") == 2 + len(PACKED)


def test_check_refuses_a_truncated_copy_and_one_without_its_binary(guide, tmp_path):
    crate, _ = guide
    fmu2 = fmus(crate)[0]
    cut = tmp_path / "cut.fmu"
    cut.write_bytes(fmu2.read_bytes()[: fmu2.stat().st_size // 2])
    bare = tmp_path / "bare.fmu"
    rezip(fmu2, bare, drop=["binaries/"])
    out = check(cut, bare, fmu2)
    assert out.returncode == 1
    assert f"{cut}: not a whole zip archive" in out.stderr
    assert f"{bare}: no binary" in out.stderr
    assert f"{fmu2}: ok" in out.stdout


def test_check_names_each_fault_of_an_inconsistent_fmu(guide, tmp_path):
    crate, _ = guide
    fmu3 = fmus(crate)[1]
    bad = tmp_path / "bad.fmu"

    def damage(name, data):
        if name != "modelDescription.xml":
            return data
        text = data.decode()
        text = re.sub(r'instantiationToken="\{[0-9a-f]', 'instantiationToken="{z', text, count=1)
        text = text.replace('causality="input"', 'causality="inlet"', 1)
        return text.encode()

    rezip(fmu3, bad, change=damage)
    out = check(bad)
    assert out.returncode == 1
    assert "causality=\"inlet\" is not one of" in out.stderr
    assert "refuses the XML's instantiationToken" in out.stderr


def test_check_never_crashes_on_garbage(tmp_path):
    junk = tmp_path / "junk.fmu"
    junk.write_bytes(os.urandom(4096))
    empty = tmp_path / "empty.fmu"
    empty.write_bytes(b"")
    out = check(junk, empty, tmp_path / "absent.fmu")
    assert out.returncode == 1
    assert out.stderr.count("cargo fmu check:") == 3
    assert "panicked" not in out.stderr


def test_a_workspace_of_several_models_asks_which(tmp_path):
    out = subprocess.run(["cargo", "fmu", "build", "--manifest-path", str(ROOT / "Cargo.toml"),
                          "--out", str(tmp_path)], env=ENV, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 1
    assert "name one with --package" in out.stderr
    for package, _ in PACKED.values():
        assert package in out.stderr


def test_building_one_model_leaves_the_others_untouched(tmp_path):
    out = tmp_path / "dist"
    shutil.copytree(DIST, out)
    others = {p: (p.stat().st_mtime_ns, p.read_bytes())
              for p in out.rglob("*.fmu") if not p.name.startswith("Dahlquist")}
    libs = {p: p.stat().st_mtime_ns
            for p in (ROOT / "target" / "x86_64-unknown-linux-gnu" / "release").glob("lib*.so")
            if "dahlquist" not in p.name}
    r = subprocess.run(["cargo", "fmu", "build", "--manifest-path", str(ROOT / "Cargo.toml"),
                        "--package", "dahlquist", "--glibc", "2.17", "--out", str(out)],
                       cwd=ROOT, env=dict(ENV, CARGO_ZIGBUILD_PYTHON_PATH=str(ROOT / ".venv/bin/python")),
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    assert "wrote" in r.stdout and "Dahlquist.fmu" in r.stdout
    assert "HydraulicServo" not in r.stdout + r.stderr and "IntegralSMC" not in r.stdout
    for p, (mtime, data) in others.items():
        assert p.stat().st_mtime_ns == mtime and p.read_bytes() == data, p
    for p, mtime in libs.items():
        assert p.stat().st_mtime_ns == mtime, p


def test_two_table_faults_are_both_named_by_the_crates_cargo_test(tmp_path):
    new = subprocess.run(["cargo", "fmu", "new", str(tmp_path / "faulty")], env=ENV,
                         capture_output=True, text=True, timeout=120)
    assert new.returncode == 0, new.stderr
    lib = tmp_path / "faulty" / "src" / "lib.rs"
    src = lib.read_text()
    bad = src.replace('.real("N/m", 4.0, field!(k))', '.real("lbf/in", 4.0, field!(k))')
    bad = bad.replace('.depends_on(&["x", "v", "F"])', '.depends_on(&["x", "v", "G"])')
    assert bad.count("lbf/in") == 1 and bad.count('"G"') == 1
    lib.write_text(bad)
    out = sh("cargo test --test physics table_is_consistent", tmp_path / "faulty", timeout=600)
    assert out.returncode != 0
    text = out.stdout + out.stderr
    assert "has 2 fault(s)" in text, text[-2000:]
    assert "k: unit 'lbf/in' not declared" in text
    assert "der(v): depends on 'G', no such variable" in text


# Faults of the FMI 2.0 XML that fmpy's schema validation also reports: what
# `cargo fmu check` says of each, as a fragment of its message.
XML_FAULTS = {
    "no guid": (lambda x: re.sub(r' guid="[^"]*"', "", x, count=1), "has no guid"),
    "a causality FMI does not have": (
        lambda x: x.replace('causality="output"', 'causality="result"', 1), 'causality="result"'),
    "a variability FMI does not have": (
        lambda x: x.replace('variability="tunable"', 'variability="sometimes"', 1),
        'variability="sometimes"'),
    "a start that is not a number": (
        lambda x: re.sub(r'start="[-0-9.e]+"', 'start="one"', x, count=1), 'start="one" is not a number'),
    "no ModelVariables": (
        lambda x: re.sub(r"<ModelVariables>.*</ModelVariables>", "", x, flags=re.S), "no <ModelVariables>"),
}


@pytest.mark.parametrize("fault", sorted(XML_FAULTS))
def test_check_finds_what_the_fmi_schema_finds(guide, tmp_path, fault):
    crate, _ = guide
    mutate, said = XML_FAULTS[fault]
    bad = tmp_path / "bad.fmu"
    rezip(fmus(crate)[0], bad,
          change=lambda n, d: mutate(d.decode()).encode() if n == "modelDescription.xml" else d)
    assert validate_fmu(str(bad)) != [], "fmpy's schema validation finds it too"
    out = check(bad)
    assert out.returncode == 1
    assert said in out.stderr, out.stderr
