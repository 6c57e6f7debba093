//! Integrator tests: observed order, error estimate order, exact landing,
//! step-guess carry-over, and no heap allocation per step.

mod common;

use fmu_plant::solver::dp5_step;
use fmu_plant::{Dopri5, P_START_DEFAULT, Params, Plant, State};
use nalgebra::SVector;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

// --- an allocation counter for the current thread ---------------------------
struct Counting;
thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;
fn allocs() -> usize {
    ALLOCS.with(|c| c.get())
}

/// Fixed-step DP5 from 0 to `t_end` with `n` steps.
fn dp5_fixed<const N: usize, F>(
    mut f: F,
    x0: SVector<f64, N>,
    t_end: f64,
    n: usize,
) -> SVector<f64, N>
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let h = t_end / n as f64;
    let mut x = x0;
    let mut k1 = f(0.0, &x);
    for i in 0..n {
        let (x5, k7, _) = dp5_step(&mut f, i as f64 * h, &x, &k1, h);
        x = x5;
        k1 = k7;
    }
    x
}

fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn order(e1: f64, e2: f64) -> f64 {
    (e1 / e2).log2()
}

#[test]
fn fixed_step_order_is_5_on_an_oscillator() {
    // x'' = -w² x, exact solution cos(w t).
    let w = 2.0 * std::f64::consts::PI;
    let f = |_: f64, x: &SVector<f64, 2>| SVector::<f64, 2>::new(x[1], -w * w * x[0]);
    let x0 = SVector::<f64, 2>::new(1.0, 0.0);
    let errs: Vec<f64> = [20, 40, 80, 160]
        .iter()
        .map(|&n| {
            let x = dp5_fixed(f, x0, 1.0, n);
            (x[0] - 1.0).abs().max((x[1] - 0.0).abs() / w)
        })
        .collect();
    let orders: Vec<f64> = errs.windows(2).map(|e| order(e[0], e[1])).collect();
    println!(
        "oscillator errors {}, observed orders {orders:.3?}",
        sci(&errs)
    );
    for p in orders {
        assert!((4.7..5.4).contains(&p), "observed order {p}");
    }
}

#[test]
fn fixed_step_order_is_5_on_the_plant() {
    // A smooth run of (1)-(3): small opening, pressures well inside (Pr, Ps),
    // rod oscillating at the hydraulic frequency. Reference: RK4 at 1e-6 s
    // on the independent equations of tests/common.
    let (u, t_end) = (0.002, 0.02);
    let x0 = [P_START_DEFAULT, P_START_DEFAULT, 0.05, 0.0];
    let mut xr = x0;
    let n_ref = 20000;
    for _ in 0..n_ref {
        common::rk4_step(125000.0, &mut xr, u, 0.0, t_end / n_ref as f64);
    }
    let p = Params::NOMINAL;
    let f = |_: f64, x: &State| p.rhs(x, u, 0.0, 0.0);
    let errs: Vec<f64> = [50, 100, 200]
        .iter()
        .map(|&n| {
            let x = dp5_fixed(f, State::from(x0), t_end, n);
            // Pressure error relative to Ps, speed error relative to 1 m/s.
            ((x[0] - xr[0]).abs() / 3e7)
                .max((x[1] - xr[1]).abs() / 3e7)
                .max((x[2] - xr[2]).abs())
        })
        .collect();
    let orders: Vec<f64> = errs.windows(2).map(|e| order(e[0], e[1])).collect();
    println!(
        "plant errors {}, observed orders {orders:.3?} (P1 at the end: {:.4e})",
        sci(&errs),
        xr[0]
    );
    assert!(xr[0] > 1.1e5 && xr[0] < 2.99e7 && xr[1] > 1.1e5 && xr[1] < 2.99e7);
    for o in orders {
        assert!((4.6..5.5).contains(&o), "observed order {o}");
    }
}

#[test]
fn error_estimate_is_order_5_locally() {
    // The embedded estimate x5 - x4 of one step scales as h^5.
    let w = 2.0 * std::f64::consts::PI;
    let mut f = |_: f64, x: &SVector<f64, 2>| SVector::<f64, 2>::new(x[1], -w * w * x[0]);
    let x0 = SVector::<f64, 2>::new(1.0, 0.3);
    let k1 = f(0.0, &x0);
    let e: Vec<f64> = [0.02, 0.01, 0.005]
        .iter()
        .map(|&h| dp5_step(&mut f, 0.0, &x0, &k1, h).2.norm())
        .collect();
    let orders: Vec<f64> = e.windows(2).map(|e| order(e[0], e[1])).collect();
    println!("local error estimates {}, orders {orders:.3?}", sci(&e));
    for o in orders {
        assert!((4.7..5.3).contains(&o), "local estimate order {o}");
    }
}

