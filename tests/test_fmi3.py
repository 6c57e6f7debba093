"""The FMI 3.0 FMUs against the FMI 2.0 ones, through fmpy: the same
closed loop bit for bit (the runner's Gauss-Seidel loop, `--fmi 3`), the
plant's Model Exchange under CVode to 1e-9, and the directional and adjoint
derivatives against central differences at 100 random points each."""

import ctypes
import random

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Model, FMU3Slave

from cosim import runner, scenarios
from cosim.__main__ import main
from test_plant_me import (INPUTS, ME_STATES, NX, T_END, central_differences, check_columns,
                           random_point, u_profile)

FMI2 = runner.fmus_in(None, 2)
FMI3 = runner.fmus_in(None, 3)
PLANT3 = FMI3["plant"]
DAHLQUIST3 = PLANT3.parent / "Dahlquist.fmu"
SCENARIOS = {sc.name: sc for sc in scenarios.load(scenarios.DEFAULT_FILE)}


@pytest.fixture(scope="module", autouse=True)
def built():
    for p in [*FMI2.values(), *FMI3.values(), DAHLQUIST3]:
        if not p.is_file():
            pytest.fail(f"{p} is missing: run ./build-fmu.sh")


@pytest.mark.parametrize("name", ["realizable_sign", "realizable_sign_1ms_implicit"])
def test_the_closed_loop_is_bit_identical_in_both_versions(name):
    """Scenario 5, and the same at 1 ms with the implicit law: y, u and P1
    (and every other recorded signal) at every recorded point."""
    sc = SCENARIOS[name]
    r2 = runner.simulate(sc, FMI2, progress=None)
    r3 = runner.simulate(sc, FMI3, progress=None)
    for k in runner.BUFFER:
        a, b = r2.data[k], r3.data[k]
        assert np.array_equal(a.view(np.int64), b.view(np.int64)), (k, np.max(np.abs(a - b)))
    assert r2.metrics["ts5"] == r3.metrics["ts5"]
    assert [w[1:] for w in r2.warnings] == [w[1:] for w in r3.warnings]


