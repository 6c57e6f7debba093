//! The implicit (backward-Euler) sliding-mode law, checked against an
//! independent explicit Euler step of the nominal plant (1)–(3) (design kl,
//! d = 0, no leakage) written out here, and σ of (6) evaluated by hand.

use fmi_layer::{Model, NoLog};
use fmu_controller::implicit::{self, Hydraulics, Sample};
use fmu_controller::laws::Config;
use fmu_controller::{Controller, Discretization, Law, Switching};

const B: f64 = 2.2e9;
const PS: f64 = 300e5;
const PR: f64 = 1e5;
const V0: f64 = 0.458e-3;
const K: f64 = 1.46e-5;
const S1: f64 = 3.1e-3;
const S2: f64 = 1.5e-3;
const MASS: f64 = 70.0;
const BF: f64 = 590.0;
const KL: f64 = 125_000.0;
const U_MAX: f64 = 0.02;

/// The state at t_k: (P1, P2, v, y).
type X = [f64; 4];

/// One explicit Euler step of the nominal plant with u held.
fn nominal_euler(x: &X, u: f64, h: f64) -> X {
    let [p1, p2, v, y] = *x;
    let r = |a: f64| a.max(0.0).sqrt();
    let (q1, q2) = if u >= 0.0 {
        (K * u * r(PS - p1), -K * u * r(p2 - PR)) // (2), (3)
    } else {
        (K * u * r(p1 - PR), -K * u * r(PS - p2))
    };
    let dp1 = B / (V0 + S1 * y) * (q1 - S1 * v); // (1a)
    let dp2 = B / (V0 - S2 * y) * (q2 + S2 * v); // (1b)
    let dv = (S1 * p1 - S2 * p2 - BF * v - KL * y) / MASS; // (1c)
    [p1 + h * dp1, p2 + h * dp2, v + h * dv, y + h * v] // (1d), d = 0
}

/// The surface gains for λ, by (13)–(15).
fn gains(lambda: f64) -> (f64, f64, f64) {
    (
        (3.0 * lambda * MASS - BF) / S1,
        (3.0 * lambda * lambda * MASS - KL) / S1,
        lambda.powi(3) * MASS / S1,
    )
}

/// σ of (6) by hand.
fn sigma(lambda: f64, y_int: f64, x: &X, y_ref: f64) -> f64 {
    let (c2, c3, c4) = gains(lambda);
    let [p1, p2, v, y] = *x;
    c4 * y_int + c3 * (y - y_ref) + c2 * v + (S1 * p1 - S2 * p2 - KL * y_ref) / S1
}

fn config(law: Law, sw: Switching, lambda: f64) -> Config {
    let mut c = Controller::new();
    c.set_law(law);
    c.set_switching(sw);
    c.params.lambda = lambda;
    c.params.a = 2e-6;
    c.params.phi = 5e5;
    c.params.config().unwrap()
}

fn sample(x: &X, y_int: f64) -> Sample {
    Sample {
        y_ref: 0.2,
        y: x[3],
        v: x[2],
        e: S1 * x[0] - S2 * x[1],
        p: Some((x[0], x[1])),
        y_int,
    }
}

/// The independent σ_{k+1} for the command u: the nominal Euler step, and
/// y_int advanced by (5) or by (19) with σ at the end of the step (solved for
/// σ_{k+1}, which appears on both sides).
fn sigma_next(law: Law, lambda: f64, x: &X, y_int: f64, u: f64, h: f64) -> f64 {
    let x1 = nominal_euler(x, u, h);
    let y_tilde = x[3] - 0.2;
    let free = sigma(lambda, y_int + h * y_tilde, &x1, 0.2);
    match law {
        // σ1 = free − C4·h·σ1/C3.
        Law::IsmcRealizable => {
            let (_, c3, c4) = gains(lambda);
            free / (1.0 + h * c4 / c3)
        }
        _ => free,
    }
}

/// States along the paper's responses: reaching, moving, near rest, at rest,
/// both pressure orders.
const STATES: [X; 5] = [
    [15.05e6, 15.05e6, 0.0, 0.0],
    [4.0e6, 9.0e6, 0.45, 0.08],
    [7.5e6, 10.0e6, -0.1, 0.199],
    [12.0e6, 10.0e6, 0.01, 0.19],
    [20.0e6, 5.0e6, -0.3, 0.25],
];

const LAWS: [(Law, f64); 2] = [(Law::IsmcRealizable, 90.0), (Law::Ismc, 15.0)];

