//! Equilibria (trim points) of the plant and its Jacobians: a damped Newton
//! method with a central-difference Jacobian on the balances of eqs.
//! (1a)–(1c) ([`Params::balance`]). [`trim`] is the still start of
//! `init = equilibrium`; [`fd_jacobian`] and [`linearize`] give the
//! Jacobians of the right-hand side about any point (for a linear model
//! about a trim point).

use crate::physics::{Params, State};
use fmi_layer::fmt::{exact, quantity as q};
use nalgebra::{SMatrix, SVector};

/// Central-difference Jacobian `∂f/∂x` at `x`, with step `dx[j]` in
/// component `j`.
pub fn fd_jacobian<const N: usize, const M: usize>(
    f: impl Fn(&SVector<f64, M>) -> SVector<f64, N>,
    x: &SVector<f64, M>,
    dx: &SVector<f64, M>,
) -> SMatrix<f64, N, M> {
    let mut jac = SMatrix::<f64, N, M>::zeros();
    for j in 0..M {
        let (mut xp, mut xm) = (*x, *x);
        xp[j] += dx[j];
        xm[j] -= dx[j];
        let col = (f(&xp) - f(&xm)) / (xp[j] - xm[j]);
        jac.set_column(j, &col);
    }
    jac
}

/// The linearization of eqs. (1a)–(1d) about `(x, u, d, F_load)`:
/// `A = ∂f/∂x` (4×4, state `[P1, P2, v, y]`) and `B = ∂f/∂[u, d, F_load]`
/// (4×3), by central differences.
pub fn linearize(
    p: &Params,
    x: &State,
    u: f64,
    d: f64,
    f_load: f64,
) -> (SMatrix<f64, 4, 4>, SMatrix<f64, 4, 3>) {
    let dx = State::new(1e-7 * p.Ps, 1e-7 * p.Ps, 1e-7, 1e-7);
    let a = fd_jacobian(|x: &State| p.rhs(x, u, d, f_load), x, &dx);
    let w = SVector::<f64, 3>::new(u, d, f_load);
    // Steps well above the rounding of each input's effect (e.g. the force
    // sum of (1c) is ~1e4 N, rounded at ~1e-12 N).
    let dw = SVector::<f64, 3>::new(
        1e-7 * u.abs().max(1e-3),
        1e-6,
        1e-6 * f_load.abs().max(p.S1 * p.Ps),
    );
    let b = fd_jacobian(|w: &SVector<f64, 3>| p.rhs(x, w[0], w[1], w[2]), &w, &dw);
    (a, b)
}

