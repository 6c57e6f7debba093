"""Figures of the plant beyond the paper's idealisation (`python -m cosim limits`):

- `stroke_end.png`: open loop, kl = 0, u = +0.02 A for 1 s then -0.02 A for
  1 s: the rod runs into each end stop and is held there (y, contact force,
  pressures);
- `cavitation_start.png`: the paper's closed-loop start (scenario 5) over the
  first 20 ms, with the default constant bulk modulus and with `cavitation`
  on (pressures);
- `still_start.png`: y_start = 0.1 m, kl = 150 000 N/m: `init = equilibrium`
  with u = u_trim held, against the default start (P1 = P2 = (Ps+Pr)/2, u = 0).

Each figure has a CSV of its data, and `limits.md` the figures' key numbers.
"""

from __future__ import annotations

import dataclasses
import os
import pathlib

import numpy as np

from . import runner, scenarios
from .fmu import FMU

BAR = 1e5


def _open_loop(fmus, params: dict, u_of_t, stop: float, h: float, outs):
    """Runs the plant alone with u = u_of_t(t_k); returns t and the outputs after each step."""
    plant = FMU({**runner.FMUS, **(fmus or {})}["plant"], "plant").instantiate()
    try:
        plant.init(params, stop=stop)
        n = round(stop / h)
        vrs = [plant.vr[o] for o in outs]
        vu = [plant.vr["u"]]
        rows = [plant.slave.getReal(vrs)]
        for k in range(n):
            plant.slave.setReal(vu, [u_of_t(k * h)])
            plant.call("doStep", plant.slave.doStep, currentCommunicationPoint=k * h, communicationStepSize=h)
            rows.append(plant.slave.getReal(vrs))
        extra = {name: plant.get(name) for name in ("y_min", "y_max", "u_trim", "Ps", "Pr")}
    finally:
        plant.close()
    return np.arange(n + 1) * h, np.array(rows), extra


def _csv(path, header, cols):
    tmp = path.with_name(path.name + ".part")
    np.savetxt(tmp, np.column_stack(cols), delimiter=",", header=",".join(header), comments="", fmt="%.10g")
    os.replace(tmp, path)


def stroke_end(out: pathlib.Path, fmus=None, command: str = "") -> list[str]:
    from .plots import _label, _save, caption, plt

    outs = ["y", "v", "P1", "P2", "F_stop"]
    t, x, ex = _open_loop(fmus, {"kl": 0.0}, lambda t: 0.02 if t < 1.0 - 1e-9 else -0.02, 2.0, 1e-3, outs)
    y, p1, p2, fs = x[:, 0], x[:, 2], x[:, 3], x[:, 4]
    _csv(out / "stroke_end.csv", ["t", *outs], [t, *x.T])
    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    ax[0].plot(t, y, label="y")
    for v, lab, above in ((ex["y_min"], "y_min", True), (ex["y_max"], "y_max", False)):
        ax[0].axhline(v, color="k", ls=":", lw=0.8)
        _label(ax[0], lab, v, above)  # on the open-stroke side of the stop: inside the axes
    ax[0].set_ylabel("position y [m]")
    ax[1].plot(t, fs / 1e3, lw=0.8)
    ax[1].set_ylabel("end-stop force F_stop [kN]")
    ax[2].plot(t, p1 / BAR, lw=0.8, label="P1")
    ax[2].plot(t, p2 / BAR, lw=0.8, label="P2")
    ax[2].set_ylabel("pressure [bar]")
    ax[2].set_xlabel("t [s]")
    ax[2].legend(loc="best")
    fig.suptitle("End stops: u = +0.02 A for 1 s, then -0.02 A (kl = 0, h = 1 ms)")
    caption(fig, command=command)
    name = _save(fig, out / "stroke_end.png")
    pen = max(y.max() - ex["y_max"], ex["y_min"] - y.min(), 0.0)
    return [name], [
        f"- stroke end (`stroke_end.png`): y in [{y.min():.5f}, {y.max():.5f}] m against the stops "
        f"[{ex['y_min']}, {ex['y_max']}] m (largest penetration {pen * 1e3:.3f} mm); at t = 1 s "
        f"F_stop = {fs[1000] / 1e3:.2f} kN, P1 = {p1[1000] / BAR:.2f} bar, P2 = {p2[1000] / BAR:.2f} bar"
    ]


