"""Trim and linearization of the plant through its Model Exchange interface.

`python -m cosim linearize [--y 0.2] [--set NAME=VALUE ...] --out DIR`:

1. Trim: the operating point where the rod holds still at position y, with
   v = 0, d = 0 and F_load = 0. The unknowns are P1, P2 and the valve's
   holding current u0; the equations are der(P1) = der(P2) = der(v) = 0
   (der(y) = v + d = 0 holds by construction). Newton's method on the FMU's
   own derivatives (fmi2SetContinuousStates, fmi2SetReal(u),
   fmi2GetDerivatives), its Jacobian from fmi2GetDirectionalDerivative, with
   a backtracking line search on the residual scaled by the state nominals.
2. Linearization about (x0, u0): A, B, C, D from the FMU's directional
   derivatives (exact, not finite differences); states P1, P2, v, y; inputs
   u, d, F_load; outputs y, v, P1, P2.
3. DIR/linearization.json, DIR/bode.png (y/u with the hydraulic mode
   marked) and the eigenvalues on stdout.

The textbook check: a valve-controlled asymmetric cylinder has the hydraulic
natural frequency w_h^2 = (B/m_t)(S1^2/V1 + S2^2/V2), V1 = V0 + S1*y,
V2 = V0 - S2*y, m_t = m + m0; the load spring kl adds kl/m_t to the square.
"""

from __future__ import annotations

import json
import math
import pathlib
from ctypes import c_double, c_uint

import numpy as np

from .fmu import FMU, CosimError

STATES = ["P1", "P2", "v", "y"]
INPUTS = ["u", "d", "F_load"]
OUTPUTS = ["y", "v", "P1", "P2"]
NOMINALS = {"P1": 1e7, "P2": 1e7, "v": 1.0, "y": 0.1}
TOL = 1e-11  # trim: max-norm of the scaled residual (nominals above, per second)
MAX_ITERATIONS = 50


class TrimError(CosimError):
    """No operating point where the rod holds still at the requested y."""


class MEModel:
    """One Model Exchange instance in continuous-time mode: its states (in
    the order of <Derivatives>), derivatives and directional derivatives,
    all addressed by variable name through the model description."""

    def __init__(self, path, params: dict | None = None, name: str = "linearize"):
        self.fmu = FMU(path, name, role="plant", unique=True, interface="ModelExchange")
        md = self.fmu.md
        if not md.modelExchange.providesDirectionalDerivative:
            raise CosimError(f"{self.fmu.path.name} does not provide directional derivatives")
        self.states = [d.variable.derivative.name for d in md.derivatives]
        self.derivatives_of = {d.variable.derivative.name: d.variable.name for d in md.derivatives}
        self.nx = len(self.states)
        self._x = (c_double * self.nx)()
        self._dx = (c_double * self.nx)()
        try:
            self.fmu.instantiate(logging_on=True)
            self.fmu.init(params)
            s = self.fmu.slave
            for _ in range(100):  # event iteration after initialization
                if not self.fmu.call("newDiscreteStates", s.newDiscreteStates)[0]:
                    break
            self.fmu.call("enterContinuousTimeMode", s.enterContinuousTimeMode)
        except BaseException:
            self.fmu.close()
            raise

    def close(self):
        self.fmu.close()

    def get(self, name):
        return self.fmu.get(name)

    def set_inputs(self, values: dict):
        for name, v in values.items():
            self.fmu.set(name, v)

    def derivatives(self, x, inputs: dict | None = None) -> np.ndarray:
        """f(x, inputs), x in the order of `states`."""
        self.set_inputs(inputs or {})
        self._x[:] = [float(v) for v in x]
        s = self.fmu.slave
        self.fmu.call("setContinuousStates", s.setContinuousStates, self._x, self.nx)
        self.fmu.call("getDerivatives", s.getDerivatives, self._dx, self.nx)
        return np.array(self._dx[:])

    def jacobian(self, unknowns: list[str], knowns: list[str]) -> np.ndarray:
        """d(unknowns)/d(knowns) at the current states and inputs, one
        fmi2GetDirectionalDerivative call per column (seed 1)."""
        vu = (c_uint * len(unknowns))(*(self.fmu.vr[n] for n in unknowns))
        out = np.zeros((len(unknowns), len(knowns)))
        dll = self.fmu.slave.dll
        dv = (c_double * len(unknowns))()
        for j, k in enumerate(knowns):
            vk = (c_uint * 1)(self.fmu.vr[k])
            seed = (c_double * 1)(1.0)
            st = dll.fmi2GetDirectionalDerivative(self.fmu.slave.component, vu, len(unknowns),
                                                  vk, 1, seed, dv)
            if st > 1:
                raise self.fmu.error(f"getDirectionalDerivative(d[{', '.join(unknowns)}]/d{k})", st)
            out[:, j] = dv[:]
        return out


