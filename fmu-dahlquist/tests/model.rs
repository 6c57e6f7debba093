//! The Dahlquist model without FFI: against the analytic solution, its
//! parameter rule, and its state round trip.

use fmi_layer::{Model, NoLog, Reader, Writer, fresh};
use fmu_dahlquist::{Dahlquist, INFO};

#[test]
fn table_is_consistent() {
    fmi_layer::assert_table_ok::<Dahlquist>();
    let names: Vec<&str> = INFO.variables.iter().map(|v| v.name).collect();
    assert_eq!(names, ["k", "x_start", "x", "steps", "der(x)"]);
    assert_eq!(INFO.n_states(), 1);
    assert_eq!(
        INFO.state_vrs().collect::<Vec<_>>(),
        [INFO.vr("x").unwrap()]
    );
}

#[test]
fn the_jacobian_matches_central_differences() {
    let (vx, vd) = (INFO.vr("x").unwrap(), INFO.vr("der(x)").unwrap());
    for (k, x) in [(0.0, 1.0), (0.7, -2.0), (3.0, 5.0), (1e3, 1e-3)] {
        let mut m = fresh::<Dahlquist>();
        m.k = k;
        m.x = x;
        let mut jac = [0.0; 4];
        m.jacobian(&[vd, vx], &[vx, vx], &mut jac).unwrap();
        let h = 1e-6 * x.abs().max(1.0);
        let f = |x: f64| {
            let mut n = m.clone();
            n.set_continuous_states(&[x]).unwrap();
            let mut dx = [0.0];
            n.derivatives(&mut dx).unwrap();
            (dx[0], n.x)
        };
        let (dp, xp) = f(x + h);
        let (dm, xm) = f(x - h);
        let fd = [(dp - dm) / (2.0 * h), (xp - xm) / (2.0 * h)];
        assert!(
            (jac[0] - fd[0]).abs() <= 1e-6 * fd[0].abs().max(1.0),
            "{jac:?} {fd:?}"
        );
        assert!((jac[2] - fd[1]).abs() <= 1e-9, "{jac:?} {fd:?}");
        assert_eq!(jac[0], jac[1]);
    }
}

#[test]
fn steps_follow_the_analytic_solution() {
    let mut m = fresh::<Dahlquist>();
    m.k = 0.7;
    m.x_start = 2.0;
    m.initialize(&mut NoLog).unwrap();
    let h = 0.01;
    for n in 0..500 {
        m.do_step(n as f64 * h, h, &mut NoLog).unwrap();
    }
    // x(5) = 2·exp(-3.5), computed independently of the stepping.
    let exact = 2.0 * (-3.5f64).exp();
    assert!((m.x - exact).abs() < 1e-13 * exact, "{} vs {exact}", m.x);
    assert_eq!(m.steps, 500);
}

#[test]
fn a_negative_or_nan_rate_is_refused_by_name() {
    for k in [-1.0, f64::NAN] {
        let mut m = fresh::<Dahlquist>();
        m.k = k;
        let e = m.initialize(&mut NoLog).unwrap_err();
        assert!(e.contains("parameter k"), "{e}");
    }
}

#[test]
fn save_and_load_continue_identically() {
    let mut a = fresh::<Dahlquist>();
    a.k = 2.0;
    a.initialize(&mut NoLog).unwrap();
    a.do_step(0.0, 0.1, &mut NoLog).unwrap();
    let mut w = Writer::default();
    fmi_layer::save(&a, &mut w);
    let mut b = fresh::<Dahlquist>();
    fmi_layer::load(&mut b, &mut Reader::new(&w.buf)).unwrap();
    assert_eq!(a, b);
    a.do_step(0.1, 0.1, &mut NoLog).unwrap();
    b.do_step(0.1, 0.1, &mut NoLog).unwrap();
    assert_eq!(a.x.to_bits(), b.x.to_bits());
    // Truncations fail and leave the target as it was.
    let before = b.clone();
    for n in 0..w.buf.len() {
        assert!(fmi_layer::load(&mut b, &mut Reader::new(&w.buf[..n])).is_err());
    }
    assert_eq!(b, before);
}
