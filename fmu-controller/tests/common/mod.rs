//! Test-only helpers: an independent model of the paper's plant (1)–(3) and a
//! fixed-step closed loop that drives `Controller` the way a co-simulation
//! master does (set inputs at t_k, read u_k, step both).
#![allow(dead_code)]

use fmi_layer::{Model, NoLog};
use fmu_controller::{Controller, Discretization};

pub const B: f64 = 2.2e9;
pub const PS: f64 = 300e5;
pub const PR: f64 = 1e5;
pub const M0: f64 = 50.0;
pub const M: f64 = 20.0;
pub const S1: f64 = 3.1e-3;
pub const S2: f64 = 1.5e-3;
pub const V0: f64 = 0.458e-3;
pub const BF: f64 = 590.0;
pub const K: f64 = 1.46e-5;
pub const ALPHA: f64 = 4.605e-13;
pub const GAMMA: f64 = 10622.0;

/// The plant's true parameters that differ between runs.
#[derive(Clone, Copy)]
pub struct Truth {
    pub kl: f64,
    pub d: f64,
}

pub const PAPER_TRUTH: Truth = Truth {
    kl: 1.2 * 125_000.0,
    d: 0.1,
};

/// x = [P1, P2, v, y].
pub fn plant_rhs(x: &[f64; 4], u: f64, tr: &Truth) -> [f64; 4] {
    let [p1, p2, v, y] = *x;
    let r = |a: f64| a.max(0.0).sqrt();
    let (q1, q2) = if u >= 0.0 {
        (
            K * u * r(PS - p1) + ALPHA * (PS + PR - 2.0 * p1) / (1.0 + GAMMA * u),
            -K * u * r(p2 - PR) + ALPHA * (PS + PR - 2.0 * p2) / (1.0 + GAMMA * u),
        )
    } else {
        (
            K * u * r(p1 - PR) + ALPHA * (PS + PR - 2.0 * p1) / (1.0 - GAMMA * u),
            -K * u * r(PS - p2) + ALPHA * (PS + PR - 2.0 * p2) / (1.0 - GAMMA * u),
        )
    };
    [
        B / (V0 + S1 * y) * (q1 - S1 * v),
        B / (V0 - S2 * y) * (q2 + S2 * v),
        (S1 * p1 - S2 * p2 - BF * v - tr.kl * y) / (M + M0),
        v + tr.d,
    ]
}

pub fn rk4(x: &mut [f64; 4], u: f64, tr: &Truth, dt: f64) {
    let add = |a: &[f64; 4], k: &[f64; 4], s: f64| {
        let mut o = *a;
        for i in 0..4 {
            o[i] += s * k[i];
        }
        o
    };
    let k1 = plant_rhs(x, u, tr);
    let k2 = plant_rhs(&add(x, &k1, dt / 2.0), u, tr);
    let k3 = plant_rhs(&add(x, &k2, dt / 2.0), u, tr);
    let k4 = plant_rhs(&add(x, &k3, dt), u, tr);
    for i in 0..4 {
        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// One sample of a closed-loop run.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub t: f64,
    pub x: [f64; 4],
    pub u: f64,
    pub sigma: f64,
    pub y_hat: f64,
    pub v_hat: f64,
    pub e_hat: f64,
}

/// Runs the loop for `t_end` with communication step `h`; the plant takes
/// `plant_sub` RK4 steps per communication step. Returns every `keep`-th sample.
pub fn closed_loop(
    c: &mut Controller,
    tr: &Truth,
    y_ref: f64,
    h: f64,
    t_end: f64,
    plant_sub: usize,
    keep: usize,
) -> Result<Vec<Sample>, String> {
    let mut x = [15.05e6, 15.05e6, 0.0, 0.0];
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n / keep + 1);
    for k in 0..n {
        let t = k as f64 * h;
        c.set_inputs(y_ref, x[3], x[2], x[0], x[1]);
        let u = c.output_u();
        if k % keep == 0 {
            out.push(Sample {
                t,
                x,
                u,
                sigma: c.sigma(),
                y_hat: c.y_hat(),
                v_hat: c.v_hat(),
                e_hat: c.e_hat(),
            });
        }
        for _ in 0..plant_sub {
            rk4(&mut x, u, tr, h / plant_sub as f64);
        }
        c.do_step(t, h, &mut NoLog).map_err(|e| e.message)?;
    }
    Ok(out)
}

/// Ts5%: the last time |y − y_ref| > 5 % of y_ref.
pub fn settling_time(s: &[Sample], y_ref: f64) -> f64 {
    s.iter()
        .rev()
        .find(|p| (p.x[3] - y_ref).abs() > 0.05 * y_ref)
        .map_or(0.0, |p| p.t)
}

/// (max y − y_ref)/y_ref.
pub fn overshoot(s: &[Sample], y_ref: f64) -> f64 {
    s.iter().map(|p| p.x[3]).fold(f64::MIN, f64::max) / y_ref - 1.0
}

/// (y_ref − mean y over the last 0.5 s)/y_ref.
pub fn sse(s: &[Sample], y_ref: f64) -> f64 {
    let t_end = s.last().map_or(0.0, |p| p.t);
    let tail: Vec<f64> = s
        .iter()
        .filter(|p| p.t >= t_end - 0.5)
        .map(|p| p.x[3])
        .collect();
    (y_ref - tail.iter().sum::<f64>() / tail.len() as f64) / y_ref
}

/// A controller with start values and the explicit discretization (the
/// law these tests check), `setup` applied, then initialised.
pub fn controller(setup: impl FnOnce(&mut Controller)) -> Controller {
    let mut c = fmi_layer::fresh::<Controller>();
    c.set_discretization(Discretization::Explicit);
    setup(&mut c);
    c.initialize(&mut NoLog).expect("initialize");
    c
}