def cavitation_start(out: pathlib.Path, fmus=None, command: str = "") -> list[str]:
    from .plots import _save, caption, plt

    sc = scenarios.select(scenarios.load(), ["realizable_sign"])[0]
    runs = {}
    for cav in (False, True):
        s = dataclasses.replace(sc, stop_time=0.02, plant={**sc.plant, "cavitation": cav})
        runs[cav] = runner.simulate(s, fmus, progress=None)
    t = runs[False].t
    _csv(out / "cavitation_start.csv", ["t", "P1", "P2", "P1_cavitation", "P2_cavitation"],
         [t, runs[False]["P1"], runs[False]["P2"], runs[True]["P1"], runs[True]["P2"]])
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for a, cav, title in ((ax[0], False, "cavitation = false (eq. (1), constant B)"),
                          (ax[1], True, "cavitation = true (entrained air, 0.5 %)")):
        r = runs[cav]
        a.plot(t * 1e3, r["P1"] / BAR, label="P1")
        a.plot(t * 1e3, r["P2"] / BAR, label="P2")
        a.axhline(0.0, color="k", lw=0.8)
        a.set_ylabel("pressure [bar]")
        a.set_title(title, fontsize=10)
        a.legend(loc="best")
    ax[1].set_xlabel("t [ms]")
    fig.suptitle("The paper's start (scenario 5): the first 20 ms")
    caption(fig, command=command)
    name = _save(fig, out / "cavitation_start.png")
    lines = []
    for cav in (False, True):
        r = runs[cav]
        k = int(np.argmin(np.minimum(r["P1"], r["P2"])))
        lines.append(f"- scenario 5's start, cavitation = {str(cav).lower()} (`cavitation_start.png`): "
                     f"min(P1, P2) = {min(r['P1'].min(), r['P2'].min()) / BAR:.2f} bar at t = {t[k] * 1e3:.2f} ms")
    return [name], lines


def still_start(out: pathlib.Path, fmus=None, command: str = "") -> list[str]:
    from .plots import _save, caption, plt

    base = {"kl": 150000.0, "y_start": 0.1}
    t, xe, ex = _open_loop(fmus, {**base, "init": 2}, lambda t: 0.0, 0.0, 1e-3, ["y"])  # u_trim only
    u_trim = ex["u_trim"]
    t, xe, _ = _open_loop(fmus, {**base, "init": 2}, lambda t: u_trim, 0.5, 1e-4, ["y", "v"])
    _, xg, _ = _open_loop(fmus, base, lambda t: 0.0, 0.5, 1e-4, ["y", "v"])
    _csv(out / "still_start.csv", ["t", "y_equilibrium", "v_equilibrium", "y_given", "v_given"],
         [t, xe[:, 0], xe[:, 1], xg[:, 0], xg[:, 1]])
    fig, ax = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    ax[0].plot(t, xg[:, 0], label="init = given, u = 0")
    ax[0].plot(t, xe[:, 0], label=f"init = equilibrium, u = u_trim = {u_trim * 1e6:.2f} µA")
    ax[0].set_ylabel("position y [m]")
    ax[0].legend(loc="best")
    ax[1].plot(t, xg[:, 1], lw=0.8)
    ax[1].plot(t, xe[:, 1], lw=0.8)
    ax[1].set_ylabel("velocity v [m/s]")
    ax[1].set_xlabel("t [s]")
    fig.suptitle("Still start at y_start = 0.1 m (kl = 150 000 N/m, d = 0)")
    caption(fig, command=command)
    name = _save(fig, out / "still_start.png")
    return [name], [
        f"- still start (`still_start.png`): u_trim = {u_trim:.6e} A; over 0.5 s max |y - 0.1| = "
        f"{np.abs(xe[:, 0] - 0.1).max():.3e} m and max |v| = {np.abs(xe[:, 1]).max():.3e} m/s with "
        f"init = equilibrium, {np.abs(xg[:, 0] - 0.1).max():.3e} m and {np.abs(xg[:, 1]).max():.3e} m/s "
        f"with the default start and u = 0"
    ]


def write_all(out_dir="results", fmus=None, command: str = "") -> list[str]:
    """Writes the three figures (with `command`, the command line, under each)
    and limits.md; returns their names."""
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    names, lines = [], []
    for f in (stroke_end, cavitation_start, still_start):
        n, ls = f(out, fmus, command)
        names += n
        lines += ls
    text = ("# The plant beyond the paper's idealisation\n\nWritten by `python -m cosim limits` "
            "(plant FMU through fmpy, default parameters unless stated).\n\n" + "\n".join(lines) + "\n")
    (out / "limits.md").write_text(text)
    return names + ["limits.md"]