def check_position(m: MEModel, y: float):
    """Raises TrimError if the rod cannot hold still at `y`: outside the
    open stroke (a chamber volume <= 0), or beyond an end stop."""
    if not math.isfinite(y):
        raise TrimError(f"y = {y} is not a finite position")
    V0, S1, S2 = m.get("V0"), m.get("S1"), m.get("S2")
    lo, hi = -V0 / S1, V0 / S2
    if not lo < y < hi:
        raise TrimError(f"no equilibrium at y = {y:g} m: outside the stroke {lo:.6g} < y < {hi:.6g} m "
                        "(a chamber volume V0 + S1*y or V0 - S2*y would be <= 0)")
    if m.get("end_stops"):
        y_min, y_max = m.get("y_min"), m.get("y_max")
        if not y_min <= y <= y_max:
            raise TrimError(f"no equilibrium at y = {y:g} m held by the valve: beyond the end stops "
                            f"y_min = {y_min:g} m, y_max = {y_max:g} m (there the stop holds the rod, "
                            "for any current)")


def trim(m: MEModel, y: float) -> tuple[np.ndarray, float, int]:
    """(x0 in STATES order, u0, iterations): P1, P2, u with
    der(P1) = der(P2) = der(v) = 0 at v = 0, y given, d = F_load = 0."""
    check_position(m, y)
    idx = {n: m.states.index(n) for n in STATES}
    Ps, Pr = m.get("Ps"), m.get("Pr")
    S1, S2, kl = m.get("S1"), m.get("S2"), m.get("kl")
    rows = [m.derivatives_of[n] for n in ("P1", "P2", "v")]
    scale = np.array([NOMINALS[n] for n in ("P1", "P2", "v")])
    zscale = np.array([NOMINALS["P1"], NOMINALS["P2"], 1e-3])  # u: mA
    # Start: mid pressure in chamber 2, chamber 1 balancing the spring, valve closed.
    pm = 0.5 * (Ps + Pr)
    lo, hi = Pr + 1e-9 * (Ps - Pr), Ps - 1e-9 * (Ps - Pr)
    z = np.array([min(max((kl * y + S2 * pm) / S1, lo), hi), pm, 0.0])

    def project(z):
        return np.array([min(max(z[0], lo), hi), min(max(z[1], lo), hi), z[2]])

    def state(z):
        x = np.zeros(m.nx)
        x[idx["P1"]], x[idx["P2"]], x[idx["v"]], x[idx["y"]] = z[0], z[1], 0.0, y
        return x

    def residual(z):
        f = m.derivatives(state(z), {"u": z[2], "d": 0.0, "F_load": 0.0})
        return np.array([f[idx["P1"]], f[idx["P2"]], f[idx["v"]]]) / scale

    r = residual(z)
    for it in range(1, MAX_ITERATIONS + 1):
        if np.max(np.abs(r)) <= TOL:
            return state(z)[[idx[n] for n in STATES]], float(z[2]), it - 1
        # residual(z) has just set the states and u at z.
        J = m.jacobian(rows, ["P1", "P2", "u"]) / scale[:, None] * zscale[None, :]
        try:
            step = -np.linalg.solve(J, r) * zscale
        except np.linalg.LinAlgError:
            raise TrimError(f"no equilibrium found at y = {y:g} m: singular Jacobian after {it - 1} "
                            f"Newton iterations (scaled residual {np.max(np.abs(r)):.3g})") from None
        norm0, t = np.linalg.norm(r), 1.0
        for _ in range(40):
            zn = project(z + t * step)
            rn = residual(zn)
            if np.all(np.isfinite(rn)) and np.linalg.norm(rn) < (1 - 1e-4 * t) * norm0:
                break
            t *= 0.5
        else:
            raise TrimError(f"no equilibrium found at y = {y:g} m: Newton makes no progress after "
                            f"{it - 1} iterations (scaled residual {np.max(np.abs(r)):.3g})")
        z, r = zn, rn
    if np.max(np.abs(r)) <= TOL:
        return state(z)[[idx[n] for n in STATES]], float(z[2]), MAX_ITERATIONS
    raise TrimError(f"no equilibrium found at y = {y:g} m: {MAX_ITERATIONS} Newton iterations "
                    f"left the scaled residual at {np.max(np.abs(r)):.3g}")


