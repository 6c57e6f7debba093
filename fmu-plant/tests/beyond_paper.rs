//! The plant beyond eqs. (1)–(3): end stops, the entrained-air bulk modulus
//! of `cavitation`, and the still start (trim). References are closed forms
//! typed here from the formulas, numerical derivatives of the mixture's
//! volume law, or plain integration of the plant from the trimmed state.

use fmu_plant::physics::{P_ATM, P1, P2, V, Y};
use fmu_plant::trim::{fd_jacobian, linearize, trim};
use fmu_plant::{P_START_DEFAULT, Params, Plant, SolverSettings, State};
use nalgebra::SVector;

// ----------------------------------------------------------------- end stops

fn run_u(plant: &mut Plant, u: f64, t0: f64, n: usize, h: f64, mut each: impl FnMut(&Plant)) {
    plant.set_inputs(u, 0.0, 0.0);
    for i in 0..n {
        plant
            .advance(t0 + i as f64 * h, h)
            .unwrap_or_else(|e| panic!("u = {u}: {}", e.message));
        each(plant);
    }
}

#[test]
fn full_current_holds_the_rod_at_each_stop_and_pulling_away_releases_it() {
    let p = Params {
        kl: 0.0,
        ..Params::NOMINAL
    };
    let x0 = State::new(P_START_DEFAULT, P_START_DEFAULT, 0.0, 0.0);
    let mut plant = Plant::new(p, x0, SolverSettings::DEFAULT).unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut track = |m: &Plant| {
        let x = m.state();
        assert!(x.iter().all(|v| v.is_finite()));
        lo = lo.min(x[Y]);
        hi = hi.max(x[Y]);
    };
    run_u(&mut plant, 0.02, 0.0, 1000, 1e-3, &mut track);
    let x = plant.state();
    // Held at the upper stop: static penetration F/k_stop, well under 2 mm.
    assert!((x[Y] - p.y_max).abs() < 1e-3, "y = {}", x[Y]);
    assert!(x[V].abs() < 1e-3, "v = {}", x[V]);
    assert!(x[P1] <= p.Ps + 1.0 && x[P2] >= 0.0);
    // The stop carries the hydraulic force (force balance of (1c) at rest).
    let f_stop = p.stop_force(x[Y], x[V]);
    assert!(
        ((p.S1 * x[P1] - p.S2 * x[P2]) + f_stop).abs() < 1.0,
        "{f_stop}"
    );
    run_u(&mut plant, -0.02, 1.0, 1000, 1e-3, &mut track);
    let x = plant.state();
    assert!((x[Y] - p.y_min).abs() < 1e-3, "y = {}", x[Y]);
    println!("y range [{lo}, {hi}], stops [{}, {}]", p.y_min, p.y_max);
    assert!(lo >= p.y_min - 2e-3 && hi <= p.y_max + 2e-3);
    assert!(hi > p.y_max - 5e-3 && lo < p.y_min + 5e-3);
}

#[test]
fn held_at_a_stop_against_the_perturbation_d_the_pressures_settle() {
    // d moves y but not the chambers' volume flows in (1a)-(1b); at a stop
    // the rod is held (dy/dt = 0, v = -d), and the pressures must not drift.
    let p = Params {
        kl: 0.0,
        cavitation: true,
        ..Params::NOMINAL
    };
    let x0 = State::new(P_START_DEFAULT, P_START_DEFAULT, 0.0, 0.0);
    let mut plant = Plant::new(p, x0, SolverSettings::DEFAULT).unwrap();
    plant.set_inputs(0.02, 0.1, 0.0);
    let h = 1e-3;
    for i in 0..4000 {
        plant.advance(i as f64 * h, h).unwrap();
    }
    let x4 = plant.state();
    for i in 4000..5000 {
        plant.advance(i as f64 * h, h).unwrap();
    }
    let x5 = plant.state();
    println!("at 4 s {x4:?}\nat 5 s {x5:?}");
    assert!((x5[Y] - p.y_max).abs() < 1e-3 && (x5[V] + 0.1).abs() < 1e-6);
    for k in [P1, P2] {
        assert!(x5[k] >= 0.0 && x5[k] <= 1.001 * p.Ps, "{k}: {}", x5[k]);
        assert!(
            (x5[k] - x4[k]).abs() < 1e-3 * p.Ps,
            "drift {k}: {} -> {}",
            x4[k],
            x5[k]
        );
    }
}

