"""The wheel (scripts/wheel.py, the last step of ./build-fmu.sh; docs/wheel.md).

1. Two builds of the same files give the same bytes, those of the wheel
   ./build-fmu.sh wrote; the entries are sorted and carry one timestamp
   (SOURCE_DATE_EPOCH when set).
2. It holds the runner, its scenario file, the Python API, every FMU of
   dist/ (the same bytes) and the C headers, and nothing Python loads itself
   that is not pure Python (the ground of its py3-none-any tag); RECORD's
   hashes are right.
3. The Python API in a checkout gives the checkout's dist/ files.
4. Without Dask, `sweep` names the extra to install.
5. Installed into a fresh venv of this machine's Python with the [sweep]
   extra from the package registry (the newest dependencies, and again each
   at its lower bound's release series), with no repository and no cargo on
   PATH or PYTHONPATH, from an empty folder: `run --scenario
   realizable_sign_1ms_implicit` and a two-sample `sweep` pass on the packed
   FMUs, and each FMU loads into fmpy through `hydraulic_servo.fmu`.
6. The same in the Debian 11 folder (its Python 3.9, the lowest the wheel
   admits), as tests/test_old_glibc.py runs things there (root only).
"""

import base64
import hashlib
import json
import os
import pathlib
import shutil
import subprocess
import sys
import time
import tomllib
import zipfile

import pytest
from fmpy import read_model_description

from conftest import DIST, PACKED, ROOT
from test_old_glibc import debian11, inside  # noqa: F401  (fixtures: the Debian 11 folder)

WHEEL_PY = ROOT / "scripts" / "wheel.py"
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
NAME = f"{PROJECT['name'].replace('-', '_')}-{PROJECT['version']}-py3-none-any.whl"
SCENARIO = "realizable_sign_1ms_implicit"
SWEEP = ["sweep", SCENARIO, "--vary", "plant.F_load=0:500", "--samples", "2", "--quiet", "--out", "sweep"]
FOLDERS = ("", "fmi3", "aarch64-linux")  # of dist/, as build-fmu.sh writes them
# The settings pip needs here to reach the registry (certificates, proxies, index).
PIP_ENV = ("PIP_", "SSL_CERT", "REQUESTS_CA_BUNDLE", "HTTP_PROXY", "HTTPS_PROXY", "http_proxy",
           "https_proxy", "NO_PROXY", "no_proxy")

# Each FMU through the API into fmpy: instantiated, initialized, one step;
# argv: the FMI versions to load.
LOAD = r"""
import json, sys, tempfile
import hydraulic_servo
from fmpy import extract, instantiate_fmu, read_model_description
out = {}
for fmi in map(int, sys.argv[1:]):
    for name in hydraulic_servo.MODELS:
        path = hydraulic_servo.fmu(name, fmi=fmi)
        md = read_model_description(str(path))
        kind = "CoSimulation" if md.coSimulation is not None else "ModelExchange"
        with tempfile.TemporaryDirectory() as tmp:
            fmu = instantiate_fmu(extract(str(path), unzipdir=tmp), md, fmi_type=kind)
            if fmi == 2:
                fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            if kind == "CoSimulation":
                fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
            fmu.terminate()
            fmu.freeInstance()
        out[f"{name} {fmi}"] = [str(path), md.fmiVersion, md.guid, kind]
for name in hydraulic_servo.MODELS:  # another CPU's archives: there, and readable
    try:
        path = hydraulic_servo.fmu(name, fmi=2, platform="aarch64-linux")
    except FileNotFoundError:
        continue
    out[f"{name} aarch64"] = [str(path), read_model_description(str(path)).guid]
out["header"] = str(hydraulic_servo.header("hydraulic_servo_fmu.h"))
print(json.dumps(out))
"""