def full_state(m: MEModel, x0) -> np.ndarray:
    """The FMU's state vector from x0 in STATES order; any other state (the
    servo valve's spool, constant with the static valve) at 0."""
    x = np.zeros(m.nx)
    for i, n in enumerate(STATES):
        x[m.states.index(n)] = x0[i]
    return x


def linear_model(m: MEModel, x0: np.ndarray, u0: float) -> dict:
    """A, B, C, D at (x0 in STATES order, u = u0, d = F_load = 0) from the
    FMU's directional derivatives."""
    m.derivatives(full_state(m, x0), {"u": u0, "d": 0.0, "F_load": 0.0})
    ders = [m.derivatives_of[n] for n in STATES]
    return {"A": m.jacobian(ders, STATES), "B": m.jacobian(ders, INPUTS),
            "C": m.jacobian(OUTPUTS, STATES), "D": m.jacobian(OUTPUTS, INPUTS)}


def hydraulic_mode(eigenvalues) -> tuple[float, float]:
    """(natural frequency [rad/s], damping ratio) of the complex pair with
    the largest imaginary part."""
    lam = max(eigenvalues, key=lambda z: abs(z.imag))
    if lam.imag == 0:
        raise CosimError(f"no oscillatory mode among the eigenvalues {list(eigenvalues)}")
    wn = abs(lam)
    return wn, -lam.real / wn


def textbook(p: dict, y: float) -> dict:
    """The textbook hydraulic natural frequency of a valve-controlled
    asymmetric cylinder at y, without and with the load spring."""
    V1, V2 = p["V0"] + p["S1"] * y, p["V0"] - p["S2"] * y
    mt = p["m"] + p["m0"]
    wh2 = p["B"] / mt * (p["S1"] ** 2 / V1 + p["S2"] ** 2 / V2)
    return {"V1": V1, "V2": V2, "m_t": mt, "omega_h": math.sqrt(wh2),
            "omega_h_with_spring": math.sqrt(wh2 + p["kl"] / mt)}


def frequency_response(lin: dict, w: np.ndarray, out: str = "y", inp: str = "u") -> np.ndarray:
    A, B, C, D = (np.asarray(lin[k]) for k in "ABCD")
    i, j = OUTPUTS.index(out), INPUTS.index(inp)
    n = A.shape[0]
    return np.array([C[i] @ np.linalg.solve(1j * wk * np.eye(n) - A, B[:, j]) + D[i, j] for wk in w])


def frequencies(eigenvalues, wn: float) -> np.ndarray:
    """From a decade below the slowest mode (so that the DC gain shows) to
    1.5 decades above the hydraulic mode."""
    slowest = min((abs(z) for z in eigenvalues if abs(z) > 0), default=wn)
    lo = min(math.log10(slowest) - 1, math.log10(wn) - 3)
    return np.logspace(lo, math.log10(wn) + 1.5, 800)


def plot_bode(lin: dict, wn: float, zeta: float, path, y: float, given: dict | None = None,
              command: str = ""):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    eig = np.linalg.eigvals(np.asarray(lin["A"]))
    w = frequencies(eig, wn)
    g = frequency_response(lin, w)
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5))
    a1.semilogx(w, 20 * np.log10(np.abs(g)), lw=1.4)
    a1.set_ylabel("|y/u| [dB re 1 m/A]")
    a2.semilogx(w, np.degrees(np.unwrap(np.angle(g))), lw=1.4)
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("angular frequency [rad/s]")
    for a in (a1, a2):
        a.axvline(wn, color="C3", ls="--", lw=1)
        a.grid(True, which="both", alpha=0.3)
    a1.text(0.02, 0.06, f"hydraulic mode: ω_n = {wn:.1f} rad/s ({wn / (2 * math.pi):.1f} Hz), ζ = {zeta:.3g}",
            transform=a1.transAxes, fontsize=9, color="C3",
            bbox=dict(facecolor="white", edgecolor="none", alpha=0.9))
    slowest = min(eig, key=abs)
    for a in (a1, a2):
        a.axvline(abs(slowest), color="C2", ls=":", lw=1)
    a2.text(abs(slowest), 0.05, f" slowest pole {slowest.real:.3g} 1/s", transform=a2.get_xaxis_transform(),
            fontsize=8, color="C2")
    a1.text(0.02, 0.18, f"DC gain |y/u|(0) = {abs(frequency_response(lin, np.array([0.0]))[0]):.4g} m/A",
            transform=a1.transAxes, fontsize=9, bbox=dict(facecolor="white", edgecolor="none", alpha=0.9))
    extra = ", ".join(f"{k} = {v}" for k, v in (given or {}).items())
    a1.set_title(f"Plant y/u linearized at the trim point y = {y:g} m (v = 0, d = 0, F_load = 0)"
                 + (f"\nset: {extra}" if extra else ""), fontsize=10)
    from .plots import caption, metadata

    caption(fig, command=command)

    fig.savefig(path, dpi=110, metadata=metadata(fig))
    plt.close(fig)


