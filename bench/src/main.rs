//! `fmu-bench`: runs the benchmarks and prints Markdown sections
//! (the body of `results/bench.md`; `scripts/bench.sh` adds the machine).
//!
//! ```text
//! fmu-bench [--quick] [--fmpy FILE.json] [--wp-csv FILE.csv] [--rk4-csv FILE.csv] [SECTION...]
//! SECTION: rhs | dostep | closed | wp | me | rk4   (default: all)
//!          prof-dostep | prof-closed     (one untimed run each, for a profiler)
//!          count fmi|inproc|c H N [SUB]  (N open-loop steps of H through the C ABI, in
//!                                         process, or of the C RK4 with SUB sub-steps:
//!                                         one untimed run, for callgrind)
//!          count c-dopri5 H N            (the same with the C DOPRI5, bench/c/dopri5_plant.c)
//!          count rhs-plant|rhs-c|rhs-none 0 N  (N calls of the plant's per-stage
//!                                         right-hand side, of the C DOPRI5's, out of
//!                                         line, or of none: the loop alone)
//!          count closed-fmi|closed-inproc H N [explicit|implicit]   (scenario 5, the same)
//!          fingerprint                   (bit patterns of results through the C ABI,
//!                                         to diff two builds of the FMUs)
//!          libm                          (fmi_layer::math against the system's libm:
//!                                         results that differ, and by how many ulps)
//!          count math std|libm|none CASE N   (N calls of one function of `libm`'s
//!                                         table, for callgrind; `count math list`;
//!                                         `count math dump CASE N`: its draws)
//! ```
//!
//! `--fmpy` reads the fmpy timings written by `bench/fmpy_bench.py` for the
//! closed-loop table; `--wp-csv` writes the work–precision data for the plot;
//! `--rk4-csv` the C RK4's sub-steps of equal accuracy (for `scripts/bench.sh`'s
//! instruction counts).

use fmi_layer::{Model, NoLog};
use fmu_bench::harness::{Summary, ns_per_iter, sample};
use fmu_bench::*;
use fmu_controller::{Discretization, Feedback, Law, Switching};
use fmu_plant::physics::{P1, P2, Y};
use fmu_plant::solver::dp5_step;
use fmu_plant::{SolverSettings, State};
use std::fmt::Write as _;
use std::hint::black_box;
use std::sync::Mutex;

/// Rows of the closing "targets" table, filled by the sections.
static TARGETS: Mutex<Vec<String>> = Mutex::new(Vec::new());

fn target(what: &str, goal: &str, measured: String, met: bool) {
    TARGETS.lock().unwrap().push(format!(
        "| {what} | {goal} | {measured} | {} |",
        if met { "yes" } else { "**no**" }
    ));
}

struct Opts {
    quick: bool,
    fmpy: Option<String>,
    wp_csv: Option<String>,
    rk4_csv: Option<String>,
    sections: Vec<String>,
}

fn parse_args() -> Opts {
    let mut o = Opts {
        quick: false,
        fmpy: None,
        wp_csv: None,
        rk4_csv: None,
        sections: Vec::new(),
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--quick" => o.quick = true,
            "--fmpy" => o.fmpy = args.next(),
            "--wp-csv" => o.wp_csv = args.next(),
            "--rk4-csv" => o.rk4_csv = args.next(),
            "rhs" | "dostep" | "closed" | "wp" | "sampled" | "me" | "me-plant" | "rk4"
            | "prof-dostep" | "prof-closed" | "fingerprint" | "fmi3" | "libm" => o.sections.push(a),
            "count" => {
                let rest: Vec<String> = args.by_ref().collect();
                if let Err(e) = count(&rest) {
                    eprintln!("fmu-bench: count: {e}");
                    std::process::exit(2);
                }
                std::process::exit(0);
            }
            "-h" | "--help" => {
                eprintln!(
                    "usage: fmu-bench [--quick] [--fmpy FILE.json] [--wp-csv FILE.csv] \
                     [--rk4-csv FILE.csv] [rhs|dostep|closed|wp|sampled|me|me-plant|fmi3|rk4|libm]...\n       \
                     fmu-bench count fmi|inproc|c|closed-fmi|closed-inproc H N [SUB|DISC]\n       \
                     fmu-bench count math std|libm|none CASE N | count math list | count math dump CASE N"
                );
                std::process::exit(0);
            }
            _ => {
                eprintln!("fmu-bench: unknown argument {a:?} (try --help)");
                std::process::exit(2);
            }
        }
    }
    if o.sections.is_empty() {
        o.sections = [
            "rhs", "dostep", "closed", "wp", "sampled", "me", "me-plant", "fmi3", "rk4",
        ]
        .map(String::from)
        .to_vec();
    }
    o
}

fn main() {
    let o = parse_args();
    let mut out = String::new();
    for s in &o.sections {
        eprintln!("fmu-bench: {s} ...");
        let r = match s.as_str() {
            "rhs" => rhs_section(&o, &mut out),
            "dostep" => dostep_section(&o, &mut out),
            "closed" => closed_section(&o, &mut out),
            "wp" => wp_section(&o, &mut out),
            "sampled" => sampled_section(&o, &mut out),
            "me" => me_section(&o, &mut out),
            "me-plant" => me_plant_section(&o, &mut out),
            "fmi3" => fmi3_section(&o, &mut out),
            "rk4" => rk4_section(&o, &mut out),
            "prof-dostep" => prof_dostep(),
            "prof-closed" => prof_closed(),
            "fingerprint" => fingerprint(&mut out),
            "libm" => libm_section(&o, &mut out),
            _ => unreachable!(),
        };
        if let Err(e) = r {
            eprintln!("fmu-bench: {s}: {e}");
            std::process::exit(1);
        }
    }
    let targets = TARGETS.lock().unwrap();
    if !targets.is_empty() {
        writeln!(out, "## Targets (this run)\n").unwrap();
        writeln!(
            out,
            "| target | goal | measured (median [min–max]) | met |\n|---|---|---|---|"
        )
        .unwrap();
        for t in targets.iter() {
            writeln!(out, "{t}").unwrap();
        }
        writeln!(out).unwrap();
    }
    print!("{out}");
}

type Res = Result<(), String>;

// ------------------------------------------------- 5. Model Exchange calls

/// The example FMU's Model Exchange calls through the C ABI against the
/// bare right-hand side in process: the layer's overhead per call.
fn me_section(o: &Opts, out: &mut String) -> Res {
    use fmu_dahlquist::Dahlquist;
    let runs = if o.quick { 5 } else { 21 };
    let n: u64 = if o.quick { 200_000 } else { 2_000_000 };
    let inst = me_instance::<Dahlquist>("libdahlquist.so")?;
    let f = *inst.fns();
    let mut m = fmi_layer::fresh::<Dahlquist>();
    m.initialize(&mut NoLog)?;
    let xs: Vec<f64> = (0..1024).map(|i| 1.0 + i as f64 * 1e-3).collect();
    let x_of = |i: u64| xs[(i % 1024) as usize];

    let bare = sample(2, runs, || {
        ns_per_iter(n, |_| {
            black_box(black_box(&m).rhs());
        })
    });
    let get = sample(2, runs, || {
        let mut dx = 0.0;
        ns_per_iter(n, |_| {
            // SAFETY: a live instance in ContinuousTimeMode, one element.
            let st = unsafe { (f.fmi2GetDerivatives)(black_box(inst.c), &mut dx, 1) };
            black_box((st, dx));
        })
    });
    let bare_pair = sample(2, runs, || {
        ns_per_iter(n, |i| {
            let mut m = black_box(&m).clone();
            m.x = x_of(i);
            black_box(m.rhs());
        })
    });
    let pair = sample(2, runs, || {
        let mut dx = 0.0;
        ns_per_iter(n, |i| {
            let x = x_of(i);
            // SAFETY: a live instance in ContinuousTimeMode, one element each.
            let s1 = unsafe { (f.fmi2SetContinuousStates)(black_box(inst.c), &x, 1) };
            // SAFETY: as above.
            let s2 = unsafe { (f.fmi2GetDerivatives)(black_box(inst.c), &mut dx, 1) };
            black_box((s1, s2, dx));
        })
    });
    writeln!(
        out,
        "## 5. Model Exchange calls of the example FMU (Dahlquist) through the C ABI\n"
    )
    .unwrap();
    writeln!(
        out,
        "One run: {n} calls on one instance in ContinuousTimeMode \
         (target/x86_64-unknown-linux-gnu/release/libdahlquist.so, dlopen, logging off); ns per call, \
         median [min–max] of {runs} runs. The bare RHS is `Dahlquist::rhs` \
         (der(x) = -k·x) in process.\n"
    )
    .unwrap();
    me_table(
        out,
        "Dahlquist",
        [
            ("bare RHS `Dahlquist::rhs`", bare),
            ("`fmi2GetDerivatives`", get),
            ("bare: set x, then RHS", bare_pair),
            ("`fmi2SetContinuousStates` + `fmi2GetDerivatives`", pair),
        ],
    );
    Ok(())
}

