//! The FMI model: table, refusals, feedthrough, observer independence, FMU state.

use fmi_layer::{Causality, Kind, Model, NoLog, Reader, Writer};
use fmu_controller::laws::AntiWindup;
use fmu_controller::{Controller, Discretization, Feedback, INFO, Law, Switching};

/// A fresh controller with the explicit discretization, the law these tests
/// check (the implicit law has its own tests in `implicit.rs`).
fn fresh() -> Controller {
    let mut c = fmi_layer::fresh::<Controller>();
    c.set_discretization(Discretization::Explicit);
    c
}

#[test]
fn table_is_consistent_and_has_the_interface_names() {
    INFO.check().unwrap();
    let names: Vec<&str> = INFO.variables.iter().map(|v| v.name).collect();
    for n in [
        "y_ref",
        "y",
        "v",
        "P1",
        "P2",
        "law",
        "switching",
        "feedback",
        "k0",
        "ki",
        "lambda",
        "A",
        "phi",
        "u_max",
        "m",
        "m0",
        "S1",
        "S2",
        "b",
        "kl",
        "L1",
        "L2",
        "L3",
        "y_hat_start",
        "internal_step",
        "u",
        "sigma",
        "y_int",
        "y_hat",
        "v_hat",
        "E_hat",
        "saturated",
        "C1",
        "C2",
        "C3",
        "C4",
    ] {
        assert!(names.contains(&n), "missing {n}");
    }
    for v in INFO.variables {
        if let Kind::Real { unit, .. } = v.kind {
            assert!(!unit.is_empty() && !v.description.is_empty(), "{}", v.name);
        }
    }
    let u = INFO.by_name("u").unwrap();
    assert_eq!(u.causality, Causality::Output);
    assert_eq!(u.depends_on, &["y_ref", "y", "v", "P1", "P2"]);
    for c in ["C1", "C2", "C3", "C4"] {
        assert_eq!(
            INFO.by_name(c).unwrap().causality,
            Causality::CalculatedParameter
        );
    }
    assert_eq!(INFO.model_identifier, "IntegralSMC");
}

fn real(c: &Controller, name: &str) -> f64 {
    match INFO.by_name(name).map(|v| &v.kind) {
        Some(Kind::Real { get, .. }) => get(c),
        _ => panic!("{name} is not a Real"),
    }
}

#[test]
fn start_values_and_calculated_parameters() {
    let c = fresh();
    assert_eq!(c.inputs.y_ref, 0.2);
    assert_eq!(c.inputs.p1, 15.05e6);
    assert_eq!(c.params.law, Law::IsmcRealizable as i32);
    assert_eq!(c.params.lambda, 90.0);
    assert_eq!(c.params.u_max, 0.02);
    assert_eq!((c.params.l1, c.params.l2, c.params.l3), (1e7, 3000.0, 30.0));
    assert_eq!(c.y_hat(), -0.1);
    assert_eq!(c.params.internal_step, 1e-6);
    let g = c.gains();
    assert_eq!(real(&c, "C1"), g.c1);
    assert_eq!(real(&c, "C4"), g.c4);
    assert!(real(&c, "C3") > 0.0);
}

fn refused(setup: impl FnOnce(&mut Controller)) -> String {
    let mut c = fresh();
    setup(&mut c);
    match c.initialize(&mut NoLog) {
        Err(e) => e,
        Ok(()) => panic!("accepted"),
    }
}

