"""Figures in the paper's layout (matplotlib, Agg backend), from full-rate data.

Per scenario: `<name>_states.png` (position with y_ref and the +-5 % band,
velocity, pressures with lines at Pr and Ps; Figs. 2-4, 6, 8, 10),
`<name>_control.png` (u, and sigma on a symmetric-log axis so the sliding
phase near 0 shows next to the 1e8 Pa reaching phase; Figs. 7, 9, 11) and,
for observer scenarios, `<name>_observer.png` (y_hat vs y, v_hat vs v + d,
E_hat vs E; Fig. 12) and `<name>_observer_start.png` (the same over the
first 20 ms, where the observer converges).

Across scenarios: `laws_y.png`, every scenario's y(t) on one axis, read
from the scenarios' CSV files.
"""

from __future__ import annotations

import os
import pathlib
import textwrap
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

BAR = 1e5
SIGMA_LINEAR = 1e4  # Pa: sigma's symmetric-log axis is linear within +-this
OBSERVER_START = 0.02  # s: the span of <name>_observer_start.png
OVERLAY = "laws_y.png"


# Long records are drawn thinned (`thin`): per bucket of samples, its first
# sample, its minimum and its maximum, THIN buckets across the run (a few per
# pixel column of a 7-inch figure at 110 dpi). A spike or the chattering
# band stays as drawn; matplotlib no longer transforms, lays out and places
# legends around 300 000 points per line.
THIN = 2000


def thin(t, y):
    """(t, y) with, for more than 3 * THIN samples, only each bucket's first,
    lowest and highest sample (and a NaN of it, so a gap stays a gap), in
    time order."""
    import numpy as np

    t, y = np.asarray(t), np.asarray(y)
    n = y.size
    if n <= 3 * THIN:
        return t, y
    m = -(-n // THIN)  # samples per bucket
    pad = np.full(THIN * m, np.nan)
    pad[:n] = y
    rows = pad.reshape(THIN, m)
    lo = np.argmin(np.where(np.isnan(rows), np.inf, rows), axis=1)
    hi = np.argmax(np.where(np.isnan(rows), -np.inf, rows), axis=1)
    base = np.arange(THIN) * m
    gaps = np.isnan(rows)
    gap = (base + np.argmax(gaps, axis=1))[gaps.any(axis=1)]  # a NaN of each bucket that has one
    idx = np.unique(np.concatenate([base, base + lo, base + hi, gap, [n - 1]]))
    idx = idx[idx < n]
    return t[idx], y[idx]


def _plot(ax, t, y, *args, **kw):
    """ax.plot of the thinned (t, y)."""
    return ax.plot(*thin(t, y), *args, **kw)


# A panel's y-axis covers its lines' samples from the ROBUST_Q to the
# 1 - ROBUST_Q quantile (with a margin) when the full range is more than
# ROBUST_FACTOR times that: a short spike (v_hat's 9 m/s in the observer's
# first millisecond) then no longer flattens the panel. The clipped extremes
# are marked at the panel's edge with their value and time.
ROBUST_Q = 0.005
ROBUST_FACTOR = 3.0


def robust_ylim(ax, t, lines: dict, unit: str) -> list[str]:
    """Sets `ax`'s y-limits from `lines` (label -> samples at times `t`) as
    ROBUST_Q says, and marks what falls outside; returns one text per mark
    ("v̂ up to 9.02 m/s at t = 0.4 ms"), none if nothing is clipped."""
    import numpy as np

    t = np.asarray(t)
    both = np.concatenate([np.asarray(y, dtype=float) for y in lines.values()])
    both = both[np.isfinite(both)]
    if both.size == 0:
        return []
    lo, hi = np.quantile(both, [ROBUST_Q, 1 - ROBUST_Q])
    span = hi - lo
    full = both.max() - both.min()
    if not (span > 0 and full > ROBUST_FACTOR * span):
        return []
    bottom, top = lo - 0.15 * span, hi + 0.15 * span
    ax.set_ylim(bottom, top)
    marks = []
    for label, y in lines.items():
        y = np.asarray(y, dtype=float)
        for k, edge, outside, word in ((np.nanargmax(y), top, y > top, "up to"),
                                       (np.nanargmin(y), bottom, y < bottom, "down to")):
            if not outside.any():
                continue
            ax.plot([t[k]], [edge], marker="^" if edge == top else "v", color="C3", ms=6, clip_on=False,
                    zorder=5)
            marks.append(f"{label} {word} {y[k]:.3g} {unit} at t = {_time(t[k])}")
    if marks:
        ax.text(0.5, 0.97, "clipped (▲▼): " + "; ".join(marks), transform=ax.transAxes, fontsize=7,
                color="C3", ha="center", va="top",
                bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=0.5))
    return marks