/// The plant's Model Exchange calls through the C ABI against the bare
/// physics in process: fmi2GetDerivatives against `Params::rhs`, and one
/// full Jacobian (4 derivatives by 4 states and 3 inputs: seven
/// fmi2GetDirectionalDerivative calls of one seed each) against
/// `Params::jacobian`.
fn me_plant_section(o: &Opts, out: &mut String) -> Res {
    use fmu_plant::{Params, Plant};
    let runs = if o.quick { 5 } else { 21 };
    let n: u64 = if o.quick { 100_000 } else { 1_000_000 };
    let inst = me_instance::<Plant>("libhydraulic_servo.so")?;
    let f = *inst.fns();
    let vr = |name: &str| fmi_host::vr_of::<Plant>(name).ok_or(format!("no {name}"));
    let (u, d, fl) = (0.01, 0.05, 100.0);
    inst.check(inst.set_real(&[vr("u")?, vr("d")?, vr("F_load")?], &[u, d, fl]))?;
    let x = State::new(2e7, 1e7, 0.05, 0.1);
    // The six Model Exchange states: P1, P2, v, y and the (static) spool's two.
    let x6 = [x[0], x[1], x[2], x[3], 0.0, 0.0];
    // SAFETY: a live instance; an array of 6.
    inst.check(unsafe { (f.fmi2SetContinuousStates)(inst.c, x6.as_ptr(), 6) })?;
    let p = Params::NOMINAL;
    let ders = [vr("der(P1)")?, vr("der(P2)")?, vr("der(v)")?, vr("der(y)")?];
    let knowns = [
        vr("P1")?,
        vr("P2")?,
        vr("v")?,
        vr("y")?,
        vr("u")?,
        vr("d")?,
        vr("F_load")?,
    ];
    let m = n / 10;

    let bare = sample(2, runs, || {
        ns_per_iter(n, |_| {
            black_box(black_box(&p).rhs(black_box(&x), u, d, fl));
        })
    });
    let get = sample(2, runs, || {
        let mut dx = [0.0; 6];
        ns_per_iter(n, |_| {
            // SAFETY: a live instance in ContinuousTimeMode, six elements.
            let st = unsafe { (f.fmi2GetDerivatives)(black_box(inst.c), dx.as_mut_ptr(), 6) };
            black_box((st, dx));
        })
    });
    let bare_jac = sample(2, runs, || {
        ns_per_iter(m, |_| {
            black_box(black_box(&p).jacobian(black_box(&x), u, d, fl));
        })
    });
    // One full Jacobian: a call per state and input, four derivatives each.
    let full_jacobian = || {
        let mut col = [0.0; 4];
        for k in &knowns {
            // SAFETY: a live instance; arrays of the stated lengths.
            let st = unsafe {
                (f.fmi2GetDirectionalDerivative)(
                    black_box(inst.c),
                    ders.as_ptr(),
                    4,
                    k,
                    1,
                    &1.0,
                    col.as_mut_ptr(),
                )
            };
            black_box((st, col));
        }
    };
    let jac = sample(2, runs, || ns_per_iter(m, |_| full_jacobian()));
    // A master that reads the Jacobian at a new point each time (a Newton
    // iteration): the states set, then the seven calls, of which the first
    // computes the plant's Jacobian and the other six read it from its cache.
    let xb = State::new(2.02e7, 1e7, 0.05, 0.1);
    let x6b = [xb[0], xb[1], xb[2], xb[3], 0.0, 0.0];
    let bare_new = sample(2, runs, || {
        ns_per_iter(m, |i| {
            let xs = if i % 2 == 0 { &x } else { &xb };
            black_box(black_box(&p).jacobian(black_box(xs), u, d, fl));
        })
    });
    let jac_new = sample(2, runs, || {
        ns_per_iter(m, |i| {
            let xs = if i % 2 == 0 { &x6 } else { &x6b };
            // SAFETY: a live instance in ContinuousTimeMode, six elements.
            let st = unsafe { (f.fmi2SetContinuousStates)(black_box(inst.c), xs.as_ptr(), 6) };
            black_box(st);
            full_jacobian();
        })
    });
    writeln!(
        out,
        "## 6. Model Exchange calls of the plant (HydraulicServo) through the C ABI\n"
    )
    .unwrap();
    writeln!(
        out,
        "One instance in ContinuousTimeMode at P1 = 200 bar, P2 = 100 bar, v = 0.05 m/s, \
         y = 0.1 m, u = 0.01 A, d = 0.05 m/s, F_load = 100 N (target/x86_64-unknown-linux-gnu/release/libhydraulic_servo.so, \
         dlopen, logging off); ns per call, median [min–max] of {runs} runs of {n} calls \
         ({m} for the Jacobians). The bare figures are `Params::rhs` and `Params::jacobian` \
         in process; one full Jacobian through the C ABI is seven \
         fmi2GetDirectionalDerivative calls (one seed per state and input, four derivatives each).\n"
    )
    .unwrap();
    me_table(
        out,
        "HydraulicServo",
        [
            ("bare RHS `Params::rhs`", bare),
            ("`fmi2GetDerivatives`", get),
            ("bare Jacobian `Params::jacobian` (4 x 7)", bare_jac),
            ("full Jacobian: 7 x `fmi2GetDirectionalDerivative`", jac),
        ],
    );
    writeln!(
        out,
        "At a new point each time (two points alternating; the plant computes its Jacobian \
         at the first of the seven calls and keeps it for the other six):\n\n\
         | call | ns per Jacobian |\n|---|---|\n\
         | bare Jacobian `Params::jacobian` (4 x 7) | {} |\n\
         | `fmi2SetContinuousStates` + 7 x `fmi2GetDirectionalDerivative` | {} |\n",
        bare_new.show(1),
        jac_new.show(1)
    )
    .unwrap();
    Ok(())
}

/// A Model Exchange instance of `M` from `lib_file` (in `FMU_BENCH_LIB_DIR`
/// if set, else the workspace's release build), initialized, in
/// ContinuousTimeMode, logging off.
fn me_instance<M: Model>(lib_file: &str) -> Result<fmi_host::Instance, String> {
    let lib_path = match std::env::var_os("FMU_BENCH_LIB_DIR") {
        Some(d) => std::path::PathBuf::from(d).join(lib_file),
        None => fmi_host::workspace_binary(lib_file),
    };
    let lib = fmi_host::Library::load(&lib_path)?;
    let guid = fmi_layer::guid(M::info());
    let inst = fmi_host::Instance::new_me(&lib, "bench", &guid, false)?;
    inst.init(None, &[], &[])?;
    let f = *inst.fns();
    // SAFETY: a live instance in EventMode.
    inst.check(unsafe { (f.fmi2EnterContinuousTimeMode)(inst.c) })?;
    Ok(inst)
}

/// The table of a Model Exchange section, rows `[bare RHS, fmi2GetDerivatives,
/// two more]`, and the overhead of fmi2GetDerivatives over the bare RHS with
/// its target (≤ 50 ns) for `model`.
fn me_table(out: &mut String, model: &str, rows: [(&str, Summary); 4]) {
    writeln!(out, "| call | ns per call |\n|---|---|").unwrap();
    for (what, s) in &rows {
        writeln!(out, "| {what} | {} |", s.show(1)).unwrap();
    }
    let over = rows[1].1.median - rows[0].1.median;
    writeln!(
        out,
        "\nOverhead of one fmi2GetDerivatives over the bare RHS (difference of \
         the medians): {over:.1} ns.\n"
    )
    .unwrap();
    target(
        &format!("fmi2GetDerivatives overhead over the bare RHS ({model})"),
        "≤ 50 ns",
        format!("{over:.1} ns"),
        over <= 50.0,
    );
}

// ---------------------------------------------------- FMI 3.0 against FMI 2.0

