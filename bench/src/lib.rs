//! The benchmarks: the cases, the loops through the C ABI and in
//! process, and the harness. The binary `fmu-bench` runs them and prints
//! Markdown; `scripts/bench.sh` writes `results/bench.md`.
//!
//! Every loop comes in two versions doing the same numerical work: through the
//! FMUs' C ABI (dlopen of the release cdylibs, via `fmi-host`) and in process
//! on the Rust models (`Plant`, `Controller`) without FMI. Both return their
//! final state so the caller can check they agree bit for bit.

pub mod c_dopri5;
pub mod c_rk4;
pub mod harness;
pub mod libm_cmp;
pub mod reference;

use fmi_host::{Instance, Library};
use fmi_layer::{Model, NoLog};
use fmu_controller::{Controller, Discretization, Feedback, Law, Switching};
use fmu_plant::physics::{P1, P2, V, Y};
use fmu_plant::{P_START_DEFAULT, Params, Plant, SolverSettings, State};
use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

/// The true spring of the open-loop reference case and of the closed loop [N/m].
pub const KL_TRUE: f64 = 150_000.0;
/// The constant velocity perturbation d [m/s].
pub const D: f64 = 0.1;
/// Scenario 5: y_ref [m], λ [1/s], u_max [A], the controller's nominal kl.
pub const Y_REF: f64 = 0.2;
pub const LAMBDA: f64 = 90.0;
pub const U_MAX: f64 = 0.02;
pub const KL_NOMINAL: f64 = 125_000.0;

/// u(t) = 0.02·sin(2π·5·t) [A] of the doStep benchmark.
#[inline]
pub fn u_sine(t: f64) -> f64 {
    0.02 * (2.0 * std::f64::consts::PI * 5.0 * t).sin()
}

/// The plant's value reference of `name`, from its variable table.
pub fn vr_plant(name: &str) -> u32 {
    fmu_plant::INFO
        .vr(name)
        .unwrap_or_else(|| panic!("plant has no {name}"))
}

/// The controller's value reference of `name`, from its variable table.
pub fn vr_ctrl(name: &str) -> u32 {
    fmu_controller::INFO
        .vr(name)
        .unwrap_or_else(|| panic!("controller has no {name}"))
}

/// The nominal plant with the true spring kl = 150000 N/m.
pub fn plant_params() -> Params {
    Params {
        kl: KL_TRUE,
        ..Params::NOMINAL
    }
}

/// The default start: P1 = P2 = (Ps + Pr)/2, v = y = 0.
pub fn plant_x0() -> State {
    State::new(P_START_DEFAULT, P_START_DEFAULT, 0.0, 0.0)
}

/// The in-process plant of the open-loop case and of scenario 5.
pub fn plant_inproc(settings: SolverSettings) -> Plant {
    let mut p = Plant::new(plant_params(), plant_x0(), settings).expect("plant parameters");
    p.set_inputs(0.0, D, 0.0);
    p
}

/// The in-process controller of scenario 5 (ISMC_realizable, λ = 90, sign,
/// full state, explicit as in the paper's runs), initialized.
pub fn controller_inproc() -> Controller {
    controller_inproc_with(Discretization::Explicit)
}

/// [`controller_inproc`] with the discretization `disc`.
pub fn controller_inproc_with(disc: Discretization) -> Controller {
    let mut c = Controller::new();
    c.set_discretization(disc);
    c.set_law(Law::IsmcRealizable);
    c.set_switching(Switching::Sign);
    c.set_feedback(Feedback::FullState);
    c.params.lambda = LAMBDA;
    c.params.u_max = U_MAX;
    c.params.design.kl = KL_NOMINAL;
    c.inputs.y_ref = Y_REF;
    c.initialize(&mut NoLog).expect("controller parameters");
    c
}

/// The two release cdylibs, loaded once.
pub struct Binaries {
    pub plant: Arc<Library>,
    pub controller: Arc<Library>,
}

impl Binaries {
    /// `target/x86_64-unknown-linux-gnu/release/libhydraulic_servo.so` and `libintegral_smc.so`, or
    /// the two files in `$FMU_BENCH_LIB_DIR` if set (e.g. a build with
    /// debug symbols for a profiler).
    pub fn load() -> Result<Binaries, String> {
        let path = |name: &str| match std::env::var_os("FMU_BENCH_LIB_DIR") {
            Some(dir) => std::path::PathBuf::from(dir).join(name),
            None => fmi_host::workspace_binary(name),
        };
        Ok(Binaries {
            plant: Library::load(&path("libhydraulic_servo.so"))?,
            controller: Library::load(&path("libintegral_smc.so"))?,
        })
    }
}

