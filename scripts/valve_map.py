"""The robustness map of the valve-and-noise sweeps: Ts5% and std(u) over the
last second as colour over the true valve bandwidth and the position noise,
one row per sweep directory (each holding the sweep.csv of
`hydraulic-servo sweep SCENARIO --vary plant.valve_bandwidth=LO:HI
--vary plant.y_noise=LO:HI ...`).

    .venv/bin/python scripts/valve_map.py OUT.png DIR [DIR ...]
"""

import csv
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402


def load(directory):
    rows = list(csv.DictReader(open(pathlib.Path(directory) / "sweep.csv")))
    ok = [r for r in rows if r["status"] == "ok"]
    f = np.array([float(r["plant.valve_bandwidth"]) for r in ok])
    n = np.array([1e6 * float(r["plant.y_noise"]) for r in ok])
    ts = np.array([float(r["Ts5"]) for r in ok])
    us = np.array([1e3 * float(r["u_std"]) for r in ok])
    return f, n, ts, us, len(rows) - len(ok)


def main(out, dirs):
    fig, ax = plt.subplots(len(dirs), 2, figsize=(10.5, 3.9 * len(dirs)), squeeze=False)
    for i, d in enumerate(dirs):
        f, n, ts, us, failed = load(d)
        name = pathlib.Path(d).name.removeprefix("sweep-")
        for j, (c, label, norm, cmap) in enumerate([
                (ts, "Ts5% [s]", LogNorm(0.3, 3.0), "viridis"),
                (np.maximum(us, 1e-3), "std(u), last 1 s [mA]", LogNorm(0.1, 20.0), "magma")]):
            a = ax[i][j]
            sc = a.scatter(f, n, c=c, norm=norm, cmap=cmap, s=28, edgecolors="k", linewidths=0.3)
            bad = (ts > 0.45) | (us > 2.0)
            a.scatter(f[bad], n[bad], marker="x", color="C3", s=14, linewidths=0.8,
                      label="misses Ts5% <= 0.45 s or std(u) <= 2 mA")
            a.axvline(100.0, color="0.4", ls="--", lw=0.8, label="controller's nominal 100 Hz")
            fig.colorbar(sc, ax=a, label=label)
            a.set_xlabel("true valve bandwidth, plant.valve_bandwidth [Hz]")
            a.set_ylabel("position noise, plant.y_noise [um rms]")
            a.set_title(f"{name}: {label}" + (f" ({failed} failed)" if failed else ""), fontsize=9)
            a.legend(fontsize=7, loc="upper right")
    fig.suptitle("Scenario 5, implicit, h = 1 ms, sensors wired: the controller's valve model is 100 Hz, "
                 "damping 0.7; 1 um resolution, 0.5 bar pressure noise", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
