//! `cosim-loop`: one closed-loop run of a plant FMU and a controller FMU over
//! their C ABI ([`fmi_host::closed_loop`]), for the Python sweep
//! (`python -m cosim sweep`), which calls it once per sample.
//!
//! ```text
//! cosim-loop --plant LIB GUID --controller LIB GUID
//!            --plant-vrs U,D,Y,V,P1,P2[,N_STEPS,N_RHS] --controller-vrs Y_REF,Y,V,P1,P2,U
//!            --step H --steps N --y-ref Y_REF --d D [--stop T]
//!            [--plant-meas-vrs Y_MEAS,P1_MEAS,P2_MEAS] [--record]
//!            [--real plant|controller VR VALUE]... [--int plant|controller VR VALUE]... [--bool plant|controller VR 0|1]...
//! ```
//!
//! `--real`/`--int`/`--bool` set parameters in initialization mode, in the order given.
//! With `--plant-meas-vrs` the controller reads the plant's sensors as its y,
//! P1, P2; the record still holds the true signals.
//! The coupling is the Python runner's Gauss–Seidel order; the record is the
//! plant's y, v, P1, P2 and the controller's u at t_k = k·h for k = 0..=N.
//! The step-response metrics of `cosim/metrics.py` are computed from it as
//! the loop runs ([`fmi_host::metrics`]); the record itself is only kept and
//! sent with `--record`.
//!
//! Output on stdout: one line of JSON (`status` "ok" or the error message,
//! `samples`, `columns`, the plant's solver statistics, the timings (the
//! loop's wall and CPU time),
//! `metrics` (named as `cosim.metrics.compute` names them; null if not
//! finite) and `warnings`, the FMUs' log messages of status Warning or worse as
//! `[side, status, category, message]`, at most `MAX_WARNINGS` a side), then,
//! with `--record` and if the run succeeded, `samples` rows of the columns as
//! little-endian f64.
//! A failed run (an FMU error, the rod leaving the stroke) is a JSON status
//! with exit code 0; wrong arguments exit with code 2 and a message on stderr.

use fmi_host::Library;
use fmi_host::closed_loop::{ClosedLoop, ControllerVrs, PlantVrs, Setup, Side};
use fmi_host::metrics::{Accumulator, Metrics};
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage: cosim-loop --plant LIB GUID --controller LIB GUID \
--plant-vrs U,D,Y,V,P1,P2[,N_STEPS,N_RHS] --controller-vrs Y_REF,Y,V,P1,P2,U \
--step H --steps N --y-ref Y_REF --d D [--stop T] [--plant-meas-vrs Y_MEAS,P1_MEAS,P2_MEAS] [--record] \
[--real plant|controller VR VALUE]... [--int plant|controller VR VALUE]... [--bool plant|controller VR 0|1]...";

/// The parsed command line.
#[derive(Default)]
struct Args {
    plant: Option<(String, String)>,
    controller: Option<(String, String)>,
    plant_vrs: Vec<u32>,
    controller_vrs: Vec<u32>,
    meas_vrs: Option<Vec<u32>>,
    step: Option<f64>,
    steps: Option<u64>,
    y_ref: Option<f64>,
    d: Option<f64>,
    stop: Option<f64>,
    record: bool,
    reals: [Vec<(u32, f64)>; 2],
    ints: [Vec<(u32, i32)>; 2],
    bools: [Vec<(u32, bool)>; 2],
}

fn parse_num<T: std::str::FromStr>(what: &str, s: &str) -> Result<T, String> {
    s.parse::<T>()
        .map_err(|_| format!("{what}: cannot read {s:?} as a number"))
}

fn parse_vrs(what: &str, s: &str) -> Result<Vec<u32>, String> {
    s.split(',').map(|x| parse_num(what, x)).collect()
}

fn side_index(s: &str) -> Result<usize, String> {
    match s {
        "plant" => Ok(0),
        "controller" => Ok(1),
        _ => Err(format!("expected plant or controller, not {s:?}")),
    }
}