#[test]
fn initialize_refuses_bad_configurations_with_the_condition() {
    type Setup = Box<dyn FnOnce(&mut Controller)>;
    let cases: Vec<(Setup, &[&str])> = vec![
        (
            Box::new(|c| c.params.lambda = 15.0),
            &[
                "lambda = 15",
                "(21)",
                "sqrt(kl/(3*(m+m0)))",
                "ISMC_realizable",
            ],
        ),
        (
            Box::new(|c| c.params.lambda = 24.0),
            &["lambda = 24", "(21)"],
        ),
        (
            // Just above the eq. (21) bound C3 -> 0+ and eq. (19) turns stiff:
            // the explicit sub-step would diverge (eigenvalue -C4/C3).
            Box::new(|c| c.params.lambda = (125000.0f64 / 210.0).sqrt() * (1.0 + 1e-9)),
            &["internal_step*C4/C3", "must be < 2", "(19)"],
        ),
        (
            Box::new(|c| c.params.u_max = 0.0),
            &["u_max = 0", "u_max > 0"],
        ),
        (
            Box::new(|c| c.params.u_max = -0.02),
            &["u_max = -0.02", "u_max > 0"],
        ),
        (
            Box::new(|c| {
                c.set_switching(Switching::Tanh);
                c.params.a = 0.0;
            }),
            &["A = 0", "A > 0", "tanh"],
        ),
        (
            Box::new(|c| {
                c.set_switching(Switching::Tanh);
                c.params.a = -1.0;
            }),
            &["A = -1", "tanh"],
        ),
        (
            Box::new(|c| {
                c.set_switching(Switching::Sat);
                c.params.phi = 0.0;
            }),
            &["phi = 0", "phi > 0", "sat"],
        ),
        (
            Box::new(|c| c.params.internal_step = 0.0),
            &["internal_step = 0", "internal_step > 0"],
        ),
        (
            Box::new(|c| {
                c.set_law(Law::Ismc);
                c.params.lambda = 1e120;
            }),
            &["non-finite gains", "lambda = 1e120"],
        ),
        (
            Box::new(|c| c.params.k0 = f64::NAN),
            &["k0 = NaN", "not finite"],
        ),
        (
            Box::new(|c| {
                c.set_law(Law::Ismc);
                c.params.lambda = 0.0;
            }),
            &["lambda = 0", "lambda > 0"],
        ),
        (Box::new(|c| c.params.law = 9), &["law = 9", "LawType"]),
        (Box::new(|c| c.params.switching = 0), &["switching = 0"]),
        (Box::new(|c| c.params.feedback = 3), &["feedback = 3"]),
        (Box::new(|c| c.params.antiwindup = -1), &["antiwindup = -1"]),
        (
            Box::new(|c| {
                c.set_law(Law::P);
                c.params.k0 = 0.0;
            }),
            &["k0 = 0", "law = P"],
        ),
        (
            Box::new(|c| {
                c.set_law(Law::Pi);
                c.params.ki = 0.0;
            }),
            &["ki = 0", "ki > 0", "law = PI"],
        ),
        (
            Box::new(|c| {
                c.set_law(Law::PiAntiWindup);
                c.params.antiwindup = AntiWindup::BackCalculation as i32;
                c.params.tt = 0.0;
            }),
            &["Tt = 0", "Tt > 0", "back_calculation"],
        ),
        (
            Box::new(|c| c.params.design.s1 = 0.0),
            &["S1 = 0", "S1 > 0"],
        ),
        (
            Box::new(|c| c.params.design.m = -1.0),
            &["m = -1", "m >= 0"],
        ),
        (Box::new(|c| c.params.l1 = 0.0), &["L1 = 0", "(eq. 25)"]),
        (Box::new(|c| c.params.l3 = -30.0), &["L3 = -30"]),
        (
            Box::new(|c| c.params.tau_z2 = 0.0),
            &["tau_z2 = 0", "tau_z2 > 0"],
        ),
        (Box::new(|c| c.params.tau_z1 = -1.0), &["tau_z1 = -1"]),
    ];
    for (setup, words) in cases {
        let msg = refused(setup);
        for w in words {
            assert!(msg.contains(w), "message {msg:?} lacks {w:?}");
        }
    }
}