def _time(t: float) -> str:
    return f"{1e3 * t:.3g} ms" if abs(t) < 1 else f"{t:.3g} s"


def _wrap(title: str, width: int = 80) -> str:
    """A figure title in lines that fit a 7-inch figure at 10 pt."""
    return textwrap.fill(title, width)


def caption(fig, sc=None, command: str = "") -> None:
    """Lays the figure out (tight_layout), with a footer under the plot: the
    command line that made it (`command`, else the scenario's), and the
    overrides of scenario `sc`."""
    lines = []
    command = command or (sc.command if sc is not None else "")
    if command:
        lines.append(f"command: {command}")
    if sc is not None and sc.overrides:
        from .scenarios import overrides_text

        lines.append(f"set on top of scenario {sc.name}: {overrides_text(sc.overrides)}")
    if not lines:
        fig.tight_layout()
        return
    lines = [textwrap.fill(line, 150, subsequent_indent="    ") for line in lines]
    text = "\n".join(lines)
    fig.text(0.01, 0.005, text, fontsize=6, color="0.3", ha="left", va="bottom")
    fig.cosim_caption = " ".join(text.split())
    height = fig.get_figheight()
    fig.tight_layout(rect=(0, min(0.3, 0.016 * 8 / height * (1 + text.count("\n") + 1)), 1, 1))


def metadata(fig) -> dict:
    """PNG text chunks: the figure's title and the caption of `caption`."""
    title = fig._suptitle.get_text() if fig._suptitle is not None else ""
    if not title and fig.axes:
        title = fig.axes[0].get_title()
    return {"Title": " ".join(title.split()), "Description": getattr(fig, "cosim_caption", ""),
            "Axes": axes_text(fig)}


def axes_text(fig) -> str:
    """Each panel's title, axis labels and panel notes (a clipped spike), for
    the PNG's "Axes" text: "title; x: t [s]; y: velocity v [m/s]; clipped ... | ..."."""
    panels = []
    for a in fig.axes:
        parts = [a.get_title()] if a.get_title() else []
        parts += [f"x: {a.get_xlabel()}"] if a.get_xlabel() else []
        parts += [f"y: {a.get_ylabel()}"] if a.get_ylabel() else []
        parts += [t.get_text() for t in a.texts if t.get_text().startswith("clipped")]
        if parts:
            panels.append("; ".join(" ".join(p.split()) for p in parts))
    return " | ".join(panels)


def _save(fig, path: pathlib.Path):
    tmp = path.with_name(path.stem + ".part.png")
    fig.savefig(tmp, dpi=110, metadata=metadata(fig))
    plt.close(fig)
    os.replace(tmp, path)
    return path.name


class _Names(list):
    """The figure names written, each reported to `progress` as it is added."""

    def __init__(self, stem, progress):
        super().__init__()
        self.stem, self.progress, self.t0 = stem, progress, time.perf_counter()

    def append(self, name):
        super().append(name)
        if self.progress:
            self.progress(f"[{self.stem}] wrote {name} ({time.perf_counter() - self.t0:.1f} s)")


def plot_run(run, out_dir: pathlib.Path, progress=None) -> list[str]:
    """Writes the scenario's figures to `out_dir`; returns their file names.
    `progress` (a function of one line), if given, hears of each figure."""
    sc, t = run.scenario, run.t
    from .runner import parameter

    fmus = getattr(run, "fmus", None)  # the FMUs that ran (--dist), for the start values the scenario does not set
    pr, ps = parameter(sc, "plant", "Pr", fmus), parameter(sc, "plant", "Ps", fmus)
    names = _Names(sc.stem, progress)

    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    _plot(ax[0], t, run["y"], label="y")
    ax[0].axhline(sc.y_ref, color="k", ls="--", lw=0.8, label="y_ref")
    ax[0].axhspan(0.95 * sc.y_ref, 1.05 * sc.y_ref, color="g", alpha=0.15, label="±5 %")
    ax[0].set_ylabel("position y [m]")
    ax[0].legend(loc="lower right")
    _plot(ax[1], t, run["v"], lw=0.7)
    robust_ylim(ax[1], t, {"v": run["v"]}, "m/s")
    ax[1].set_ylabel("velocity v [m/s]")
    _plot(ax[2], t, run["P1"] / BAR, lw=0.7, label="P1")
    _plot(ax[2], t, run["P2"] / BAR, lw=0.7, label="P2")
    for p, lab in ((pr, "Pr"), (ps, "Ps")):
        ax[2].axhline(p / BAR, color="k", ls=":", lw=0.8)
        ax[2].annotate(lab, (t[-1], p / BAR), ha="right", va="bottom")
    ax[2].set_ylabel("pressure [bar]")
    ax[2].set_xlabel("t [s]")
    ax[2].legend(loc="best")
    fig.suptitle(_wrap(sc.label), fontsize=10)
    caption(fig, sc)
    names.append(_save(fig, out_dir / f"{sc.stem}_states.png"))

    fig, ax = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    _plot(ax[0], t, run["u"] * 1e3, lw=0.7)
    ax[0].set_ylabel("u [mA]")
    _sigma(ax[1], run)
    ax[1].set_ylabel("σ [Pa]")
    ax[1].text(0.99, 0.03, f"symmetric-log axis, linear within ±{SIGMA_LINEAR:g} Pa", fontsize=7,
               color="0.3", transform=ax[1].transAxes, ha="right", va="bottom",
               bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=0.5))
    ax[1].set_xlabel("t [s]")
    fig.suptitle(_wrap(f"{sc.label}: control and sliding surface"), fontsize=10)
    caption(fig, sc)
    names.append(_save(fig, out_dir / f"{sc.stem}_control.png"))

    if sc.observer:
        title = (f"{sc.label}: observer" if sc.overrides or not sc.figure
                 else f"{sc.title}: observer (paper Fig. 12)")
        names.append(_observer(run, out_dir, t.size, f"{sc.stem}_observer.png", title))
        n = int((t <= OBSERVER_START + 1e-12).sum())
        names.append(_observer(run, out_dir, n, f"{sc.stem}_observer_start.png",
                               f"{sc.label}: observer, first {1e3 * OBSERVER_START:g} ms"))
    return list(names)