/// A plant instance through the C ABI, initialized as the open-loop case.
pub fn plant_fmi(lib: &Arc<Library>, stop: f64) -> Result<Instance, String> {
    plant_fmi_with(lib, stop, &[])
}

/// [`plant_fmi`] with further Real parameters set during initialization.
pub fn plant_fmi_with(
    lib: &Arc<Library>,
    stop: f64,
    extra: &[(u32, f64)],
) -> Result<Instance, String> {
    let inst = Instance::new(lib, "plant", &fmi_layer::guid(&fmu_plant::INFO), false)?;
    let mut reals = vec![
        (vr_plant("kl"), KL_TRUE),
        (vr_plant("d"), D),
        (vr_plant("y_start"), 0.0),
        (vr_plant("v_start"), 0.0),
        (vr_plant("P1_start"), P_START_DEFAULT),
        (vr_plant("P2_start"), P_START_DEFAULT),
    ];
    reals.extend_from_slice(extra);
    inst.init(Some(stop), &reals, &[])?;
    Ok(inst)
}

/// A controller instance through the C ABI, initialized as scenario 5
/// (explicit, as in the paper's runs).
pub fn controller_fmi(lib: &Arc<Library>, stop: f64) -> Result<Instance, String> {
    controller_fmi_with(lib, stop, Discretization::Explicit)
}

/// [`controller_fmi`] with the discretization `disc`.
pub fn controller_fmi_with(
    lib: &Arc<Library>,
    stop: f64,
    disc: Discretization,
) -> Result<Instance, String> {
    let inst = Instance::new(
        lib,
        "controller",
        &fmi_layer::guid(&fmu_controller::INFO),
        false,
    )?;
    inst.init(
        Some(stop),
        &[
            (vr_ctrl("u_max"), U_MAX),
            (vr_ctrl("kl"), KL_NOMINAL),
            (vr_ctrl("lambda"), LAMBDA),
            (vr_ctrl("y_ref"), Y_REF),
        ],
        &[
            (vr_ctrl("feedback"), Feedback::FullState as i32),
            (vr_ctrl("law"), Law::IsmcRealizable as i32),
            (vr_ctrl("switching"), Switching::Sign as i32),
            (vr_ctrl("discretization"), disc as i32),
        ],
    )?;
    Ok(inst)
}

fn plant_state_fmi(inst: &Instance) -> Result<[f64; 4], String> {
    let vr = [vr_plant("P1"), vr_plant("P2"), vr_plant("v"), vr_plant("y")];
    let mut x = [0.0; 4];
    match inst.get_real(&vr, &mut x) {
        0 => Ok(x),
        s => Err(format!("fmi2GetReal: status {s}: {}", inst.last_message())),
    }
}

fn state_array(x: &State) -> [f64; 4] {
    [x[P1], x[P2], x[V], x[Y]]
}

/// One open-loop run: the timed loop and where it ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpenLoop {
    /// Wall time of the loop [s].
    pub secs: f64,
    /// [P1, P2, v, y] at the end.
    pub x: [f64; 4],
    /// Accepted internal steps.
    pub steps: u64,
    /// Rejected trials (0 through the C ABI: not an output).
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs: u64,
}

impl OpenLoop {
    /// The result of an in-process run that took `secs`, ending at `p`.
    fn of(secs: f64, p: &Plant) -> OpenLoop {
        let s = p.stats();
        OpenLoop {
            secs,
            x: state_array(&p.state()),
            steps: s.accepted,
            rejected: s.rejected,
            rhs: s.rhs,
        }
    }
}