#[test]
fn initialize_accepts_the_paper_configurations() {
    for (law, lambda, sw) in [
        (Law::P, 90.0, Switching::Sign),
        (Law::Pi, 90.0, Switching::Sign),
        (Law::PiAntiWindup, 90.0, Switching::Sign),
        (Law::Ismc, 15.0, Switching::Sign), // C3 < 0 is fine without (19)
        (Law::IsmcRealizable, 90.0, Switching::Sign),
        (Law::IsmcRealizable, 90.0, Switching::Tanh),
        (Law::IsmcRealizable, 24.4, Switching::Sat),
    ] {
        for fb in [Feedback::FullState, Feedback::Observer] {
            let mut c = fresh();
            c.set_law(law);
            c.params.lambda = lambda;
            c.set_switching(sw);
            c.set_feedback(fb);
            c.initialize(&mut NoLog)
                .unwrap_or_else(|e| panic!("{law:?} {lambda} {sw:?} {fb:?}: {e}"));
        }
    }
}

#[test]
fn initialize_resets_the_states() {
    let mut c = fresh();
    c.initialize(&mut NoLog).unwrap();
    c.set_inputs(0.2, 0.05, 0.0, 15.05e6, 15.05e6);
    c.do_step(0.0, 1e-3, &mut NoLog).unwrap();
    assert!(c.y_int() != 0.0 && c.y_hat() != -0.1);
    c.params.y_hat_start = 0.03;
    c.initialize(&mut NoLog).unwrap();
    assert_eq!(
        (c.y_int(), c.y_hat(), c.v_hat(), c.e_hat()),
        (0.0, 0.03, 0.0, 0.0)
    );
}

#[test]
fn u_is_direct_feedthrough_and_held_through_the_step() {
    let mut c = fresh();
    c.set_law(Law::P);
    c.initialize(&mut NoLog).unwrap();
    c.set_inputs(0.2, 0.19, 0.0, 15.05e6, 15.05e6);
    let u0 = c.output_u();
    c.set_inputs(0.2, 0.18, 0.0, 15.05e6, 15.05e6);
    assert!(
        (c.output_u() - 2.0 * u0).abs() < 1e-15,
        "no step needed to see the new input"
    );
    // The step does not change u for the same inputs (P has no state).
    c.do_step(0.0, 1e-5, &mut NoLog).unwrap();
    assert!((c.output_u() - 2.0 * u0).abs() < 1e-15);
}

#[test]
fn do_step_refuses_bad_steps_and_keeps_its_state() {
    let mut c = fresh();
    c.initialize(&mut NoLog).unwrap();
    let before = c.clone();
    for h in [0.0, -1e-5, f64::NAN, f64::INFINITY] {
        let e = c.do_step(0.5, h, &mut NoLog).unwrap_err();
        assert_eq!(e.t_good, 0.5);
        assert!(e.message.contains("h ="), "{}", e.message);
        assert_eq!(c, before);
    }
    c.params.internal_step = 1e-12;
    let e = c.do_step(0.0, 1.0, &mut NoLog).unwrap_err();
    assert!(e.message.contains("internal steps"), "{}", e.message);
}

/// The bits of everything that evolves.
fn state_bits(c: &Controller) -> Vec<u64> {
    let s = c.state();
    let o = &s.observer;
    [s.y_int, o.y_hat, o.v_hat, o.delta, o.z2, o.z1, s.y_prev]
        .iter()
        .map(|x| x.to_bits())
        .collect()
}

/// A y trajectory and some unrelated v, P1, P2 signals.
fn drive(c: &mut Controller, k: usize, salt: f64) {
    let t = k as f64 * 1e-5;
    let y = 0.2 * (1.0 - (-10.0 * t).exp()) + 1e-4 * (900.0 * t).sin();
    let x = (k as f64 * 0.37 + salt).sin();
    c.set_inputs(0.2, y, 0.3 * x, 15e6 + 1e7 * x, 15e6 - 1e7 * x * salt.cos());
}