def _label(ax, text, y, above=True):
    """`text` just above (or below) the line at `y`, inside the axes' right edge."""
    ax.annotate(text, xy=(1.0, y), xycoords=("axes fraction", "data"), xytext=(-3, 2 if above else -2),
                textcoords="offset points", ha="right", va="bottom" if above else "top", fontsize=8,
                bbox=dict(facecolor="white", edgecolor="none", alpha=0.7, pad=0.5))


def _implicit(sc, fmus=None) -> bool:
    """Whether the controller runs the implicit discretization (item name or number)."""
    from .runner import parameter

    d = sc.controller.get("discretization")
    if isinstance(d, str):
        return d == "implicit"
    return int(parameter(sc, "controller", "discretization", fmus)) == 2


def _sigma(ax, run):
    """σ on a symlog axis; with sat switching the boundary layer ±φ, drawn
    against the σ the law switches on: σ_k with the explicit law, the
    predicted σ_(k+1) with the implicit one."""
    import numpy as np
    from .runner import parameter

    sc, t = run.scenario, run.t
    sliding = sc.controller.get("law", "ISMC_realizable") in ("ISMC", "ISMC_realizable")
    fmus = getattr(run, "fmus", None)
    implicit = sliding and _implicit(sc, fmus)
    _plot(ax, t, run["sigma"], lw=0.7, label="σ_k of (6) at the sample" if implicit else "σ")
    ax.set_yscale("symlog", linthresh=SIGMA_LINEAR)
    ax.axhline(0.0, color="k", lw=0.5)
    if sliding and sc.controller.get("switching") == "sat":
        phi, u_max = parameter(sc, "controller", "phi", fmus), parameter(sc, "controller", "u_max", fmus)
        if implicit:
            u = np.asarray(run["u"])
            nxt = np.where(np.abs(u) < u_max * (1 - 1e-9), -phi * u / u_max, np.nan)
            _plot(ax, t, nxt, lw=0.9, color="tab:orange",
                    label="σ_(k+1) the implicit law solves for: −φ·u/u_max (|u| < u_max)")
        for s in (phi, -phi):
            ax.axhline(s, color="g", ls="--", lw=0.8)
        _label(ax, "+φ", phi, above=False)  # inside the band: never past the axes' edge
        _label(ax, "−φ", -phi)
    if implicit:
        ax.legend(loc="lower right", fontsize=7)
        ax.set_title("implicit law: u is set from the predicted σ_(k+1), not from σ_k", fontsize=8)


def plot_comparison(sc, other, out_dir: pathlib.Path) -> str:
    """`<sc.name>_vs_<other.name>.png`: y, u and sigma of two scenarios, read
    from their CSVs in `out_dir` (run both first)."""
    from .csvfile import read

    a, b = (read(out_dir / f"{s.stem}.csv")[0] for s in (sc, other))
    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for run, s, style in ((b, other, dict(lw=0.7, color="tab:red")),
                          (a, sc, dict(lw=1.0, color="tab:blue"))):
        label = f"{s.stem} (h = {s.step:g} s)"
        _plot(ax[0], run["t"], run["y"], label=label, **style)
        _plot(ax[1], run["t"], run["u"] * 1e3, label=label, **style)
        _plot(ax[2], run["t"], run["sigma"], label=label, **style)
    ax[0].axhline(sc.y_ref, color="k", ls="--", lw=0.8)
    ax[0].axhspan(0.95 * sc.y_ref, 1.05 * sc.y_ref, color="g", alpha=0.15)
    ax[0].set_ylabel("position y [m]")
    ax[0].legend(loc="lower right")
    ax[1].set_ylabel("u [mA]")
    ax[2].set_ylabel("σ [Pa]")
    ax[2].set_xlabel("t [s]")
    fig.suptitle(_wrap(f"{sc.label} vs {other.label}"), fontsize=10)
    caption(fig, sc)
    return _save(fig, out_dir / f"{sc.stem}_vs_{other.stem}.png")