def build(out: pathlib.Path, **env) -> pathlib.Path:
    done = subprocess.run([sys.executable, str(WHEEL_PY), "--out", str(out)], cwd=ROOT,
                          env={**os.environ, **env}, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    (wheel,) = out.glob("*.whl")
    assert wheel.name == NAME
    return wheel


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    return build(tmp_path_factory.mktemp("wheel"))


def dist_fmus() -> dict:
    """path under hydraulic_servo/fmus/ -> the FMU in dist/."""
    return {(f"{sub}/" if sub else "") + p.name: p for sub in FOLDERS for p in sorted((DIST / sub).glob("*.fmu"))}


def test_two_builds_give_the_same_bytes(wheel, tmp_path):
    again = build(tmp_path / "again")
    assert again.read_bytes() == wheel.read_bytes()
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        assert len({i.date_time for i in z.infolist()}) == 1
    info = [n for n in names if ".dist-info/" in n]
    assert names[:-len(info)] == sorted(names[:-len(info)]), "the packages' entries are not sorted"
    assert names[-1].endswith(".dist-info/RECORD") and info[:-1] == sorted(info[:-1])
    dated = build(tmp_path / "dated", SOURCE_DATE_EPOCH="1700000000")  # 2023-11-14T22:13:20Z
    with zipfile.ZipFile(dated) as z:
        assert {i.date_time for i in z.infolist()} == {(2023, 11, 14, 22, 13, 20)}


def test_build_fmu_sh_wrote_this_wheel(wheel):
    built = sorted((DIST / "python").glob("*.whl"))
    assert [p.name for p in built] == [NAME], f"{built}: run ./build-fmu.sh"
    assert built[0].read_bytes() == wheel.read_bytes(), "dist/python/ is stale: run ./build-fmu.sh"


def test_the_wheel_holds_the_runner_the_fmus_and_the_headers(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        info = f"{NAME.split('-py3')[0]}.dist-info"
        for path in [*(ROOT / "cosim").glob("*.py"), ROOT / "cosim" / "scenarios.toml",
                     *(ROOT / "hydraulic_servo").glob("*.py")]:
            assert z.read(path.relative_to(ROOT).as_posix()) == path.read_bytes(), path
        fmus = dist_fmus()
        assert {"HydraulicServo.fmu", "fmi3/HydraulicServo.fmu"} <= set(fmus)
        assert len(fmus) >= 2 * len(PACKED)
        for arc, path in fmus.items():
            assert z.read(f"hydraulic_servo/fmus/{arc}") == path.read_bytes(), arc
        headers = sorted((ROOT / "include").glob("*.h"))
        assert len(headers) == 3
        for h in headers:
            assert z.read(f"hydraulic_servo/include/{h.name}") == h.read_bytes(), h.name
        # py3-none-any: every binary is inside an .fmu archive, which fmpy
        # extracts and loads; nothing in the wheel is an extension module.
        own = [n for n in names if n.endswith((".so", ".pyd", ".dll", ".dylib", ".exe"))]
        assert not own, own
        assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]
        wheel_file = z.read(f"{info}/WHEEL").decode()
        assert "Tag: py3-none-any\n" in wheel_file and "Root-Is-Purelib: true\n" in wheel_file
        meta = z.read(f"{info}/METADATA").decode()
        assert f"Requires-Python: {PROJECT['requires-python']}\n" in meta
        assert "Provides-Extra: sweep\n" in meta
        for dep in PROJECT["optional-dependencies"]["sweep"]:
            assert f'Requires-Dist: {dep}; extra == "sweep"\n' in meta
        for dep in PROJECT["dependencies"]:
            assert f"Requires-Dist: {dep}\n" in meta
        assert "hydraulic-servo = cosim.__main__:cli" in z.read(f"{info}/entry_points.txt").decode()
        record = z.read(f"{info}/RECORD").decode().splitlines()
        assert {r.split(",")[0] for r in record} == names
        for row in record:
            arc, digest, size = row.split(",")
            if arc.endswith("RECORD"):
                continue
            data = z.read(arc)
            want = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
            assert (digest, int(size)) == (f"sha256={want}", len(data)), arc


def test_the_python_api_in_a_checkout_gives_dist():
    import hydraulic_servo

    assert set(hydraulic_servo.MODELS) == set(PACKED)
    assert hydraulic_servo.dist_dir() == DIST
    for name in PACKED:
        assert hydraulic_servo.fmu(name) == DIST / f"{name}.fmu"
        assert hydraulic_servo.fmu(name, fmi=3) == DIST / "fmi3" / f"{name}.fmu"
        assert hydraulic_servo.fmu(name, platform="x86_64") == DIST / f"{name}.fmu"
    assert hydraulic_servo.header("hydraulic_servo_fmu3.h") == ROOT / "include" / "hydraulic_servo_fmu3.h"
    with pytest.raises(ValueError, match="the FMUs are"):
        hydraulic_servo.fmu("NoSuchModel")
    with pytest.raises(ValueError, match="fmi=4"):
        hydraulic_servo.fmu("HydraulicServo", fmi=4)


def test_sweep_without_dask_names_the_extra(monkeypatch, capsys, tmp_path):
    from cosim.__main__ import main

    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed: ImportError
    assert main([*SWEEP[:-1], str(tmp_path / "sweep")]) == 2
    err = capsys.readouterr().err
    assert f"pip install '{PROJECT['name']}[sweep]'" in err, err
    assert "Traceback" not in err


def test_without_cosim_loop_a_sample_runs_through_fmpy_with_the_same_metrics(monkeypatch):
    # What the installed sweep does (no cosim-loop in the wheel), against the
    # native master's record, whose metrics cosim.metrics computes too.
    from cosim import native, scenarios

    (sc,) = scenarios.select(scenarios.load(), [SCENARIO])
    by_loop = native.simulate(sc, record=True)
    assert by_loop.status == "ok", by_loop.status
    monkeypatch.setattr(native.locate, "cosim_loop", lambda: None)
    assert native.binary() is None
    by_fmpy = native.simulate(sc, record=True)
    assert by_fmpy.status == "ok", by_fmpy.status
    for k in ("ts5", "overshoot", "sse", "v_ripple", "P1_min", "P2_max", "u_std", "settled"):
        assert by_fmpy.metrics[k] == by_loop.metrics[k], k
    for c in native.COLUMNS:
        assert by_fmpy.data[c].tobytes() == by_loop.data[c].tobytes(), c
    assert [w[:2] for w in by_fmpy.warnings] == [w[:2] for w in by_loop.warnings]


def check_runs(out: dict, where: str, empty: pathlib.Path, versions=(2, 3)):
    """The outputs of the installed runs (`out`: name -> CompletedProcess,
    plus the LOAD script's), `where` the installed package's folder as the
    runs saw it, `empty` the run folder here."""
    for what in ("run", "sweep", "load"):
        assert out[what].returncode == 0, f"{what}:\n{out[what].stdout}\n{out[what].stderr}"
    guid = {p.stem: read_model_description(str(p)).guid for p in DIST.glob("*.fmu")}
    summary = (empty / "results" / "summary.md").read_text()
    # The packed FMUs, the same as dist/'s, ran.
    for name in ("HydraulicServo", "IntegralSMC"):
        assert f"`{name}.fmu`, GUID `{guid[name]}`" in summary
    assert f"`{SCENARIO}`" in summary
    rows = (empty / "sweep" / "sweep.csv").read_text().splitlines()
    assert len(rows) == 3 and all(r.split(",")[-2] == "ok" for r in rows[1:]), rows
    assert "- closed loop: fmpy (no cosim-loop" in (empty / "sweep" / "summary.md").read_text()
    loaded = json.loads(out["load"].stdout.strip().splitlines()[-1])
    for name in PACKED:
        for fmi in versions:
            path, version, g, _ = loaded[f"{name} {fmi}"]
            assert path.startswith(where) and version.startswith(str(fmi)), loaded
            assert path.endswith(f"hydraulic_servo/fmus/{'fmi3/' if fmi == 3 else ''}{name}.fmu")
        assert loaded[f"{name} 2"][2] == guid[name]
        assert (f"{name} aarch64" in loaded) == (DIST / "aarch64-linux" / f"{name}.fmu").is_file()
    assert loaded["header"].startswith(where)


def pip_env() -> dict:
    """This environment's pip settings, but none that adds local wheels: the
    dependencies come from the registry."""
    return {k: v for k, v in os.environ.items()
            if k.startswith(PIP_ENV) and k not in ("PIP_FIND_LINKS", "PIP_NO_INDEX")}


def lowest(requirement: str) -> str:
    """A constraint for the release series of `requirement`'s lower bound:
    "numpy>=2.0,<3" -> "numpy==2.0.*" (with its marker)."""
    spec, sep, marker = requirement.partition(";")
    name, _, rest = spec.partition(">=")
    return f"{name.strip()}=={rest.split(',')[0].strip()}.*" + (f";{marker}" if sep else "")


@pytest.mark.parametrize("bounds", ["newest", "lowest"])
def test_installed_from_the_registry_runs_without_the_repository(wheel, tmp_path, bounds):
    python = shutil.which("python3", path="/usr/bin:/bin")
    assert python, "no system python3"
    venv, home, empty = tmp_path / "venv", tmp_path / "home", tmp_path / "empty"
    home.mkdir()
    empty.mkdir()
    subprocess.run([python, "-m", "venv", str(venv)], check=True, timeout=300)
    path = f"{venv / 'bin'}:/usr/bin:/bin"
    env = {"PATH": path, "HOME": str(home), "LANG": "C.UTF-8", "TMPDIR": str(home)}  # Dask's scratch too
    assert shutil.which("cargo", path=path) is None
    pins = []
    if bounds == "lowest":  # every dependency at its lower bound's release series, but
        # numpy: fmpy 0.3.24 needs numpy 2.1.3 or newer (numpy 2.0 runs in Debian 11, below).
        deps = [d for d in PROJECT["dependencies"] + PROJECT["optional-dependencies"]["sweep"]
                if not d.startswith("numpy")]
        (tmp_path / "lowest.txt").write_text("".join(lowest(d) + "\n" for d in deps))
        pins = ["--constraint", str(tmp_path / "lowest.txt")]
    t0 = time.perf_counter()
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "--quiet", f"{wheel}[sweep]", *pins],
                         cwd=empty, env={**env, **pip_env()}, capture_output=True, text=True, timeout=1200)
    assert pip.returncode == 0, pip.stderr
    print(f"pip install {wheel.name}[sweep] ({wheel.stat().st_size / 1e6:.1f} MB), {bounds}: "
          f"{time.perf_counter() - t0:.1f} s")
    if bounds == "lowest":
        listed = subprocess.run([str(venv / "bin" / "pip"), "list", "--format=json"], env=env,
                                capture_output=True, text=True, timeout=60).stdout
        got = {d["name"].lower(): d["version"] for d in json.loads(listed)}
        assert got["fmpy"] == "0.3.24" and got["dask"].startswith("2024.8."), got
    hs = str(venv / "bin" / "hydraulic-servo")
    out = {"run": [hs, "run", "--scenario", SCENARIO, "--jobs", "1", "--quiet"],
           "sweep": [hs, *SWEEP], "load": [str(venv / "bin" / "python"), "-c", LOAD, "2", "3"]}
    out = {k: subprocess.run(v, cwd=empty, env=env, capture_output=True, text=True, timeout=600)
           for k, v in out.items()}
    where = "import hydraulic_servo, cosim; print(hydraulic_servo.HERE); print(cosim.__file__)"
    site = subprocess.run([str(venv / "bin" / "python"), "-c", where], cwd=empty, env=env,
                          capture_output=True, text=True, timeout=60).stdout.strip()
    assert all(line.startswith(str(venv)) for line in site.splitlines()), site
    assert site.startswith(str(venv)), site
    check_runs(out, str(venv), empty)


