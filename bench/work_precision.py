"""Work-precision plot of the plant's solver settings (benchmark 4).

    .venv/bin/python bench/work_precision.py results/work_precision.csv results/work_precision.png

Reads the CSV written by `fmu-bench wp --wp-csv FILE` (one row per rtol/atol
setting: relative errors of y and P1 at t = 1 s against the RK4 reference,
internal steps, wall time) and draws error against accepted internal steps
and against wall time, one line per sweep, y solid and P1 dashed.
"""

from __future__ import annotations

import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DEFAULT = (1e-8, 1e-8)


def main(src: str, dst: str) -> int:
    with open(src, newline="") as f:
        rows = list(csv.DictReader(f))
    series: dict[str, list[dict]] = {}
    for r in rows:
        series.setdefault(r["series"], []).append(r)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, xkey, xlabel in (
        (axes[0], "accepted", "accepted internal steps over 1 s"),
        (axes[1], "wall_ms_median", "wall time over 1 s [ms] (median, in process)"),
    ):
        for (name, rs), color in zip(series.items(), colors):
            rs = sorted(rs, key=lambda r: float(r[xkey]))
            x = [float(r[xkey]) for r in rs]
            for key, style, what in (("err_y", "-o", "y"), ("err_P1", "--s", "P1")):
                ax.loglog(x, [max(float(r[key]), 1e-17) for r in rs], style, color=color,
                          ms=4, label=f"{what}, {name}")
        for r in rows:
            if (float(r["rtol"]), float(r["atol"])) == DEFAULT:
                for key in ("err_y", "err_P1"):
                    ax.loglog(float(r[xkey]), float(r[key]), "k*", ms=12, zorder=5)
        ax.set_xlabel(xlabel)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("relative error at t = 1 s vs RK4 (h = 1e-7 s)")
    axes[0].plot([], [], "k*", ms=12, label="default rtol = atol = 1e-8")
    axes[1].legend(fontsize=7, loc="upper right")
    fig.suptitle("HydraulicServo DP5(4): work-precision, open-loop reference run "
                 "(u on a 1 ms grid, d = 0.1 m/s, kl = 150000 N/m)", fontsize=10)
    fig.tight_layout()
    fig.savefig(dst, dpi=120)
    print(f"wrote {dst}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