def plot_comparisons(rows, out_dir) -> None:
    """Adds row["comparison"] = [figure] for each row whose scenario names a
    `compare` scenario that also ran without error."""
    by_name = {r["scenario"].name: r for r in rows}
    for r in rows:
        other = by_name.get(r["scenario"].compare)
        if r["error"] or not other or other["error"]:
            continue
        r["comparison"] = [plot_comparison(r["scenario"], other["scenario"], pathlib.Path(out_dir))]
def _observer(run, out_dir, n, name, title):
    """y_hat, v_hat, E_hat against the plant's y, v + d, E over the first n samples."""
    from .runner import parameter

    sc, t, fmus = run.scenario, run.t[:n], getattr(run, "fmus", None)
    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    _plot(ax[0], t, run["y"][:n], label="y")
    _plot(ax[0], t, run["y_hat"][:n], "--", label="ŷ")
    ax[0].set_ylabel("position y, ŷ [m]")
    _plot(ax[1], t, run["v"][:n] + sc.d, label="v + d")
    _plot(ax[1], t, run["v_hat"][:n], "--", lw=0.7, label="v̂")
    robust_ylim(ax[1], t, {"v + d": run["v"][:n] + sc.d, "v̂": run["v_hat"][:n]}, "m/s")
    ax[1].set_ylabel("velocity v + d, v̂ [m/s]")
    _plot(ax[2], t, run["E"][:n], label="E = S1·P1 − S2·P2")
    dkl = parameter(sc, "plant", "kl", fmus) - parameter(sc, "controller", "kl", fmus)
    b = parameter(sc, "controller", "b", fmus)
    _plot(ax[2], t, run["E"][:n] + b * sc.d - dkl * run["y"][:n], ":", color="k", lw=0.8,
               label="E + b·d − δkl·y (eq. 36)")
    _plot(ax[2], t, run["E_hat"][:n], "--", lw=0.7, label="Ê")
    robust_ylim(ax[2], t, {"E": run["E"][:n], "Ê": run["E_hat"][:n]}, "N")
    ax[2].set_ylabel("force E, Ê [N]")
    ax[2].set_xlabel("t [s]")
    for a in ax:
        a.legend(loc="best")
    if n < run.t.size:
        ax[2].set_xlabel(f"t [s] (first {1e3 * t[-1]:g} ms)")
    fig.suptitle(_wrap(title), fontsize=10)
    caption(fig, sc)
    return _save(fig, out_dir / name)


def plot_overlay(out_dir, rows) -> str | None:
    """`laws_y.png`: y(t) of every scenario of `rows` that ran at the first
    one's step, read back from its CSV in `out_dir`, with y_ref and the
    +-5 % band. None if none ran."""
    from .csvfile import read

    out_dir = pathlib.Path(out_dir)
    # The scenarios at the first one's step (the paper's seven at 10 us).
    step = rows[0]["scenario"].step if rows else None
    ok = [r for r in rows if not r["error"] and r["scenario"].step == step
          and (out_dir / f"{r['scenario'].stem}.csv").is_file()]
    if not ok:
        return None
    fig, ax = plt.subplots(figsize=(8, 5))
    for i, r in enumerate(ok, 1):
        cols, units = read(out_dir / f"{r['scenario'].stem}.csv")
        if units["t"] != "s" or units["y"] != "m":
            raise ValueError(f"{r['scenario'].stem}.csv: t and y must be in s and m, not {units}")
        _plot(ax, cols["t"], cols["y"], lw=0.9, label=f"{i}. {r['scenario'].label}")
    y_ref = ok[0]["scenario"].y_ref
    ax.axhline(y_ref, color="k", ls="--", lw=0.8)
    ax.axhspan(0.95 * y_ref, 1.05 * y_ref, color="g", alpha=0.12, label="y_ref ±5 %")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position y [m]")
    ax.legend(loc="lower right", fontsize=7.5)
    ax.set_title("Rod position y(t) of each scenario")
    caption(fig, ok[0]["scenario"])
    return _save(fig, out_dir / OVERLAY)
