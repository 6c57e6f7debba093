//! Independent reference code for the tests: the plant's equations written
//! again from the paper on plain arrays, and a classical fixed-step RK4. Uses
//! nothing from the crate under test.
//!
//! The benchmarks' reference (`bench/src/reference.rs`) holds the same
//! equations and RK4, on purpose: this crate's tests cannot depend on the
//! bench crate, which depends on this crate, and the reference must not come
//! from the plant's own code. Each copy is checked against the plant by its
//! own users (these tests; the work-precision benchmark).
#![allow(dead_code)]

/// Nominal parameters, with the spring constant as an argument.
pub struct P {
    pub kl: f64,
}

const B: f64 = 2.2e9;
const PS: f64 = 300e5;
const PR: f64 = 1e5;
const M: f64 = 70.0; // m + m0
const S1: f64 = 3.1e-3;
const S2: f64 = 1.5e-3;
const V0: f64 = 0.458e-3;
const BF: f64 = 590.0;
const K: f64 = 1.46e-5;
const ALPHA: f64 = 4.605e-13;
const GAMMA: f64 = 10622.0;

fn sq(x: f64) -> f64 {
    // The paper's orifice with the argument clamped at 0.
    if x > 0.0 { x.sqrt() } else { 0.0 }
}

/// Eqs. (1a)-(1d), (2), (3) for x = [P1, P2, v, y].
pub fn rhs(p: &P, x: &[f64; 4], u: f64, d: f64) -> [f64; 4] {
    let [p1, p2, v, y] = *x;
    let (q1, q2) = if u >= 0.0 {
        (
            K * u * sq(PS - p1) + ALPHA * (PS + PR - 2.0 * p1) / (1.0 + GAMMA * u),
            -K * u * sq(p2 - PR) + ALPHA * (PS + PR - 2.0 * p2) / (1.0 + GAMMA * u),
        )
    } else {
        (
            K * u * sq(p1 - PR) + ALPHA * (PS + PR - 2.0 * p1) / (1.0 - GAMMA * u),
            -K * u * sq(PS - p2) + ALPHA * (PS + PR - 2.0 * p2) / (1.0 - GAMMA * u),
        )
    };
    [
        B / (V0 + S1 * y) * (q1 - S1 * v),
        B / (V0 - S2 * y) * (q2 + S2 * v),
        (S1 * p1 - S2 * p2 - BF * v - p.kl * y) / M,
        v + d,
    ]
}

/// One classical RK4 step.
pub fn rk4_step(p: &P, x: &mut [f64; 4], u: f64, d: f64, h: f64) {
    let k1 = rhs(p, x, u, d);
    let x2: [f64; 4] = std::array::from_fn(|i| x[i] + 0.5 * h * k1[i]);
    let k2 = rhs(p, &x2, u, d);
    let x3: [f64; 4] = std::array::from_fn(|i| x[i] + 0.5 * h * k2[i]);
    let k3 = rhs(p, &x3, u, d);
    let x4: [f64; 4] = std::array::from_fn(|i| x[i] + h * k3[i]);
    let k4 = rhs(p, &x4, u, d);
    for i in 0..4 {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// The open-loop reference input: u held on a 1 ms grid.
pub fn u_open_loop(k: usize) -> f64 {
    0.02 * (2.0 * std::f64::consts::PI * 5.0 * (k as f64 * 1e-3)).sin()
}

/// The open-loop reference run (d = 0.1, kl = 150000, default start) to
/// t = 1 s with a fixed RK4 step of 1 ms / `sub`.
pub fn open_loop_rk4(sub: usize) -> [f64; 4] {
    let p = P { kl: 150000.0 };
    let pe = (PS + PR) / 2.0;
    let mut x = [pe, pe, 0.0, 0.0];
    let h = 1e-3 / sub as f64;
    for k in 0..1000 {
        let u = u_open_loop(k);
        for _ in 0..sub {
            rk4_step(&p, &mut x, u, 0.1, h);
        }
    }
    x
}