#[test]
fn contact_force_is_exactly_zero_between_the_stops_and_the_rhs_is_the_papers() {
    let on = Params::NOMINAL;
    let off = Params {
        end_stops: false,
        ..Params::NOMINAL
    };
    for i in 0..=400 {
        let y = on.y_min + (on.y_max - on.y_min) * i as f64 / 400.0;
        for ydot in [-1.0, 0.0, 0.7] {
            assert_eq!(on.stop_force(y, ydot).to_bits(), 0.0f64.to_bits());
        }
        let x = State::new(2.1e7, 0.9e7, 0.3, y);
        let (a, b) = (on.rhs(&x, 0.01, 0.1, 5.0), off.rhs(&x, 0.01, 0.1, 5.0));
        for k in 0..4 {
            assert_eq!(a[k].to_bits(), b[k].to_bits());
        }
    }
    // Beyond a stop: Hunt–Crossley k*delta + d*delta*d(delta)/dt, by hand.
    let delta = 1e-4;
    let f = on.stop_force(on.y_max + delta, 0.2);
    assert!((f + (1e9 * delta + 5e9 * delta * 0.2)).abs() < 1e-6, "{f}");
    let f = on.stop_force(on.y_min - delta, -0.2);
    assert!((f - (1e9 * delta + 5e9 * delta * 0.2)).abs() < 1e-6, "{f}");
    // Leaving fast: the law would pull, the stop does not.
    assert_eq!(on.stop_force(on.y_max + delta, -1.0), 0.0);
    assert_eq!(off.stop_force(on.y_max + delta, 0.0), 0.0);
}

#[test]
fn without_end_stops_leaving_the_stroke_is_still_an_error() {
    let p = Params {
        kl: 0.0,
        end_stops: false,
        ..Params::NOMINAL
    };
    let x0 = State::new(P_START_DEFAULT, P_START_DEFAULT, 0.0, 0.0);
    let mut plant = Plant::new(p, x0, SolverSettings::DEFAULT).unwrap();
    plant.set_inputs(0.02, 0.0, 0.0);
    let err = (0..2000).find_map(|i| plant.advance(i as f64 * 1e-3, 1e-3).err());
    let e = err.expect("the rod should leave the stroke");
    assert!(e.message.contains("leaves the stroke"), "{}", e.message);
}

// --------------------------------------------------------------- cavitation

/// The entrained share of the air, typed again: 1 up to P_ATM, a cubic
/// smoothstep down to 0 at P_dissolve.
fn theta(p: f64, pd: f64) -> f64 {
    if p <= P_ATM {
        1.0
    } else if p >= pd {
        0.0
    } else {
        let s = (p - P_ATM) / (pd - P_ATM);
        1.0 - 3.0 * s * s + 2.0 * s * s * s
    }
}

/// Mixture volume per liquid volume minus 1, with the liquid's volume
/// linear in p: -(p - P_ATM)/B + air_fraction*theta(p)*(P_ATM/p)^(1/n).
fn mixture_volume(p: f64, prm: &Params) -> f64 {
    -(p - P_ATM) / prm.B
        + prm.air_fraction * theta(p, prm.P_dissolve) * (P_ATM / p).powf(1.0 / prm.n_poly)
}