/// The FMI 3.0 front against the FMI 2.0 front of the same binaries, in
/// one run with the variants alternating run by run: the example FMU's
/// Model Exchange calls against its bare RHS, and the plant's per-call
/// Co-Simulation overhead (one input set, one output read, one step).
fn fmi3_section(o: &Opts, out: &mut String) -> Res {
    use fmi_host::fmi3::{Instance3, Library3};
    use fmu_dahlquist::Dahlquist;
    let runs = if o.quick { 5 } else { 21 };
    let n: u64 = if o.quick { 200_000 } else { 2_000_000 };
    let lib_path = |f: &str| match std::env::var_os("FMU_BENCH_LIB_DIR") {
        Some(d) => std::path::PathBuf::from(d).join(f),
        None => fmi_host::workspace_binary(f),
    };
    // Model Exchange, Dahlquist.
    let me2 = me_instance::<Dahlquist>("libdahlquist.so")?;
    let f2 = *me2.fns();
    let lib3 = Library3::load(&lib_path("libdahlquist.so"))?;
    let me3 =
        Instance3::model_exchange(&lib3, "bench3", &fmi_layer::guid(Dahlquist::info()), false)?;
    me3.init(None, &[])?;
    let f3 = *me3.fns();
    // SAFETY: a live instance in Event Mode.
    me3.check(unsafe { (f3.fmi3EnterContinuousTimeMode)(me3.c) })?;
    let mut m = fmi_layer::fresh::<Dahlquist>();
    m.initialize(&mut NoLog)?;
    let xs: Vec<f64> = (0..1024).map(|i| 1.0 + i as f64 * 1e-3).collect();
    let x_of = |i: u64| xs[(i % 1024) as usize];
    // Co-Simulation, the plant.
    let plant = fmu_plant::Plant::info();
    let guid = fmi_layer::guid(plant);
    let cs_lib2 = fmi_host::Library::load(&lib_path("libhydraulic_servo.so"))?;
    let cs2 = fmi_host::Instance::new(&cs_lib2, "bench2", &guid, false)?;
    cs2.init(None, &[], &[])?;
    let g2 = *cs2.fns();
    let cs_lib3 = Library3::load(&lib_path("libhydraulic_servo.so"))?;
    let cs3 = Instance3::co_simulation(&cs_lib3, "bench3", &guid, false)?;
    cs3.init(None, &[])?;
    let g3 = *cs3.fns();
    let vr_u = plant.vr("u").ok_or("no u")?;
    let vr_y = plant.vr("y").ok_or("no y")?;
    let n_step: u64 = if o.quick { 20_000 } else { 100_000 };
    let h = 1e-5;
    let (mut t2, mut t3) = (0.0f64, 0.0f64);

    const ROWS: usize = 11;
    let mut v: Vec<Vec<f64>> = vec![Vec::new(); ROWS];
    for r in 0..runs + 2 {
        let mut dx = 0.0;
        let mut y = 0.0;
        let (mut e, mut st, mut er, mut last) = (0u8, 0u8, 0u8, 0.0f64);
        let sample = [
            ns_per_iter(n, |_| {
                black_box(black_box(&m).rhs());
            }),
            ns_per_iter(n, |_| {
                // SAFETY: a live instance in ContinuousTimeMode, one element.
                let s = unsafe { (f2.fmi2GetDerivatives)(black_box(me2.c), &mut dx, 1) };
                black_box((s, dx));
            }),
            ns_per_iter(n, |_| {
                // SAFETY: a live instance in Continuous-Time Mode, one element.
                let s =
                    unsafe { (f3.fmi3GetContinuousStateDerivatives)(black_box(me3.c), &mut dx, 1) };
                black_box((s, dx));
            }),
            ns_per_iter(n, |i| {
                let x = x_of(i);
                // SAFETY: as above.
                let s1 = unsafe { (f2.fmi2SetContinuousStates)(black_box(me2.c), &x, 1) };
                // SAFETY: as above.
                let s2 = unsafe { (f2.fmi2GetDerivatives)(black_box(me2.c), &mut dx, 1) };
                black_box((s1, s2, dx));
            }),
            ns_per_iter(n, |i| {
                let x = x_of(i);
                // SAFETY: as above.
                let s1 = unsafe { (f3.fmi3SetContinuousStates)(black_box(me3.c), &x, 1) };
                // SAFETY: as above.
                let s2 =
                    unsafe { (f3.fmi3GetContinuousStateDerivatives)(black_box(me3.c), &mut dx, 1) };
                black_box((s1, s2, dx));
            }),
            ns_per_iter(n, |i| {
                let u = 1e-4 * (i % 7) as f64;
                // SAFETY: a live instance in Step Mode, one value.
                black_box(unsafe { (g2.fmi2SetReal)(black_box(cs2.c), &vr_u, 1, &u) });
            }),
            ns_per_iter(n, |i| {
                let u = 1e-4 * (i % 7) as f64;
                // SAFETY: as above.
                black_box(unsafe { (g3.fmi3SetFloat64)(black_box(cs3.c), &vr_u, 1, &u, 1) });
            }),
            ns_per_iter(n, |_| {
                // SAFETY: as above.
                black_box(unsafe { (g2.fmi2GetReal)(black_box(cs2.c), &vr_y, 1, &mut y) });
            }),
            ns_per_iter(n, |_| {
                // SAFETY: as above.
                black_box(unsafe { (g3.fmi3GetFloat64)(black_box(cs3.c), &vr_y, 1, &mut y, 1) });
            }),
            ns_per_iter(n_step, |_| {
                // SAFETY: as above; t is the FMU's time.
                let s = unsafe { (g2.fmi2DoStep)(black_box(cs2.c), t2, h, 1) };
                t2 += h;
                black_box(s);
            }),
            ns_per_iter(n_step, |_| {
                // SAFETY: as above, with writable outputs.
                let s = unsafe {
                    (g3.fmi3DoStep)(
                        black_box(cs3.c),
                        t3,
                        h,
                        1,
                        &mut e,
                        &mut st,
                        &mut er,
                        &mut last,
                    )
                };
                t3 += h;
                black_box(s);
            }),
        ];
        if r >= 2 {
            for (k, x) in sample.iter().enumerate() {
                v[k].push(*x);
            }
        }
    }
    let s: Vec<Summary> = v.iter().map(|x| Summary::of(x)).collect();
    writeln!(out, "## 6b. The FMI 3.0 front against the FMI 2.0 front\n").unwrap();
    writeln!(
        out,
        "The same binaries through both fronts, in one run, the variants alternating run \
         by run: {n} calls (steps: {n_step} of h = 1e-5 s) per variant and run; ns per call, \
         median [min–max] of {runs} runs. Model Exchange: the example FMU (Dahlquist) in \
         Continuous-Time Mode, against its bare RHS in process; Co-Simulation: the plant \
         in Step Mode, one value per call.\n"
    )
    .unwrap();
    writeln!(
        out,
        "| call | FMI 2.0 | FMI 3.0 | 3.0 / 2.0 |\n|---|---|---|---|"
    )
    .unwrap();
    let pairs = [
        ("get derivatives (Dahlquist)", 1, 2),
        ("set states + get derivatives (Dahlquist)", 3, 4),
        ("set one input (plant)", 5, 6),
        ("get one output (plant)", 7, 8),
        ("one step of 1e-5 s (plant)", 9, 10),
    ];
    writeln!(out, "| bare RHS `Dahlquist::rhs` | {} | | |", s[0].show(1)).unwrap();
    for (what, a, b) in pairs {
        writeln!(
            out,
            "| {what} | {} | {} | {:.2} |",
            s[a].show(1),
            s[b].show(1),
            s[b].median / s[a].median
        )
        .unwrap();
    }
    let over3 = s[2].median - s[0].median;
    writeln!(
        out,
        "\nOverhead of fmi3GetContinuousStateDerivatives over the bare RHS \
         (difference of the medians): {over3:.1} ns.\n"
    )
    .unwrap();
    for (what, a, b) in pairs {
        let ratio = s[b].median / s[a].median;
        target(
            &format!("FMI 3.0 / FMI 2.0, {what}"),
            "≤ 1.0 (wall noise: ≤ 1.05)",
            format!("{ratio:.2}"),
            ratio <= 1.05,
        );
    }
    Ok(())
}

// ------------------------------------------------------------------ 1. RHS

/// Plant state [P1, P2, v, y] and input u of a recorded row.
fn row_state(r: &[f64; 11]) -> (State, f64) {
    (State::new(r[3], r[4], r[2], r[1]), r[6])
}