/// Calls `f` with every law of LAWS under switching `sw`, every step of
/// `steps` and every state of STATES, in that nesting: f(law, λ, the law's
/// configuration, h, the state, C4, σ_k at y_int = 0).
fn each_case(
    sw: Switching,
    steps: &[f64],
    mut f: impl FnMut(Law, f64, &Config, f64, &X, f64, f64),
) {
    for (law, lambda) in LAWS {
        let cfg = config(law, sw, lambda);
        for &h in steps {
            for x in &STATES {
                let (_, _, c4) = gains(lambda);
                let sig0 = sigma(lambda, 0.0, x, 0.2);
                f(law, lambda, &cfg, h, x, c4, sig0);
            }
        }
    }
}

#[test]
fn sign_law_reaches_sigma_zero_in_one_step_when_the_command_fits() {
    let hyd = Hydraulics::PAPER;
    let mut checked = [0usize; 2];
    each_case(
        Switching::Sign,
        &[1e-5, 1e-4, 1e-3],
        |law, lambda, cfg, h, x, c4, sig0| {
            // y_int sweeps σ_k through ±1.2 of the one-step authority.
            let authority = h * 4e11 * U_MAX;
            for i in -50..=50 {
                let target = i as f64 / 50.0 * 1.2 * authority;
                let y_int = (target - sig0) / c4;
                let (step, _) = implicit::law(cfg, &hyd, h, &sample(x, y_int));
                let s1 = sigma_next(law, lambda, x, y_int, step.u, h);
                let scale = sig0.abs().max(authority);
                if step.u.abs() < U_MAX {
                    assert!(
                        s1.abs() <= 1e-9 * scale,
                        "{law:?} h {h} x {x:?}: u = {} leaves σ_k+1 = {s1}",
                        step.u
                    );
                    checked[usize::from(step.u < 0.0)] += 1;
                }
            }
        },
    );
    // Both valve directions were exercised.
    assert!(checked[0] > 100 && checked[1] > 100, "{checked:?}");
}

#[test]
fn sign_law_saturates_with_the_explicit_sign_when_the_command_does_not_fit() {
    let hyd = Hydraulics::PAPER;
    each_case(
        Switching::Sign,
        &[1e-5, 1e-4, 1e-3],
        |law, lambda, cfg, h, x, c4, sig0| {
            for target in [-5e8, -3e7, 3e7, 5e8] {
                let y_int = (target - sig0) / c4;
                let s = sample(x, y_int);
                let (step, _) = implicit::law(cfg, &hyd, h, &s);
                // The explicit law at the same samples: −u_max·sign(σ_k).
                let explicit = cfg.evaluate(s.y_ref, s.y, s.v, s.e, y_int);
                assert_eq!(step.u, explicit.u, "{law:?} h {h} σ {target}");
                assert_eq!(step.u.abs(), U_MAX);
                // Saturated because σ = 0 was out of reach: σ_k+1 keeps its sign.
                let s1 = sigma_next(law, lambda, x, y_int, step.u, h);
                assert_eq!(s1.signum(), target.signum(), "{law:?} h {h} σ {target}");
            }
        },
    );
}

#[test]
fn implicit_law_is_continuous_in_sigma_across_the_saturation_boundary() {
    let hyd = Hydraulics::PAPER;
    for sw in [Switching::Sign, Switching::Sat, Switching::Tanh] {
        for (law, lambda) in LAWS {
            let cfg = config(law, sw, lambda);
            let h = 1e-3;
            let x = &STATES[2];
            let (_, _, c4) = gains(lambda);
            let sig0 = sigma(lambda, 0.0, x, 0.2);
            let span = 2.0 * h * 4e11 * U_MAX + 4e6;
            let n = 20_000;
            let mut prev = f64::NAN;
            let (mut max_jump, mut lo, mut hi) = (0.0f64, 0.0f64, 0.0f64);
            for i in 0..=n {
                let target = -span + 2.0 * span * i as f64 / n as f64;
                let (step, _) = implicit::law(&cfg, &hyd, h, &sample(x, (target - sig0) / c4));
                if prev.is_finite() {
                    max_jump = max_jump.max((step.u - prev).abs());
                }
                prev = step.u;
                lo = lo.min(step.u);
                hi = hi.max(step.u);
            }
            // The sweep reaches both limits (tanh to within 1e-9), in steps of
            // ≈ 1e-4·u_max.
            let tol = if sw == Switching::Tanh {
                1e-9 * U_MAX
            } else {
                0.0
            };
            assert!(
                (lo + U_MAX).abs() <= tol && (hi - U_MAX).abs() <= tol,
                "{sw:?} {law:?}: [{lo}, {hi}]"
            );
            assert!(max_jump < 2e-3 * U_MAX, "{sw:?} {law:?}: jump {max_jump}");
        }
    }
}

