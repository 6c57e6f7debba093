"""The guide (docs/guide/) and the other notes under docs/, with the README:
every relative link resolves, anchors included; every command block is run
here, or names the test or the campaign that runs it; the Python examples
run from an empty temporary folder; and the counts the text quotes (the
scenarios, the FMUs) are those of the code."""

import os
import pathlib
import re
import subprocess
import sys

import pytest

from conftest import DIST, PACKED, PACKED3, ROOT

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
GUIDE = sorted((ROOT / "docs" / "guide").glob("*.md"))
FENCE = re.compile(r"^```(\w*)\n(.*?)^```\n", flags=re.S | re.M)


def rel(path):
    return path.relative_to(ROOT).as_posix()


def prose(text):
    """The text without its fenced blocks and inline code."""
    text = FENCE.sub("", text)
    return re.sub(r"`[^`\n]*`", "", text)


def blocks(path, lang):
    return [code for k, code in FENCE.findall(path.read_text()) if k == lang]


# --- links -------------------------------------------------------------------------

def slug(heading):
    """GitHub's anchor for a Markdown heading."""
    text = re.sub(r"`", "", heading.strip().lower())
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path):
    seen, out = {}, set()
    for heading in re.findall(r"^#{1,6} (.+)$", FENCE.sub("", path.read_text()), flags=re.M):
        base = slug(heading)
        n = seen.get(base, 0)
        seen[base] = n + 1
        out.add(base if n == 0 else f"{base}-{n}")
    return out


def links(path):
    for target in re.findall(r"\]\(([^)\s]+)\)", prose(path.read_text())):
        if re.match(r"[a-z]+:", target):
            continue
        yield target


def test_the_slug_is_githubs():
    assert slug("FMI 3.0") == "fmi-30"
    assert slug("Two commands, on a fresh machine") == "two-commands-on-a-fresh-machine"
    assert slug("What is checked, at every run of `./test.sh` (as root)") == \
        "what-is-checked-at-every-run-of-testsh-as-root"


@pytest.mark.parametrize("doc", DOCS, ids=rel)
def test_every_relative_link_resolves(doc):
    bad = []
    for target in links(doc):
        file, _, anchor = target.partition("#")
        dest = (doc.parent / file).resolve() if file else doc
        if not dest.exists():
            bad.append(f"{target}: no such file")
        elif not str(dest).startswith(str(ROOT)):
            bad.append(f"{target}: outside the repository")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            bad.append(f"{target}: no heading #{anchor} in {rel(dest)}")
    assert not bad, bad


def test_the_guide_has_its_topics_and_the_index_links_each():
    names = {p.name for p in GUIDE}
    assert names >= {"index.md", "using-the-fmus.md", "runner.md", "paper-results.md",
                     "beyond-the-paper.md", "linearization.md", "sweeps.md", "fmi3.md",
                     "performance.md", "reliability.md", "conventions.md", "variables.md",
                     "export-your-model.md"}, names
    index = (ROOT / "docs" / "guide" / "index.md").read_text()
    missing = [n for n in sorted(names - {"index.md"}) if f"]({n})" not in index]
    assert not missing, missing
    assert "no HTML rendering is needed" in index


def test_the_variables_tables_live_in_the_guide_and_the_build_writes_them_there():
    text = (ROOT / "docs" / "guide" / "variables.md").read_text()
    for ident in ("HydraulicServo", "IntegralSMC"):
        assert f"<!-- variables:{ident} -->" in text and f"<!-- /variables:{ident} -->" in text
    assert "<!-- variables:" not in (ROOT / "README.md").read_text()
    assert "fmu-pack docs docs/guide/variables.md include/fmu_value_references.h" in \
        (ROOT / "build-fmu.sh").read_text()
    assert "docs/guide/variables.md" in (ROOT / "test.sh").read_text()