#[test]
fn adaptive_error_follows_tolerance() {
    // Tolerance proportionality: global error shrinks with the tolerance.
    let w = 2.0 * std::f64::consts::PI;
    let f = |_: f64, x: &SVector<f64, 2>| SVector::<f64, 2>::new(x[1], -w * w * x[0]);
    let mut prev = f64::INFINITY;
    for tol in [1e-5, 1e-7, 1e-9, 1e-11] {
        let mut s = Dopri5::new(tol, tol, 1.0, SVector::<f64, 2>::new(1.0, w));
        let mut x = SVector::<f64, 2>::new(1.0, 0.0);
        s.integrate(f, |_| true, 0.0, 3.0, &mut x).unwrap();
        let err = (x[0] - 1.0).abs();
        println!("tol {tol:e}: error {err:.3e}, {:?}", s.stats);
        assert!(err < 100.0 * tol, "error {err} at tol {tol}");
        assert!(err < prev);
        prev = err;
    }
}

#[test]
fn lands_exactly_and_never_overshoots() {
    let w = 3.0;
    let mut s = Dopri5::new(1e-8, 1e-8, 0.1, SVector::<f64, 2>::new(1.0, w));
    let mut x = SVector::<f64, 2>::new(1.0, 0.0);
    let t_max = Cell::new(f64::NEG_INFINITY);
    let f = |t: f64, x: &SVector<f64, 2>| {
        t_max.set(t_max.get().max(t));
        SVector::<f64, 2>::new(x[1], -w * w * x[0])
    };
    let mut t = 0.0;
    for i in 1..=37 {
        let t1 = i as f64 * 0.0123;
        s.integrate(f, |_| true, t, t1, &mut x).unwrap();
        assert!(t_max.get() <= t1, "evaluated at {} > {t1}", t_max.get());
        t = t1;
    }
    let exact = (w * t).cos();
    assert!((x[0] - exact).abs() < 1e-7);
}

#[test]
fn step_guess_is_carried_across_calls() {
    // Many short calls must not restart the step size: the total accepted
    // steps stay close to one long call's (plus one clipped step per call).
    let w = 2.0;
    let f = |_: f64, x: &SVector<f64, 2>| SVector::<f64, 2>::new(x[1], -w * w * x[0]);
    let nominal = SVector::<f64, 2>::new(1.0, w);
    let mut one = Dopri5::new(1e-9, 1e-9, 1.0, nominal);
    let mut x1 = SVector::<f64, 2>::new(1.0, 0.0);
    one.integrate(f, |_| true, 0.0, 10.0, &mut x1).unwrap();
    let mut many = Dopri5::new(1e-9, 1e-9, 1.0, nominal);
    let mut x2 = SVector::<f64, 2>::new(1.0, 0.0);
    for i in 0..100 {
        many.integrate(f, |_| true, i as f64 * 0.1, (i + 1) as f64 * 0.1, &mut x2)
            .unwrap();
    }
    println!("one call {:?}, 100 calls {:?}", one.stats, many.stats);
    assert!(many.stats.accepted <= one.stats.accepted + 100 + 10);
    assert!((x1 - x2).norm() < 1e-7);
    // FSAL: after the first call no call re-evaluates its first stage.
    // 1 first derivative + 1 in the initial-step heuristic + 6 per trial.
    assert_eq!(
        many.stats.rhs,
        2 + 6 * (many.stats.accepted + many.stats.rejected)
    );
}

#[test]
fn no_heap_allocation_per_step() {
    let mut plant = Plant::nominal();
    plant.set_inputs(0.01, 0.1, 0.0);
    plant.advance(0.0, 1e-3).unwrap(); // warm-up
    let before = allocs();
    for i in 1..200 {
        plant.set_inputs(0.01 * (i as f64 * 0.1).sin(), 0.1, 0.0);
        plant.advance(i as f64 * 1e-3, 1e-3).unwrap();
    }
    let n = allocs() - before;
    assert_eq!(n, 0, "{n} allocations in 199 steps");
    assert!(plant.stats().accepted > 199);
}