#[test]
fn with_observer_feedback_v_p1_p2_change_nothing() {
    for law in [Law::Ismc, Law::IsmcRealizable, Law::PiAntiWindup] {
        for sw in [Switching::Sign, Switching::Sat] {
            let make = || {
                let mut c = fresh();
                c.set_law(law);
                c.set_switching(sw);
                c.set_feedback(Feedback::Observer);
                c.initialize(&mut NoLog).unwrap();
                c
            };
            let (mut a, mut b) = (make(), make());
            for k in 0..3000 {
                drive(&mut a, k, 0.0);
                drive(&mut b, k, 1.7);
                assert_ne!(a.inputs.v, b.inputs.v);
                assert_eq!(a.output_u().to_bits(), b.output_u().to_bits(), "k {k}");
                assert_eq!(a.sigma().to_bits(), b.sigma().to_bits(), "k {k}");
                assert_eq!(a.is_saturated(), b.is_saturated());
                a.do_step(k as f64 * 1e-5, 1e-5, &mut NoLog).unwrap();
                b.do_step(k as f64 * 1e-5, 1e-5, &mut NoLog).unwrap();
                assert_eq!(state_bits(&a), state_bits(&b), "k {k}");
            }
        }
    }
}

#[test]
fn with_full_state_feedback_the_same_change_matters() {
    let make = || {
        let mut c = fresh();
        c.set_law(Law::Ismc);
        c.set_switching(Switching::Sat);
        c.initialize(&mut NoLog).unwrap();
        c
    };
    let (mut a, mut b) = (make(), make());
    drive(&mut a, 5, 0.0);
    drive(&mut b, 5, 1.7);
    assert_ne!(a.sigma(), b.sigma());
}

fn saved(c: &Controller) -> Vec<u8> {
    let mut w = Writer::default();
    fmi_layer::save(c, &mut w);
    w.buf
}

#[test]
fn save_load_round_trip_continues_bit_identically() {
    for fb in [Feedback::FullState, Feedback::Observer] {
        let mut a = fresh();
        a.set_switching(Switching::Sat);
        a.set_feedback(fb);
        a.initialize(&mut NoLog).unwrap();
        for k in 0..500 {
            drive(&mut a, k, 0.4);
            a.do_step(k as f64 * 1e-5, 1e-5, &mut NoLog).unwrap();
        }
        let snap = saved(&a);
        // Load into a controller with other parameters and state.
        let mut b = fresh();
        b.set_law(Law::P);
        b.params.lambda = 15.0;
        b.params.u_max = 1.0;
        fmi_layer::load(&mut b, &mut Reader::new(&snap)).unwrap();
        assert_eq!(saved(&b), snap);
        for k in 500..1500 {
            drive(&mut a, k, 0.4);
            drive(&mut b, k, 0.4);
            assert_eq!(a.output_u().to_bits(), b.output_u().to_bits());
            a.do_step(k as f64 * 1e-5, 1e-5, &mut NoLog).unwrap();
            b.do_step(k as f64 * 1e-5, 1e-5, &mut NoLog).unwrap();
            assert_eq!(state_bits(&a), state_bits(&b));
        }
        // Restoring the earlier snapshot rewinds.
        fmi_layer::load(&mut a, &mut Reader::new(&snap)).unwrap();
        assert_eq!(saved(&a), snap);
    }
}