def test_the_variables_tables_are_current(tmp_path):
    copy = tmp_path / "variables.md"
    copy.write_text((ROOT / "docs" / "guide" / "variables.md").read_text())
    out = subprocess.run([str(ROOT / "target" / "release" / "fmu-pack"), "docs", str(copy),
                          str(tmp_path / "vr.h")], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert copy.read_text() == (ROOT / "docs" / "guide" / "variables.md").read_text()


# --- the Python examples of the guide ---------------------------------------------------

SETUP = blocks(ROOT / "docs" / "guide" / "using-the-fmus.md", "sh")[0]
PYTHON = [(doc, code) for doc in GUIDE for code in blocks(doc, "python")]


def test_the_guide_has_python_examples():
    # Open loop, Model Exchange, the closed loop by hand, the Error state, SSP, FMI 3.0.
    assert len(PYTHON) >= 6
    assert SETUP.strip() == 'export HYDRAULIC_SERVO_DIST="$(pwd)/dist"'


@pytest.mark.parametrize("doc, code", PYTHON,
                         ids=[f"{rel(d)}-{i + 1}" for i, (d, _) in enumerate(PYTHON)])
def test_a_python_example_runs_from_an_empty_folder(doc, code, tmp_path):
    """The guide's set-up line in the checkout, then the block in an empty folder."""
    assert "dist/" not in code.replace("the checkout's dist/", ""), "a relative path to dist/"
    where = tmp_path / "anywhere"
    where.mkdir()
    env = dict(os.environ)
    env.pop("HYDRAULIC_SERVO_DIST", None)
    script = (f"set -euo pipefail\ncd '{ROOT}'\n{SETUP}\ncd '{where}'\n"
              f"'{sys.executable}' - <<'PYBLOCK'\n{code}PYBLOCK\n")
    out = subprocess.run(["bash", "-c", script], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, f"stdout:\n{out.stdout}\nstderr:\n{out.stderr}"


# --- the shell blocks of the README and docs/ -----------------------------------------------
#
# Each block, by its first line, is run here as pasted ("run"), run here with
# the named replacements that make it small ("small": fewer samples, a shorter
# run, the same commands), or run elsewhere ("elsewhere": the files named run
# it, or its every step, and the test checks that they still say so). A block
# without an entry fails, so a new block is run or says where it is.

SMALL_SAMPLES = [("--samples 200", "--samples 3"), ("--samples 10000", "--samples 3")]
SHORT_RUN = [("--scenario realizable_sign --out results",
              "--scenario realizable_sign --set stop_time=0.05 --out results"),
             ("--set controller.switching=sat", "--set controller.switching=sat --set stop_time=0.05")]

SH = {
    # README
    'ROOT=$(pwd)              # the checkout':
        ("readme", "tests/test_readme.py runs the quickstarts from an empty folder"),
    'ROOT=$(pwd)              # the checkout, where dist/python/ is':
        ("readme", "tests/test_readme.py runs the quickstarts from an empty folder"),
    # docs/wheel.md: a fresh venv, the wheel, a run and a sweep.
    "python3 -m venv venv":
        ("elsewhere", {"tests/test_wheel.py": ["venv", "realizable_sign_1ms_implicit", "--samples"]}),
    "./paper.sh    # setup, build dist/*.fmu, run the 18 closed-loop scenarios (the paper's 7, 7 at "
    "0.1 ms to 2 ms, and 4 with a real valve and sensors) in parallel, print the summary":
        ("elsewhere", {".ci/run": ["./test.sh"],
                       "paper.sh": ["scripts/setup.sh", "./build-fmu.sh", "cosim ssp", "cosim limits",
                                    "cosim run"],
                       "test.sh": ["scripts/setup.sh", "./build-fmu.sh", "pytest tests/"],
                       "tests/test_closed_loop.py": ["scenarios.load()"],
                       "tests/test_ssp.py": ['"ssp"'],
                       "tests/test_plant_limits.py": ["limits"]}),
    # docs/guide/using-the-fmus.md
    'export HYDRAULIC_SERVO_DIST="$(pwd)/dist"':
        ("elsewhere", {"tests/test_docs.py": ["SETUP = blocks("]}),
    # docs/guide/runner.md
    ".venv/bin/hydraulic-servo run --scenario realizable_sign --out results": ("small", SHORT_RUN),
    ".venv/bin/hydraulic-servo run --list": ("run", []),
    ".venv/bin/hydraulic-servo run --scenario realizable_sign --set controller.lambda=60 "
    "--set controller.switching=sat": ("small", SHORT_RUN),
    # docs/guide/linearization.md
    ".venv/bin/python -m cosim linearize --y 0.2 --out results/linearize":
        ("run", ["omega_n = 854.1", "omega_n = 790.5867"]),
    # docs/guide/sweeps.md
    ".venv/bin/python -m cosim sweep realizable_sign --vary plant.kl=120000:180000 \\":
        ("small", SMALL_SAMPLES + [("plant.kl=120000:180000:7", "plant.kl=120000:180000:2"),
                                   ("controller.lambda=60:120:5", "controller.lambda=60:120:2")]),
    ".venv/bin/dask scheduler --port 8786                               # on HOST":
        ("elsewhere", {"tests/test_sweep.py": ['"scheduler"', '"worker"', "--scheduler"]}),
    # docs/guide/beyond-the-paper.md
    ".venv/bin/hydraulic-servo sweep realistic_1ms --vary plant.valve_bandwidth=30:300 \\":
        ("small", SMALL_SAMPLES),
    # docs/guide/beyond-the-paper.md and docs/encoder-grid.md: 4320 runs a command
    # (2.5 minutes of both vCPUs); its corners and centre run through fmpy.
    ".venv/bin/python scripts/encoder_grid.py results/encoder-grid --map "
    "docs/figures/encoder_robustness_map.png":
        ("elsewhere", {"tests/test_encoder_grid.py": ["y_resolution", "y_noise"],
                       "scripts/encoder_grid.py": ["--untold", "--map"]}),
    # docs/guide/reliability.md: a fuzzing campaign, TARGET and SECONDS to choose.
    "rm -rf fuzz/work/TARGET && FUZZ_ASAN=0 nice -n 19 scripts/fuzz.sh TARGET SECONDS 10000000":
        ("elsewhere", {".ci/run": ["scripts/fuzz.sh --all 60"]}),
    # docs/guide/export-your-model.md: run in order, in one shell, outside the repository.
    "cargo fmu new msd": ("elsewhere", {"tests/test_cargo_fmu.py": ["export-your-model.md", "guide_blocks()"]}),
    "cargo test": ("elsewhere", {"tests/test_cargo_fmu.py": ["export-your-model.md", "guide_blocks()"]}),
    "sed -i 's/^authors = .*/authors = [\"Ada Lovelace <ada@example.org>\"]/' Cargo.toml":
        ("elsewhere", {"tests/test_cargo_fmu.py": ["guide_blocks()", "Ada Lovelace"]}),
    "cargo fmu build": ("elsewhere", {"tests/test_cargo_fmu.py": ["guide_blocks()"]}),
    "cargo fmu check target/fmu/Msd.fmu target/fmu/fmi3/Msd.fmu":
        ("elsewhere", {"tests/test_cargo_fmu.py": ["guide_blocks()"]}),
    "python - <<'PY'": ("elsewhere", {"tests/test_cargo_fmu.py": ["guide_blocks()"]}),
}

SH_BLOCKS = [(doc, code) for doc in DOCS for code in blocks(doc, "sh")]


def first_line(code):
    return code.splitlines()[0].rstrip()


def test_every_shell_block_is_run_or_says_where():
    unknown = [f"{rel(d)}: {first_line(c)}" for d, c in SH_BLOCKS if first_line(c) not in SH]
    assert not unknown, unknown
    stale = sorted(set(SH) - {first_line(c) for _, c in SH_BLOCKS})
    assert not stale, stale


@pytest.mark.parametrize("key", [k for k, (mode, _) in SH.items() if mode == "elsewhere"])
def test_a_block_run_elsewhere_is_still_run_there(key):
    for name, needles in SH[key][1].items():
        text = (ROOT / name).read_text()
        missing = [n for n in needles if n not in text]
        assert not missing, (name, missing)


def scratch(tmp_path):
    """A folder laid out as the checkout's root for the commands (.venv, dist,
    target, scripts, cosim), where results/ and docs/figures/ are its own: a
    block that writes a committed figure writes it here."""
    for name in (".venv", "dist", "target", "scripts", "cosim", "fuzz"):
        (tmp_path / name).symlink_to(ROOT / name)
    (tmp_path / "docs" / "figures").mkdir(parents=True)
    return tmp_path


RUN_HERE = [(d, c) for d, c in SH_BLOCKS if SH.get(first_line(c), ("",))[0] in ("run", "small")]


@pytest.mark.parametrize("doc, code", RUN_HERE,
                         ids=[f"{rel(d)}:{first_line(c)[:50]}" for d, c in RUN_HERE])
def test_a_shell_block_runs(doc, code, tmp_path):
    mode, what = SH[first_line(code)]
    expect = []
    if mode == "small":
        for old, new in what:
            code = code.replace(old, new)
    else:
        expect = what
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("HYDRAULIC_SERVO_DIST", None)
    out = subprocess.run(["bash", "-c", "set -euo pipefail\n" + code], cwd=scratch(tmp_path), env=env,
                         capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, f"{code}\nstdout:\n{out.stdout}\nstderr:\n{out.stderr}"
    missing = [e for e in expect if e not in out.stdout]
    assert not missing, (missing, out.stdout)


# --- the counts the text quotes ---------------------------------------------------------

WORDS = {"two": 2, "three": 3, "four": 4, "six": 6, "seven": 7}


def all_text():
    return {rel(d): d.read_text() for d in DOCS}


def test_the_scenario_counts_are_the_files():
    from cosim import scenarios

    found = scenarios.load()
    listed = subprocess.run([sys.executable, "-m", "cosim", "run", "--list"], cwd=ROOT, capture_output=True,
                            text=True, timeout=120, check=True).stdout.strip().splitlines()[1:]
    assert len(listed) == len(found)
    quoted = []
    for name, text in all_text().items():
        flat = " ".join(text.split())
        for pattern in (r"\bthe (\d+) (?:closed-loop )?scenarios of `cosim/scenarios\.toml`",
                        r"\brun the (\d+) closed-loop scenarios", r"\bprints the (\d+) scenarios"):
            quoted += [(name, int(n)) for n in re.findall(pattern, flat)]
    assert len(quoted) >= 3, quoted
    wrong = [q for q in quoted if q[1] != len(found)]
    assert not wrong, (len(found), wrong)
    # The breakdown the README gives: the paper's seven at 10 us, four with a
    # real valve and sensors, the rest sampled at 0.1 ms to 2 ms.
    paper = [s for s in found if s.step == 1e-5]
    real = [s for s in found if s.name.startswith("realistic")]
    sampled = [s for s in found if s not in paper and s not in real]
    assert (len(paper), len(sampled), len(real)) == (7, 7, 4)
    assert all(1e-4 <= s.step <= 2e-3 for s in sampled)
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert (f"(the paper's {len(paper)}, {len(sampled)} at 0.1 ms to 2 ms, and {len(real)} with a real valve "
            "and sensors)") in readme


def test_the_paper_results_table_has_a_row_per_scenario_it_names():
    from cosim import scenarios

    text = (ROOT / "docs" / "guide" / "paper-results.md").read_text()
    rows = re.findall(r"^\| (\d+) \| [^|]* \| `([\w]+)` \|", text, flags=re.M)
    names = [s.name for s in scenarios.load()]
    assert [n for _, n in rows] == names[:len(rows)]
    assert f"Its {len(rows)} rows are the first {len(rows)} scenarios" in " ".join(text.split())
    assert all(n.startswith("realistic_") for n in names[len(rows):])


def test_the_fmu_counts_are_the_builds():
    models = len(PACKED)
    assert models == len(PACKED3) == 3
    readme = (ROOT / "README.md").read_text()
    flat = " ".join(readme.split())
    count = WORDS[re.search(r"as \*\*(\w+) FMUs", flat).group(1)]
    per = WORDS[re.search(r"(\w+) models, each packed as an FMI 2\.0 and an FMI 3\.0 FMU", flat).group(1)]
    assert (count, per) == (2 * models, models)
    table = re.findall(r"^\| `(dist/[^`]+\.fmu)` \| (2\.0|3\.0) \|", readme, flags=re.M)
    assert len(table) == count
    built = sorted([rel(p) for p in DIST.glob("*.fmu")] + [rel(p) for p in (DIST / "fmi3").glob("*.fmu")])
    assert sorted(f for f, _ in table) == built
    assert all((v == "3.0") == f.startswith("dist/fmi3/") for f, v in table)
    aarch64 = DIST / "aarch64-linux"
    if aarch64.is_dir():  # built as root only
        assert sorted(p.name for p in aarch64.glob("*.fmu")) == sorted(pathlib.Path(f).name for f, v in table
                                                                        if v == "2.0")


def test_no_text_says_the_fmus_are_two_fmi2_fmus():
    hits = [name for name, text in all_text().items()
            if re.search(r"\btwo \**FMI 2\.0 FMUs", " ".join(text.split()))]
    assert not hits, hits


def test_shell_blocks_use_the_venv_python():
    bare = [f"{rel(d)}: {ln.strip()}" for d, c in SH_BLOCKS for ln in c.splitlines()
            if re.match(r"\s*(PYTHONPATH=\S+ )?python3? -m cosim", ln)]
    assert not bare, bare
