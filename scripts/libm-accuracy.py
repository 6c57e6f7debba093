"""The error of the system's libm and of the libm crate (fmi_layer::math)
against the exact value, on the draws of `fmu-bench libm` (the models'
argument ranges): for each case, the largest error of each in ulps of the
exact result, and how many results of each are the correctly rounded ones.
Markdown on stdout. A one-time measurement for docs/libm.md, not a test: it
needs mpmath, which requirements.txt does not pin (any venv with mpmath:
`python3 -m venv /tmp/mp && /tmp/mp/bin/pip install mpmath`).

    /tmp/mp/bin/python scripts/libm-accuracy.py [N]    # N draws per case (default 100000)
"""

import pathlib
import struct
import subprocess
import sys

import mpmath

ROOT = pathlib.Path(__file__).resolve().parent.parent
BENCH = ROOT / "target" / "release" / "fmu-bench"
mpmath.mp.prec = 160

EXACT = {
    "pow": lambda x, y: mpmath.power(x, y),
    "exp": lambda x, _: mpmath.exp(x),
    "exp_m1": lambda x, _: mpmath.expm1(x),
    "ln": lambda x, _: mpmath.log(x),
    "cos": lambda x, _: mpmath.cos(x),
    "sin": lambda x, _: mpmath.sin(x),
    "tanh": lambda x, _: mpmath.tanh(x),
    "log10": lambda x, _: mpmath.log10(x),
}


def f64(bits):
    return struct.unpack("<d", struct.pack("<Q", int(bits, 16)))[0]


def ulp(v):
    """The spacing of doubles at the exact value v (an mpf)."""
    m, e = mpmath.frexp(abs(v))  # |v| = m·2^e, 0.5 <= m < 1
    return mpmath.ldexp(1, max(int(e) - 53, -1074))


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    cases = subprocess.run([BENCH, "count", "math", "list"], capture_output=True, text=True,
                           check=True).stdout.splitlines()
    print("| function | range | system: max ulps | correctly rounded | "
          "libm crate: max ulps | correctly rounded |")
    print("|---|---|---|---|---|---|")
    for line in cases:
        i, name, rng = line.split("\t")
        rows = subprocess.run([BENCH, "count", "math", "dump", i, str(n)], capture_output=True,
                              text=True, check=True).stdout.splitlines()
        worst = [0.0, 0.0]
        rounded = [0, 0]
        for row in rows:
            x, y, *got = (f64(b) for b in row.split())
            exact = EXACT[name](mpmath.mpf(x), mpmath.mpf(y))
            nearest = float(exact)  # mpmath rounds to nearest
            u = ulp(exact)
            for k, g in enumerate(got):
                worst[k] = max(worst[k], float(abs(mpmath.mpf(g) - exact) / u))
                rounded[k] += g == nearest
        print(f"| {name} | {rng} | {worst[0]:.3f} | {100 * rounded[0] / n:.3f} % | "
              f"{worst[1]:.3f} | {100 * rounded[1] / n:.3f} % |")


if __name__ == "__main__":
    main()