fn rhs_section(o: &Opts, out: &mut String) -> Res {
    let runs = if o.quick { 5 } else { 21 };
    let (h, n) = (1e-5, if o.quick { 30_000 } else { 300_000 });
    // The arguments: the recorded trajectory of scenario 5 (in process).
    let (_, rec) = closed_loop_inproc_rec(h, n)?;
    let rows = &rec[..n];
    let p = plant_params();
    let mut table: Vec<(&str, Summary)> = Vec::new();
    let per_row = |f: &mut dyn FnMut() -> f64| sample(2, runs, f);

    table.push((
        "`Params::rhs`, eqs. (1)–(3): throughput (independent calls)",
        per_row(&mut || {
            ns_per_iter(n as u64, |k| {
                let (x, u) = row_state(&rows[k as usize]);
                black_box(black_box(&p).rhs(&x, u, D, 0.0));
            })
        }),
    ));
    table.push((
        "`Params::rhs`: latency (each call's argument depends on the previous result)",
        per_row(&mut || {
            let zero = black_box(0.0);
            let mut f = State::zeros();
            let ns = ns_per_iter(n as u64, |k| {
                let (x, u) = row_state(&rows[k as usize]);
                f = p.rhs(&(x + f * zero), u, D, 0.0);
            });
            black_box(f);
            ns
        }),
    ));
    table.push((
        "independent plain-array RHS (`bench/src/reference.rs`): latency, same chain",
        per_row(&mut || {
            let zero = black_box(0.0);
            let mut f = [0.0; 4];
            let ns = ns_per_iter(n as u64, |k| {
                let r = &rows[k as usize];
                let x = [
                    r[3] + f[0] * zero,
                    r[4] + f[1] * zero,
                    r[2] + f[2] * zero,
                    r[1] + f[3] * zero,
                ];
                f = reference::rhs(KL_TRUE, &x, r[6], D);
            });
            black_box(f);
            ns
        }),
    ));
    table.push((
        "one internal DP5 step from a new input: k1 + `dp5_step` (7 RHS), latency, h = 1e-5 s",
        per_row(&mut || {
            let zero = black_box(0.0);
            let mut prev = State::zeros();
            let ns = ns_per_iter(n as u64, |k| {
                let (x, u) = row_state(&rows[k as usize]);
                let x = x + prev * zero;
                let mut f = |_t: f64, x: &State| p.rhs(x, u, D, 0.0);
                let k1 = f(0.0, &x);
                let (xn, _k7, _e) = dp5_step(&mut f, 0.0, &x, &k1, h);
                prev = xn;
            });
            black_box(prev);
            ns
        }),
    ));

    // The controller of scenario 5, fed the recorded inputs in order.
    let c0 = controller_inproc();
    table.push((
        "`Controller::set_inputs` + `output_u` (law (5), (6), (19), saturation (4))",
        per_row(&mut || {
            let mut c = c0.clone();
            ns_per_iter(n as u64, |k| {
                let r = &rows[k as usize];
                c.set_inputs(r[0], r[1], r[2], r[3], r[4]);
                black_box(black_box(&c).output_u());
            })
        }),
    ));
    let cfg = c0.params.config().ok_or("controller enumerations")?;
    let obs_p = c0.params.observer();
    let dt = c0.params.internal_step;
    let sub = (h / dt).round();
    let factors = obs_p.factors(dt);
    let d = c0.params.design();
    table.push((
        "one internal sub-step, bare: law + ẏ_int (19) + observer (25)–(29)",
        per_row(&mut || {
            let mut y_int = 0.0;
            let mut obs = c0.state().observer;
            let ns = ns_per_iter(n as u64, |k| {
                let r = &rows[k as usize];
                let e = d.s1 * r[3] - d.s2 * r[4];
                let at = cfg.evaluate(r[0], r[1], r[2], e, y_int);
                y_int += dt * cfg.y_int_rate(&at);
                obs.step(&obs_p, r[1], &factors);
            });
            black_box((y_int, obs));
            ns
        }),
    ));
    let step = |c: &mut fmu_controller::Controller, k: usize| {
        let r = &rows[k];
        c.set_inputs(r[0], r[1], r[2], r[3], r[4]);
        c.do_step(k as f64 * h, h, &mut NoLog).unwrap();
    };
    let do_step = per_row(&mut || {
        let mut c = c0.clone();
        let ns = ns_per_iter(n as u64, |k| step(&mut c, k as usize));
        black_box(&c);
        ns
    });
    table.push((
        "`Controller::set_inputs` + `do_step`, h = 1e-5 s: per call",
        do_step,
    ));
    table.push((
        "… the same, per internal sub-step (÷ 10)",
        do_step.scale(1.0 / sub),
    ));

    writeln!(
        out,
        "## 1. Right-hand side and controller update (plain Rust)
"
    )
    .unwrap();
    writeln!(
        out,
        "In process, no FMI, release build (`opt-level = 3`, fat LTO, no target-cpu \
         flags). Arguments: the {n} recorded rows of scenario 5 (plant state, u, \
         controller inputs at t_k = k·1e-5 s), replayed in order; each run times one \
         pass with `std::time::Instant`; median [min–max] over {runs} runs after 2 \
         warm-up runs. *Latency* chains the calls (the next argument is the row plus \
         0·previous result, which the compiler cannot remove), as in an integrator; \
         *throughput* lets independent calls overlap. Controller: scenario 5 \
         (ISMC_realizable, λ = 90, sign, full state), internal_step = {dt:e} s, so \
         {sub} sub-steps per communication step.\n"
    )
    .unwrap();
    writeln!(out, "| what | ns per call |\n|---|---|").unwrap();
    for (label, s) in table {
        writeln!(out, "| {label} | {} |", s.show(1)).unwrap();
    }
    writeln!(out).unwrap();
    Ok(())
}

// ------------------------------------------------------ 2. doStep, C ABI

fn dostep_section(o: &Opts, out: &mut String) -> Res {
    let runs = if o.quick { 3 } else { 11 };
    let bin = Binaries::load()?;
    writeln!(out, "## 2. Plant doStep through the C ABI vs in process\n").unwrap();
    writeln!(
        out,
        "`target/x86_64-unknown-linux-gnu/release/libhydraulic_servo.so` loaded with dlopen (libloading, \
         `fmi-host`); per communication step fmi2SetReal(u), fmi2DoStep(t, h), \
         fmi2GetReal(y), u = 0.02·sin(2π·5·t), over 1 s; plant kl = 150000 N/m, \
         d = 0.1 m/s, default solver settings (rtol = atol = 1e-8, max_step = 1e-3 s). \
         In process: the same loop on `fmu_plant::Plant` (`set_inputs`, `advance`, \
         `state`), same binary profile. Runs alternate FMI / in-process; median \
         [min–max] over {runs} runs (+1 warm-up each). Ratio and overhead are per run \
         pair. Each run simulates the 1 s 100000·h times (100 000 communication steps \
         per run for every h). Instantiation and initialization are not timed.\n"
    )
    .unwrap();
    writeln!(
        out,
        "| h [s] | comm. steps | internal steps / comm. step | FMI ns / comm. step | \
         in-process ns / comm. step | ratio FMI / in-process | overhead ns / comm. step \
         | overhead ns / FMI call (÷3) | FMI ns / internal step | final state identical |"
    )
    .unwrap();
    writeln!(out, "|---|---|---|---|---|---|---|---|---|---|").unwrap();
    for h in [1e-5f64, 1e-4, 1e-3] {
        let n = (1.0 / h).round() as usize;
        let (mut f_ns, mut i_ns, mut ratio, mut over, mut per_int) =
            (vec![], vec![], vec![], vec![], vec![]);
        let mut identical = true;
        let mut steps = 0;
        // Each sample simulates 1 s `reps` times (100 000 communication
        // steps per sample for every h), alternating FMI and in process.
        let reps = (100_000 / n).max(1);
        for r in 0..=runs {
            let (mut fa, mut fb) = (0.0, 0.0);
            for _ in 0..reps {
                let a = open_loop_fmi(&bin.plant, h, n)?;
                let b = open_loop_inproc(h, n)?;
                identical &= a.x.map(f64::to_bits) == b.x.map(f64::to_bits) && a.steps == b.steps;
                steps = b.steps;
                fa += a.secs;
                fb += b.secs;
            }
            if r == 0 {
                continue; // warm-up
            }
            let m = (n * reps) as f64;
            f_ns.push(fa * 1e9 / m);
            i_ns.push(fb * 1e9 / m);
            ratio.push(fa / fb);
            over.push((fa - fb) * 1e9 / m);
            per_int.push(fa * 1e9 / (steps as f64 * reps as f64));
        }
        let over = Summary::of(&over);
        if h == 1e-4 {
            let r = Summary::of(&ratio);
            target(
                "plant doStep FMI / in-process ratio at h = 1e-4 s",
                "≤ 1.3×",
                r.show(3),
                r.median <= 1.3,
            );
            let per_call = over.scale(1.0 / 3.0);
            target(
                "FMI overhead per call at h = 1e-4 s (SetReal, DoStep, GetReal)",
                "≤ 100 ns",
                format!(
                    "{} ns ({} ns per communication step)",
                    per_call.show(0),
                    over.show(0)
                ),
                per_call.median <= 100.0,
            );
        }
        writeln!(
            out,
            "| {h:e} | {n} | {:.3} | {} | {} | {} | {} | {} | {} | {} |",
            steps as f64 / n as f64,
            Summary::of(&f_ns).show(0),
            Summary::of(&i_ns).show(0),
            Summary::of(&ratio).show(3),
            over.show(0),
            over.scale(1.0 / 3.0).show(0),
            Summary::of(&per_int).show(0),
            if identical { "yes (bit for bit)" } else { "NO" }
        )
        .unwrap();
    }
    writeln!(out).unwrap();

    // Per-call cost of the layer alone.
    let iters = if o.quick { 200_000 } else { 2_000_000 };
    let inst = plant_fmi(&bin.plant, 1.0)?;
    let f = *inst.fns();
    let c = inst.c;
    let (vu, vy) = (vr_plant("u"), vr_plant("y"));
    let p_out: [u32; 5] = ["y", "v", "P1", "P2", "F_hyd"].map(vr_plant);
    let mut y5 = [0.0; 5];
    let mut y = 0.0;
    let mut st = 0;
    let mut rows: Vec<(&str, Summary)> = Vec::new();
    rows.push((
        "fmi2GetReal(y), 1 value",
        sample(2, runs, || {
            ns_per_iter(iters, |_| {
                // SAFETY: a live instance; an array of length 1.
                st |= unsafe { (f.fmi2GetReal)(c, &vy, 1, &mut y) };
                black_box(y);
            })
        }),
    ));
    rows.push((
        "fmi2GetReal(y, v, P1, P2, F_hyd), 5 values",
        sample(2, runs, || {
            ns_per_iter(iters, |_| {
                // SAFETY: a live instance; arrays of length 5.
                st |= unsafe { (f.fmi2GetReal)(c, p_out.as_ptr(), 5, y5.as_mut_ptr()) };
                black_box(&y5);
            })
        }),
    ));
    rows.push((
        "fmi2SetReal(u), 1 value, alternating between two values",
        sample(2, runs, || {
            ns_per_iter(iters, |k| {
                let u = if k & 1 == 0 { 0.01 } else { 0.011 };
                // SAFETY: a live instance; arrays of length 1.
                st |= unsafe { (f.fmi2SetReal)(c, &vu, 1, &u) };
            })
        }),
    ));
    let mut plant = plant_inproc(SolverSettings::DEFAULT);
    rows.push((
        "in process: `Plant::set_inputs` + `Plant::state()[Y]`",
        sample(2, runs, || {
            ns_per_iter(iters, |k| {
                let u = if k & 1 == 0 { 0.01 } else { 0.011 };
                plant.set_inputs(black_box(u), D, 0.0);
                black_box(plant.state()[Y]);
            })
        }),
    ));
    if st > 1 {
        return Err(format!("per-call benchmark: status {st}"));
    }
    writeln!(
        out,
        "Per call, the layer alone ({iters} calls per run, median [min–max] of {runs} runs, \
         after initialization):\n"
    )
    .unwrap();
    writeln!(out, "| call | ns per call |\n|---|---|").unwrap();
    for (label, s) in rows {
        writeln!(out, "| {label} | {} |", s.show(1)).unwrap();
    }
    writeln!(out).unwrap();
    Ok(())
}