/// `n` communication steps of `h` through the C ABI: per step
/// fmi2SetReal(u), fmi2DoStep(t, h), fmi2GetReal(y), u = 0.02·sin(2π·5·t).
pub fn open_loop_fmi(lib: &Arc<Library>, h: f64, n: usize) -> Result<OpenLoop, String> {
    let inst = plant_fmi(lib, n as f64 * h)?;
    let f = *inst.fns();
    let c = inst.c;
    let (vu, vy) = (vr_plant("u"), vr_plant("y"));
    let mut y = 0.0;
    let mut status = 0;
    let t0 = Instant::now();
    for k in 0..n {
        let t = k as f64 * h;
        let u = u_sine(t);
        // SAFETY: a live instance; arrays of length 1.
        status |= unsafe { (f.fmi2SetReal)(c, &vu, 1, &u) };
        // SAFETY: a live instance; arrays of length 1.
        status |= unsafe { (f.fmi2DoStep)(c, t, h, 1) };
        // SAFETY: a live instance; arrays of length 1.
        status |= unsafe { (f.fmi2GetReal)(c, &vy, 1, &mut y) };
        black_box(y);
    }
    let secs = t0.elapsed().as_secs_f64();
    if status > 1 {
        return Err(format!("status {status}: {}", inst.last_message()));
    }
    let mut counts = [0; 2];
    inst.get_integer(&[vr_plant("n_steps"), vr_plant("n_rhs")], &mut counts);
    Ok(OpenLoop {
        secs,
        x: plant_state_fmi(&inst)?,
        steps: counts[0] as u64,
        rejected: 0,
        rhs: counts[1] as u64,
    })
}

/// The same loop on `Plant` in process (`Plant::set_inputs`, `Plant::advance`,
/// `Plant::state`), no FMI.
pub fn open_loop_inproc(h: f64, n: usize) -> Result<OpenLoop, String> {
    let mut p = plant_inproc(SolverSettings::DEFAULT);
    let t0 = Instant::now();
    for k in 0..n {
        let t = k as f64 * h;
        let u = u_sine(t);
        p.set_inputs(u, D, 0.0);
        p.advance(t, h).map_err(|e| e.message)?;
        black_box(p.state()[Y]);
    }
    Ok(OpenLoop::of(t0.elapsed().as_secs_f64(), &p))
}

/// The work–precision case (the open-loop reference run) in process: u held on the 1 ms grid,
/// one communication step per 1 ms, to t = 1 s, with `settings`.
pub fn open_loop_reference(settings: SolverSettings) -> Result<OpenLoop, String> {
    let mut p = plant_inproc(settings);
    let h = 1e-3;
    let t0 = Instant::now();
    for k in 0..1000 {
        p.set_inputs(reference::u_open_loop(k), D, 0.0);
        p.advance(k as f64 * h, h).map_err(|e| e.message)?;
    }
    Ok(OpenLoop::of(t0.elapsed().as_secs_f64(), &p))
}

/// Columns of the closed loop's record, as in the fmpy runner's buffer.
pub const ROW: [&str; 11] = [
    "y_ref", "y", "v", "P1", "P2", "E", "u", "sigma", "y_hat", "v_hat", "E_hat",
];

/// One closed-loop run of scenario 5.
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    /// Wall time of the 300 000-step loop [s].
    pub loop_secs: f64,
    /// Wall time including instantiation and initialization [s].
    pub total_secs: f64,
    /// The last recorded row (t = 3 s).
    pub last: [f64; 11],
    /// Sum of y over all rows (a cheap fingerprint of the trajectory).
    pub y_sum: f64,
}

/// Scenario 5 through the C ABI of both FMUs, exactly the fmpy runner's
/// Gauss–Seidel master: per step controller fmi2SetReal(y_ref, y, v, P1, P2),
/// fmi2GetReal(u, sigma, y_hat, v_hat, E_hat), record the row, plant
/// fmi2SetReal(u), plant fmi2DoStep, controller fmi2DoStep, plant
/// fmi2GetReal(y, v, P1, P2, F_hyd).
pub fn closed_loop_fmi(bin: &Binaries, h: f64, n: usize) -> Result<ClosedLoop, String> {
    closed_loop_fmi_with(bin, h, n, Discretization::Explicit)
}

