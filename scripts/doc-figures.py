"""Makes the figures and reference results shipped in each FMU's documentation/.

    .venv/bin/python scripts/doc-figures.py      (after ./build-fmu.sh)

writes, from the FMUs in dist/ (and target/release/cosim-loop):

- fmu-plant/documentation/figures/step.png, bode.png;
  fmu-plant/documentation/reference/HydraulicServo_{in,ref}.csv, _ref.opt
- fmu-controller/documentation/figures/scenario5.png, observer_1ms.png;
  fmu-controller/documentation/reference/IntegralSMC_{in,ref}.csv, _ref.opt
- fmu-dahlquist/documentation/figures/decay.png;
  fmu-dahlquist/documentation/reference/Dahlquist_ref.csv, _ref.opt

They are committed; build-fmu.sh only packs them. Every run is deterministic
(same FMUs, same files). tests/test_doc_reference.py replays each reference
input through the packed FMU and compares with the _ref.csv.

The reference results follow the FMI Cross-Check layout: <id>_in.csv (time
and the inputs, one row per communication point), <id>_ref.csv (time and
the outputs) and <id>_ref.opt (StartTime, StopTime, StepSize, RelTol, and
the comparison tolerance of this project). Semantics: Co-Simulation with the
step StepSize and every parameter at its default; at each row's time t_k the
inputs of that row are set, then the outputs are read (so a direct-feedthrough
output sees the inputs of t_k), then fmi2DoStep(t_k, StepSize).
"""

from __future__ import annotations

import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from cosim import linearize, native, runner, scenarios  # noqa: E402
from doc_reference import COMPARE_REL_TOL, REFERENCES, replay  # noqa: E402

DIST = ROOT / "dist"
PNG = {"dpi": 100, "metadata": {"Software": None}}
plt.rcParams.update({"font.size": 10, "axes.grid": True, "grid.alpha": 0.3,
                     "figure.figsize": (8, 4.8), "lines.linewidth": 1.2})


def out(crate: str, sub: str, name: str) -> pathlib.Path:
    p = ROOT / crate / "documentation" / sub / name
    p.parent.mkdir(parents=True, exist_ok=True)
    return p


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, **PNG)
    plt.close(fig)
    print(f"wrote {path.relative_to(ROOT)} ({path.stat().st_size // 1024} kB)")


# -- the plant ---------------------------------------------------------------

