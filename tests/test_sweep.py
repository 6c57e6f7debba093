"""`python -m cosim sweep`: sampling, parameter checks, failed runs as rows,
a sweep row against a single `cosim run`, and the same sweep on a real Dask
cluster (a `dask scheduler` and two `dask worker` processes on 127.0.0.1),
also with one worker killed mid-sweep."""

import contextlib
import csv
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from cosim import native, runner, scenarios, sweep

ROOT = runner.ROOT
DASK = os.path.join(os.path.dirname(sys.executable), "dask")
SCENARIO = "realizable_sign"
KL = "plant.kl=120000:180000"


def cosim(*args, timeout=600):
    """`python -m cosim ARGS` from the repository root; its CompletedProcess."""
    p = subprocess.run([sys.executable, "-m", "cosim", *args], cwd=ROOT, capture_output=True, text=True,
                       timeout=timeout)
    assert p.returncode == 0, p.stderr
    return p


def table(path):
    """sweep.csv without the wall_s column (the one column that is a measurement)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    i = rows[0].index("wall_s")
    return [r[:i] + r[i + 1:] for r in rows]


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    """The 8-sample sweep of scenario 5 over kl on the default LocalCluster."""
    out = tmp_path_factory.mktemp("local")
    cosim("sweep", SCENARIO, "--vary", KL, "--samples", "8", "--seed", "3", "--out", str(out), "--quiet")
    return out


# --- sampling and arguments ---------------------------------------------------

def test_latin_hypercube_has_one_point_per_stratum_and_is_seeded():
    u = sweep.latin_hypercube(50, 3, seed=7)
    assert u.shape == (50, 3) and (u >= 0).all() and (u < 1).all()
    for j in range(3):
        assert sorted(np.floor(u[:, j] * 50).astype(int)) == list(range(50))
    assert np.array_equal(u, sweep.latin_hypercube(50, 3, seed=7))
    assert not np.array_equal(u, sweep.latin_hypercube(50, 3, seed=8))


def test_grid_is_the_full_factorial():
    axes = [sweep.parse_vary("plant.kl=1:3:3", grid=True), sweep.parse_vary("controller.lambda=60:120:2", grid=True)]
    pts = sweep.draw(axes, None, 0, grid=True)
    assert [(p["plant.kl"], p["controller.lambda"]) for p in pts] == [
        (1.0, 60.0), (1.0, 120.0), (2.0, 60.0), (2.0, 120.0), (3.0, 60.0), (3.0, 120.0)]


def test_random_samples_lie_in_the_box():
    axes = [sweep.parse_vary(KL, grid=False), sweep.parse_vary("controller.lambda=60:120", grid=False)]
    pts = sweep.draw(axes, 20, 1, grid=False)
    assert len(pts) == 20
    assert all(120000 <= p["plant.kl"] <= 180000 and 60 <= p["controller.lambda"] <= 120 for p in pts)


@pytest.mark.parametrize("text, grid, needle", [
    ("plant.kl=1", False, "LO:HI"),
    ("plant.kl=2:1", False, "LO <= HI"),
    ("plant.kl=1:2", True, "LO:HI:COUNT"),
    ("pump.kl=1:2", False, "plant.NAME or controller.NAME"),
    ("plant.kl=a:b", False, "numbers"),
])
def test_bad_vary_is_refused(text, grid, needle):
    with pytest.raises(ValueError, match=needle):
        sweep.parse_vary(text, grid)


@pytest.mark.parametrize("key, needle", [
    ("plant.nope", "no variable"),
    ("plant.y", "only parameters"),  # an output
    ("plant.u", "connected"),  # driven by the controller
    ("controller.law", "only Real"),  # an Enumeration
])
def test_unsweepable_variables_are_refused(key, needle):
    with pytest.raises(ValueError, match=needle):
        sweep.check_axes([sweep.Axis(key, 0.0, 1.0)])


def test_override_sets_tables_and_master_sources():
    (sc,) = scenarios.select(scenarios.load(), [SCENARIO])
    o = scenarios.override(sc, {"plant.kl": 1.0, "controller.lambda": 2.0, "plant.d": 0.3,
                                "controller.y_ref": 0.1})
    assert (o.plant["kl"], o.controller["lambda"], o.d, o.y_ref) == (1.0, 2.0, 0.3, 0.1)
    assert sc.plant["kl"] == 150000.0 and sc.d == 0.1  # the original is unchanged


# --- the sweep ----------------------------------------------------------------

def test_failed_runs_are_rows_with_their_message(tmp_path):
    """B < 0 is refused at initialization and d = 30 m/s drives the rod out of
    the stroke (the paper's open stroke: end stops off): three rows with the
    FMU's message, one good row, no gap."""
    open_stroke = tmp_path / "scenarios.toml"
    open_stroke.write_text(scenarios.DEFAULT_FILE.read_text() + f"""
[[scenario]]
name = "open_stroke"
title = "{SCENARIO} without end stops"
plant = {{ end_stops = false }}
controller = {{ law = "ISMC_realizable", switching = "sign", lambda = 90.0 }}
""")
    cosim("sweep", "open_stroke", "--file", str(open_stroke), "--grid", "--vary", "plant.B=-1e9:2.2e9:2",
          "--vary", "plant.d=0.1:30:2", "--out", str(tmp_path), "--quiet")
    rows = sweep.read_csv(tmp_path / "sweep.csv")
    assert [r["sample"] for r in rows] == ["0", "1", "2", "3"]
    status = {(float(r["plant.B"]), float(r["plant.d"])): r["status"] for r in rows}
    assert "B = -1e9 Pa (-1e4 bar) is below its minimum 1000000 Pa (10 bar)" in status[-1e9, 0.1]
    assert "B = -1e9 Pa (-1e4 bar) is below its minimum 1000000 Pa (10 bar)" in status[-1e9, 30.0]
    assert "the rod leaves the stroke" in status[2.2e9, 30.0]
    assert status[2.2e9, 0.1] == "ok"
    assert all(r["Ts5"] == "" for r in rows if r["status"] != "ok")
    summary = (tmp_path / "summary.md").read_text()
    assert "## Failures: 3" in summary and "leaves the stroke" in summary
    assert (tmp_path / "sweep.png").stat().st_size > 10_000


def test_sweep_outputs(local_sweep):
    rows = sweep.read_csv(local_sweep / "sweep.csv")
    assert list(rows[0]) == ["sample", "plant.kl", "Ts5", "overshoot", "SSE", "v_ripple", "P_min", "P_max",
                             "u_std", "P_min_50ms", "P_max_50ms", "status", "wall_s"]
    assert len(rows) == 8 and all(r["status"] == "ok" for r in rows)
    summary = (local_sweep / "summary.md").read_text()
    for needle in ("| 5 % |", "| 50 % |", "| 95 % |", "## Worst sample", "## Failures: 0", "Latin hypercube"):
        assert needle in summary
    assert (local_sweep / "sweep.png").stat().st_size > 10_000


def test_same_command_same_table(local_sweep, tmp_path):
    cosim("sweep", SCENARIO, "--vary", KL, "--samples", "8", "--seed", "3", "--out", str(tmp_path), "--quiet")
    assert table(tmp_path / "sweep.csv") == table(local_sweep / "sweep.csv")


def test_sweep_row_equals_a_single_cosim_run(local_sweep, tmp_path):
    """The row of one kl against `python -m cosim run --set plant.kl=...`
    (the fmpy runner): the same Ts5 and overshoot in its summary.md, and the
    same values to the last bit through `cosim.runner.simulate`."""
    row = sweep.read_csv(local_sweep / "sweep.csv")[0]
    cosim("run", "--scenario", SCENARIO, "--set", f"plant.kl={row['plant.kl']}", "--jobs", "1", "--quiet",
          "--out", str(tmp_path))
    lines = (tmp_path / "summary.md").read_text().splitlines()
    head = [c.strip() for c in next(ln for ln in lines if ln.startswith("| # |")).split("|")]
    line = next(ln for ln in lines if f"| `{SCENARIO}` |" in ln)
    cells = [c.strip() for c in line.split("|")]
    ts5, overshoot = cells[head.index("Ts5% [s]")], cells[head.index("overshoot %")]
    assert ts5 == f"{float(row['Ts5']):.3f}" and overshoot == f"{100 * float(row['overshoot']):.1f}"
    (sc,) = scenarios.select(scenarios.load(), [SCENARIO])
    m = runner.simulate(scenarios.override(sc, {"plant.kl": float(row["plant.kl"])}), progress=None).metrics
    assert (m["ts5"], m["overshoot"], m["sse"], m["v_ripple"]) == tuple(
        float(row[c]) for c in ("Ts5", "overshoot", "SSE", "v_ripple"))
    assert (min(m["P1_min"], m["P2_min"]), max(m["P1_max"], m["P2_max"])) == (
        float(row["P_min"]), float(row["P_max"]))


# --- on a real Dask cluster ---------------------------------------------------

def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def dask_cluster(workers=2):
    """A `dask scheduler` and `workers` single-threaded `dask worker`s (no
    nanny, so a killed worker stays dead) on 127.0.0.1; stopped on exit."""
    from distributed import Client

    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "cwd": ROOT, "env": env}
    procs = [subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], **quiet)]
    try:
        for i in range(workers):
            procs.append(subprocess.Popen([DASK, "worker", address, "--host", "127.0.0.1", "--nthreads", "1",
                                           "--no-nanny", "--no-dashboard", "--name", f"w{i}"], **quiet))
        with Client(address, timeout="60s") as client:
            client.wait_for_workers(workers, timeout=120)
            yield address, client, procs[1:]
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_cluster_sweep_equals_local(local_sweep, tmp_path):
    with dask_cluster() as (address, _, _):
        p = cosim("sweep", SCENARIO, "--vary", KL, "--samples", "8", "--seed", "3", "--scheduler", address,
                  "--out", str(tmp_path), "--quiet")
    assert "8 runs (0 failed)" in p.stdout
    assert table(tmp_path / "sweep.csv") == table(local_sweep / "sweep.csv")
    assert f"scheduler: {address}" in (tmp_path / "summary.md").read_text()


