//! An independent high-accuracy reference for the work–precision benchmark:
//! eqs. (1a)–(1d), (2), (3) written again on plain arrays from the paper's
//! nomenclature (orifice "paper": sqrt arguments clamped at 0) and a classical
//! fixed-step RK4. Uses nothing from `fmu_plant::physics` or `fmu_plant::solver`.
//!
//! The plant's tests use this file too (`fmu-plant/tests/common/mod.rs`
//! compiles it as a module of theirs): they cannot depend on this crate,
//! which depends on the plant, and a reference must not come from the
//! plant's own code. So it stays free of any dependency.

const B: f64 = 2.2e9;
const PS: f64 = 300e5;
const PR: f64 = 1e5;
const MASS: f64 = 20.0 + 50.0; // m + m0
const S1: f64 = 3.1e-3;
const S2: f64 = 1.5e-3;
const V0: f64 = 0.458e-3;
const BF: f64 = 590.0;
const K: f64 = 1.46e-5;
const ALPHA: f64 = 4.605e-13;
const GAMMA: f64 = 10622.0;

fn clamped_sqrt(x: f64) -> f64 {
    if x > 0.0 { x.sqrt() } else { 0.0 }
}

/// ẋ for x = [P1, P2, v, y], valve current `u`, perturbation `d`, spring `kl`.
pub fn rhs(kl: f64, x: &[f64; 4], u: f64, d: f64) -> [f64; 4] {
    let [p1, p2, v, y] = *x;
    let leak = |p: f64| ALPHA * (PS + PR - 2.0 * p) / (1.0 + GAMMA * u.abs());
    let (r1, r2) = if u >= 0.0 {
        (clamped_sqrt(PS - p1), clamped_sqrt(p2 - PR))
    } else {
        (clamped_sqrt(p1 - PR), clamped_sqrt(PS - p2))
    };
    let q1 = K * u * r1 + leak(p1);
    let q2 = -K * u * r2 + leak(p2);
    [
        B / (V0 + S1 * y) * (q1 - S1 * v),
        B / (V0 - S2 * y) * (q2 + S2 * v),
        (S1 * p1 - S2 * p2 - BF * v - kl * y) / MASS,
        v + d,
    ]
}

/// One classical RK4 step of size `h`.
pub fn rk4_step(kl: f64, x: &mut [f64; 4], u: f64, d: f64, h: f64) {
    let k1 = rhs(kl, x, u, d);
    let x2: [f64; 4] = std::array::from_fn(|i| x[i] + 0.5 * h * k1[i]);
    let k2 = rhs(kl, &x2, u, d);
    let x3: [f64; 4] = std::array::from_fn(|i| x[i] + 0.5 * h * k2[i]);
    let k3 = rhs(kl, &x3, u, d);
    let x4: [f64; 4] = std::array::from_fn(|i| x[i] + h * k3[i]);
    let k4 = rhs(kl, &x4, u, d);
    for i in 0..4 {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// The open-loop reference input: u held on a 1 ms grid, u_k = 0.02·sin(2π·5·t_k).
pub fn u_open_loop(k: usize) -> f64 {
    0.02 * (2.0 * std::f64::consts::PI * 5.0 * (k as f64 * 1e-3)).sin()
}

/// The open-loop reference run (d = 0.1 m/s, kl = 150000 N/m, P1 = P2 =
/// (Ps + Pr)/2, v = y = 0) to t = 1 s with a fixed RK4 step of 1 ms / `sub`.
/// Returns [P1, P2, v, y] at 1 s.
pub fn open_loop_rk4(sub: usize) -> [f64; 4] {
    let pe = (PS + PR) / 2.0;
    let mut x = [pe, pe, 0.0, 0.0];
    let h = 1e-3 / sub as f64;
    for k in 0..1000 {
        let u = u_open_loop(k);
        for _ in 0..sub {
            rk4_step(150000.0, &mut x, u, 0.1, h);
        }
    }
    x
}