def plant_step():
    """From the still start at y = 0.2 m (init = equilibrium), u = u_trim for
    10 ms, then u_trim + 1 mA; every other parameter at its default."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    path = DIST / "HydraulicServo.fmu"
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="step")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["init"]], [2])
    fmu.setReal([vr["y_start"]], [0.2])
    fmu.exitInitializationMode()
    u_trim = fmu.getReal([vr["u_trim"]])[0]
    h, t_step, stop = 1e-4, 0.01, 0.2
    names = ["y", "v", "P1", "P2"]
    rows = []
    for k in range(round(stop / h) + 1):
        t = k * h
        u = u_trim + (1e-3 if t >= t_step - 1e-12 else 0.0)
        fmu.setReal([vr["u"]], [u])
        rows.append([t, u, *fmu.getReal([vr[n] for n in names])])
        if k < round(stop / h):
            fmu.doStep(t, h)
    fmu.terminate()
    fmu.freeInstance()
    r = np.array(rows)
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(8, 6.2))
    ax[0].plot(r[:, 0], 1e3 * r[:, 1], color="k")
    ax[0].set_ylabel("u [mA]")
    ax[1].plot(r[:, 0], 1e3 * r[:, 2])
    ax[1].set_ylabel("y [mm]")
    ax[2].plot(r[:, 0], 1e-5 * r[:, 4], label="P1")
    ax[2].plot(r[:, 0], 1e-5 * r[:, 5], label="P2")
    ax[2].set_ylabel("pressure [bar]")
    ax[2].set_xlabel("t [s]")
    ax[2].legend(loc="center right")
    fig.suptitle(f"HydraulicServo: step of +1 mA on the holding current u_trim = {1e6 * u_trim:.2f} µA\n"
                 "from rest at y = 0.2 m (Co-Simulation, h = 0.1 ms, defaults, init = equilibrium)")
    save(fig, out("fmu-plant", "figures", "step.png"))
    return {"u_trim": u_trim, "y_end": r[-1, 2], "v_end": r[-1, 3]}


def plant_bode():
    """Linearization about the rest at y = 0.2 m (d = F_load = 0) through the
    Model Exchange interface (cosim.linearize: trim, then the FMU's
    directional derivatives), y/u."""
    m = linearize.MEModel(DIST / "HydraulicServo.fmu", {})
    try:
        x0, u0, _ = linearize.trim(m, 0.2)
        lin = linearize.linear_model(m, x0, u0)
    finally:
        m.close()
    eig = np.linalg.eigvals(np.asarray(lin["A"]))
    wn, zeta = linearize.hydraulic_mode(eig)
    w = linearize.frequencies(eig, wn)
    g = linearize.frequency_response(lin, w)
    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 5.6))
    ax[0].semilogx(w, 20 * np.log10(np.abs(g)))
    ax[0].set_ylabel("|y/u| [dB re 1 m/A]")
    ax[1].semilogx(w, np.degrees(np.unwrap(np.angle(g))))
    ax[1].set_ylabel("phase [°]")
    ax[1].set_xlabel("ω [rad/s]")
    for a in ax:
        a.axvline(wn, color="C3", ls="--", lw=0.8)
    ax[0].annotate(f"hydraulic mode ω_n = {wn:.0f} rad/s, ζ = {zeta:.3f}", (wn, ax[0].get_ylim()[1]),
                   xytext=(-6, -14), textcoords="offset points", ha="right", color="C3")
    fig.suptitle(f"HydraulicServo: Bode plot of y/u, linearized at rest at y = 0.2 m\n"
                 f"(u0 = {1e6 * u0:.2f} µA, d = F_load = 0, defaults; Model Exchange Jacobian)")
    save(fig, out("fmu-plant", "figures", "bode.png"))
    return {"omega_n": wn, "zeta": zeta, "u0": u0}


# -- the controller ----------------------------------------------------------

def scenario(name):
    return scenarios.select(scenarios.load(), [name])[0]


def controller_scenario5():
    """Scenario 5 (ISMC_realizable, sign, λ = 90, explicit, h = 10 µs) in the
    native master, plant FMU and controller FMU."""
    sc = scenario("realizable_sign")
    run = native.simulate(sc, record=True)
    if run.status != "ok":
        raise SystemExit(f"scenario 5: {run.status}")
    t, d = run.t, run.data
    n = np.searchsorted(t, 1.0)
    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 5.6))
    ax[0].plot(t[:n], 1e3 * d["y"][:n], label="y")
    ax[0].axhline(1e3 * sc.y_ref, color="k", ls=":", lw=0.8, label="y_ref")
    ax[0].set_ylabel("y [mm]")
    ax[0].legend(loc="lower right")
    ax[1].plot(t[:n], 1e3 * d["u"][:n], lw=0.5, color="C1", alpha=0.35, label="u (switches at 10 µs)")
    w = round(1e-3 / sc.step)
    mean = np.convolve(d["u"][:n], np.ones(w) / w, mode="valid")
    ax[1].plot(t[w - 1:n], 1e3 * mean, color="k", lw=1.0, label="u averaged over 1 ms")
    ax[1].set_ylabel("u [mA]")
    ax[1].legend(loc="lower left")
    ax[1].set_xlabel("t [s]")
    mt = run.metrics
    fig.suptitle(f"IntegralSMC, scenario 5: ISMC_realizable, sign, λ = 90, explicit, h = 10 µs\n"
                 f"with the HydraulicServo FMU: Ts5% {mt['ts5']:.3f} s, overshoot "
                 f"{100 * mt['overshoot']:.2f} %, SSE {100 * mt['sse']:.2f} %")
    save(fig, out("fmu-controller", "figures", "scenario5.png"))
    return mt


def controller_observer():
    """Scenario 7 at h = 1 ms with the implicit law: the observer against the plant."""
    sc = scenario("observer_1ms_implicit")
    run = runner.simulate(sc, progress=None)
    t = run.t
    err = np.abs(run["y_hat"] - run["y"])
    late = t >= 0.05
    fig, ax = plt.subplots(2, 2, figsize=(9, 5.8), sharex="col", width_ratios=[3, 2])
    for col, t_end, style in ((0, 0.6, {}), (1, 0.03, {"marker": ".", "ms": 4})):
        n = np.searchsorted(t, t_end) + 1
        a, b = ax[0, col], ax[1, col]
        a.plot(t[:n], 1e3 * run["y"][:n], label="y (plant)", **style)
        a.plot(t[:n], 1e3 * run["y_hat"][:n], "--", label="ŷ (observer)", **style)
        b.plot(t[:n], 1e3 * (run["v"][:n] + sc.d), label="v + d (plant)", **style)
        b.plot(t[:n], 1e3 * run["v_hat"][:n], "--", label="v̂ (observer)", **style)
        b.set_xlabel("t [s]" if col == 0 else "t [s], the first 30 ms")
    ax[0, 0].set_ylabel("position [mm]")
    ax[1, 0].set_ylabel("velocity [mm/s]")
    ax[0, 0].legend(loc="lower right")
    ax[1, 0].legend(loc="upper right")
    fig.suptitle("IntegralSMC, scenario 7 at h = 1 ms: implicit law, observer feedback, ŷ(0) = −0.1 m,\n"
                 "with the HydraulicServo FMU; after 50 ms "
                 + ("ŷ = y to the last bit" if err[late].max() == 0 else f"|ŷ − y| ≤ {err[late].max():.1e} m"))
    save(fig, out("fmu-controller", "figures", "observer_1ms.png"))
    return {"max_err_after_50ms": float(err[late].max()), **run.metrics}


# -- Dahlquist -----------------------------------------------------------------

def dahlquist():
    ref = REFERENCES["Dahlquist"]
    t, cols = replay(DIST / "Dahlquist.fmu", ref)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    ax.plot(t, cols["x"], "o", ms=3, label="FMU, h = 0.1 s")
    tt = np.linspace(0, t[-1], 400)
    ax.plot(tt, np.exp(-tt), "k", lw=0.8, label="exp(−t)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("x")
    ax.legend()
    fig.suptitle("Dahlquist: x(t) with the defaults k = 1, x_start = 1 (Co-Simulation)")
    save(fig, out("fmu-dahlquist", "figures", "decay.png"))


# -- reference results -----------------------------------------------------------

def fmt(x: float) -> str:
    return repr(float(x))


def write_reference(ident: str):
    """Records the reference input (the controller's: the closed loop with the
    plant FMU) and the FMU's outputs on it."""
    ref = REFERENCES[ident]
    crate = ref["crate"]
    if ref["inputs"]:
        t, inputs = ref["make_inputs"](DIST)
        path = out(crate, "reference", f"{ident}_in.csv")
        with path.open("w") as f:
            f.write(",".join(["time", *ref["inputs"]]) + "\n")
            for k in range(t.size):
                f.write(",".join(fmt(x) for x in [t[k], *(inputs[n][k] for n in ref["inputs"])]) + "\n")
        print(f"wrote {path.relative_to(ROOT)}")
    t, cols = replay(DIST / f"{ident}.fmu", ref)
    path = out(crate, "reference", f"{ident}_ref.csv")
    with path.open("w") as f:
        f.write(",".join(["time", *ref["outputs"]]) + "\n")
        for k in range(t.size):
            f.write(",".join(fmt(x) for x in [t[k], *(cols[n][k] for n in ref["outputs"])]) + "\n")
    print(f"wrote {path.relative_to(ROOT)}")
    opt = out(crate, "reference", f"{ident}_ref.opt")
    opt.write_text(
        f"StartTime, 0.0\nStopTime, {ref['stop']!r}\nStepSize, {ref['step']!r}\n"
        f"RelTol, {ref['rel_tol']!r}\nCompareRelTol, {COMPARE_REL_TOL!r}\n")
    print(f"wrote {opt.relative_to(ROOT)}")


def main():
    for ident in REFERENCES:
        write_reference(ident)
    print("plant step:", plant_step())
    print("plant Bode:", plant_bode())
    print("scenario 5:", controller_scenario5())
    print("observer 1 ms:", controller_observer())
    dahlquist()


if __name__ == "__main__":
    main()
