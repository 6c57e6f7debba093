//! The anchor of the doStep benchmark, `bench/c/dopri5_plant.c` (eqs. (1)–(3)
//! and the plant's Dormand–Prince 5(4) written again in C), gives the plant's
//! bits: the same state at 1 s and 2 s of the open-loop case, the same
//! accepted steps, rejected trials and RHS evaluations, at communication
//! steps of 1e-5, 1e-4 and 1e-3 s and the default tolerances.

use fmu_bench::{c_dopri5, open_loop_inproc};

fn same_bits(h: f64, n: usize) {
    let c = c_dopri5::open_loop_c(h, n).unwrap();
    let r = open_loop_inproc(h, n).unwrap();
    assert_eq!(
        c.x.map(f64::to_bits),
        r.x.map(f64::to_bits),
        "h = {h}, {n} steps: C {:?}, plant {:?}",
        c.x,
        r.x
    );
    assert_eq!(
        (c.steps, c.rejected, c.rhs),
        (r.steps, r.rejected, r.rhs),
        "h = {h}, {n} steps: accepted, rejected, rhs"
    );
    // The case is not trivial: the rod moved, the steps were adaptive.
    assert!(c.x[3].abs() > 1e-3, "y = {}", c.x[3]);
    assert!(c.steps >= n as u64);
}

#[test]
fn c_dopri5_gives_the_plants_bits_at_1_and_2_s() {
    for h in [1e-4f64, 1e-3] {
        let n = (1.0 / h).round() as usize;
        same_bits(h, n);
        same_bits(h, 2 * n);
    }
}

#[test]
fn c_dopri5_gives_the_plants_bits_at_1e_5() {
    same_bits(1e-5, 100_000);
    same_bits(1e-5, 200_000);
}

/// The C right-hand side is the plant's, bit for bit, on both sides of
/// u = 0 and with a clamped orifice.
#[test]
fn c_rhs_is_the_plants() {
    let p = fmu_bench::plant_params();
    for (u, x) in [
        (0.013, [1.2e7, 1.9e7, 0.03, 0.01]),
        (-0.007, [2.1e7, 0.8e7, -0.05, -0.02]),
        (0.02, [3.05e7, 0.5e5, 0.0, 0.1]),
        (0.0, [1.505e7, 1.505e7, 0.0, 0.0]),
    ] {
        let want = p.rhs(&fmu_plant::State::from(x), u, fmu_bench::D, 0.0);
        let got = c_dopri5::rhs(u, &x);
        assert_eq!(
            got.map(f64::to_bits),
            [want[0], want[1], want[2], want[3]].map(f64::to_bits),
            "u = {u}, x = {x:?}"
        );
    }
}