def test_killed_worker_mid_sweep_still_gives_the_whole_table(local_sweep, tmp_path):
    """One of the two workers is killed (SIGKILL) while it holds sweep tasks;
    Dask runs them again on the other, and the table is complete and the same."""
    (sc,) = scenarios.select(scenarios.load(), [SCENARIO])
    axes = [sweep.parse_vary(KL, grid=False)]
    with dask_cluster() as (address, client, workers):
        result = {}

        def go():
            try:
                result["sweep"] = sweep.run(sc, axes, samples=8, seed=3, scheduler=address, progress=False)
            except BaseException as e:  # reported by the assertion below
                result["error"] = e

        th = threading.Thread(target=go)
        th.start()
        name_of = {a: w["name"] for a, w in client.scheduler_info()["workers"].items()}
        victim, held = None, []
        deadline = time.monotonic() + 120
        while victim is None and th.is_alive() and time.monotonic() < deadline:
            for addr, keys in client.processing().items():
                keys = [k for k in keys if str(k).startswith(f"{SCENARIO}-")]
                if keys:
                    victim = workers[int(name_of[addr][1:])]  # named w0, w1
                    held = keys
                    victim.send_signal(signal.SIGKILL)
                    break
            time.sleep(0.005)
        th.join(timeout=600)
        survivor = next(p for p in workers if p is not victim)
    assert victim is not None, "no worker was seen holding a sweep task"
    assert "error" not in result, result.get("error")
    sw = result["sweep"]
    assert [r["status"] for r in sw.rows] == ["ok"] * 8
    # The tasks the victim held were finished by the survivor.
    samples = {int(str(k).rsplit("-", 1)[1]) for k in held}
    assert any(sw.rows[i]["worker"] == survivor.pid for i in samples), (samples, [r["worker"] for r in sw.rows])
    sweep.write_outputs(sw, tmp_path)
    assert table(tmp_path / "sweep.csv") == table(local_sweep / "sweep.csv")


@pytest.mark.parametrize("args, needle", [
    ([], "missing --step"),
    (["--step", "x"], "--step: cannot read \"x\" as a number"),
    (["--bogus"], "unknown argument \"--bogus\""),
    (["--real", "pump", "1", "2"], "expected plant or controller"),
])
def test_cosim_loop_refuses_bad_arguments(args, needle):
    p = subprocess.run([str(native.binary()), "--plant-vrs", "0,1,2,3,4,5", "--controller-vrs", "0,1,2,3,4,5",
                        *args], capture_output=True, text=True)
    assert p.returncode == 2 and needle in p.stderr and "usage: cosim-loop" in p.stderr, p.stderr