#[test]
fn load_rejects_bad_buffers_and_keeps_the_state() {
    let mut a = fresh();
    a.initialize(&mut NoLog).unwrap();
    a.do_step(0.0, 1e-5, &mut NoLog).unwrap();
    let snap = saved(&a);
    let mut target = fresh();
    let before = target.clone();
    for n in 0..snap.len() {
        assert!(
            fmi_layer::load(&mut target, &mut Reader::new(&snap[..n])).is_err(),
            "prefix {n}"
        );
        assert_eq!(target, before);
    }
    let mut long = snap.clone();
    long.push(0);
    assert!(
        fmi_layer::load(&mut target, &mut Reader::new(&long))
            .unwrap_err()
            .contains("trailing")
    );
    // The variables come first (5 inputs, 5 enums, 35 real parameters), then
    // the model's magic and its states.
    let magic_at = 5 * 8 + 5 * 4 + 35 * 8;
    let mut bad = snap.clone();
    bad[magic_at] ^= 1;
    assert!(
        fmi_layer::load(&mut target, &mut Reader::new(&bad))
            .unwrap_err()
            .contains("magic")
    );
    // A NaN where y_int sits (after the variables and the magic).
    let mut nan = snap.clone();
    let at = magic_at + 8;
    nan[at..at + 8].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
    let e = fmi_layer::load(&mut target, &mut Reader::new(&nan)).unwrap_err();
    assert!(e.contains("y_int"), "{e}");
    // The last byte is a boolean: 2 is not one.
    let mut b = snap.clone();
    *b.last_mut().unwrap() = 2;
    assert!(fmi_layer::load(&mut target, &mut Reader::new(&b)).is_err());
    assert_eq!(target, before);
}

#[test]
fn internal_substeps_are_bounded_by_internal_step() {
    // ISMC_realizable's integral is linear with rate C4/C3 ≈ 32 /s: Euler error ∝ dt.
    let run = |step: f64| {
        let mut c = fresh();
        c.params.internal_step = step;
        c.initialize(&mut NoLog).unwrap();
        c.set_inputs(0.2, 0.19, 0.01, 12e6, 10e6);
        c.do_step(0.0, 1e-2, &mut NoLog).unwrap();
        c.y_int()
    };
    let fine = run(1e-7);
    let e6 = (run(1e-6) - fine).abs();
    let e5 = (run(1e-5) - fine).abs();
    assert!(e5 > 5.0 * e6 && e5 < 15.0 * e6, "{e5} {e6}");
}

/// The serialized state with `h_prev` replaced by `h`: h_prev is the 8th of
/// the 19 reals that, with two booleans and a count, end the model's payload.
fn with_h_prev(snap: &[u8], h: f64) -> Vec<u8> {
    let at = snap.len() - 8 - 2 - 12 * 8;
    let mut b = snap.to_vec();
    b[at..at + 8].copy_from_slice(&h.to_le_bytes());
    b
}

/// An implicit-law controller with the observer after one step of 0.1 ms.
fn implicit_observer_after_one_step() -> Controller {
    let mut c = fmi_layer::fresh::<Controller>();
    c.set_feedback(Feedback::Observer);
    c.initialize(&mut NoLog).unwrap();
    c.set_inputs(0.2, 0.0, 0.0, 15.05e6, 15.05e6);
    assert!(c.output_u().is_finite());
    c.do_step(0.0, 1e-4, &mut NoLog).unwrap();
    c
}