fn parse(argv: &[String]) -> Result<Args, String> {
    let mut a = Args::default();
    let mut it = argv.iter();
    while let Some(flag) = it.next() {
        let mut next = |n: &str| {
            it.next()
                .map(String::as_str)
                .ok_or(format!("{flag}: missing {n}"))
        };
        match flag.as_str() {
            "--plant" => a.plant = Some((next("LIB")?.into(), next("GUID")?.into())),
            "--controller" => a.controller = Some((next("LIB")?.into(), next("GUID")?.into())),
            "--plant-vrs" => a.plant_vrs = parse_vrs(flag, next("VRS")?)?,
            "--controller-vrs" => a.controller_vrs = parse_vrs(flag, next("VRS")?)?,
            "--plant-meas-vrs" => a.meas_vrs = Some(parse_vrs(flag, next("VRS")?)?),
            "--step" => a.step = Some(parse_num(flag, next("H")?)?),
            "--steps" => a.steps = Some(parse_num(flag, next("N")?)?),
            "--y-ref" => a.y_ref = Some(parse_num(flag, next("Y_REF")?)?),
            "--d" => a.d = Some(parse_num(flag, next("D")?)?),
            "--stop" => a.stop = Some(parse_num(flag, next("T")?)?),
            "--record" => a.record = true,
            "--real" => {
                let i = side_index(next("plant|controller")?)?;
                let vr = parse_num(flag, next("VR")?)?;
                a.reals[i].push((vr, parse_num(flag, next("VALUE")?)?));
            }
            "--int" => {
                let i = side_index(next("plant|controller")?)?;
                let vr = parse_num(flag, next("VR")?)?;
                a.ints[i].push((vr, parse_num(flag, next("VALUE")?)?));
            }
            "--bool" => {
                let i = side_index(next("plant|controller")?)?;
                let vr = parse_num(flag, next("VR")?)?;
                let b = match next("VALUE")? {
                    "0" | "false" => false,
                    "1" | "true" => true,
                    v => return Err(format!("{flag}: expected 0 or 1, not {v:?}")),
                };
                a.bools[i].push((vr, b));
            }
            _ => return Err(format!("unknown argument {flag:?}")),
        }
    }
    Ok(a)
}

/// What to run: the setup, the plant's statistics VRs (if given), the
/// number of steps and whether to send the record.
struct Run {
    setup: Setup,
    stats_vrs: Option<[u32; 2]>,
    n: u64,
    record: bool,
}

/// The run the arguments describe.
fn setup(a: Args) -> Result<Run, String> {
    let missing = |what: &str| format!("missing {what}");
    let load = |(lib, guid): (String, String), reals, ints, bools| -> Result<Side, String> {
        Ok(Side {
            lib: Library::load(Path::new(&lib))?,
            guid,
            reals,
            ints,
            bools,
        })
    };
    let [pr, cr] = a.reals;
    let [pi, ci] = a.ints;
    let [pb, cb] = a.bools;
    let pv = &a.plant_vrs;
    let cv = &a.controller_vrs;
    if pv.len() != 6 && pv.len() != 8 {
        return Err("--plant-vrs needs 6 or 8 value references".into());
    }
    if cv.len() != 6 {
        return Err("--controller-vrs needs 6 value references".into());
    }
    let meas = match a.meas_vrs.as_deref() {
        None => None,
        Some(&[y, p1, p2]) => Some([y, p1, p2]),
        Some(_) => return Err("--plant-meas-vrs needs 3 value references".into()),
    };
    let h = a.step.ok_or(missing("--step"))?;
    let n = a.steps.ok_or(missing("--steps"))?;
    let s = Setup {
        plant: load(a.plant.ok_or(missing("--plant"))?, pr, pi, pb)?,
        controller: load(a.controller.ok_or(missing("--controller"))?, cr, ci, cb)?,
        plant_vrs: PlantVrs {
            u: pv[0],
            d: pv[1],
            y: pv[2],
            v: pv[3],
            p1: pv[4],
            p2: pv[5],
            meas,
        },
        controller_vrs: ControllerVrs {
            y_ref: cv[0],
            y: cv[1],
            v: cv[2],
            p1: cv[3],
            p2: cv[4],
            u: cv[5],
        },
        h,
        y_ref: a.y_ref.ok_or(missing("--y-ref"))?,
        d: a.d.ok_or(missing("--d"))?,
        stop_time: a.stop,
    };
    let stats = (pv.len() == 8).then(|| [pv[6], pv[7]]);
    Ok(Run {
        setup: s,
        stats_vrs: stats,
        n,
        record: a.record,
    })
}

