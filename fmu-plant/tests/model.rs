//! The FMI model without FFI: table, initialization rules, communication-step
//! independence, stroke limits, non-finite inputs, state save/load, logging.

mod common;

use fmi_layer::{Kind, Log, Model, NoLog, Reader, Writer, fresh};
use fmu_plant::physics::{P1, P2, V, Y};
use fmu_plant::{INFO, P_START_DEFAULT, Plant, Stats};

fn var(name: &str) -> &'static fmi_layer::Variable<Plant> {
    INFO.by_name(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

fn set_real(m: &mut Plant, name: &str, v: f64) {
    match &var(name).kind {
        Kind::Real { set: Some(f), .. } => f(m, v),
        _ => panic!("{name} is not a settable Real"),
    }
}

fn get_real(m: &Plant, name: &str) -> f64 {
    match &var(name).kind {
        Kind::Real { get, .. } => get(m),
        _ => panic!("{name} is not a Real"),
    }
}

fn set_enum(m: &mut Plant, name: &str, v: i32) {
    match &var(name).kind {
        Kind::Enumeration { set: Some(f), .. } => f(m, v),
        _ => panic!("{name} is not a settable Enumeration"),
    }
}

fn set_bool(m: &mut Plant, name: &str, v: bool) {
    match &var(name).kind {
        Kind::Boolean { set: Some(f), .. } => f(m, v),
        _ => panic!("{name} is not a settable Boolean"),
    }
}

fn get_bool(m: &Plant, name: &str) -> bool {
    match &var(name).kind {
        Kind::Boolean { get, .. } => get(m),
        _ => panic!("{name} is not a Boolean"),
    }
}

fn get_enum(m: &Plant, name: &str) -> i32 {
    match &var(name).kind {
        Kind::Enumeration { get, .. } => get(m),
        _ => panic!("{name} is not an Enumeration"),
    }
}

fn initialized() -> Plant {
    let mut m = fresh::<Plant>();
    m.initialize(&mut NoLog).unwrap();
    m
}

#[test]
fn table_is_consistent() {
    INFO.check().unwrap();
    let names: Vec<&str> = INFO.variables.iter().map(|v| v.name).collect();
    assert_eq!(
        names,
        [
            "u",
            "d",
            "F_load",
            "B",
            "Ps",
            "Pr",
            "m0",
            "S1",
            "S2",
            "V0",
            "m",
            "b",
            "kl",
            "k",
            "alpha",
            "gamma",
            "P1_start",
            "P2_start",
            "v_start",
            "y_start",
            "rtol",
            "atol",
            "max_step",
            "orifice",
            "y",
            "v",
            "P1",
            "P2",
            "Q1",
            "Q2",
            "F_hyd",
            "n_steps",
            "n_rhs",
            "end_stops",
            "y_min",
            "y_max",
            "k_stop",
            "d_stop",
            "cavitation",
            "air_fraction",
            "n_poly",
            "P_dissolve",
            "init",
            "u_trim",
            "F_stop",
            "n_cavitation_events",
            "der(P1)",
            "der(P2)",
            "der(v)",
            "der(y)",
            "spool",
            "spool_rate",
            "der(spool)",
            "der(spool_rate)",
            "valve_bandwidth",
            "valve_damping",
            "u_rated",
            "y_resolution",
            "y_noise",
            "P_noise",
            "noise_seed",
            "y_meas",
            "P1_meas",
            "P2_meas",
        ]
    );
    // At initialization the states show their start values, whatever u is.
    for n in ["y", "v", "P1", "P2"] {
        let start = format!("{n}_start");
        assert_eq!(
            INFO.initial_dependencies_of(n),
            Some(&[start.as_str()][..]),
            "{n}"
        );
    }
    for (i, v) in INFO.variables.iter().enumerate() {
        assert_eq!(INFO.vr(v.name), Some(i as u32));
        // Outputs: direct feedthrough; derivatives: the states and inputs
        // of eqs. (1a)-(1d) (d beyond an end stop).
        let deps: &[&str] = match v.name {
            "Q1" | "Q2" => &["u"],
            "der(P1)" => &["P1", "v", "y", "u", "d", "spool"],
            "der(P2)" => &["P2", "v", "y", "u", "d", "spool"],
            "der(v)" => &["P1", "P2", "v", "y", "d", "F_load"],
            "der(y)" => &["v", "d"],
            "der(spool)" => &["spool_rate"],
            "der(spool_rate)" => &["spool", "spool_rate", "u"],
            _ => &[],
        };
        assert_eq!(v.depends_on, deps, "{}", v.name);
    }
    for u in INFO.units {
        if u.name == "m3/(s.A.Pa0.5)" {
            assert!(u.base.is_none());
        } else {
            assert!(u.base.is_some(), "{}", u.name);
        }
    }
}

#[test]
fn fresh_has_the_nomenclature_defaults() {
    let m = fresh::<Plant>();
    let expect = [
        ("B", 2.2e9),
        ("Ps", 300e5),
        ("Pr", 1e5),
        ("m0", 50.0),
        ("S1", 3.1e-3),
        ("S2", 1.5e-3),
        ("V0", 0.458e-3),
        ("m", 20.0),
        ("b", 590.0),
        ("kl", 125000.0),
        ("k", 1.46e-5),
        ("alpha", 4.605e-13),
        ("gamma", 10622.0),
        ("P1_start", 15.05e6),
        ("P2_start", 15.05e6),
        ("v_start", 0.0),
        ("y_start", 0.0),
        ("u", 0.0),
        ("d", 0.0),
        ("F_load", 0.0),
        // Outputs during initialization show the start values.
        ("P1", 15.05e6),
        ("y", 0.0),
    ];
    for (n, v) in expect {
        assert_eq!(get_real(&m, n), v, "{n}");
    }
    assert_eq!(get_enum(&m, "orifice"), 1);
    assert_eq!(get_enum(&m, "init"), 1);
    assert!(get_bool(&m, "end_stops"));
    assert!(!get_bool(&m, "cavitation"));
    for (n, v) in [
        ("y_min", -0.05),
        ("y_max", 0.27),
        ("air_fraction", 0.005),
        ("P_dissolve", 3e6),
    ] {
        assert_eq!(get_real(&m, n), v, "{n}");
    }
    let m = initialized();
    assert_eq!(m.state().as_slice(), &[15.05e6, 15.05e6, 0.0, 0.0]);
    assert!((get_real(&m, "F_hyd") - 24080.0).abs() < 1e-9);
    match &var("n_steps").kind {
        Kind::Integer { get, .. } => assert_eq!(get(&m), 0),
        _ => panic!("n_steps is not an Integer"),
    }
}

#[test]
fn q1_q2_feed_through_from_u() {
    let mut m = initialized();
    assert_eq!(get_real(&m, "Q1"), 0.0);
    set_real(&mut m, "u", 0.01);
    // k*u*sqrt(Ps - P1) + 0 leakage at P1 = (Ps+Pr)/2: 1.46e-7*sqrt(14.95e6).
    let q1 = 1.46e-7 * 14.95e6_f64.sqrt();
    assert!((get_real(&m, "Q1") - q1).abs() < 1e-12 * q1);
    assert!((get_real(&m, "Q2") + q1).abs() < 1e-12 * q1);
}

#[test]
fn initialize_rejects_each_bad_parameter() {
    let cases: &[(&str, f64, &str)] = &[
        ("B", 0.0, "B > 0"),
        ("B", -1.0, "B > 0"),
        ("S1", 0.0, "S1 > 0"),
        ("S2", -1e-3, "S2 > 0"),
        ("V0", 0.0, "V0 > 0"),
        ("m0", -1.0, "m0 >= 0"),
        ("b", -1.0, "b >= 0"),
        ("kl", -1.0, "kl >= 0"),
        ("k", -1e-6, "k >= 0"),
        ("alpha", -1e-13, "alpha >= 0"),
        ("gamma", -1.0, "gamma >= 0"),
        ("Pr", -1.0, "Pr >= 0"),
        ("Ps", 1e5, "Ps > Pr"),
        ("Ps", 5e4, "Ps > Pr"),
        ("P1_start", -1.0, "P1_start <= 2*Ps"),
        ("P1_start", 6.1e7, "P1_start <= 2*Ps"),
        ("P2_start", 7e7, "P2_start <= 2*Ps"),
        ("y_start", 0.31, "y_start < V0/S2"),
        ("y_start", -0.148, "-V0/S1 < y_start"),
        ("y_start", 0.458e-3 / 1.5e-3, "y_start < V0/S2"),
        ("v_start", f64::NAN, "finite"),
        ("rtol", 0.0, "rtol > 0"),
        ("rtol", 0.5, "rtol <= 0.1"),
        ("atol", 0.0, "atol > 0"),
        ("max_step", 0.0, "max_step > 0"),
        ("max_step", f64::INFINITY, "finite"),
    ];
    for &(name, value, rule) in cases {
        let mut m = fresh::<Plant>();
        set_real(&mut m, name, value);
        let e = m.initialize(&mut NoLog).unwrap_err();
        println!("{e}");
        assert!(e.contains(name), "{name}: {e}");
        assert!(e.contains(rule), "{name}: {e}");
        assert!(
            e.contains(&format!("{name} = {}", fmi_layer::table::fmt_real(value)))
                || !value.is_finite(),
            "{e}"
        );
    }
    let mut m = fresh::<Plant>();
    set_real(&mut m, "m", 0.0);
    set_real(&mut m, "m0", 0.0);
    let e = m.initialize(&mut NoLog).unwrap_err();
    assert!(e.contains("m + m0 > 0"), "{e}");
    for bad in [0, 3, -1] {
        let mut m = fresh::<Plant>();
        set_enum(&mut m, "orifice", bad);
        let e = m.initialize(&mut NoLog).unwrap_err();
        assert!(e.contains("orifice") && e.contains(&bad.to_string()), "{e}");
    }
    // Edge cases that are allowed.
    let mut m = fresh::<Plant>();
    for (n, v) in [
        ("b", 0.0),
        ("kl", 0.0),
        ("alpha", 0.0),
        ("gamma", 0.0),
        ("m", 0.0),
    ] {
        set_real(&mut m, n, v);
    }
    set_real(&mut m, "P1_start", 0.0);
    set_real(&mut m, "P2_start", 6e7);
    set_enum(&mut m, "orifice", 2);
    m.initialize(&mut NoLog).unwrap();
}

/// The open-loop reference run through the model with communication step
/// `hc`: returns the state at t = 1 s and the solver statistics.
fn open_loop(hc: f64) -> ([f64; 4], Stats) {
    let mut m = fresh::<Plant>();
    set_real(&mut m, "kl", 150000.0);
    set_real(&mut m, "d", 0.1);
    m.initialize(&mut NoLog).unwrap();
    let per = (1e-3 / hc).round() as usize;
    for i in 0..1000 * per {
        set_real(&mut m, "u", common::u_open_loop(i / per));
        m.do_step(i as f64 * hc, hc, &mut NoLog).unwrap();
    }
    let x = m.state();
    ([x[0], x[1], x[2], x[3]], m.stats())
}

#[test]
fn communication_step_independence() {
    // Reference: plain RK4 at 1e-7 s on the independent equations, plus
    // RK4 at 1e-6 s to show the reference itself is converged.
    let reference = std::thread::spawn(|| common::open_loop_rk4(10_000));
    let reference_coarse = std::thread::spawn(|| common::open_loop_rk4(1_000));
    let runs: Vec<_> = [1e-5, 1e-4, 1e-3]
        .into_iter()
        .map(|hc| (hc, std::thread::spawn(move || open_loop(hc))))
        .collect();
    let xr = reference.join().unwrap();
    let xc = reference_coarse.join().unwrap();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    println!(
        "reference at 1 s: P1 = {:.10e}, P2 = {:.10e}, v = {:.10e}, y = {:.10e}",
        xr[0], xr[1], xr[2], xr[3]
    );
    println!(
        "RK4 1e-6 vs 1e-7: y {:.2e}, P1 {:.2e}, P2 {:.2e}",
        rel(xc[3], xr[3]),
        rel(xc[0], xr[0]),
        rel(xc[1], xr[1])
    );
    assert!(rel(xc[3], xr[3]) < 1e-9);
    let results: Vec<_> = runs
        .into_iter()
        .map(|(hc, j)| (hc, j.join().unwrap()))
        .collect();
    for (hc, (x, s)) in &results {
        println!(
            "hc = {hc:e}: rel. error y {:.2e}, P1 {:.2e}, P2 {:.2e}, v {:.2e}; per simulated second: \
             {} accepted, {} rejected steps, {} rhs",
            rel(x[3], xr[3]),
            rel(x[0], xr[0]),
            rel(x[1], xr[1]),
            rel(x[2], xr[2]),
            s.accepted,
            s.rejected,
            s.rhs
        );
        assert!(rel(x[3], xr[3]) < 1e-6);
        assert!(rel(x[0], xr[0]) < 1e-5);
        assert!(rel(x[1], xr[1]) < 1e-5);
    }
    for (_, (a, _)) in &results {
        for (_, (b, _)) in &results {
            assert!(rel(a[3], b[3]) < 1e-6);
            assert!(rel(a[0], b[0]) < 1e-5);
            assert!(rel(a[1], b[1]) < 1e-5);
        }
    }
}

#[test]
fn leaving_the_stroke_stops_at_the_last_good_point() {
    // Full opening, no spring, no end stops: the rod runs into the upper
    // stroke end.
    let mut m = fresh::<Plant>();
    set_real(&mut m, "kl", 0.0);
    set_bool(&mut m, "end_stops", false);
    m.initialize(&mut NoLog).unwrap();
    set_real(&mut m, "u", 0.02);
    let h = 1e-3;
    let mut err = None;
    for i in 0..2000 {
        let t = i as f64 * h;
        if let Err(e) = m.do_step(t, h, &mut NoLog) {
            err = Some((t, e));
            break;
        }
        assert!(m.state()[Y] < 0.458e-3 / 1.5e-3);
    }
    let (t, e) = err.expect("the rod should leave the stroke");
    println!("t = {t}: {e:?}");
    let x = m.state();
    assert!(x.iter().all(|v| v.is_finite()));
    assert!(0.458e-3 - 1.5e-3 * x[Y] > 0.0 && 0.458e-3 + 3.1e-3 * x[Y] > 0.0);
    assert!(e.t_good >= t && e.t_good < t + h, "t_good {}", e.t_good);
    // Close to the end: less than 1 µm short.
    assert!(0.458e-3 / 1.5e-3 - x[Y] < 1e-6);
    assert!(e.message.contains("stroke"), "{}", e.message);
    assert!(e.message.contains("y = "), "{}", e.message);
    assert!(e.message.contains("t = "), "{}", e.message);
    assert!(e.message.contains("V0/S2"), "{}", e.message);
    for n in ["y", "v", "P1", "P2", "Q1", "Q2", "F_hyd"] {
        assert!(get_real(&m, n).is_finite(), "{n}");
    }

    // Retracting into the lower end (with d pushing the same way).
    let mut m = fresh::<Plant>();
    set_real(&mut m, "kl", 0.0);
    set_bool(&mut m, "end_stops", false);
    m.initialize(&mut NoLog).unwrap();
    set_real(&mut m, "u", -0.02);
    set_real(&mut m, "d", -0.1);
    let mut err = None;
    for i in 0..2000 {
        if let Err(e) = m.do_step(i as f64 * h, h, &mut NoLog) {
            err = Some(e);
            break;
        }
    }
    let e = err.expect("the rod should leave the stroke");
    assert!(e.message.contains("V0/S1"), "{}", e.message);
    let x = m.state();
    assert!(x.iter().all(|v| v.is_finite()));
    assert!(0.458e-3 + 3.1e-3 * x[Y] > 0.0);
}

#[test]
fn non_finite_input_is_refused_and_state_kept() {
    let mut m = initialized();
    m.set_inputs(0.01, 0.0, 0.0);
    m.advance(0.0, 1e-3).unwrap();
    let x = m.state();
    for bad in [f64::NAN, f64::INFINITY] {
        m.set_inputs(bad, 0.0, 0.0);
        let e = m.advance(1e-3, 1e-3).unwrap_err();
        assert_eq!(e.t_good, 1e-3);
        assert!(e.message.contains("u"));
        assert_eq!(m.state(), x);
    }
    m.set_inputs(0.01, 0.0, f64::NEG_INFINITY);
    let e = m.advance(1e-3, 1e-3).unwrap_err();
    assert!(e.message.contains("F_load"));
    assert_eq!(m.state(), x);
}

fn bits(m: &Plant) -> Vec<u64> {
    let mut v: Vec<u64> = m.state().iter().map(|x| x.to_bits()).collect();
    let s = m.stats();
    v.extend([s.accepted, s.rejected, s.rhs, m.step_guess().to_bits()]);
    v
}

fn drive(m: &mut Plant, from: usize, n: usize) -> Vec<Vec<u64>> {
    (from..from + n)
        .map(|i| {
            let t = i as f64 * 1e-3;
            set_real(m, "u", 0.015 * (30.0 * t).sin());
            m.do_step(t, 1e-3, &mut NoLog).unwrap();
            bits(m)
        })
        .collect()
}

#[test]
fn save_load_continues_bit_identically() {
    let mut a = fresh::<Plant>();
    set_real(&mut a, "d", 0.05);
    set_real(&mut a, "F_load", 500.0);
    set_enum(&mut a, "orifice", 2);
    a.initialize(&mut NoLog).unwrap();
    drive(&mut a, 0, 300);
    let mut w = Writer::default();
    fmi_layer::save(&a, &mut w);
    let cont_a = drive(&mut a, 300, 300);

    let mut b = fresh::<Plant>();
    let mut r = Reader::new(&w.buf);
    fmi_layer::load(&mut b, &mut r).unwrap();
    r.finish().unwrap();
    assert_eq!(get_enum(&b, "orifice"), 2);
    assert_eq!(get_real(&b, "F_load"), 500.0);
    let cont_b = drive(&mut b, 300, 300);
    assert_eq!(cont_a, cont_b);

    // Every truncation fails, and leaves the target untouched.
    let before = bits(&b);
    for n in 0..w.buf.len() {
        assert!(
            fmi_layer::load(&mut b, &mut Reader::new(&w.buf[..n])).is_err(),
            "prefix {n}"
        );
    }
    assert_eq!(bits(&b), before);
    // The variables come first, in table order: 23 Reals (3 inputs, 13
    // parameters, 4 starts, 3 solver settings), then the orifice, then the
    // model's tag. A bad orifice value fails.
    let orifice_at = 23 * 8;
    let tag_at = orifice_at + 4;
    let mut bad = w.buf.clone();
    bad[orifice_at..orifice_at + 4].copy_from_slice(&7i32.to_le_bytes());
    let e = fmi_layer::load(&mut b, &mut Reader::new(&bad)).unwrap_err();
    assert!(e.contains("orifice"), "{e}");
    // A corrupted parameter (B, after the 3 inputs) fails the initialization rules.
    let mut bad = w.buf.clone();
    bad[24..32].copy_from_slice(&(-1.0f64).to_bits().to_le_bytes());
    let e = fmi_layer::load(&mut b, &mut Reader::new(&bad)).unwrap_err();
    assert!(e.contains("B"), "{e}");
    // A wrong tag fails.
    let mut bad = w.buf.clone();
    bad[tag_at] ^= 0xff;
    assert!(fmi_layer::load(&mut b, &mut Reader::new(&bad)).is_err());
}

struct Capture {
    on: bool,
    events: Vec<String>,
}

impl Log for Capture {
    fn enabled(&self, c: &str) -> bool {
        self.on && c == "logEvents"
    }
    fn event(&mut self, _: &str, m: &str) {
        assert!(self.on, "event while disabled: {m}");
        self.events.push(m.to_string());
    }
    fn warning(&mut self, m: &str) {
        panic!("unexpected warning {m}");
    }
}

#[test]
fn log_events_report_solver_statistics() {
    let mut m = fresh::<Plant>();
    let mut log = Capture {
        on: true,
        events: vec![],
    };
    m.initialize(&mut log).unwrap();
    m.do_step(0.0, 1e-3, &mut log).unwrap();
    assert_eq!(log.events.len(), 2);
    assert!(log.events[1].contains("accepted"), "{}", log.events[1]);
    let mut off = Capture {
        on: false,
        events: vec![],
    };
    m.do_step(1e-3, 1e-3, &mut off).unwrap();
    assert!(off.events.is_empty());
}

#[test]
fn nominal_equals_fresh_initialized() {
    let a = Plant::nominal();
    let b = initialized();
    assert_eq!(a.state(), b.state());
    assert_eq!(a.params(), b.params());
    assert_eq!(a.settings(), b.settings());
    assert_eq!(a.state()[P1], P_START_DEFAULT);
    assert_eq!(a.state()[P2], P_START_DEFAULT);
    assert_eq!(a.state()[V], 0.0);
}

/// Records warnings and degraded results separately.
#[derive(Default)]
struct Warnings {
    warnings: Vec<String>,
    degraded: Vec<String>,
}

impl Log for Warnings {
    fn enabled(&self, _: &str) -> bool {
        false
    }
    fn event(&mut self, _: &str, _: &str) {}
    fn warning(&mut self, m: &str) {
        self.warnings.push(m.to_string());
    }
    fn degraded(&mut self, m: &str) {
        self.degraded.push(m.to_string());
    }
}

/// From the default start with u = +u_max and d = 0.1 m/s (true kl), P1
/// falls below 0 Pa once: counted once, logged once as an informational
/// warning (the result is the equations' solution, not degraded), and
/// counted even when no one listens to warnings.
#[test]
fn pressure_excursions_are_counted_and_warned_once_each() {
    let run = |log: &mut dyn Log| {
        let mut m = fresh::<Plant>();
        set_real(&mut m, "kl", 150_000.0);
        m.initialize(&mut NoLog).unwrap();
        m.set_inputs(0.02, 0.1, 0.0);
        let mut below = 0;
        let mut was = false;
        for k in 0..500 {
            m.do_step(k as f64 * 1e-4, 1e-4, log).unwrap();
            let now = m.state()[P1] < 0.0 || m.state()[P2] < 0.0;
            below += (now && !was) as i32;
            was = now;
        }
        (m.cavitation_events(), below)
    };
    let mut log = Warnings::default();
    let (events, entries) = run(&mut log);
    assert_eq!(entries, 1);
    assert_eq!(events, 1);
    assert_eq!(log.warnings.len(), 1, "{:?}", log.warnings);
    assert!(log.warnings[0].contains("below 0 Pa absolute"));
    assert!(log.degraded.is_empty());
    assert_eq!(run(&mut NoLog).0, 1);
}

#[test]
fn initialize_rejects_bad_end_stop_cavitation_and_init_parameters() {
    let stops: &[(&str, f64, &str)] = &[
        ("y_min", 0.3, "y_min < y_max"),
        ("y_min", -0.2, "y_min > -V0/S1"),
        ("y_max", 0.31, "y_max < V0/S2"),
        ("k_stop", 0.0, "k_stop > 0"),
        ("d_stop", -1.0, "d_stop >= 0"),
        ("y_max", f64::NAN, "finite"),
    ];
    let cavitation: &[(&str, f64, &str)] = &[
        ("air_fraction", -0.1, "0 <= air_fraction < 1"),
        ("air_fraction", 1.0, "0 <= air_fraction < 1"),
        ("n_poly", 0.9, "n_poly >= 1"),
        ("P_dissolve", 1e5, "P_dissolve > 101325 Pa"),
    ];
    for (flag, cases) in [("end_stops", stops), ("cavitation", cavitation)] {
        for &(name, value, rule) in cases {
            let mut m = fresh::<Plant>();
            set_bool(&mut m, flag, true);
            set_real(&mut m, name, value);
            let e = m.initialize(&mut NoLog).unwrap_err();
            println!("{e}");
            assert!(e.contains(name) && e.contains(rule), "{name}: {e}");
            // Unused when the feature is off.
            let mut m = fresh::<Plant>();
            set_bool(&mut m, flag, false);
            set_real(&mut m, name, value);
            if value.is_finite() {
                m.initialize(&mut NoLog).unwrap();
            }
        }
    }
    for bad in [0, 3] {
        let mut m = fresh::<Plant>();
        set_enum(&mut m, "init", bad);
        let e = m.initialize(&mut NoLog).unwrap_err();
        assert!(e.contains("init") && e.contains(&bad.to_string()), "{e}");
    }
}

#[test]
fn init_equilibrium_starts_at_rest_and_publishes_u_trim() {
    let mut m = fresh::<Plant>();
    set_real(&mut m, "kl", 150000.0);
    set_real(&mut m, "y_start", 0.1);
    set_real(&mut m, "d", 0.1);
    set_enum(&mut m, "init", 2);
    m.initialize(&mut NoLog).unwrap();
    let x = m.state();
    assert_eq!((x[Y], x[V]), (0.1, -0.1));
    let u_trim = get_real(&m, "u_trim");
    assert!(u_trim < 0.0 && u_trim > -0.02, "{u_trim}");
    // The derivative at the trimmed state is zero (flows and force balance).
    let dx = m.params().rhs(&x, u_trim, 0.1, 0.0);
    assert!(dx[P1].abs() < 1e-3 && dx[P2].abs() < 1e-3, "{dx:?}");
    assert!(dx[V].abs() < 1e-9 && dx[Y] == 0.0, "{dx:?}");
    // With init = given, u_trim is 0 and the start values are used.
    let m = initialized();
    assert_eq!(get_real(&m, "u_trim"), 0.0);
    assert_eq!(m.state()[P1], P_START_DEFAULT);
    // Unreachable: beyond the upper stop.
    let mut m = fresh::<Plant>();
    set_real(&mut m, "y_start", 0.29);
    set_enum(&mut m, "init", 2);
    let e = m.initialize(&mut NoLog).unwrap_err();
    assert!(
        e.contains("y_start = 0.29 m (290 mm)") && e.contains("no equilibrium"),
        "{e}"
    );
    // Unreachable: more load than the cylinder can hold.
    let mut m = fresh::<Plant>();
    set_real(&mut m, "F_load", 2e5);
    set_enum(&mut m, "init", 2);
    let e = m.initialize(&mut NoLog).unwrap_err();
    assert!(
        e.contains("init = equilibrium") && e.contains("hydraulic force"),
        "{e}"
    );
}

#[test]
fn jacobian_value_references_match_the_table() {
    use fmu_plant::model::*;
    for (name, vr) in [
        ("u", VR_U),
        ("d", VR_D),
        ("F_load", VR_F_LOAD),
        ("y", VR_Y),
        ("v", VR_V),
        ("P1", VR_P1),
        ("P2", VR_P2),
        ("Q1", VR_Q1),
        ("Q2", VR_Q2),
        ("F_hyd", VR_F_HYD),
        ("n_steps", VR_N_STEPS),
        ("n_rhs", VR_N_RHS),
        ("u_trim", VR_U_TRIM),
        ("F_stop", VR_F_STOP),
        ("der(P1)", VR_DER_P1),
        ("der(P2)", VR_DER_P2),
        ("der(v)", VR_DER_V),
        ("der(y)", VR_DER_Y),
        ("spool", VR_SPOOL),
        ("spool_rate", VR_SPOOL_RATE),
        ("der(spool)", VR_DER_SPOOL),
        ("der(spool_rate)", VR_DER_SPOOL_RATE),
        ("y_meas", VR_Y_MEAS),
        ("P1_meas", VR_P1_MEAS),
        ("P2_meas", VR_P2_MEAS),
    ] {
        assert_eq!(INFO.vr(name), Some(vr), "{name}");
    }
    // The states, in the order of the derivative declarations: P1, P2, v,
    // y, then the spool's x_v and w_v.
    let states: Vec<u32> = INFO.state_vrs().collect();
    assert_eq!(
        states,
        vec![VR_P1, VR_P2, VR_V, VR_Y, VR_SPOOL, VR_SPOOL_RATE]
    );
    // The set the FMI layer keeps per instance says the same.
    let set = INFO.state_set();
    assert_eq!(set.count(), 6);
    for vr in 0..INFO.variables.len() as u32 {
        assert_eq!(set.contains(&INFO, vr), states.contains(&vr), "vr {vr}");
    }
}

/// The extended Jacobian is cached per point (a master reads a full one
/// with one directional derivative per seed). After any change of what it
/// depends on (a parameter, the valve, an input, the state) the answer is
/// that of the new point: bit for bit that of a plant given the change
/// before its first Jacobian, so a stale cache entry cannot pass.
#[test]
fn the_cached_jacobian_follows_every_change_of_its_point() {
    use fmu_plant::model::*;
    let unknowns = [VR_DER_P1, VR_DER_P2, VR_DER_V, VR_DER_Y, VR_Q1];
    let knowns = [VR_P1, VR_P2, VR_V, VR_Y, VR_U, VR_D, VR_F_LOAD];
    let jac = |m: &Plant| {
        let mut j = [0.0; 35];
        Model::jacobian(m, &unknowns, &knowns, &mut j).unwrap();
        j.map(f64::to_bits)
    };
    let start = || {
        let mut m = initialized();
        set_real(&mut m, "u", 0.004);
        set_real(&mut m, "d", 0.02);
        m
    };
    type Change = fn(&mut Plant);
    // (d and F_load enter eqs. (1)-(3) additively: not in the Jacobian.)
    let changes: [(&str, Change); 5] = [
        ("kl", |m| set_real(m, "kl", 2.0 * get_real(m, "kl"))),
        ("B", |m| set_real(m, "B", 0.5 * get_real(m, "B"))),
        ("valve_bandwidth", |m| set_real(m, "valve_bandwidth", 80.0)),
        ("u", |m| set_real(m, "u", -0.007)),
        ("state", |m| {
            m.set_continuous_states(&[1.5e7, 0.9e7, 0.01, 0.05, 0.0, 0.0])
                .unwrap()
        }),
    ];
    for (what, change) in changes {
        let mut cached = start();
        let before = jac(&cached);
        assert_eq!(jac(&cached), before, "{what}: a repeat is the same");
        change(&mut cached);
        let mut reference = start();
        change(&mut reference);
        let after = jac(&cached);
        assert_eq!(after, jac(&reference), "{what}: the new point's Jacobian");
        assert_ne!(after, before, "{what}: the Jacobian depends on it");
    }
}

/// A state set after a good step (a changed start) is tested again at the
/// next step: a non-finite state, or one outside the stroke, is refused and
/// kept, whatever the steps before it.
#[test]
fn a_bad_state_after_a_good_step_is_refused() {
    let y_out = 2.0 * fmu_plant::Params::NOMINAL.stroke().1;
    for (i, bad) in [f64::NAN, f64::INFINITY, y_out].into_iter().enumerate() {
        let mut m = initialized();
        m.set_inputs(0.01, 0.0, 0.0);
        m.advance(0.0, 1e-4).unwrap();
        // Only the input changed: the step from the state it left is good.
        m.set_inputs(-0.01, 0.0, 0.0);
        m.advance(1e-4, 1e-4).unwrap();
        let mut x = m.state();
        x[if i < 2 { P1 } else { Y }] = bad;
        m.set_state(x);
        let e = m.advance(2e-4, 1e-4).unwrap_err();
        assert!(
            e.message.contains("state kept at t = 0.0002 s"),
            "{bad}: {}",
            e.message
        );
        assert_eq!(e.t_good, 2e-4);
        assert_eq!(m.state().map(f64::to_bits), x.map(f64::to_bits));
    }
}