def test_installed_in_debian_11_runs_with_its_python_3_9(wheel, debian11, inside):  # noqa: F811
    here, there = inside
    shutil.copy(wheel, here)
    os.mkdir(os.path.join(here, "empty"))
    # As scripts/debootstrap-once.sh's pip there: the host's certificates in /opt/host-ca.crt.
    keep = {k: v for k, v in pip_env().items() if k.startswith(("PIP_INDEX_URL", "PIP_EXTRA_INDEX_URL"))
            or "proxy" in k.lower()}
    script = (f"cd {there}/empty && python3 -c 'import sys; assert sys.version_info[:2] == (3, 9), sys.version' "
              f"&& python3 -m venv {there}/venv && {there}/venv/bin/pip install --quiet "
              f"--disable-pip-version-check --cert /opt/host-ca.crt --only-binary=:all: "
              f"'{there}/{wheel.name}[sweep]'")
    env = {"PATH": "/usr/bin:/bin", "LANG": "C.UTF-8", "HOME": there, "TMPDIR": there}

    def chrooted(cmd, extra=None):
        # A private mount namespace with /proc mounted in the folder (Dask reads /proc/meminfo).
        chroot = shutil.which("chroot") or "/usr/sbin/chroot"
        return subprocess.run(["unshare", "--mount", "--fork", "sh", "-c",
                               'mount -t proc proc "$0/proc" && exec "$2" "$0" sh -c "$1"', debian11, cmd, chroot],
                              env={**env, **(extra or {})}, capture_output=True, text=True, timeout=1200)

    t0 = time.perf_counter()
    pip = chrooted(script, keep)
    assert pip.returncode == 0, pip.stderr
    print(f"Debian 11: pip install {wheel.name}[sweep]: {time.perf_counter() - t0:.1f} s")
    hs = f"{there}/venv/bin/hydraulic-servo"
    load = pathlib.Path(here) / "load.py"
    load.write_text(LOAD)
    out = {"run": f"{hs} run --scenario {SCENARIO} --jobs 1 --quiet",
           "sweep": f"{hs} " + " ".join(SWEEP), "load": f"{there}/venv/bin/python {there}/load.py 2",
           # fmpy 0.3.21, the newest for Python 3.9, reads no FMI 3.0 model
           # description of these FMUs (pyproject.toml, docs/wheel.md).
           "fmi3": f"{there}/venv/bin/python {there}/load.py 3",
           "run3": f"{hs} run --fmi 3 --scenario {SCENARIO} --jobs 1 --quiet --out fmi3"}
    out = {k: chrooted(f"cd {there}/empty && {v}") for k, v in out.items()}
    check_runs(out, f"{there}/venv", pathlib.Path(here) / "empty", versions=(2,))
    assert out["fmi3"].returncode != 0
    assert "unexpected keyword argument 'description'" in out["fmi3"].stderr, out["fmi3"].stderr
    # and the runner says so, in one line, instead of "rebuild it".
    assert out["run3"].returncode == 2, out["run3"].stderr
    assert "FMI 3.0 needs fmpy 0.3.24 or newer, which needs Python 3.10" in out["run3"].stderr
    assert "Traceback" not in out["run3"].stderr and "rebuild" not in out["run3"].stderr