def parameters_of(m: MEModel) -> dict:
    """Every parameter of the FMU with the value it holds."""
    return {v.name: m.get(v.name) for v in m.fmu.md.modelVariables if v.causality == "parameter"}


def run(path, y: float, params: dict, out_dir, given: dict | None = None, command: str = "") -> dict:
    """Trim, linearize, write linearization.json and bode.png; returns the
    JSON's content (`parameters`: every parameter's value in the FMU; `set`:
    the values given in `params`). `given` (name -> text) goes into the
    Bode plot's title, `command` (the command line) under it."""
    out = pathlib.Path(out_dir)
    m = MEModel(path, params)
    try:
        missing = [n for n in STATES + INPUTS + OUTPUTS if n not in m.fmu.var]
        missing += [n for n in STATES if n not in m.derivatives_of]
        if missing:
            raise CosimError(f"{m.fmu.path.name} lacks {missing} (states {m.states})")
        if "valve_bandwidth" in m.fmu.var and m.get("valve_bandwidth") != 0.0:
            raise CosimError(f"valve_bandwidth = {m.get('valve_bandwidth')!r}: the linearization covers "
                             "the static valve of eqs. (2)-(3) (valve_bandwidth = 0) only")
        x0, u0, iterations = trim(m, y)
        lin = linear_model(m, x0, u0)
        p = parameters_of(m)
        f0 = m.derivatives(full_state(m, x0), {"u": u0, "d": 0.0, "F_load": 0.0})
    finally:
        m.close()
    eig = np.linalg.eigvals(lin["A"])
    eig = eig[np.lexsort((eig.imag, eig.real))]
    wn, zeta = hydraulic_mode(eig)
    book = textbook(p, y)
    result = {
        "states": STATES, "inputs": INPUTS, "outputs": OUTPUTS,
        "x0": [float(v) for v in x0], "u0": [u0, 0.0, 0.0],
        "parameters": p,
        "set": dict(params),
        **{k: lin[k].tolist() for k in "ABCD"},
        "eigenvalues": [[float(z.real), float(z.imag)] for z in eig],
        "trim": {"y": y, "newton_iterations": iterations,
                 "scaled_residual": float(max(abs(f0[m.states.index(n)]) / NOMINALS[n] for n in STATES))},
        "hydraulic_mode": {"omega_n": wn, "zeta": zeta},
        "textbook": book,
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "linearization.json").write_text(json.dumps(result, indent=1) + "\n")
    plot_bode(lin, wn, zeta, out / "bode.png", y, given, command)
    return result


def describe(res: dict) -> str:
    """The command's printout: trim point, eigenvalues, hydraulic mode against the textbook."""
    x0 = dict(zip(res["states"], res["x0"]))
    lines = [f"trim at y = {res['trim']['y']:g} m: u0 = {res['u0'][0]:.6e} A, P1 = {x0['P1']:.6e} Pa, "
             f"P2 = {x0['P2']:.6e} Pa ({res['trim']['newton_iterations']} Newton iterations, "
             f"scaled residual {res['trim']['scaled_residual']:.1e})",
             "eigenvalues of A [1/s]:"]
    for re_, im in res["eigenvalues"]:
        lines.append(f"  {re_:+.6e} {'+' if im >= 0 else '-'} {abs(im):.6e}j")
    wn, zeta = res["hydraulic_mode"]["omega_n"], res["hydraulic_mode"]["zeta"]
    b = res["textbook"]
    lines.append(f"hydraulic mode: omega_n = {wn:.4f} rad/s, zeta = {zeta:.4g}")
    lines.append(f"textbook omega_h = {b['omega_h']:.4f} rad/s ({(wn / b['omega_h'] - 1) * 100:+.3f} %), "
                 f"with the spring sqrt(omega_h^2 + kl/m_t) = {b['omega_h_with_spring']:.4f} rad/s "
                 f"({(wn / b['omega_h_with_spring'] - 1) * 100:+.3f} %)")
    return "\n".join(lines)