/// Values per record row: y, v, P1, P2, u.
const COLUMNS: usize = 5;

/// Log messages of one side reported in the JSON header, at most.
const MAX_WARNINGS: usize = 100;

/// What one run produced.
struct Outcome {
    status: String,
    /// (side, status, category, message) of status Warning or worse.
    warnings: Vec<(&'static str, i32, String, String)>,
    /// The record (with `--record`), `COLUMNS` values per sample.
    record: Vec<f64>,
    samples: u64,
    metrics: Option<Metrics>,
    stats: [f64; 2],
    init_s: f64,
    loop_s: f64,
    /// CPU time of the loop (this thread) [s].
    loop_cpu_s: f64,
}

/// CPU time of the calling thread [s].
#[cfg(unix)]
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid clock id and a valid out pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// CPU time of the calling thread [s]: its kernel and user time, from
/// kernel32's GetThreadTimes (in units of 100 ns).
#[cfg(windows)]
fn thread_cpu_s() -> f64 {
    #[repr(C)]
    #[derive(Default)]
    struct FileTime {
        low: u32,
        high: u32,
    }
    unsafe extern "system" {
        fn GetCurrentThread() -> *mut std::ffi::c_void;
        fn GetThreadTimes(
            thread: *mut std::ffi::c_void,
            creation: *mut FileTime,
            exit: *mut FileTime,
            kernel: *mut FileTime,
            user: *mut FileTime,
        ) -> i32;
    }
    let [mut c, mut e, mut k, mut u] = Default::default();
    // SAFETY: takes no arguments; returns a pseudo-handle that needs no closing.
    let thread = unsafe { GetCurrentThread() };
    // SAFETY: that handle and four valid out pointers.
    let ok = unsafe { GetThreadTimes(thread, &mut c, &mut e, &mut k, &mut u) };
    let s = |t: &FileTime| ((t.high as u64) << 32 | t.low as u64) as f64 * 1e-7;
    if ok != 0 { s(&k) + s(&u) } else { f64::NAN }
}

/// The samples of a run: the metrics as it goes, and the record if kept.
struct Sink {
    metrics: Accumulator,
    record: Option<Vec<f64>>,
    h: f64,
    samples: u64,
}

impl Sink {
    /// The sample at t_k (k = the samples so far); refuses a non-finite one.
    fn push(&mut self, x: [f64; COLUMNS]) -> Result<(), String> {
        if !x.iter().all(|v| v.is_finite()) {
            let names = ["y", "v", "P1", "P2", "u"];
            let bad: Vec<&str> = (0..COLUMNS)
                .filter(|&i| !x[i].is_finite())
                .map(|i| names[i])
                .collect();
            let t = self.samples as f64 * self.h;
            return Err(format!("non-finite {bad:?} at t = {t} s"));
        }
        let [y, v, p1, p2, u] = x;
        self.metrics.push(y, v, p1, p2, u);
        if let Some(rec) = &mut self.record {
            rec.extend_from_slice(&x);
        }
        self.samples += 1;
        Ok(())
    }
}

/// Runs `n` steps, taking y, v, P1, P2 and u at every communication point.
fn run(r: &Run) -> Outcome {
    let (s, n) = (&r.setup, r.n);
    let t0 = Instant::now();
    let mut out = Outcome {
        status: "ok".into(),
        warnings: Vec::new(),
        record: Vec::new(),
        samples: 0,
        metrics: None,
        stats: [f64::NAN; 2],
        init_s: 0.0,
        loop_s: 0.0,
        loop_cpu_s: 0.0,
    };
    let mut lp = match ClosedLoop::new(s, "cosim-loop") {
        Ok(lp) => lp,
        Err(e) => {
            out.status = format!("initialization: {e}");
            return out;
        }
    };
    out.init_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let cpu1 = thread_cpu_s();
    let mut sink = Sink {
        metrics: Accumulator::new(s.h, n, s.y_ref, s.d),
        record: r
            .record
            .then(|| Vec::with_capacity(COLUMNS * (n as usize + 1))),
        h: s.h,
        samples: 0,
    };
    let result = (|| -> Result<(), String> {
        for _ in 0..n {
            let x = lp.step()?;
            sink.push([x.y, x.v, x.p1, x.p2, x.u])?;
        }
        // The point t_N: the plant's outputs, and the controller's exchange
        // (as the Python runner does for its last record row).
        let (pv, cv) = (s.plant_vrs, s.controller_vrs);
        let mut x = [0.0; 4];
        lp.plant
            .check(lp.plant.get_real(&[pv.y, pv.v, pv.p1, pv.p2], &mut x))
            .map_err(|e| format!("t = {}: plant fmi2GetReal: {e}", lp.time()))?;
        let inputs = lp
            .controller_inputs(x)
            .map_err(|e| format!("t = {}: {e}", lp.time()))?;
        let mut u = [0.0];
        let st = lp
            .controller
            .set_real(&[cv.y_ref, cv.y, cv.v, cv.p1, cv.p2], &inputs)
            | lp.controller.get_real(&[cv.u], &mut u);
        lp.controller
            .check(st)
            .map_err(|e| format!("t = {}: controller final exchange: {e}", lp.time()))?;
        sink.push([x[0], x[1], x[2], x[3], u[0]])?;
        if let Some(vrs) = r.stats_vrs {
            let mut counts = [0; 2];
            let st = lp.plant.get_integer(&vrs, &mut counts);
            lp.plant
                .check(st)
                .map_err(|e| format!("plant fmi2GetInteger(n_steps, n_rhs): {e}"))?;
            out.stats = counts.map(f64::from);
        }
        Ok(())
    })();
    out.loop_s = t1.elapsed().as_secs_f64();
    out.loop_cpu_s = thread_cpu_s() - cpu1;
    for (side, inst) in [("plant", &lp.plant), ("controller", &lp.controller)] {
        if let Ok(m) = inst.messages.lock() {
            out.warnings.extend(
                m.iter()
                    .filter(|(st, _, _)| *st >= 1)
                    .take(MAX_WARNINGS)
                    .map(|(st, c, t)| (side, *st, c.clone(), t.clone())),
            );
        }
    }
    match result {
        Ok(()) => {
            out.samples = sink.samples;
            out.metrics = Some(sink.metrics.finish());
            out.record = sink.record.unwrap_or_default();
        }
        Err(e) => out.status = e,
    }
    out
}

/// `s` as a JSON string literal.
fn json_str(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            '\r' => o.push_str("\\r"),
            '\t' => o.push_str("\\t"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\u{:04x}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// `x` as a JSON number (shortest round-trip form), or null if not finite.
fn json_num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "null".into()
    }
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let r = match parse(&argv).and_then(setup) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("cosim-loop: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let out = run(&r);
    let samples = out.samples;
    let metrics: Vec<String> = out
        .metrics
        .iter()
        .flat_map(Metrics::named)
        .map(|(k, v)| format!("{}: {}", json_str(k), json_num(v)))
        .collect();
    let warnings: Vec<String> = out
        .warnings
        .iter()
        .map(|(side, st, c, t)| {
            format!(
                "[{}, {st}, {}, {}]",
                json_str(side),
                json_str(c),
                json_str(t)
            )
        })
        .collect();
    let header = format!(
        "{{\"status\": {}, \"samples\": {samples}, \"columns\": [\"y\", \"v\", \"P1\", \"P2\", \"u\"], \
         \"plant_steps\": {}, \"plant_rhs\": {}, \"init_s\": {}, \"loop_s\": {}, \"loop_cpu_s\": {}, \"metrics\": {{{}}}, \"warnings\": [{}]}}\n",
        json_str(&out.status),
        json_num(out.stats[0]),
        json_num(out.stats[1]),
        json_num(out.init_s),
        json_num(out.loop_s),
        json_num(out.loop_cpu_s),
        metrics.join(", "),
        warnings.join(", "),
    );
    let mut bytes = Vec::with_capacity(header.len() + 8 * out.record.len());
    bytes.extend_from_slice(header.as_bytes());
    for x in &out.record {
        bytes.extend_from_slice(&x.to_le_bytes());
    }
    let mut stdout = std::io::stdout().lock();
    if stdout
        .write_all(&bytes)
        .and_then(|_| stdout.flush())
        .is_err()
    {
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}
