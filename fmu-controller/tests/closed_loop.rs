//! The paper's scenarios, closed natively around an independent test-only model
//! of the plant (1)–(3) (RK4, 1 µs), with the true spring 1.2·kl and d = 0.1 m/s,
//! y_ref = 0.2 m, h = 1e-5 s, 3 s. The criteria are the project's closed-loop thresholds.
//! Print the figures with `cargo test --release --test closed_loop -- --nocapture`.

mod common;

use common::*;
use fmu_controller::laws::AntiWindup;
use fmu_controller::{Controller, Feedback, Law, Switching};

struct Figures {
    ts5: f64,
    overshoot: f64,
    sse: f64,
    ripple: f64,
    p_range: (f64, f64),
    y_hat_err_50ms: f64,
    e_hat_err: f64,
}

/// Runs the scenarios on parallel threads, results in order.
fn parallel(runs: Vec<(String, Setup)>) -> Vec<Figures> {
    std::thread::scope(|sc| {
        let handles: Vec<_> = runs
            .into_iter()
            .map(|(name, setup)| sc.spawn(move || scenario(&name, setup)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("scenario thread"))
            .collect()
    })
}

type Setup = Box<dyn FnOnce(&mut Controller) + Send>;

fn scenario(name: &str, setup: impl FnOnce(&mut Controller)) -> Figures {
    let mut c = controller(setup);
    let s = closed_loop(&mut c, &PAPER_TRUTH, 0.2, 1e-5, 3.0, 10, 1).unwrap();
    let tail: Vec<&Sample> = s.iter().filter(|p| p.t >= 1.0).collect();
    let mean = tail.iter().map(|p| p.x[2] + 0.1).sum::<f64>() / tail.len() as f64;
    let ripple = (tail
        .iter()
        .map(|p| (p.x[2] + 0.1 - mean).powi(2))
        .sum::<f64>()
        / tail.len() as f64)
        .sqrt();
    let after: Vec<&Sample> = s.iter().filter(|p| p.t >= 0.05).collect();
    let p_range = (
        after
            .iter()
            .map(|p| p.x[0].min(p.x[1]))
            .fold(f64::MAX, f64::min),
        after
            .iter()
            .map(|p| p.x[0].max(p.x[1]))
            .fold(f64::MIN, f64::max),
    );
    let y_hat_err_50ms = after
        .iter()
        .map(|p| (p.y_hat - p.x[3]).abs())
        .fold(0.0, f64::max);
    // Δ against E + b·d − δkl·y (36), over t ≥ 1 s.
    let e_hat_err = tail
        .iter()
        .map(|p| (p.e_hat - (S1 * p.x[0] - S2 * p.x[1] + BF * 0.1 - 25_000.0 * p.x[3])).abs())
        .fold(0.0, f64::max);
    let f = Figures {
        ts5: settling_time(&s, 0.2),
        overshoot: overshoot(&s, 0.2),
        sse: sse(&s, 0.2),
        ripple,
        p_range,
        y_hat_err_50ms,
        e_hat_err,
    };
    println!(
        "{name:28} Ts5 {:.3} s  overshoot {:+.2} %  SSE {:+.3} %  ripple(v+d) {:.1e} m/s  \
         P1,P2 in [{:.1}, {:.1}] bar  |y_hat-y| after 50 ms {:.1e} m  |E_hat-(36)| {:.0} N",
        f.ts5,
        100.0 * f.overshoot,
        100.0 * f.sse,
        f.ripple,
        f.p_range.0 / 1e5,
        f.p_range.1 / 1e5,
        f.y_hat_err_50ms,
        f.e_hat_err
    );
    f
}

#[test]
fn scenario_4_ismc_lambda_15() {
    let f = scenario("4 ISMC λ=15 sign", |c| {
        c.set_law(Law::Ismc);
        c.params.lambda = 15.0;
    });
    assert!((f.ts5 - 0.91).abs() <= 0.06, "Ts5 {}", f.ts5);
    assert!(
        (0.20..=0.30).contains(&f.overshoot),
        "overshoot {}",
        f.overshoot
    );
}

#[test]
fn scenarios_5_6_realizable_lambda_90() {
    let cases = [
        ("5 ISMC_realizable sign", Switching::Sign),
        ("6 ISMC_realizable sat", Switching::Sat),
        ("6 ISMC_realizable tanh", Switching::Tanh),
    ];
    let runs = cases
        .iter()
        .map(|&(name, sw)| {
            let setup: Setup = Box::new(move |c| c.set_switching(sw));
            (name.to_string(), setup)
        })
        .collect();
    for ((name, sw), f) in cases.into_iter().zip(parallel(runs)) {
        assert!((f.ts5 - 0.35).abs() <= 0.03, "{name}: Ts5 {}", f.ts5);
        assert!(f.overshoot <= 0.03, "{name}: overshoot {}", f.overshoot);
        assert!(f.sse.abs() <= 0.002, "{name}: SSE {}", f.sse);
        if sw != Switching::Sign {
            assert!(
                f.ripple < 1e-6,
                "{name}: smooth switching removes chattering"
            );
        }
    }
}

#[test]
fn scenario_7_observer_feedback() {
    let runs = [Switching::Sat, Switching::Tanh]
        .into_iter()
        .map(|sw| {
            let setup: Setup = Box::new(move |c| {
                c.set_switching(sw);
                c.set_feedback(Feedback::Observer);
            });
            (format!("7 observer {sw:?}"), setup)
        })
        .collect();
    for f in parallel(runs) {
        assert!(f.y_hat_err_50ms < 1e-3, "{}", f.y_hat_err_50ms);
        assert!(f.ts5 <= 0.45, "Ts5 {}", f.ts5);
        assert!(f.sse.abs() <= 0.01, "SSE {}", f.sse);
        assert!(
            f.p_range.0 >= PR - 1e5 && f.p_range.1 <= PS + 1e5,
            "{:?}",
            f.p_range
        );
        assert!(f.e_hat_err < 100.0, "E_hat error {}", f.e_hat_err);
    }
}

#[test]
fn scenarios_1_2_3_p_and_pi() {
    let runs: Vec<(String, Setup)> = vec![
        ("1 P".into(), Box::new(|c| c.set_law(Law::P))),
        ("2 PI".into(), Box::new(|c| c.set_law(Law::Pi))),
        (
            "3 PI_antiwindup clamping".into(),
            Box::new(|c| c.set_law(Law::PiAntiWindup)),
        ),
        (
            "3 PI_antiwindup back-calc Tt=1".into(),
            Box::new(|c| {
                c.set_law(Law::PiAntiWindup);
                c.params.antiwindup = AntiWindup::BackCalculation as i32;
            }),
        ),
    ];
    let [p, pi, clamp, back]: [Figures; 4] = match parallel(runs).try_into() {
        Ok(a) => a,
        Err(_) => panic!("four scenarios"),
    };
    assert!(p.sse.abs() > 0.02 || p.ts5 > 2.5, "P leaves an error");
    assert!(
        pi.ts5 > clamp.ts5 && pi.ts5 > back.ts5,
        "{} {} {}",
        pi.ts5,
        clamp.ts5,
        back.ts5
    );
    assert!(pi.overshoot > clamp.overshoot && pi.overshoot > back.overshoot);
}