def test_the_runner_runs_a_scenario_on_fmi3(tmp_path, capsys):
    assert main(["run", "--fmi", "3", "--scenario", "realizable_sign_1ms_implicit", "--quiet",
                 "--jobs", "1", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "realizable_sign_1ms_implicit" in out
    assert (tmp_path / "summary.md").is_file()


def me_run(path):
    """CVode on the plant's Model Exchange interface, u held on a 1 ms grid."""
    rows = []
    n = round(T_END / 1e-3)
    for k in range(n):
        rows.append((k * 1e-3, u_profile(k), 0.1))
        rows.append(((k + 1) * 1e-3, u_profile(k), 0.1))
    sig = np.array(rows, dtype=[("time", float), ("u", float), ("d", float)])
    return simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode",
                        relative_tolerance=1e-10, stop_time=T_END, input=sig,
                        output_interval=1e-3, output=["y", "v", "P1", "P2"])


def test_model_exchange_under_cvode_agrees_with_fmi2_to_1e_9():
    a, b = me_run(FMI2["plant"]), me_run(PLANT3)
    assert np.array_equal(a["time"], b["time"])
    for n in ["y", "v", "P1", "P2"]:
        scale = np.max(np.abs(a[n]))
        err = np.max(np.abs(a[n] - b[n])) / scale
        assert err <= 1e-9, (n, err)


def test_dahlquist_runs_in_both_interfaces():
    for kind in ["CoSimulation", "ModelExchange"]:
        r = simulate_fmu(str(DAHLQUIST3), fmi_type=kind, stop_time=1.0,
                         **({"solver": "CVode"} if kind == "ModelExchange" else {}))
        x = r["x"][-1]
        # der(x) = -k*x from x(0) = 1 with the start value k = 1.
        assert abs(x - np.exp(-1.0)) < 1e-5, (kind, x)


def _instance(cls, name):
    md = read_model_description(str(PLANT3))
    unzipped = extract(str(PLANT3))
    kind = md.modelExchange if cls is FMU3Model else md.coSimulation
    fmu = cls(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=kind.modelIdentifier,
              instanceName=name)
    fmu.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, vr


def test_directional_and_adjoint_derivatives_match_central_differences():
    """Model Exchange: the state derivatives and outputs by the states and
    inputs. Each column of J from fmi3GetDirectionalDerivative and each row
    from fmi3GetAdjointDerivative against central differences, and a random
    seed through both against the finite-difference J and its transpose."""
    rng = random.Random(11)
    fmu, vr = _instance(FMU3Model, "plant-me3")
    fmu.enterInitializationMode(startTime=0.0)
    fmu.setFloat64([vr["valve_bandwidth"]], [100.0])
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    outputs = ["y", "v", "P1", "P2", "Q1", "Q2", "F_hyd", "F_stop"]
    rows = [f"der({n})" for n in ME_STATES] + outputs
    knowns = ME_STATES + INPUTS
    row_vrs, known_vrs, out_vrs = [vr[r] for r in rows], [vr[n] for n in knowns], [vr[n] for n in outputs]

    def evaluate(z):
        fmu.setContinuousStates((ctypes.c_double * NX)(*z[:NX]), NX)
        fmu.setFloat64([vr[n] for n in INPUTS], z[NX:])
        dx = (ctypes.c_double * NX)()
        fmu.getContinuousStateDerivatives(dx, NX)
        return list(dx) + fmu.getFloat64(out_vrs)

    for _ in range(100):
        x, w = random_point(rng)
        z = x + w
        fd = central_differences(evaluate, z, knowns, len(rows))
        evaluate(z)
        dd = [[0.0] * len(knowns) for _ in rows]
        for j in range(len(knowns)):
            col = fmu.getDirectionalDerivative(row_vrs, [known_vrs[j]], [1.0])
            for i, c in enumerate(col):
                dd[i][j] = c
        adj = [fmu.getAdjointDerivative([row_vrs[i]], known_vrs, [1.0], nSensitivity=len(knowns))
               for i in range(len(rows))]
        check_columns(dd, fd, rows, ("directional", z))
        check_columns(adj, fd, rows, ("adjoint", z))
        seed_k = [rng.uniform(-1, 1) for _ in knowns]
        seed_u = [rng.uniform(-1, 1) for _ in rows]
        jv = fmu.getDirectionalDerivative(row_vrs, known_vrs, seed_k)
        vj = fmu.getAdjointDerivative(row_vrs, known_vrs, seed_u, nSensitivity=len(knowns))
        for i in range(len(rows)):
            want = sum(dd[i][j] * seed_k[j] for j in range(len(knowns)))
            assert abs(jv[i] - want) <= 1e-12 * max(1.0, sum(abs(dd[i][j]) for j in range(len(knowns))))
        for j in range(len(knowns)):
            want = sum(dd[i][j] * seed_u[i] for i in range(len(rows)))
            assert abs(vj[j] - want) <= 1e-12 * max(1.0, sum(abs(dd[i][j]) for i in range(len(rows))))
    fmu.terminate()
    fmu.freeInstance()


def test_co_simulation_adjoint_is_the_transpose_of_the_directional_derivative():
    rng = random.Random(12)
    fmu, vr = _instance(FMU3Slave, "plant-cs3")
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    rows = ["y", "v", "P1", "P2", "Q1", "Q2", "F_hyd", "F_stop"]
    row_vrs, in_vrs = [vr[n] for n in rows], [vr[n] for n in INPUTS]

    def outputs_at(w):
        fmu.setFloat64(in_vrs, w)
        return fmu.getFloat64(row_vrs)

    t = 0.0
    for _ in range(100):
        _, w = random_point(rng)
        fmu.setFloat64(in_vrs, w)
        fmu.doStep(t, 1e-3)
        t += 1e-3
        fd = central_differences(outputs_at, w, INPUTS, len(rows))
        fmu.setFloat64(in_vrs, w)
        adj = [fmu.getAdjointDerivative([row_vrs[i]], in_vrs, [1.0], nSensitivity=3)
               for i in range(len(rows))]
        check_columns(adj, fd, rows, ("CS adjoint", t, w))
    fmu.terminate()
    fmu.freeInstance()
