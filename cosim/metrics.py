"""Step-response metrics, computed from full-rate signals.

Definitions:
- Ts5 %: the last time |y - y_ref| > 5 % of y_ref (0 if never; the last sample
  time, with `settled` False, if y ends outside the band);
- overshoot: (max y - y_ref) / y_ref;
- SSE: (y_ref - mean of y over the last 0.5 s) / y_ref;
- velocity ripple: std of (v + d) over t >= 1 s (NaN for shorter runs);
- P1/P2 ranges: min and max over the run; P range after 50 ms: min and max
  of both pressures over t >= 50 ms (past the start's transient);
- u std: standard deviation of the valve current u over the last second
  (chattering shows as about u_max);
- y swing: max - min of y over the last 0.5 s (a loop that still
  oscillates inside the 5 % band shows here);
- time to the band (`first_in_band`, not part of `compute`): the first
  time |y - y_ref| <= 5 % of y_ref (NaN if never), what decides whether a
  run is long enough to judge its settling (`cosim.report.too_short`;
  the runner's row carries it as `t_band`).
"""

from __future__ import annotations

import numpy as np


def settling_time(t, y, y_ref, band=0.05):
    """(Ts, settled): the last time |y - y_ref| > band*|y_ref|, and whether y ends inside the band."""
    outside = np.abs(np.asarray(y) - y_ref) > band * abs(y_ref)
    idx = np.flatnonzero(outside)
    if idx.size == 0:
        return 0.0, True
    return float(t[idx[-1]]), bool(idx[-1] != len(t) - 1)


def first_in_band(t, y, y_ref, band=0.05) -> float:
    """The first time |y - y_ref| <= band*|y_ref|, NaN if y never gets there."""
    inside = np.abs(np.asarray(y) - y_ref) <= band * abs(y_ref)
    return float(np.asarray(t)[np.argmax(inside)]) if inside.any() else float("nan")


def overshoot(y, y_ref):
    """(max y - y_ref) / y_ref (negative if y never reaches y_ref)."""
    return float((np.max(y) - y_ref) / y_ref)


def steady_state_error(t, y, y_ref, window=0.5):
    """(y_ref - mean of y over the last `window` seconds) / y_ref."""
    t = np.asarray(t)
    tail = t >= t[-1] - window - 1e-12
    return float((y_ref - np.mean(np.asarray(y)[tail])) / y_ref)


def velocity_ripple(t, v, d, t_from=1.0):
    """Standard deviation of the rod speed v + d over t >= t_from."""
    sel = np.asarray(t) >= t_from - 1e-12
    return float(np.std(np.asarray(v)[sel] + d)) if sel.any() else float("nan")


def u_std(t, u, window=1.0):
    """Standard deviation of u over the last `window` seconds."""
    t = np.asarray(t)
    return float(np.std(np.asarray(u)[t >= t[-1] - window - 1e-12]))


def swing(t, y, window=0.5):
    """max - min of y over the last `window` seconds."""
    t, y = np.asarray(t), np.asarray(y)
    tail = y[t >= t[-1] - window - 1e-12]
    return float(tail.max() - tail.min())


def compute(t, y, v, p1, p2, y_ref, d, u=None):
    """All scalar metrics as a dict (SI units, ratios as fractions)."""
    ts, settled = settling_time(t, y, y_ref)
    return {
        "u_std": float("nan") if u is None else u_std(t, u),
        "ts5": ts,
        "settled": settled,
        "overshoot": overshoot(y, y_ref),
        "sse": steady_state_error(t, y, y_ref),
        "y_swing": swing(t, y),
        "v_ripple": velocity_ripple(t, v, d),
        "P1_min": float(np.min(p1)),
        "P1_max": float(np.max(p1)),
        "P2_min": float(np.min(p2)),
        "P2_max": float(np.max(p2)),
        **pressure_range(t, p1, p2),
    }


def pressure_range(t, p1, p2, t_from=0.05):
    """{"P_min_50ms", "P_max_50ms"}: min and max of P1 and P2 over t >= t_from."""
    sel = np.asarray(t) >= t_from - 1e-12
    if not sel.any():
        return {"P_min_50ms": float("nan"), "P_max_50ms": float("nan")}
    both = np.r_[np.asarray(p1)[sel], np.asarray(p2)[sel]]
    return {"P_min_50ms": float(both.min()), "P_max_50ms": float(both.max())}