/// [`closed_loop_fmi`] with the controller's discretization `disc`.
pub fn closed_loop_fmi_with(
    bin: &Binaries,
    h: f64,
    n: usize,
    disc: Discretization,
) -> Result<ClosedLoop, String> {
    let t_start = Instant::now();
    let stop = n as f64 * h;
    let plant = plant_fmi(&bin.plant, stop)?;
    let ctrl = controller_fmi_with(&bin.controller, stop, disc)?;
    let (pf, cf) = (*plant.fns(), *ctrl.fns());
    let (pc, cc) = (plant.c, ctrl.c);
    let c_in: [u32; 5] = ["y_ref", "y", "v", "P1", "P2"].map(vr_ctrl);
    let c_out: [u32; 5] = ["u", "sigma", "y_hat", "v_hat", "E_hat"].map(vr_ctrl);
    let p_out: [u32; 5] = ["y", "v", "P1", "P2", "F_hyd"].map(vr_plant);
    let p_u = vr_plant("u");
    // Written (not zero-mapped) before the clock starts, so the first touch of
    // each fresh page is not timed inside the loop.
    let mut rec = vec![[f64::NAN; 11]; n + 1];
    let mut row = [0.0f64; 11];
    row[0] = Y_REF;
    let mut status;
    // SAFETY: live instances; every array has the length passed.
    unsafe {
        status = (pf.fmi2GetReal)(pc, p_out.as_ptr(), 5, row[1..6].as_mut_ptr());
    }
    let t_loop = Instant::now();
    for (k, r) in rec.iter_mut().take(n).enumerate() {
        let t = k as f64 * h;
        // SAFETY: live instances; every array has the length passed.
        status |= unsafe { (cf.fmi2SetReal)(cc, c_in.as_ptr(), 5, row[0..5].as_ptr()) };
        // SAFETY: live instances; every array has the length passed.
        status |= unsafe { (cf.fmi2GetReal)(cc, c_out.as_ptr(), 5, row[6..11].as_mut_ptr()) };
        *r = row;
        // SAFETY: live instances; every array has the length passed.
        status |= unsafe { (pf.fmi2SetReal)(pc, &p_u, 1, &row[6]) };
        // SAFETY: live instances; every array has the length passed.
        status |= unsafe { (pf.fmi2DoStep)(pc, t, h, 1) };
        // SAFETY: live instances; every array has the length passed.
        status |= unsafe { (cf.fmi2DoStep)(cc, t, h, 1) };
        // SAFETY: live instances; every array has the length passed.
        status |= unsafe { (pf.fmi2GetReal)(pc, p_out.as_ptr(), 5, row[1..6].as_mut_ptr()) };
    }
    // SAFETY: live instances; every array has the length passed.
    status |= unsafe { (cf.fmi2SetReal)(cc, c_in.as_ptr(), 5, row[0..5].as_ptr()) };
    // SAFETY: live instances; every array has the length passed.
    status |= unsafe { (cf.fmi2GetReal)(cc, c_out.as_ptr(), 5, row[6..11].as_mut_ptr()) };
    rec[n] = row;
    let loop_secs = t_loop.elapsed().as_secs_f64();
    if status > 1 {
        return Err(format!(
            "status {status}: plant '{}', controller '{}'",
            plant.last_message(),
            ctrl.last_message()
        ));
    }
    drop((plant, ctrl));
    let total_secs = t_start.elapsed().as_secs_f64();
    Ok(ClosedLoop {
        loop_secs,
        total_secs,
        last: row,
        y_sum: rec.iter().map(|r| r[1]).sum(),
    })
}

/// Scenario 5 in process on `Plant` and `Controller`, the same master and
/// the same recorded row, no FMI.
pub fn closed_loop_inproc(h: f64, n: usize) -> Result<ClosedLoop, String> {
    closed_loop_inproc_rec(h, n).map(|(c, _)| c)
}

/// [`closed_loop_inproc`], also returning the record (rows of [`ROW`] at
/// t_k = k·h, k = 0..=n): the realistic arguments of the RHS and controller
/// benchmarks.
pub fn closed_loop_inproc_rec(h: f64, n: usize) -> Result<(ClosedLoop, Vec<[f64; 11]>), String> {
    closed_loop_inproc_rec_with(h, n, Discretization::Explicit)
}