#[test]
fn smooth_switching_solves_the_implicit_equation() {
    // u = −u_max·s(σ_k+1(u)) with σ_k+1 from the independent Euler step.
    let hyd = Hydraulics::PAPER;
    for (sw, s) in [
        (
            Switching::Sat,
            (|x: f64| (x / 5e5).clamp(-1.0, 1.0)) as fn(f64) -> f64,
        ),
        (Switching::Tanh, |x: f64| (2e-6 * x).tanh()),
    ] {
        each_case(sw, &[1e-5, 1e-3], |law, lambda, cfg, h, x, c4, sig0| {
            for target in [-2e7, -1e6, -1e5, 0.0, 3e5, 2e6, 4e7] {
                let y_int = (target - sig0) / c4;
                let (step, _) = implicit::law(cfg, &hyd, h, &sample(x, y_int));
                let s1 = sigma_next(law, lambda, x, y_int, step.u, h);
                let residual = step.u + U_MAX * s(s1);
                assert!(
                    residual.abs() <= 1e-9 * U_MAX,
                    "{sw:?} {law:?} h {h} σ {target}: u {} residual {residual}",
                    step.u
                );
            }
        });
    }
}

#[test]
fn controller_runs_the_implicit_law_once_per_step_with_a_consistent_integral() {
    // Through the model: u_k read at t_k, then do_step; y_int(t_k + h) is the
    // (19) update with σ_k+1 = 0 when u_k is inside the limits.
    let h = 1e-3;
    let x = STATES[2];
    let mut c = Controller::new();
    c.set_discretization(Discretization::Implicit);
    c.initialize(&mut NoLog).unwrap();
    // A first step at h sets the sampling period the output uses.
    c.set_inputs(0.2, x[3], x[2], x[0], x[1]);
    c.do_step(0.0, h, &mut NoLog).unwrap();
    // Move y_int so that the command fits.
    let (_, _, c4) = gains(90.0);
    let y_int0 = c.y_int();
    let sig0 = sigma(90.0, y_int0, &x, 0.2);
    let mut y_int = y_int0;
    let mut u = c.output_u();
    let mut k = 1;
    while u.abs() >= U_MAX && k < 400 {
        c.do_step(k as f64 * h, h, &mut NoLog).unwrap();
        y_int = c.y_int();
        u = c.output_u();
        k += 1;
    }
    assert!(u.abs() < U_MAX, "never unsaturated (σ0 {sig0}, C4 {c4})");
    c.do_step(k as f64 * h, h, &mut NoLog).unwrap();
    let s1 = sigma_next(Law::IsmcRealizable, 90.0, &x, y_int, u, h);
    assert!(s1.abs() < 1e-6 * sig0.abs().max(1e6), "σ_k+1 = {s1}");
    let expected = y_int + h * (x[3] - 0.2); // (19) with σ_k+1 = 0
    assert!((c.y_int() - expected).abs() <= 1e-12 * expected.abs().max(1e-6));
}

#[test]
fn extreme_samples_give_a_finite_command_at_the_limit() {
    let hyd = Hydraulics::PAPER;
    for sw in [Switching::Sign, Switching::Sat, Switching::Tanh] {
        let cfg = config(Law::IsmcRealizable, sw, 90.0);
        for (y_int, sign) in [(1e300, -1.0), (-1e300, 1.0)] {
            let x = STATES[0];
            let (step, _) = implicit::law(&cfg, &hyd, 1e-3, &sample(&x, y_int));
            assert_eq!(step.u, sign * U_MAX, "{sw:?} y_int {y_int}");
        }
    }
}

#[test]
fn outputs_follow_every_change_of_inputs_and_parameters_between_reads() {
    // u and sigma are read repeatedly at one communication point; each read
    // must see the latest inputs and parameters, including ones written
    // straight into the public fields. The reference is a controller with
    // the same history whose outputs were never read before the change.
    let h = 1e-3;
    let x = STATES[1];
    let build = || {
        let mut c = Controller::new();
        c.set_discretization(Discretization::Implicit);
        c.initialize(&mut NoLog).unwrap();
        c.set_inputs(0.2, x[3], x[2], x[0], x[1]);
        c.do_step(0.0, h, &mut NoLog).unwrap();
        c
    };
    let mut c = build();
    let (u0, s0) = (c.output_u(), c.sigma());
    assert_eq!((c.output_u(), c.sigma()), (u0, s0), "repeated reads agree");
    c.params.lambda = 120.0;
    let mut r = build();
    r.params.lambda = 120.0;
    assert_eq!(c.sigma(), r.sigma(), "lambda written into the field");
    assert_ne!(c.sigma(), s0);
    c.params.u_max = 1e-4;
    let mut r = build();
    r.params.lambda = 120.0;
    r.params.u_max = 1e-4;
    assert_eq!(c.output_u(), r.output_u(), "u_max written into the field");
    assert_eq!(c.output_u().abs(), 1e-4);
    c.set_inputs(0.1, x[3], x[2], x[0], x[1]);
    r.set_inputs(0.1, x[3], x[2], x[0], x[1]);
    assert_eq!(c.sigma(), r.sigma(), "new y_ref");
    assert_ne!(c.sigma(), s0);
}