// ---------------------------------------------------------- 3. closed loop

/// The fmpy timings written by `bench/fmpy_bench.py` (a flat JSON object).
fn read_fmpy(path: &str) -> Result<Vec<(String, String)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let body = text.trim().trim_start_matches('{').trim_end_matches('}');
    Ok(body
        .split(',')
        .filter_map(|kv| {
            let (k, v) = kv.split_once(':')?;
            Some((
                k.trim().trim_matches('"').to_string(),
                v.trim().trim_matches('"').to_string(),
            ))
        })
        .collect())
}

fn closed_section(o: &Opts, out: &mut String) -> Res {
    let runs = if o.quick { 2 } else { 7 };
    let (h, n) = (1e-5, 300_000);
    let sim = n as f64 * h;
    let bin = Binaries::load()?;
    let (mut nl, mut nt, mut il, mut it) = (vec![], vec![], vec![], vec![]);
    let (mut native, mut inproc) = (None, None);
    for r in 0..=runs {
        let a = closed_loop_fmi(&bin, h, n)?;
        let b = closed_loop_inproc(h, n)?;
        if r > 0 {
            nl.push(a.loop_secs);
            nt.push(a.total_secs);
            il.push(b.loop_secs);
            it.push(b.total_secs);
        }
        native = Some(a);
        inproc = Some(b);
    }
    let (native, inproc) = (native.unwrap(), inproc.unwrap());
    let same = native.last.map(f64::to_bits) == inproc.last.map(f64::to_bits)
        && native.y_sum.to_bits() == inproc.y_sum.to_bits();

    writeln!(out, "## 3. Closed loop, scenario 5 (`realizable_sign`)\n").unwrap();
    writeln!(
        out,
        "ISMC_realizable, λ = 90, sign, full-state feedback, u_max = 0.02 A, controller \
         kl = 125000 N/m; plant kl = 150000 N/m, d = 0.1 m/s; y_ref = 0.2 m; 3 s at \
         h = 1e-5 s = {n} communication steps, Gauss–Seidel master of the fmpy runner \
         (per step: controller SetReal ×5, GetReal ×5, record the row, plant SetReal(u), \
         plant DoStep, controller DoStep, plant GetReal ×5). Real-time factor \
         RTF = simulated time / wall time (3 s / wall; > 1 is faster than real time). \
         *loop* = the 300 000 steps (the record's memory is written before the clock \
         starts, so first touches of fresh pages are not timed); *total* adds loading \
         the model description (fmpy) or the binary, instantiation and initialization. \
         Native and in-process: median \
         [min–max] of {runs} runs (+1 warm-up), alternating.\n"
    )
    .unwrap();
    writeln!(
        out,
        "| way | loop wall [s] | total wall [s] | RTF (loop) | µs per comm. step | y(3 s) [m] |"
    )
    .unwrap();
    writeln!(out, "|---|---|---|---|---|---|").unwrap();
    let line = |out: &mut String, way: &str, l: Summary, t: Summary, y: f64| {
        writeln!(
            out,
            "| {way} | {} | {} | {:.1} | {:.3} | {y:.10} |",
            l.show(3),
            t.show(3),
            sim / l.median,
            l.median * 1e6 / n as f64,
        )
        .unwrap();
    };
    let mut fmpy_note = String::new();
    let mut fmpy_extra = String::new();
    if let Some(path) = &o.fmpy {
        let kv = read_fmpy(path)?;
        let get = |k: &str| -> Result<f64, String> {
            kv.iter()
                .find(|(a, _)| a == k)
                .ok_or(format!("{path}: no {k}"))?
                .1
                .parse::<f64>()
                .map_err(|e| format!("{path}: {k}: {e}"))
        };
        let s = |p: &str| -> Result<Summary, String> {
            Ok(Summary {
                median: get(&format!("{p}_median"))?,
                min: get(&format!("{p}_min"))?,
                max: get(&format!("{p}_max"))?,
                runs: get("runs")? as usize,
            })
        };
        let y_fmpy = get("y_final")?;
        let wall = s("wall")?;
        target(
            "scenario 5 in the fmpy runner (`cosim.runner.simulate` wall)",
            "< 8 s",
            format!("{} s", wall.show(2)),
            wall.median < 8.0,
        );
        let cli = get("cli_median").ok().map(|m| {
            format!(
                " The command line `python -m cosim run --scenario realizable_sign --jobs 1` \
                 end to end (interpreter start, imports, CSV, figures): {m:.2} s median \
                 [{:.2}–{:.2}].",
                get("cli_min").unwrap_or(f64::NAN),
                get("cli_max").unwrap_or(f64::NAN)
            )
        });
        let ctypes = get("ctypes_call_ns")?;
        fmpy_extra = format!(
            "fmpy details (`bench/fmpy_bench.py`, Python {}, fmpy {}): the runner's wall \
             includes its setup (FMU extraction, model description, instantiation, \
             initialization), timed alone at {:.3} s median; *loop* = wall − setup. One \
             fmi2GetReal(5 values) through fmpy's ctypes function from a Python loop costs \
             {ctypes:.0} ns; the runner makes 6 such calls per step, {:.2} µs of the \
             {:.2} µs per step, against {:.2} µs per step for the whole native step \
             (all six calls and both models).{}\n",
            kv.iter()
                .find(|(k, _)| k == "python")
                .map_or("?", |x| x.1.as_str()),
            kv.iter()
                .find(|(k, _)| k == "fmpy")
                .map_or("?", |x| x.1.as_str()),
            get("setup_median")?,
            6.0 * ctypes / 1e3,
            s("loop")?.median * 1e6 / n as f64,
            Summary::of(&nl).median * 1e6 / n as f64,
            cli.unwrap_or_default()
        );
        line(
            out,
            &format!(
                "fmpy, `cosim.runner.simulate` ({} runs)",
                get("runs")? as usize
            ),
            s("loop")?,
            s("wall")?,
            y_fmpy,
        );
        fmpy_note = format!(
            "; fmpy's y(3 s) {} the native one bit for bit",
            if y_fmpy.to_bits() == native.last[1].to_bits() {
                "equals"
            } else {
                "DIFFERS from"
            }
        );
    }
    target(
        "scenario 5, native master over the C ABI, 300 000 steps",
        "< 1 s",
        format!(
            "{} s (loop), total {} s",
            Summary::of(&nl).show(3),
            Summary::of(&nt).show(3)
        ),
        Summary::of(&nl).median < 1.0,
    );
    line(
        out,
        "native master over the C ABI (Rust, `fmu-bench`)",
        Summary::of(&nl),
        Summary::of(&nt),
        native.last[1],
    );
    line(
        out,
        "in process, no FMI (`Plant` + `Controller`)",
        Summary::of(&il),
        Summary::of(&it),
        inproc.last[1],
    );
    writeln!(
        out,
        "\nNative and in-process trajectories identical bit for bit (all 11 columns at \
         t = 3 s and Σy over all rows): {}{fmpy_note}. Native / in-process loop ratio: \
         {:.3}.\n",
        if same { "yes" } else { "NO" },
        Summary::of(&nl).median / Summary::of(&il).median
    )
    .unwrap();
    out.push_str(&fmpy_extra);
    if !fmpy_extra.is_empty() {
        out.push('\n');
    }
    Ok(())
}

// ------------------------------------------- 5. the controller at sampled rates

fn disc_name(d: Discretization) -> &'static str {
    d.name()
}