#[test]
fn bulk_modulus_matches_its_closed_form_and_is_b_from_p_dissolve_on() {
    let prm = Params {
        cavitation: true,
        ..Params::NOMINAL
    };
    let (b, alpha, n) = (prm.B, prm.air_fraction, prm.n_poly);
    // Below atmospheric pressure all air is entrained: Merritt's mixture
    // modulus, B(1 + a(pa/p)^(1/n)) / (1 + a pa^(1/n) B / (n p^((n+1)/n))).
    for p in [1e2, 1e3, 2e4, 5e4, 1e5] {
        let closed = b * (1.0 + alpha * (P_ATM / p).powf(1.0 / n))
            / (1.0 + alpha * P_ATM.powf(1.0 / n) * b / (n * p.powf((n + 1.0) / n)));
        let e = prm.bulk_modulus(p);
        assert!(
            (e - closed).abs() <= 1e-12 * closed,
            "p = {p}: {e} vs {closed}"
        );
    }
    // Everywhere below P_dissolve: E = -V dp/dV of the mixture's volume law,
    // with the derivative taken numerically (V ~ the liquid volume).
    for p in [1e3, 5e4, 2e5, 5e5, 1e6, 1.5e6, 2.5e6, 2.99e6] {
        let h = 1e-5 * p;
        let dv = (mixture_volume(p + h, &prm) - mixture_volume(p - h, &prm)) / (2.0 * h);
        let vol = 1.0 + alpha * theta(p, prm.P_dissolve) * (P_ATM / p).powf(1.0 / n);
        let reference = -vol / dv;
        let e = prm.bulk_modulus(p);
        println!(
            "p = {p:e} Pa: E = {e:e} Pa ({:.4} B), reference {reference:e}",
            e / b
        );
        assert!((e - reference).abs() <= 1e-6 * reference, "p = {p}");
        assert!(e < b);
    }
    // Exactly B at and above the dissolution pressure (so at Ps).
    for p in [prm.P_dissolve, 5e6, 1.505e7, prm.Ps, 2.0 * prm.Ps] {
        assert_eq!(prm.bulk_modulus(p), b, "p = {p}");
    }
    // Towards vacuum the mixture is as soft as the air: E -> n p (here
    // E/(n p) = (1 + 1/a)/(1 + n p/(a B)) with a = 2.6e3).
    let p = 1e-3;
    assert!((prm.bulk_modulus(p) / (n * p) - 1.0).abs() < 1e-3);
    assert_eq!(prm.bulk_modulus(0.0), 0.0);
    assert_eq!(prm.bulk_modulus(-5.0), 0.0);
    // Continuity at both ends of the dissolution range.
    for pc in [P_ATM, prm.P_dissolve] {
        let (a, c) = (
            prm.bulk_modulus(pc * (1.0 - 1e-9)),
            prm.bulk_modulus(pc * (1.0 + 1e-9)),
        );
        assert!((a - c).abs() < 1e-5 * b, "jump at {pc}: {a} vs {c}");
    }
    // Without cavitation, the constant B at every pressure.
    let off = Params::NOMINAL;
    for p in [-1e5, 0.0, 1e3, 1e5, 1e6, 3e7] {
        assert_eq!(off.bulk_modulus(p), off.B);
    }
}

#[test]
fn cavitation_keeps_pressures_positive_from_the_papers_start() {
    // Full opening from P1 = P2 = (Ps + Pr)/2: without cavitation P1 falls
    // below 0 within 5 ms; with it, both stay > 0.
    let x0 = State::new(P_START_DEFAULT, P_START_DEFAULT, 0.0, 0.0);
    for (cav, expect_negative) in [(false, true), (true, false)] {
        let p = Params {
            kl: 150000.0,
            cavitation: cav,
            ..Params::NOMINAL
        };
        let mut plant = Plant::new(p, x0, SolverSettings::DEFAULT).unwrap();
        plant.set_inputs(0.02, 0.1, 0.0);
        let mut pmin = f64::INFINITY;
        for i in 0..2000 {
            plant.advance(i as f64 * 1e-5, 1e-5).unwrap();
            let x = plant.state();
            pmin = pmin.min(x[P1]).min(x[P2]);
        }
        println!("cavitation {cav}: min pressure {pmin:e} Pa");
        assert_eq!(pmin < 0.0, expect_negative);
    }
}

// -------------------------------------------------------------- still start

fn hold(p: Params, y: f64, d: f64, f_load: f64) -> (f64, f64, f64) {
    let tr = trim(&p, y, d, f_load).unwrap_or_else(|e| panic!("y = {y}: {e}"));
    assert!(tr.x[P1] >= p.Pr && tr.x[P1] <= p.Ps && tr.x[P2] >= p.Pr && tr.x[P2] <= p.Ps);
    assert_eq!(tr.x[V], -d);
    let mut plant = Plant::new(p, tr.x, SolverSettings::DEFAULT).unwrap();
    plant.set_inputs(tr.u, d, f_load);
    let mut worst_v: f64 = 0.0;
    let mut worst_y: f64 = 0.0;
    for i in 0..1000 {
        plant.advance(i as f64 * 1e-3, 1e-3).unwrap();
        let x = plant.state();
        worst_v = worst_v.max((x[V] + d).abs());
        worst_y = worst_y.max((x[Y] - y).abs());
    }
    println!(
        "y = {y}, d = {d}, F_load = {f_load}: u_trim = {:e} A, P1 = {:e}, P2 = {:e}, \
         {} iterations; over 1 s max |v + d| = {worst_v:e}, max |y - y0| = {worst_y:e}",
        tr.u, tr.x[P1], tr.x[P2], tr.iterations
    );
    (tr.u, worst_v, worst_y)
}

