//! The observer's discrete map, one step of (25)–(29) with the nominal
//! model's Ė as known input, as the implicit law uses it: where its
//! injections vanish, that they stay within their bounds, and that the map
//! is continuous in the output error y − ŷ.

use fmu_controller::implicit::EModel;
use fmu_controller::observer::{Injections, ObserverParams, ObserverState};

const DT: f64 = 1e-5;

/// A small deterministic generator (xorshift64*), uniform in [lo, hi).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        lo + (hi - lo) * (x as f64 / (1u64 << 53) as f64)
    }
}

/// A random observer state and model over the ranges the servo reaches.
fn random_case(r: &mut Rng) -> (ObserverState, EModel) {
    let obs = ObserverState {
        y_hat: r.uniform(-0.1, 0.3),
        v_hat: r.uniform(-1.5, 1.5),
        delta: r.uniform(-1e5, 1e5),
        z2: r.uniform(-1.5, 1.5),
        z1: r.uniform(-1e5, 1e5),
    };
    let m = EModel {
        valve: r.uniform(-2.5e7, 2.5e7),
        stiffness: r.uniform(5e7, 2e8),
    };
    (obs, m)
}

fn step(obs: &ObserverState, y: f64, m: &EModel) -> (ObserverState, Injections) {
    let p = ObserverParams::default();
    let f = p.factors(DT);
    let mut next = *obs;
    let inj = next.step_with(&p, y, &f, m);
    (next, inj)
}

/// The largest change of a component, each scaled by a typical magnitude.
fn distance(a: &ObserverState, b: &ObserverState) -> f64 {
    [
        (a.y_hat - b.y_hat) / 0.1,
        (a.v_hat - b.v_hat) / 1.0,
        (a.delta - b.delta) / 1e4,
        (a.z2 - b.z2) / 1.0,
        (a.z1 - b.z1) / 1e4,
    ]
    .iter()
    .fold(0.0, |acc: f64, x| acc.max(x.abs()))
}

#[test]
fn the_output_injection_is_zero_when_the_measurement_equals_the_estimate() {
    let mut r = Rng(0x5eed_0b5e);
    for _ in 0..10_000 {
        let (obs, m) = random_case(&mut r);
        // The estimate of y at the end of the step, before any injection.
        let y = obs.y_hat + DT * obs.v_hat;
        let (next, inj) = step(&obs, y, &m);
        // Zero up to the rounding of y (an ulp of 0.3 m, 5.6e-17 m) over
        // dt·L3 = 3e-4 m: 2e-13.
        assert!(inj.s3.abs() <= 1e-12, "{} for {obs:?}", inj.s3);
        assert!((next.y_hat - y).abs() <= 1e-16, "{obs:?}");
        // Exactly zero where no rounding enters: v̂ = 0, y = ŷ.
        let still = ObserverState { v_hat: 0.0, ..obs };
        assert_eq!(step(&still, still.y_hat, &m).1.s3, 0.0);
    }
}

#[test]
fn at_a_consistent_rest_every_injection_is_zero_and_the_state_stays() {
    // ŷ = y at rest: v̂ = z2 = 0, Δ = z1 = kl·ŷ (so (26) has no drift), and
    // the model's Ė = valve − stiffness·v̂ = 0.
    let p = ObserverParams::default();
    for y in [-0.1, 0.0, 0.05, 0.2, 0.3] {
        let obs = ObserverState {
            y_hat: y,
            v_hat: 0.0,
            delta: p.kl * y,
            z2: 0.0,
            z1: p.kl * y,
        };
        let m = EModel {
            valve: 0.0,
            stiffness: 1e8,
        };
        let (next, inj) = step(&obs, y, &m);
        assert_eq!((inj.s1, inj.s2, inj.s3), (0.0, 0.0, 0.0), "y = {y}");
        assert_eq!(next, obs, "y = {y}");
    }
}

#[test]
fn the_injections_never_exceed_their_bounds() {
    let p = ObserverParams::default();
    let mut r = Rng(0xb0_0a_d5);
    for i in 0..20_000 {
        let (obs, m) = random_case(&mut r);
        // Output errors from none to far beyond what one step can absorb.
        let e = r.uniform(-1.0, 1.0) * 10f64.powi(i % 10 - 8);
        let (next, inj) = step(&obs, obs.y_hat + e, &m);
        for s in [inj.s1, inj.s2, inj.s3] {
            assert!((-1.0..=1.0).contains(&s), "{s} for {obs:?}, e = {e}");
        }
        // The state moves by at most the drift plus the bounded injection.
        let y_rate = (next.y_hat - obs.y_hat) / DT - obs.v_hat;
        assert!(y_rate.abs() <= p.l3 * (1.0 + 1e-9), "{y_rate}");
    }
}

#[test]
fn the_map_is_continuous_in_the_output_error() {
    // Lipschitz: a change ε of y changes the next state by at most K·ε. In
    // the injections' linear region the chain y → s3 → ŷ' → z2 → s2 → z1 →
    // s1 → Δ gives, at dt = 1e-5 s and the default gains and filters
    // (α = 1 − e^(−1/3) ≈ 0.28): ∂z2/∂y = α/dt ≈ 2.8e4 s⁻¹,
    // ∂s2/∂y ≈ ∂z2/∂y/(dt·L2) ≈ 9.3e5 m⁻¹, ∂z1/∂y = α·M·L2·∂s2/∂y ≈ 5.5e10 N/m
    // and ∂Δ/∂y ≈ the same, so K ≈ 5.5e6 in the scaled units of `distance`.
    // The bound 1e8 admits that and rules out any jump larger than 1e8·ε =
    // 1e-4 scaled units (1e-5 m of ŷ), where an explicit sign() jumps by
    // 2·L3·dt = 6e-4 m.
    let mut r = Rng(0xc0_47_1e);
    let eps = 1e-12;
    let mut worst: f64 = 0.0;
    for _ in 0..5_000 {
        let (obs, m) = random_case(&mut r);
        // Around zero output error, where sign() would switch, and elsewhere.
        let centre = obs.y_hat + DT * obs.v_hat + r.uniform(-1e-3, 1e-3) * r.uniform(0.0, 1.0);
        let (a, _) = step(&obs, centre, &m);
        let (b, _) = step(&obs, centre + eps, &m);
        worst = worst.max(distance(&a, &b) / eps);
    }
    assert!(worst < 1e8, "largest scaled gain {worst:e}");
    // Across the switching point itself, from just below to just above.
    for _ in 0..1_000 {
        let (obs, m) = random_case(&mut r);
        let zero = obs.y_hat + DT * obs.v_hat;
        let (a, _) = step(&obs, zero - eps, &m);
        let (b, _) = step(&obs, zero + eps, &m);
        assert!(distance(&a, &b) < 1e8 * 2.0 * eps, "{obs:?}");
    }
}