/// [`closed_loop_inproc_rec`] with the controller's discretization `disc`.
pub fn closed_loop_inproc_rec_with(
    h: f64,
    n: usize,
    disc: Discretization,
) -> Result<(ClosedLoop, Vec<[f64; 11]>), String> {
    let t_start = Instant::now();
    let mut plant = plant_inproc(SolverSettings::DEFAULT);
    let mut ctrl = controller_inproc_with(disc);
    // Written (not zero-mapped) before the clock starts, so the first touch of
    // each fresh page is not timed inside the loop.
    let mut rec = vec![[f64::NAN; 11]; n + 1];
    let x = plant.state();
    let mut row = [0.0f64; 11];
    row[0] = Y_REF;
    row[1..6].copy_from_slice(&[x[Y], x[V], x[P1], x[P2], plant.f_hyd()]);
    let outputs = |c: &mut Controller, row: &mut [f64; 11]| {
        c.set_inputs(row[0], row[1], row[2], row[3], row[4]);
        row[6..11].copy_from_slice(&[c.output_u(), c.sigma(), c.y_hat(), c.v_hat(), c.e_hat()]);
    };
    let t_loop = Instant::now();
    for (k, r) in rec.iter_mut().take(n).enumerate() {
        let t = k as f64 * h;
        outputs(&mut ctrl, &mut row);
        *r = row;
        plant.set_inputs(row[6], D, 0.0);
        plant.advance(t, h).map_err(|e| e.message)?;
        ctrl.do_step(t, h, &mut NoLog).map_err(|e| e.message)?;
        let x = plant.state();
        row[1..6].copy_from_slice(&[x[Y], x[V], x[P1], x[P2], plant.f_hyd()]);
    }
    outputs(&mut ctrl, &mut row);
    rec[n] = row;
    let loop_secs = t_loop.elapsed().as_secs_f64();
    let total_secs = t_start.elapsed().as_secs_f64();
    let y_sum = rec.iter().map(|r| r[1]).sum();
    Ok((
        ClosedLoop {
            loop_secs,
            total_secs,
            last: row,
            y_sum,
        },
        rec,
    ))
}

/// Step-response figures of one closed loop, defined as in `cosim/metrics.py`.
#[derive(Debug, Clone, Copy)]
pub struct Response {
    /// Last time |y − y_ref| > 5 % of y_ref [s].
    pub ts5: f64,
    /// (max y − y_ref)/y_ref.
    pub overshoot: f64,
    /// (y_ref − mean y over the last 0.5 s)/y_ref.
    pub sse: f64,
    /// Standard deviation of u over the last second [A].
    pub u_std: f64,
    /// Smallest and largest chamber pressure after 50 ms [Pa].
    pub p_range: (f64, f64),
}

/// Scenario 5's plant (true kl, d = 0.1 m/s) in process, closed over 3 s at
/// step `h` with a controller configured by `setup` (then initialized), the
/// same master as [`closed_loop_inproc`].
pub fn response_inproc(h: f64, setup: impl FnOnce(&mut Controller)) -> Result<Response, String> {
    let mut c = Controller::new();
    c.inputs.y_ref = Y_REF;
    c.params.u_max = U_MAX;
    c.params.design.kl = KL_NOMINAL;
    setup(&mut c);
    c.initialize(&mut NoLog)?;
    let mut plant = plant_inproc(SolverSettings::DEFAULT);
    let n = (3.0 / h).round() as usize;
    let mut rows = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 * h;
        let x = plant.state();
        c.set_inputs(Y_REF, x[Y], x[V], x[P1], x[P2]);
        let u = c.output_u();
        rows.push((t, x[Y], u, x[P1].min(x[P2]), x[P1].max(x[P2])));
        if k == n {
            break;
        }
        plant.set_inputs(u, D, 0.0);
        plant.advance(t, h).map_err(|e| e.message)?;
        c.do_step(t, h, &mut NoLog).map_err(|e| e.message)?;
    }
    let t_end = n as f64 * h;
    let ts5 = rows
        .iter()
        .rev()
        .find(|r| (r.1 - Y_REF).abs() > 0.05 * Y_REF)
        .map_or(0.0, |r| r.0);
    let overshoot = rows.iter().map(|r| r.1).fold(f64::MIN, f64::max) / Y_REF - 1.0;
    let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
    let tail = |w: f64| rows.iter().filter(move |r| r.0 >= t_end - w - 1e-12);
    let sse = (Y_REF - mean(tail(0.5).map(|r| r.1).collect())) / Y_REF;
    let us: Vec<f64> = tail(1.0).map(|r| r.2).collect();
    let um = mean(us.clone());
    let u_std = mean(us.iter().map(|u| (u - um).powi(2)).collect()).sqrt();
    let after = rows.iter().filter(|r| r.0 >= 0.05);
    let p_range = after.fold((f64::MAX, f64::MIN), |(lo, hi), r| {
        (lo.min(r.3), hi.max(r.4))
    });
    Ok(Response {
        ts5,
        overshoot,
        sse,
        u_std,
        p_range,
    })
}