/// Solves `a·x = b` by Gaussian elimination with partial pivoting; `None`
/// if `a` is singular (a zero or non-finite pivot).
pub fn solve<const N: usize>(
    mut a: SMatrix<f64, N, N>,
    mut b: SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    for k in 0..N {
        let piv = (k..N).max_by(|&i, &j| a[(i, k)].abs().total_cmp(&a[(j, k)].abs()))?;
        if !(a[(piv, k)].abs() > 0.0) || !a[(piv, k)].is_finite() {
            return None;
        }
        a.swap_rows(k, piv);
        b.swap_rows(k, piv);
        for i in k + 1..N {
            let f = a[(i, k)] / a[(k, k)];
            for j in k..N {
                a[(i, j)] -= f * a[(k, j)];
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = SVector::<f64, N>::zeros();
    for k in (0..N).rev() {
        let mut acc = b[k];
        for j in k + 1..N {
            acc -= a[(k, j)] * x[j];
        }
        x[k] = acc / a[(k, k)];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Why [`newton`] stopped without a solution.
#[derive(Debug, Clone, PartialEq)]
pub enum NewtonFailure {
    /// The Jacobian is singular at the iterate.
    Singular { iterations: usize, residual: f64 },
    /// No step along the Newton direction reduces the residual.
    NoProgress { iterations: usize, residual: f64 },
    /// The iteration limit was reached.
    MaxIterations { iterations: usize, residual: f64 },
    /// The residual is not finite at the start.
    NonFinite,
}

/// A converged [`newton`] solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution<const N: usize> {
    pub z: SVector<f64, N>,
    pub iterations: usize,
    /// Max-norm of the residual at `z`.
    pub residual: f64,
}

/// Newton's method for `g(z) = 0` with a central-difference Jacobian (steps
/// `dz`), a backtracking line search on `|g|₂` (Armijo, halving up to 40
/// times) and `project` applied to every iterate (bounds). Stops when
/// `|g|∞ ≤ tol`.
pub fn newton<const N: usize>(
    g: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    z0: SVector<f64, N>,
    dz: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    project: impl Fn(SVector<f64, N>) -> SVector<f64, N>,
    tol: f64,
    max_iterations: usize,
) -> Result<Solution<N>, NewtonFailure> {
    let mut z = project(z0);
    let mut r = g(&z);
    if !r.iter().all(|v| v.is_finite()) {
        return Err(NewtonFailure::NonFinite);
    }
    for it in 0..max_iterations {
        let res = r.amax();
        if res <= tol {
            return Ok(Solution {
                z,
                iterations: it,
                residual: res,
            });
        }
        let jac = fd_jacobian(&g, &z, &dz(&z));
        let Some(step) = solve(jac, -r) else {
            return Err(NewtonFailure::Singular {
                iterations: it,
                residual: res,
            });
        };
        let norm = r.norm();
        let mut lambda = 1.0;
        let mut accepted = None;
        for _ in 0..40 {
            let zn = project(z + step * lambda);
            let rn = g(&zn);
            if rn.iter().all(|v| v.is_finite()) && rn.norm() <= (1.0 - 1e-4 * lambda) * norm {
                accepted = Some((zn, rn));
                break;
            }
            lambda *= 0.5;
        }
        match accepted {
            Some((zn, rn)) => {
                z = zn;
                r = rn;
            }
            None => {
                return Err(NewtonFailure::NoProgress {
                    iterations: it,
                    residual: res,
                });
            }
        }
    }
    let res = r.amax();
    if res <= tol {
        Ok(Solution {
            z,
            iterations: max_iterations,
            residual: res,
        })
    } else {
        Err(NewtonFailure::MaxIterations {
            iterations: max_iterations,
            residual: res,
        })
    }
}

/// A still start: the state `x = [P1, P2, −d, y]` and the holding current
/// `u` [A] at which `dx/dt = 0` (so `dy/dt = v + d = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    pub x: State,
    pub u: f64,
    pub iterations: usize,
    /// Max-norm of the scaled balances at the solution.
    pub residual: f64,
}

/// Convergence test of [`trim`] on the scaled balances (flows relative to
/// the leakage scale `alpha·Ps`, force relative to `S1·Ps`).
pub const TRIM_TOL: f64 = 1e-12;

/// Solves for `P1`, `P2` and the valve current `u` that hold the rod at
/// `y` with `v = −d`, given `d` and `F_load`: the three balances of
/// [`Params::balance`] are zero. Unknowns are kept in `[Pr, Ps]`, where
/// every equilibrium lies (a chamber outside it cannot have zero net flow
/// at rest). The error says why there is no equilibrium.
pub fn trim(p: &Params, y: f64, d: f64, f_load: f64) -> Result<Trim, String> {
    if !p.in_stroke(y) {
        let (lo, hi) = p.stroke();
        return Err(format!(
            "no equilibrium at y = {}: outside the stroke {} < y < {}",
            exact(y, "m"),
            q(lo, "m"),
            q(hi, "m")
        ));
    }
    if p.end_stops && !(p.y_min..=p.y_max).contains(&y) {
        return Err(format!(
            "no equilibrium at y = {}: outside the end stops y_min = {}, y_max = {} \
             (a stop would push the rod)",
            exact(y, "m"),
            q(p.y_min, "m"),
            q(p.y_max, "m")
        ));
    }
    let v = -d;
    // S1*P1 - S2*P2 must carry friction, spring and load.
    let f_req = p.b * v + p.kl * y + f_load;
    let (f_lo, f_hi) = (p.S1 * p.Pr - p.S2 * p.Ps, p.S1 * p.Ps - p.S2 * p.Pr);
    if !(f_req > f_lo && f_req < f_hi) {
        return Err(format!(
            "no equilibrium at y = {}: holding it needs a hydraulic force S1*P1 - S2*P2 = \
             {} (b*v + kl*y + F_load with v = -d = {}), outside what \
             Pr <= P1, P2 <= Ps can give, {} < F < {}",
            exact(y, "m"),
            q(f_req, "N"),
            q(v, "m/s"),
            q(f_lo, "N"),
            q(f_hi, "N")
        ));
    }
    // Start: the pressures split about (Ps + Pr)/2 so that the force balance
    // holds, and the current that balances chamber 1's flow there.
    let pm = 0.5 * (p.Ps + p.Pr);
    let df = f_req - (p.S1 - p.S2) * pm;
    let clamp = |x: f64| x.clamp(p.Pr, p.Ps);
    let p1 = clamp(pm + df / (2.0 * p.S1));
    let p2 = clamp(pm - df / (2.0 * p.S2));
    let need = p.S1 * v - p.alpha * (p.Ps + p.Pr - 2.0 * p1);
    let u0 = if p.k > 0.0 {
        if need >= 0.0 {
            need / (p.k * (p.Ps - p1).max(1.0).sqrt())
        } else {
            need / (p.k * (p1 - p.Pr).max(1.0).sqrt())
        }
    } else {
        0.0
    };
    let q_scale = (p.alpha * p.Ps).max(1e-12);
    let f_scale = p.S1 * p.Ps;
    let g = |z: &SVector<f64, 3>| {
        let x = State::new(z[0], z[1], v, y);
        let (n1, n2, f) = p.balance(&x, z[2], d, f_load);
        SVector::<f64, 3>::new(n1 / q_scale, n2 / q_scale, f / f_scale)
    };
    let dz = |z: &SVector<f64, 3>| {
        SVector::<f64, 3>::new(1e-7 * p.Ps, 1e-7 * p.Ps, 1e-7 * z[2].abs().max(1e-6))
    };
    let project = |z: SVector<f64, 3>| SVector::<f64, 3>::new(clamp(z[0]), clamp(z[1]), z[2]);
    let z0 = SVector::<f64, 3>::new(p1, p2, u0);
    match newton(g, z0, dz, project, TRIM_TOL, 100) {
        Ok(s) => Ok(Trim {
            x: State::new(s.z[0], s.z[1], v, y),
            u: s.z[2],
            iterations: s.iterations,
            residual: s.residual,
        }),
        Err(f) => Err(format!(
            "no equilibrium found at y = {} (d = {}, F_load = {}): Newton's method {}",
            exact(y, "m"),
            exact(d, "m/s"),
            exact(f_load, "N"),
            match f {
                NewtonFailure::Singular {
                    iterations,
                    residual,
                } => format!(
                    "met a singular Jacobian after {iterations} iterations (residual {})",
                    q(residual, "1")
                ),
                NewtonFailure::NoProgress {
                    iterations,
                    residual,
                } => format!(
                    "stalled after {iterations} iterations (residual {})",
                    q(residual, "1")
                ),
                NewtonFailure::MaxIterations {
                    iterations,
                    residual,
                } => format!(
                    "did not converge in {iterations} iterations (residual {})",
                    q(residual, "1")
                ),
                NewtonFailure::NonFinite => "met a non-finite residual at the start".to_string(),
            }
        )),
    }
}