fn sampled_section(o: &Opts, out: &mut String) -> Res {
    let runs = if o.quick { 2 } else { 7 };
    let discs = [Discretization::Explicit, Discretization::Implicit];
    writeln!(out, "## 5. The controller at sampled rates\n").unwrap();

    // (a) The controller alone, replaying scenario 5's recorded inputs.
    writeln!(
        out,
        "Controller cost per communication step, in process: fmi2SetReal of the 5 \
         inputs, u read once, one `do_step` (`Controller::set_inputs`, `output_u`, \
         `do_step`), replaying the inputs recorded in scenario 5 with the same \
         discretization, 3 s. Full-state feedback, so the observer runs only as a \
         monitor, and with observer feedback (the same recorded inputs; the law then \
         uses v_hat and E_hat); explicit splits each step into ceil(h/internal_step) \
         sub-steps of the law and the observer, implicit brings the observer up to the \
         sample in ceil(h/observer_step) sub-steps (observer_step = 1e-5 s) and solves \
         the law once. Median [min–max] of {runs} runs.\n"
    )
    .unwrap();
    table_head(
        out,
        &[
            "feedback",
            "discretization",
            "h [s]",
            "ns per communication step",
        ],
    );
    for h in [1e-5f64, 1e-3] {
        let n = (3.0 / h).round() as usize;
        for d in discs {
            let (_, rec) = closed_loop_inproc_rec_with(h, n, d)?;
            for fb in [Feedback::FullState, Feedback::Observer] {
                let s = sample(1, runs, || {
                    let mut c = controller_inproc_with(d);
                    if fb == Feedback::Observer {
                        c.set_feedback(fb);
                        c.initialize(&mut NoLog).expect("controller parameters");
                    }
                    ns_per_iter(n as u64, |k| {
                        let r = &rec[k as usize];
                        c.set_inputs(r[0], r[1], r[2], r[3], r[4]);
                        black_box(c.output_u());
                        c.do_step(k as f64 * h, h, &mut NoLog).unwrap();
                    })
                });
                let (f, dn) = (fb.name(), disc_name(d));
                writeln!(out, "| {f} | {dn} | {h:e} | {} |", s.show(1)).unwrap();
            }
        }
    }

    // (b) Scenario 5 through the native master over the C ABI.
    let bin = Binaries::load()?;
    writeln!(
        out,
        "\nScenario 5 through the native master over the C ABI (the loop of section 3) \
         for both discretizations at h = 1e-5 s (300 000 steps) and 1e-3 s (3 000 \
         steps), loop wall only. Median [min–max] of {runs} runs (+1 warm-up).\n"
    )
    .unwrap();
    table_head(
        out,
        &[
            "discretization",
            "h [s]",
            "loop wall [s]",
            "ns per communication step",
            "y(3 s) [m]",
        ],
    );
    for h in [1e-5f64, 1e-3] {
        let n = (3.0 / h).round() as usize;
        for d in discs {
            let mut walls = vec![];
            let mut last = f64::NAN;
            for r in 0..=runs {
                let c = closed_loop_fmi_with(&bin, h, n, d)?;
                if r > 0 {
                    walls.push(c.loop_secs);
                }
                last = c.last[1];
            }
            let w = Summary::of(&walls);
            let per = w.scale(1e9 / n as f64);
            writeln!(
                out,
                "| {} | {h:e} | {} | {} | {last:.10} |",
                disc_name(d),
                w.show(4),
                per.show(0)
            )
            .unwrap();
            if h == 1e-5 && d == Discretization::Implicit {
                target(
                    "scenario 5, native master, implicit, h = 1e-5 s, per communication step",
                    "≤ 350 ns",
                    format!("{} ns", per.show(0)),
                    per.median <= 350.0,
                );
            }
        }
    }

    // (c) Step responses against the step size.
    writeln!(
        out,
        "\nStep responses against the communication step (scenario 5's plant in \
         process, true kl = 150 000 N/m, d = 0.1 m/s, y_ref = 0.2 m, 3 s; the \
         definitions of `cosim/metrics.py`; u std over the last second, pressures \
         after 50 ms). λ = 90, ISMC_realizable; every feedback and switching function \
         with both discretizations.\n"
    )
    .unwrap();
    table_head(
        out,
        &[
            &["feedback, switching", "discretization", "h [s]"],
            RESPONSE_COLUMNS,
        ]
        .concat(),
    );
    let switchings = [Switching::Sign, Switching::Tanh, Switching::Sat];
    let configs = [Feedback::FullState, Feedback::Observer]
        .into_iter()
        .flat_map(|fb| switchings.map(|sw| (fb, sw)));
    for (fb, sw) in configs {
        for d in discs {
            for h in [1e-5f64, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3] {
                let r = response_inproc(h, |c| {
                    c.set_law(Law::IsmcRealizable);
                    c.set_switching(sw);
                    c.set_feedback(fb);
                    c.set_discretization(d);
                    c.params.lambda = LAMBDA;
                })?;
                let (f, s, d) = (fb.name(), sw.name(), disc_name(d));
                writeln!(out, "| {f}, {s} | {d} | {h:e} | {} |", response_cells(&r)).unwrap();
            }
        }
    }

    // (d) The observer's step with the implicit law.
    writeln!(
        out,
        "\nThe observer's step with the implicit law: the default observer_step = 1e-5 s \
         against 1e-6 s (the explicit law's internal_step) and against one observer step \
         per communication step (observer_step = h), same runs as above.\n"
    )
    .unwrap();
    table_head(
        out,
        &[
            &["switching", "h [s]", "observer_step [s]"],
            RESPONSE_COLUMNS,
        ]
        .concat(),
    );
    for sw in [Switching::Sat, Switching::Sign] {
        for h in [1e-4f64, 1e-3] {
            for obs in [1e-6, 1e-5, h] {
                let r = response_inproc(h, |c| {
                    c.set_law(Law::IsmcRealizable);
                    c.set_switching(sw);
                    c.set_feedback(Feedback::Observer);
                    c.set_discretization(Discretization::Implicit);
                    c.params.lambda = LAMBDA;
                    c.params.observer_step = obs;
                })?;
                let cells = response_cells(&r);
                writeln!(out, "| {} | {h:e} | {obs:e} | {cells} |", sw.name()).unwrap();
            }
        }
    }
    writeln!(out).unwrap();
    Ok(())
}

/// Writes a Markdown table's head row and separator.
fn table_head(out: &mut String, columns: &[&str]) {
    writeln!(out, "| {} |", columns.join(" | ")).unwrap();
    writeln!(out, "|{}", "---|".repeat(columns.len())).unwrap();
}

/// The columns of [`response_cells`].
const RESPONSE_COLUMNS: &[&str] = &[
    "Ts5% [s]",
    "overshoot %",
    "SSE %",
    "u std [mA]",
    "pressures [bar]",
];

/// A step response's cells: Ts5%, overshoot, SSE, u std, pressure range.
fn response_cells(r: &Response) -> String {
    format!(
        "{:.3} | {:.1} | {:.3} | {:.2} | {:.0} – {:.0}",
        r.ts5,
        100.0 * r.overshoot,
        100.0 * r.sse,
        1e3 * r.u_std,
        r.p_range.0 / 1e5,
        r.p_range.1 / 1e5
    )
}

// ------------------------------------------------------ 4. work–precision