#[test]
fn a_restored_state_asks_for_at_most_max_substeps_at_its_first_read() {
    use fmu_controller::model::MAX_SUBSTEPS;
    let c = implicit_observer_after_one_step();
    let snap = saved(&c);
    assert_eq!(with_h_prev(&snap, c.state().h_prev), snap, "h_prev's place");
    let step = c.params.observer_step;
    let bound = MAX_SUBSTEPS as u64;
    // The largest catch-up a state may ask for: h_prev = MAX_SUBSTEPS
    // observer steps, found as the float where acceptance ends.
    let (mut lo, mut hi) = (MAX_SUBSTEPS * step, 2.0 * MAX_SUBSTEPS * step);
    let accepts = |h: f64| {
        let mut r = fmi_layer::fresh::<Controller>();
        fmi_layer::load(&mut r, &mut Reader::new(&with_h_prev(&snap, h))).is_ok()
    };
    assert!(accepts(lo) && !accepts(hi));
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        if accepts(mid) { lo = mid } else { hi = mid }
    }
    assert_eq!(
        f64::from_bits(lo.to_bits() + 1),
        hi,
        "the edge of acceptance is one float"
    );
    let mut r = fmi_layer::fresh::<Controller>();
    fmi_layer::load(&mut r, &mut Reader::new(&with_h_prev(&snap, lo))).unwrap();
    let before = r.substeps_run();
    r.set_inputs(0.2, 1e-3, 0.0, 15.05e6, 15.05e6);
    assert!(r.output_u().is_finite() && r.y_hat().is_finite());
    let first_read = r.substeps_run() - before;
    // Exactly the bound: the catch-up really runs ceil(h_prev/observer_step)
    // sub-steps, no more, and no read or step after it repeats them.
    assert_eq!(first_read, bound, "the first read's sub-steps");
    let after_read = r.substeps_run();
    let _ = (r.sigma(), r.v_hat(), r.e_hat(), r.is_saturated());
    r.do_step(1e-4, 1e-4, &mut NoLog).unwrap();
    assert_eq!(r.substeps_run(), after_read, "the step reuses the catch-up");
    r.set_inputs(0.2, 1.1e-3, 0.0, 15.05e6, 15.05e6);
    let _ = r.output_u();
    assert_eq!(r.substeps_run() - after_read, 10, "then 1e-4 s of 1e-5 s");

    // Past the bound: refused with a message naming h_prev and the rule,
    // the target keeping its state; the bound of before (10^9) too.
    let mut target = fmi_layer::fresh::<Controller>();
    let keep = target.clone();
    for h in [hi, 1.0001 * MAX_SUBSTEPS * step, 1e9 * step] {
        let e = fmi_layer::load(&mut target, &mut Reader::new(&with_h_prev(&snap, h))).unwrap_err();
        assert!(e.contains("h_prev") && e.contains("observer_step"), "{e}");
        assert!(e.contains("more than 1e5"), "{e}");
        assert_eq!(target, keep);
    }
    // The explicit law never catches up: its states keep any h_prev.
    let mut x = fresh();
    x.set_feedback(Feedback::Observer);
    x.initialize(&mut NoLog).unwrap();
    x.do_step(0.0, 1e-5, &mut NoLog).unwrap();
    let xs = saved(&x);
    let mut y = fresh();
    fmi_layer::load(&mut y, &mut Reader::new(&with_h_prev(&xs, 1e9 * step))).unwrap();
}

#[test]
fn no_step_runs_more_than_max_substeps() {
    use fmu_controller::model::MAX_SUBSTEPS;
    let bound = MAX_SUBSTEPS as u64;
    // Implicit law: the step is refused before it could leave a longer
    // catch-up for the next read.
    let mut c = implicit_observer_after_one_step();
    let step = c.params.observer_step;
    let keep = c.clone();
    let e = c
        .do_step(1e-4, 1.0001 * MAX_SUBSTEPS * step, &mut NoLog)
        .unwrap_err();
    assert!(
        e.message
            .contains("more than 1e5 internal steps of observer_step"),
        "{}",
        e.message
    );
    assert_eq!(c, keep);
    c.do_step(1e-4, MAX_SUBSTEPS * step, &mut NoLog).unwrap();
    let before = c.substeps_run();
    let _ = c.output_u();
    assert_eq!(c.substeps_run() - before, bound);
    // Explicit law and P: the internal steps of one communication step.
    for law in [Law::IsmcRealizable, Law::P] {
        let mut c = fresh();
        c.set_law(law);
        c.initialize(&mut NoLog).unwrap();
        let step = c.params.internal_step;
        let e = c
            .do_step(0.0, 1.0001 * MAX_SUBSTEPS * step, &mut NoLog)
            .unwrap_err();
        assert!(
            e.message.contains("internal steps of internal_step"),
            "{}",
            e.message
        );
        let before = c.substeps_run();
        c.do_step(0.0, MAX_SUBSTEPS * step, &mut NoLog).unwrap();
        assert_eq!(c.substeps_run() - before, bound);
    }
}