#[test]
fn trim_holds_the_rod_still_for_one_second() {
    let p = Params {
        kl: 150000.0,
        ..Params::NOMINAL
    };
    for (y, d, f_load) in [
        (0.1, 0.0, 0.0),
        (-0.05, 0.0, 0.0),
        (0.25, 0.0, 0.0),
        (0.1, 0.1, 0.0),
        (0.0, 0.0, -8000.0),
    ] {
        let (_, dv, dy) = hold(p, y, d, f_load);
        assert!(dv <= 1e-6, "y = {y}: |v + d| up to {dv}");
        assert!(dy <= 1e-6, "y = {y}: |y - y0| up to {dy}");
    }
    // Also with cavitation and the other orifice.
    let p2 = Params {
        cavitation: true,
        orifice: fmu_plant::Orifice::TwoWay,
        ..p
    };
    let (_, dv, dy) = hold(p2, 0.1, 0.0, 0.0);
    assert!(dv <= 1e-6 && dy <= 1e-6);
}

#[test]
fn trim_balances_are_zero_by_the_papers_formulas() {
    // Check the solution with eqs. (1c), (2), (3) typed again (u > 0 here).
    let p = Params {
        kl: 150000.0,
        ..Params::NOMINAL
    };
    let tr = trim(&p, 0.1, 0.0, 0.0).unwrap();
    let (p1, p2, u) = (tr.x[P1], tr.x[P2], tr.u);
    // Less force than P1 = P2 = (Ps + Pr)/2 gives: the valve opens to u < 0.
    assert!(u < 0.0);
    let leak = |pp: f64| 4.605e-13 * (300e5 + 1e5 - 2.0 * pp) / (1.0 - 10622.0 * u);
    let q1 = 1.46e-5 * u * (p1 - 1e5).sqrt() + leak(p1);
    let q2 = -1.46e-5 * u * (300e5 - p2).sqrt() + leak(p2);
    let force = 3.1e-3 * p1 - 1.5e-3 * p2 - 150000.0 * 0.1;
    assert!(q1.abs() < 1e-17 && q2.abs() < 1e-17, "{q1:e} {q2:e}");
    assert!(force.abs() < 1e-6, "{force:e}");
}

#[test]
fn trim_refuses_unreachable_positions_with_a_reason() {
    let p = Params {
        kl: 150000.0,
        ..Params::NOMINAL
    };
    let e = trim(&p, 0.29, 0.0, 0.0).unwrap_err();
    assert!(e.contains("end stops"), "{e}");
    let e = trim(&p, 0.4, 0.0, 0.0).unwrap_err();
    assert!(e.contains("stroke"), "{e}");
    let e = trim(&p, 0.1, 0.0, 2e5).unwrap_err();
    assert!(e.contains("hydraulic force"), "{e}");
    // Without end stops, 0.29 m (inside the stroke) is reachable.
    let free = Params {
        end_stops: false,
        ..p
    };
    assert!(trim(&free, 0.29, 0.0, 0.0).is_ok());
}

#[test]
fn linearization_has_the_papers_structural_entries() {
    let p = Params::NOMINAL;
    let x = State::new(2.0e7, 1.2e7, 0.05, 0.1);
    let (a, b) = linearize(&p, &x, 0.005, 0.1, 10.0);
    let m = p.m + p.m0;
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    assert!(rel(a[(2, 0)], p.S1 / m) < 1e-7);
    assert!(rel(a[(2, 1)], -p.S2 / m) < 1e-7);
    assert!(rel(a[(2, 2)], -p.b / m) < 1e-7);
    assert!(rel(a[(2, 3)], -p.kl / m) < 1e-7);
    assert!(rel(a[(3, 2)], 1.0) < 1e-12 && a[(3, 3)] == 0.0);
    assert!(rel(b[(3, 1)], 1.0) < 1e-8 && rel(b[(2, 2)], -1.0 / m) < 1e-7);
    // dP1/dv = -B*S1/V1.
    assert!(rel(a[(0, 2)], -p.B * p.S1 / (p.V0 + p.S1 * 0.1)) < 1e-7);
    // The generic Jacobian on a function with a known derivative.
    let f = |z: &SVector<f64, 2>| SVector::<f64, 2>::new(z[0] * z[0] * z[1], z[1].sin());
    let j = fd_jacobian(
        f,
        &SVector::<f64, 2>::new(1.5, 0.3),
        &SVector::<f64, 2>::new(1e-6, 1e-6),
    );
    assert!(rel(j[(0, 0)], 2.0 * 1.5 * 0.3) < 1e-8 && rel(j[(0, 1)], 2.25) < 1e-8);
    assert!(rel(j[(1, 1)], 0.3f64.cos()) < 1e-8 && j[(1, 0)] == 0.0);
}