fn wp_section(o: &Opts, out: &mut String) -> Res {
    let runs = if o.quick { 3 } else { 7 };
    eprintln!("fmu-bench: reference RK4 at 1e-7 s and 1e-6 s ...");
    let xr = std::thread::spawn(|| reference::open_loop_rk4(10_000));
    let xc = reference::open_loop_rk4(1_000);
    let xr = xr.join().map_err(|_| "reference panicked")?;
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let mut series: Vec<(&str, f64, f64)> = Vec::new();
    for e in 3..=12 {
        let t = 10f64.powi(-e);
        series.push(("rtol = atol", t, t));
    }
    for e in [4, 6, 8, 10, 12] {
        series.push(("rtol sweep (atol = 1e-8)", 10f64.powi(-e), 1e-8));
    }
    for e in [4, 6, 8, 10, 12] {
        series.push(("atol sweep (rtol = 1e-8)", 1e-8, 10f64.powi(-e)));
    }
    let mut csv = String::from(
        "series,rtol,atol,err_y,err_P1,err_P2,accepted,rejected,rhs,wall_ms_median,wall_ms_min,wall_ms_max\n",
    );
    writeln!(out, "## 4. Work–precision of the plant's solver settings\n").unwrap();
    writeln!(
        out,
        "Open-loop reference case: u held on a 1 ms grid, u_k = 0.02·sin(2π·5·t_k), \
         d = 0.1 m/s, kl = 150000 N/m, 0 → 1 s, one `Plant::advance` per 1 ms \
         (in process, max_step = 1e-3 s). Error = |x − x_ref| / |x_ref| at t = 1 s \
         against an independent fixed-step RK4 at 1e-7 s (`bench/src/reference.rs`; \
         RK4 at 1e-6 s differs from it by {:.1e} in y and {:.1e} in P1, the reference's \
         own error is far below that). Wall: median [min–max] of {runs} runs. \
         Plot: `results/work_precision.png`; data: `results/work_precision.csv`.\n",
        rel(xc[3], xr[3]),
        rel(xc[0], xr[0]),
    )
    .unwrap();
    writeln!(
        out,
        "| sweep | rtol | atol | rel. error y | rel. error P1 | accepted steps | rejected | RHS evals | wall [ms] |"
    )
    .unwrap();
    writeln!(out, "|---|---|---|---|---|---|---|---|---|").unwrap();
    for (name, rtol, atol) in series {
        let settings = SolverSettings {
            rtol,
            atol,
            ..SolverSettings::DEFAULT
        };
        let first = open_loop_reference(settings)?;
        let wall = sample(1, runs, || {
            open_loop_reference(settings)
                .map(|r| r.secs)
                .unwrap_or(f64::NAN)
        })
        .scale(1e3);
        let x = first.x;
        let (ey, ep1, ep2) = (rel(x[3], xr[3]), rel(x[0], xr[0]), rel(x[1], xr[1]));
        let default = if settings == SolverSettings::DEFAULT {
            " **(default)**"
        } else {
            ""
        };
        writeln!(
            out,
            "| {name}{default} | {rtol:.0e} | {atol:.0e} | {ey:.2e} | {ep1:.2e} | {} | {} | {} | {} |",
            first.steps,
            first.rejected,
            first.rhs,
            wall.show(2)
        )
        .unwrap();
        writeln!(
            csv,
            "{name},{rtol:e},{atol:e},{ey:e},{ep1:e},{ep2:e},{},{},{},{},{},{}",
            first.steps, first.rejected, first.rhs, wall.median, wall.min, wall.max
        )
        .unwrap();
    }
    writeln!(
        out,
        "\nWith max_step = 1e-3 s and u changing every 1 ms, every setting takes at least \
         1000 steps (one per 1 ms), so the loosest tolerances do not bind; the tightest \
         reach round-off (~1e-13 relative).\n"
    )
    .unwrap();
    writeln!(
        out,
        "Reference at 1 s: P1 = {:.10e} Pa, P2 = {:.10e} Pa, v = {:.10e} m/s, y = {:.10e} m.\n",
        xr[P1], xr[P2], xr[2], xr[Y]
    )
    .unwrap();
    if let Some(path) = &o.wp_csv {
        std::fs::write(path, csv).map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(())
}

// --------------------------------------- 7. doStep against a C RK4 plant

/// The C RK4's sub-steps per communication step of equal accuracy: those
/// whose error in y at 1 s is closest to the FMU's (in ratio; 1 to 64).
fn equal_accuracy_sub(h: f64, x_ref: &[f64; 4], err_fmu: f64) -> (usize, f64) {
    let n = (1.0 / h).round() as usize;
    let mut best = (1, f64::INFINITY, f64::INFINITY);
    for sub in 1..=64 {
        let e = (c_rk4::open_loop_c(h, n, sub).x[3] - x_ref[3]).abs();
        let off = (e.max(1e-300) / err_fmu).ln().abs();
        if off < best.2 {
            best = (sub, e, off);
        }
        if e < err_fmu / 10.0 {
            break; // errors only fall from here on (to round-off)
        }
    }
    (best.0, best.1)
}

fn rk4_section(o: &Opts, out: &mut String) -> Res {
    let runs = if o.quick { 3 } else { 11 };
    let bin = Binaries::load()?;
    writeln!(
        out,
        "## 7. Plant doStep through the C ABI against a hand-written C RK4\n"
    )
    .unwrap();
    writeln!(
        out,
        "The open-loop case of section 2 (u = 0.02·sin(2π·5·t_k) held over each \
         communication step, d = 0.1 m/s, kl = 150000 N/m, 0 → 1 s). The FMU at its \
         defaults (rtol = atol = 1e-8) through the C ABI, per step fmi2SetReal(u), \
         fmi2DoStep, fmi2GetReal(y); the C plant (`bench/c/rk4_plant.c`, eqs. (1)–(3) \
         written from the paper, gcc -O2 -fno-math-errno) with a classical RK4 of \
         h/sub, sub chosen as the count whose error in y at 1 s is closest to the FMU's \
         (in ratio). The anchor: the FMU's own algorithm in C (`bench/c/dopri5_plant.c`, \
         the same Dormand–Prince 5(4) and tolerances, the FMU's bits; `bench/tests/c_dopri5.rs`). \
         Errors against the same C RK4 at 1e-7 s. Wall: runs alternate \
         FMU / C RK4 / C DOPRI5, 100 000 communication steps each; ratio per pair, median [min–max] \
         of {runs} (+1 warm-up). Instructions per communication step: \
         `results/bench.md`'s callgrind rows (`scripts/bench.sh`).\n"
    )
    .unwrap();
    table_head(
        out,
        &[
            "h [s]",
            "FMU error y [m] / P1 (rel.)",
            "C RK4 sub-steps",
            "C RK4 error y [m] / P1 (rel.)",
            "FMU ns / step",
            "C ns / step",
            "ratio FMU / C",
            "C DOPRI5 ns / step",
            "ratio FMU / C DOPRI5",
        ],
    );
    let mut csv = String::from("h,sub,err_y_fmu,err_y_c\n");
    for h in [1e-5f64, 1e-4, 1e-3] {
        let n = (1.0 / h).round() as usize;
        let x_ref = c_rk4::reference(h);
        let fmu = open_loop_fmi(&bin.plant, h, n)?;
        let e_fmu = (fmu.x[3] - x_ref[3]).abs();
        let (sub, e_c) = equal_accuracy_sub(h, &x_ref, e_fmu);
        writeln!(csv, "{h:e},{sub},{e_fmu:e},{e_c:e}").unwrap();
        let p1_c = c_rk4::open_loop_c(h, n, sub).x[0];
        let rel = |a: f64| (a - x_ref[0]).abs() / x_ref[0];
        let reps = (100_000 / n).max(1);
        let anchor = c_dopri5::open_loop_c(h, n)?;
        if anchor.x.map(f64::to_bits) != fmu.x.map(f64::to_bits) {
            return Err(format!(
                "h = {h:e}: the C DOPRI5 does not give the FMU's bits"
            ));
        }
        let (mut f_ns, mut c_ns, mut ratio) = (vec![], vec![], vec![]);
        let (mut d_ns, mut ratio_d) = (vec![], vec![]);
        for r in 0..=runs {
            let (mut fa, mut ca, mut da) = (0.0, 0.0, 0.0);
            for _ in 0..reps {
                fa += open_loop_fmi(&bin.plant, h, n)?.secs;
                ca += c_rk4::open_loop_c(h, n, sub).secs;
                da += c_dopri5::open_loop_c(h, n)?.secs;
            }
            if r == 0 {
                continue;
            }
            let m = (n * reps) as f64;
            f_ns.push(fa * 1e9 / m);
            c_ns.push(ca * 1e9 / m);
            ratio.push(fa / ca);
            d_ns.push(da * 1e9 / m);
            ratio_d.push(fa / da);
        }
        let ratio = Summary::of(&ratio);
        writeln!(
            out,
            "| {h:e} | {e_fmu:.2e} / {:.2e} | {sub} | {e_c:.2e} / {:.2e} | {} | {} | {} | {} | {} |",
            rel(fmu.x[0]),
            rel(p1_c),
            Summary::of(&f_ns).show(0),
            Summary::of(&c_ns).show(0),
            ratio.show(3),
            Summary::of(&d_ns).show(0),
            Summary::of(&ratio_d).show(3)
        )
        .unwrap();
        target(
            &format!("plant doStep (C ABI) / C RK4 of equal accuracy, h = {h:e} s"),
            "≤ 1.0×",
            ratio.show(3),
            ratio.median <= 1.0,
        );
    }
    writeln!(out).unwrap();
    if let Some(path) = &o.rk4_csv {
        std::fs::write(path, csv).map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(())
}

/// The discretization named by `count`'s fourth argument (default explicit).
fn disc(args: &[String]) -> Result<Discretization, String> {
    match args.get(3).map(String::as_str) {
        None | Some("explicit") => Ok(Discretization::Explicit),
        Some("implicit") => Ok(Discretization::Implicit),
        Some(x) => Err(format!("unknown discretization {x:?}")),
    }
}

/// `count fmi|inproc H N`, `count c H N SUB`, `count closed-fmi|closed-inproc
/// H N [explicit|implicit]`: one untimed run of N communication steps of the
/// open-loop case or of scenario 5 (for instruction counts under callgrind).
fn count(args: &[String]) -> Res {
    let num = |i: usize| -> Result<f64, String> {
        args.get(i)
            .ok_or(COUNT_USAGE)?
            .parse::<f64>()
            .map_err(|e| e.to_string())
    };
    if args.first().map(String::as_str) == Some("math") {
        return count_math(&args[1..]);
    }
    let (h, n) = (num(1)?, num(2)? as usize);
    let x = match args.first().map(String::as_str) {
        Some("fmi") => open_loop_fmi(&Binaries::load()?.plant, h, n)?.x,
        Some("inproc") => open_loop_inproc(h, n)?.x,
        Some("closed-fmi") => closed_loop_fmi_with(&Binaries::load()?, h, n, disc(args)?)?.last
            [1..5]
            .try_into()
            .unwrap(),
        Some("closed-inproc") => closed_loop_inproc_rec_with(h, n, disc(args)?)?.0.last[1..5]
            .try_into()
            .unwrap(),
        Some("c") => c_rk4::open_loop_c(h, n, num(3)? as usize).x,
        Some("c-dopri5") => {
            let r = c_dopri5::open_loop_c(h, n)?;
            eprintln!(
                "count: {} accepted, {} rejected, {} rhs",
                r.steps, r.rejected, r.rhs
            );
            r.x
        }
        Some("rhs-plant") => {
            // The parameters read from memory, as the plant holds them; the
            // prepared terms made once (per communication step in the plant).
            let p = black_box(plant_params());
            let held = black_box(p.held(0.013, D, 0.0));
            count_rhs(n, |u, x| plant_stage_rhs(&p, held.as_ref(), u, x))
        }
        Some("rhs-c") => count_rhs(n, c_dopri5::rhs),
        Some("rhs-none") => count_rhs(n, no_rhs),
        _ => return Err(COUNT_USAGE.into()),
    };
    eprintln!("count: final state {x:?}");
    Ok(())
}

const COUNT_USAGE: &str =
    "usage: count fmi|inproc|c|c-dopri5 H N [SUB] | count rhs-plant|rhs-c|rhs-none 0 N";

/// The plant's right-hand side as its Co-Simulation step calls it per
/// stage, out of line (for its instructions per call).
#[inline(never)]
fn plant_stage_rhs(
    p: &fmu_plant::Params,
    held: Option<&fmu_plant::physics::Held<'_>>,
    u: f64,
    x: &[f64; 4],
) -> [f64; 4] {
    let f = fmu_plant::Plant::stage_rhs_of(p, held, u, D, 0.0, &State::from(*x));
    [f[0], f[1], f[2], f[3]]
}

/// An out-of-line function of the same signature that does no work (the
/// loop's own instructions, to subtract).
#[inline(never)]
fn no_rhs(u: f64, x: &[f64; 4]) -> [f64; 4] {
    [x[0], x[1], x[2], u]
}

/// `n` calls of `f` at states along a line through the open-loop case's
/// range (the state and u through `black_box`); the sum of the results.
fn count_rhs(n: usize, f: impl Fn(f64, &[f64; 4]) -> [f64; 4]) -> [f64; 4] {
    let mut acc = [0.0; 4];
    let u = black_box(0.013);
    for i in 0..n {
        let s = (i % 64) as f64 * (1.0 / 64.0);
        let x = black_box([1.2e7 + 1e6 * s, 1.9e7 - 1e6 * s, 0.03 * s, 0.01 * s]);
        let g = f(u, &x);
        for j in 0..4 {
            acc[j] += g[j];
        }
    }
    acc
}

/// `count math list`: the cases of `libm_cmp::CASES`, one a line (index,
/// function, range, tab-separated); `count math std|libm|none CASE N`: N
/// calls of case CASE (an index) with that implementation.
fn count_math(args: &[String]) -> Res {
    use fmu_bench::libm_cmp::{CASES, Impl, calls, table};
    let usage = "usage: count math std|libm|none CASE N | count math list | count math dump CASE N";
    let arg = |i: usize| -> Result<usize, String> {
        args.get(i)
            .ok_or(usage)?
            .parse::<usize>()
            .map_err(|e| e.to_string())
    };
    if args.first().map(String::as_str) == Some("list") {
        for (i, c) in CASES.iter().enumerate() {
            println!("{i}\t{}\t{}", c.name, c.range);
        }
        return Ok(());
    }
    if args.first().map(String::as_str) == Some("dump") {
        // The first N draws of `libm` for CASE: x, y, the system's and the
        // libm crate's result, as bit patterns (scripts/libm-accuracy.py).
        let (i, n) = (arg(1)?, arg(2)?);
        let case = CASES.get(i).ok_or("no such case (count math list)")?;
        let mut r = fmu_bench::libm_cmp::Uniform::new(1000 + i as u64);
        let mut text = String::new();
        for _ in 0..n {
            let (x, y) = (case.draw)(r.draw(), r.draw());
            let bits = [x, y, (case.std)(x, y), (case.libm)(x, y)].map(f64::to_bits);
            writeln!(
                text,
                "{:016x} {:016x} {:016x} {:016x}",
                bits[0], bits[1], bits[2], bits[3]
            )
            .unwrap();
        }
        print!("{text}");
        return Ok(());
    }
    let which = match args.first().map(String::as_str) {
        Some("std") => Impl::Std,
        Some("libm") => Impl::Libm,
        Some("none") => Impl::None,
        _ => return Err(usage.into()),
    };
    let case = CASES.get(arg(1)?).ok_or("no such case (count math list)")?;
    let args = table(case);
    eprintln!("count: sum {}", calls(case, which, &args, arg(2)?));
    Ok(())
}

// -------------------------------------------------------------- profiling

/// One second at h = 1e-4 through the C ABI and the same in process
/// (for `valgrind --tool=callgrind`).
fn prof_dostep() -> Res {
    let bin = Binaries::load()?;
    let a = open_loop_fmi(&bin.plant, 1e-4, 10_000)?;
    let b = open_loop_inproc(1e-4, 10_000)?;
    eprintln!("prof-dostep: y(1 s) = {} / {}", a.x[3], b.x[3]);
    Ok(())
}

/// Scenario 5 once through the C ABI (for `valgrind --tool=callgrind`).
fn prof_closed() -> Res {
    let bin = Binaries::load()?;
    let a = closed_loop_fmi(&bin, 1e-5, 300_000)?;
    eprintln!("prof-closed: y(3 s) = {}", a.last[1]);
    Ok(())
}

/// The FMUs' elementary functions (`fmi_layer::math`, the libm crate)
/// against the standard library's (the system's libm), on random arguments
/// in the models' ranges: how many results differ, and by how many ulps at
/// most. (The cost of a call: `scripts/libm-counts.sh math`, callgrind.)
fn libm_section(o: &Opts, out: &mut String) -> Res {
    use fmu_bench::libm_cmp::{CASES, agreement};
    let n = if o.quick { 100_000 } else { 10_000_000 };
    writeln!(
        out,
        "## libm: the libm crate against the system's libm\n\n\
         {n} random arguments per row (fixed seed).\n\n\
         | function | range | results that differ | max ulps | at |\n\
         |---|---|---|---|---|"
    )
    .unwrap();
    for (i, c) in CASES.iter().enumerate() {
        let a = agreement(c, n, 1000 + i as u64);
        let at = if a.max_ulps == 0 {
            String::new()
        } else if c.name == "pow" {
            format!("{:e}, {}", a.worst.0, a.worst.1)
        } else {
            format!("{:e}", a.worst.0)
        };
        writeln!(
            out,
            "| {} | {} | {} ({:.3} %) | {} | {at} |",
            c.name,
            c.range,
            a.differ,
            100.0 * a.differ as f64 / n as f64,
            a.max_ulps,
        )
        .unwrap();
    }
    writeln!(out).unwrap();
    Ok(())
}

/// Bit patterns of the FMUs' results through the C ABI: the open-loop case
/// for every h and solver setting of the benchmarks, and scenario 5. Run it
/// against two builds (`FMU_BENCH_LIB_DIR`) and diff the outputs to show a
/// change leaves every result identical.
fn fingerprint(out: &mut String) -> Res {
    let bin = Binaries::load()?;
    let hex = |x: &[f64]| {
        x.iter()
            .map(|v| format!("{:016x}", v.to_bits()))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for tol in [
        1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12,
    ] {
        for h in [1e-5f64, 1e-4, 1e-3] {
            let n = (1.0 / h).round() as usize;
            let per = (1e-3 / h).round() as usize;
            let inst = plant_fmi_with(
                &bin.plant,
                1.0,
                &[(vr_plant("rtol"), tol), (vr_plant("atol"), tol)],
            )?;
            let vu = vr_plant("u");
            for k in 0..n {
                let u = reference::u_open_loop(k / per);
                let s1 = inst.set_real(&[vu], &[u]);
                let s2 = inst.do_step(k as f64 * h, h);
                if s1 > 1 || s2 > 1 {
                    return Err(format!("tol {tol:e}, h {h:e}: {}", inst.last_message()));
                }
            }
            let names = ["P1", "P2", "v", "y", "Q1", "Q2", "F_hyd"];
            let mut x = [0.0; 7];
            inst.get_real(&names.map(vr_plant), &mut x);
            let mut counts = [0; 2];
            inst.get_integer(&["n_steps", "n_rhs"].map(vr_plant), &mut counts);
            writeln!(
                out,
                "open-loop tol {tol:e} h {h:e}: {} steps {} rhs {}",
                hex(&x),
                counts[0],
                counts[1]
            )
            .unwrap();
        }
    }
    let c = closed_loop_fmi(&bin, 1e-5, 300_000)?;
    writeln!(
        out,
        "scenario 5: {} sum_y {}",
        hex(&c.last),
        hex(&[c.y_sum])
    )
    .unwrap();
    Ok(())
}
