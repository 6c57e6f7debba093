//! The FMI model: [`Plant`] implements [`fmi_layer::Model`] over the
//! physics of [`crate::physics`] and the integrator of [`crate::solver`].

use crate::physics::{
    Beyond, D, F_LOAD, Held, Jacobian, Orifice, P_ATM, P1, P2, Params, State, U, V, Y,
};
use crate::solver::{Dopri5, Failure, Stats};
use crate::trim::trim;
use crate::valve::{self, SPOOL, SPOOL_RATE, Sensor, State6, Valve};
use fmi_layer::decl::{derivative, input, output, parameter};
use fmi_layer::fmt::{exact, exact_of, quantity as q, time as tm};
use fmi_layer::memo::{MemoRef, Tracked};
use fmi_layer::units;
use fmi_layer::{
    Access, DefaultExperiment, EnumType, Log, Model, ModelInfo, NoLog, Reader, StepError, Unit,
    Variable, Writer, field,
};
use std::cell::Cell;

/// Tolerances of the internal integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance, relative to the nominal values (Ps for pressures,
    /// 1 m/s for v, 1 m for y).
    pub atol: f64,
    /// Largest internal step [s].
    pub max_step: f64,
}

impl SolverSettings {
    /// The defaults: tuned so that the result at 1 s of the open-loop
    /// reference run agrees across communication steps 1e-5…1e-3 s and with a
    /// fixed-step reference to < 1e-6 (y) and < 1e-5 (P1, P2) relative.
    pub const DEFAULT: SolverSettings = SolverSettings {
        rtol: 1e-8,
        atol: 1e-8,
        max_step: 1e-3,
    };
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings::DEFAULT
    }
}

/// Default initial pressure: where the valve leakage alone settles a chamber,
/// (Ps + Pr)/2 for the nominal Ps, Pr.
pub const P_START_DEFAULT: f64 = (300e5 + 1e5) / 2.0;

/// The hydraulic servo plant as an FMI 2.0 Co-Simulation model.
#[derive(Debug, Clone)]
pub struct Plant {
    /// Tracked, so that the Jacobian's cache keys on its generation.
    params: Tracked<Params>,
    /// The raw `orifice` enumeration value (validated in `initialize`).
    orifice_code: i32,
    /// Initial state `[P1, P2, v, y]`.
    x_start: State,
    settings: SolverSettings,
    u: f64,
    d: f64,
    f_load: f64,
    x: State,
    solver: Dopri5<4>,
    initialized: bool,
    /// Whether a chamber pressure was below 0 Pa (absolute) after the last
    /// step; a new excursion is warned about once.
    cavitating: bool,
    /// Excursions below 0 Pa since initialization (output `n_cavitation_events`).
    n_cavitation: i32,
    /// The master's fmi2SetupExperiment tolerance, if it gave one.
    master_tol: Option<f64>,
    /// The raw `init` enumeration value (1 = given, 2 = equilibrium).
    init_code: i32,
    /// The holding current of the still start [A] (0 with `init = given`).
    u_trim: f64,
    /// Whether the rod was beyond an end stop after the last step (contact
    /// begins and ends are logged).
    at_stop: bool,
    /// Model Exchange: the master's time (fmi2SetTime), for log messages.
    t: f64,
    /// The servo valve's spool (static by default: the paper's valve).
    valve: Valve,
    /// The position and pressure sensors (exact by default).
    sensor: Sensor,
    /// The spool state `[x_v, w_v]` (constant with a static valve).
    spool: [f64; 2],
    /// The integrator of the extended state, used with a dynamic valve.
    solver6: Dopri5<6>,
    /// Index of the current sample of the sensors' noise: the communication
    /// points since initialization (in Model Exchange, the completed
    /// integrator steps).
    sample: u64,
    /// The extended Jacobian at the last point it was asked for: a master
    /// reads a full Jacobian with one fmi2GetDirectionalDerivative per
    /// seed, all at one point.
    jacobian_memo: MemoRef<JacobianKey, valve::Jacobian6>,
}

/// What [`Plant::jacobian6`] depends on: the parameters' generation, and the
/// bits of the valve's parameters, the state `[P1, P2, v, y]`, the spool
/// `[x_v, w_v]` and the inputs `u, d, F_load`.
type JacobianKey = (u64, [u64; 12]);

/// [`Params::rhs`] out of line for the stages beyond an end stop, and
/// those [`Held`] does not serve: `None` outside the stroke.
#[cold]
#[inline(never)]
fn beyond_stop((p, u, d, f_load): (&Params, f64, f64, f64), x: State) -> Option<State> {
    if p.in_stroke(x[Y]) {
        Some(p.rhs(&x, u, d, f_load))
    } else {
        None
    }
}

/// `init`: 1 = the given start values, 2 = the equilibrium at `y_start`.
pub const INIT_GIVEN: i32 = 1;
/// See [`INIT_GIVEN`].
pub const INIT_EQUILIBRIUM: i32 = 2;

/// The tightest relative tolerance a master's tolerance can ask for.
pub const MIN_MASTER_RTOL: f64 = 1e-13;

const SAVE_MAGIC: u32 = 0x4853_5035; // "HSP5": with the spool and the noise counter

/// The most internal steps one communication step may need (h/max_step).
const MAX_INTERNAL_STEPS: f64 = 1e9;

fn nominal_scale(p: &Params) -> State {
    State::new(p.Ps, p.Ps, 1.0, 1.0)
}

/// The nominal values of the extended state: those of [`nominal_scale`],
/// the rated current for the spool and `u_rated·ω_v` for its rate.
fn nominal_scale6(p: &Params, v: &Valve) -> State6 {
    let r = v.u_rated.abs();
    State6::new(p.Ps, p.Ps, 1.0, 1.0, r, r * v.omega().max(1.0))
}

impl Plant {
    /// A plant with the given parameters, initial state and solver settings,
    /// validated and initialized, ready to step (the in-process API: no FMI).
    pub fn new(params: Params, x0: State, settings: SolverSettings) -> Result<Plant, String> {
        let mut p = Plant::blank();
        *p.params = params;
        p.orifice_code = params.orifice.code();
        p.x_start = x0;
        p.settings = settings;
        p.initialize(&mut NoLog)?;
        Ok(p)
    }

    /// The nominal plant at the default initial state.
    pub fn nominal() -> Plant {
        let mut p = Plant::blank();
        *p.params = Params::NOMINAL;
        p.orifice_code = Params::NOMINAL.orifice.code();
        p.x_start = State::new(P_START_DEFAULT, P_START_DEFAULT, 0.0, 0.0);
        p.settings = SolverSettings::DEFAULT;
        p.valve = Valve::DEFAULT;
        p.sensor = Sensor::EXACT;
        p.x = p.x_start;
        p.reset_solver();
        p.initialized = true;
        p
    }

    fn reset_solver(&mut self) {
        let (rtol, atol) = self.effective_tolerances();
        let s = self.settings;
        self.solver = Dopri5::new(rtol, atol, s.max_step, nominal_scale(&self.params));
        self.solver6 = Dopri5::new(
            rtol,
            atol,
            s.max_step,
            nominal_scale6(&self.params, &self.valve),
        );
    }

    /// The tolerances `(rtol, atol)` the integrator uses: the parameters,
    /// each tightened to the master's fmi2SetupExperiment tolerance when that
    /// is smaller (never below [`MIN_MASTER_RTOL`]). Both are relative (atol
    /// to each state's nominal value), so one tolerance applies to both. A
    /// master cannot loosen them.
    pub fn effective_tolerances(&self) -> (f64, f64) {
        let s = self.settings;
        match self.master_tol {
            Some(t) => {
                let t = t.max(MIN_MASTER_RTOL);
                (s.rtol.min(t), s.atol.min(t))
            }
            None => (s.rtol, s.atol),
        }
    }

    /// The state `[P1, P2, v, y]`.
    pub fn state(&self) -> State {
        self.x
    }

    /// Overwrites the state (the step guess is kept; the FSAL derivative is
    /// dropped).
    pub fn set_state(&mut self, x: State) {
        self.x = x;
        self.invalidate();
    }

    /// Marks both integrators' stored derivatives stale and their states
    /// untested.
    fn invalidate(&mut self) {
        self.solver.invalidate();
        self.solver6.invalidate();
    }

    /// Marks both integrators' stored derivatives stale (an input changed).
    fn inputs_changed(&mut self) {
        self.solver.inputs_changed();
        self.solver6.inputs_changed();
    }

    /// The spool state `[x_v, w_v]` ([A], [A/s]).
    pub fn spool(&self) -> [f64; 2] {
        self.spool
    }

    /// Overwrites the spool state (see [`Plant::set_state`]).
    pub fn set_spool(&mut self, spool: [f64; 2]) {
        self.spool = spool;
        self.invalidate();
    }

    /// The valve's spool parameters.
    pub fn valve(&self) -> &Valve {
        &self.valve
    }

    /// The sensors' parameters.
    pub fn sensor(&self) -> &Sensor {
        &self.sensor
    }

    /// Sets the spool (before initialization, as the FMI parameters).
    pub fn set_valve(&mut self, valve: Valve) {
        self.valve = valve;
        self.invalidate();
    }

    /// Sets the sensors (as the FMI parameters).
    pub fn set_sensor(&mut self, sensor: Sensor) {
        self.sensor = sensor;
    }

    /// The noise sample index: communication points since initialization.
    pub fn sample(&self) -> u64 {
        self.sample
    }

    /// The opening that enters (2)–(3): `u` with a static valve, else the
    /// spool's, clamped at the rated current.
    pub fn opening(&self) -> f64 {
        if self.valve.is_dynamic() {
            self.valve.opening(self.spool[0])
        } else {
            self.u
        }
    }

    /// The measured position at the current sample.
    pub fn y_meas(&self) -> f64 {
        self.sensor.y_meas(self.x[Y], self.sample)
    }

    /// The measured chamber pressures at the current sample.
    pub fn p_meas(&self) -> (f64, f64) {
        (
            self.sensor.p_meas(self.x[P1], 1, self.sample),
            self.sensor.p_meas(self.x[P2], 2, self.sample),
        )
    }

    /// The extended state `[P1, P2, v, y, x_v, w_v]`.
    pub fn state6(&self) -> State6 {
        valve::join(&self.x, self.spool)
    }

    /// The extended right-hand side at the current state and inputs.
    pub fn rhs6(&self) -> State6 {
        self.valve
            .rhs6(&self.params, &self.state6(), self.u, self.d, self.f_load)
    }

    /// The holding current of the still start [A]: the `u` that keeps the
    /// rod at `y_start` after `init = equilibrium`, 0 with `init = given`.
    pub fn u_trim(&self) -> f64 {
        self.u_trim
    }

    /// Selects the start: [`INIT_GIVEN`] or [`INIT_EQUILIBRIUM`] (checked at
    /// initialization).
    pub fn set_init(&mut self, code: i32) {
        self.init_code = code;
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The solver settings.
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    /// Sets the inputs `u` [A], `d` [m/s], `F_load` [N].
    pub fn set_inputs(&mut self, u: f64, d: f64, f_load: f64) {
        self.set_u(u);
        self.set_d(d);
        self.set_f_load(f_load);
    }

    /// The inputs `(u, d, F_load)`.
    pub fn inputs(&self) -> (f64, f64, f64) {
        (self.u, self.d, self.f_load)
    }

    fn set_u(&mut self, u: f64) {
        if u.to_bits() != self.u.to_bits() {
            self.u = u;
            self.inputs_changed();
        }
    }
    fn set_d(&mut self, d: f64) {
        if d.to_bits() != self.d.to_bits() {
            self.d = d;
            self.inputs_changed();
        }
    }
    fn set_f_load(&mut self, f: f64) {
        if f.to_bits() != self.f_load.to_bits() {
            self.f_load = f;
            self.inputs_changed();
        }
    }

    /// Cumulative solver statistics since initialization.
    pub fn stats(&self) -> Stats {
        if self.valve.is_dynamic() {
            self.solver6.stats
        } else {
            self.solver.stats
        }
    }

    /// The solver's current step-size guess [s].
    pub fn step_guess(&self) -> f64 {
        if self.valve.is_dynamic() {
            self.solver6.step_guess()
        } else {
            self.solver.step_guess()
        }
    }

    /// Flow into chamber 1 at the current state and opening [m³/s].
    pub fn q1(&self) -> f64 {
        self.params.q1(self.x[P1], self.opening())
    }

    /// Flow into chamber 2 at the current state and opening [m³/s].
    pub fn q2(&self) -> f64 {
        self.params.q2(self.x[P2], self.opening())
    }

    /// `S1·P1 − S2·P2` [N].
    pub fn f_hyd(&self) -> f64 {
        self.params.f_hyd(&self.x)
    }

    /// The right-hand side one stage of a Co-Simulation step evaluates with
    /// a static valve, at the parameters `p` and the inputs held over the
    /// step, prepared by `held` (`p.held(u, d, f_load)`): eqs. (1a)-(1d)
    /// inside the stroke, NaN outside (for benchmarks of its cost per call).
    #[inline(always)]
    pub fn stage_rhs_of(
        p: &Params,
        held: Option<&Held<'_>>,
        u: f64,
        d: f64,
        f_load: f64,
        x: &State,
    ) -> State {
        let r = match held {
            Some(h) if p.end_stops => h.rhs::<true>(x),
            Some(h) => h.rhs::<false>(x),
            None => Err(Beyond::Stop),
        };
        match r {
            Ok(f) => f,
            Err(Beyond::Stop) => {
                beyond_stop((p, u, d, f_load), *x).unwrap_or(State::repeat(f64::NAN))
            }
            Err(Beyond::Stroke) => State::repeat(f64::NAN),
        }
    }

    /// Advances from `t` to `t + h` without logging (in-process use).
    pub fn advance(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        self.do_step(t, h, &mut NoLog)
    }

    /// Checks every parameter rule; the message names the parameter, its
    /// value and the rule.
    fn check(&self) -> Result<Orifice, String> {
        let p = &self.params;
        let fail = |name: &str, v: f64, rule: &str| -> Result<Orifice, String> {
            Err(format!(
                "parameter {name} = {} violates the rule {rule}",
                exact_of(&INFO, name, v)
            ))
        };
        if let Some((name, v)) = INFO.non_finite_parameter(self) {
            return fail(name, v, "must be finite");
        }
        for (name, v) in [("B", p.B), ("S1", p.S1), ("S2", p.S2), ("V0", p.V0)] {
            if !(v > 0.0) {
                return fail(name, v, &format!("{name} > 0"));
            }
        }
        for (name, v) in [("m0", p.m0), ("m", p.m)] {
            if !(v >= 0.0) {
                return fail(name, v, &format!("{name} >= 0"));
            }
        }
        if !(p.m + p.m0 > 0.0) {
            return Err(format!(
                "parameters m = {}, m0 = {} violate the rule m + m0 > 0",
                exact(p.m, "kg"),
                exact(p.m0, "kg")
            ));
        }
        for (name, v) in [
            ("b", p.b),
            ("kl", p.kl),
            ("k", p.k),
            ("alpha", p.alpha),
            ("gamma", p.gamma),
        ] {
            if !(v >= 0.0) {
                return fail(name, v, &format!("{name} >= 0"));
            }
        }
        if !(p.Pr >= 0.0) {
            return fail("Pr", p.Pr, "Pr >= 0");
        }
        if !(p.Ps > p.Pr) {
            return Err(format!(
                "parameter Ps = {} violates the rule Ps > Pr (Pr = {})",
                exact(p.Ps, "Pa"),
                exact(p.Pr, "Pa")
            ));
        }
        let orifice = match Orifice::from_code(self.orifice_code) {
            Some(o) => o,
            None => {
                return Err(format!(
                    "parameter orifice = {} violates the rule orifice in {{1 (paper), 2 (two_way)}}",
                    self.orifice_code
                ));
            }
        };
        for (name, v) in [
            ("P1_start", self.x_start[P1]),
            ("P2_start", self.x_start[P2]),
        ] {
            if !(0.0..=2.0 * p.Ps).contains(&v) {
                return Err(format!(
                    "parameter {name} = {} violates the rule 0 <= {name} <= 2*Ps = {}",
                    exact(v, "Pa"),
                    q(2.0 * p.Ps, "Pa")
                ));
            }
        }
        let y0 = self.x_start[Y];
        let (lo, hi) = p.stroke();
        if !p.in_stroke(y0) {
            return Err(format!(
                "parameter y_start = {} violates the rule -V0/S1 < y_start < V0/S2 \
                 ({} < y_start < {}: both chamber volumes positive)",
                exact(y0, "m"),
                q(lo, "m"),
                q(hi, "m")
            ));
        }
        for (name, v) in [
            ("rtol", self.settings.rtol),
            ("atol", self.settings.atol),
            ("max_step", self.settings.max_step),
        ] {
            if !(v > 0.0) {
                return fail(name, v, &format!("{name} > 0"));
            }
        }
        if !(self.settings.rtol <= 0.1) {
            return fail("rtol", self.settings.rtol, "rtol <= 0.1");
        }
        if p.end_stops {
            if !(p.y_min < p.y_max) {
                return Err(format!(
                    "parameters y_min = {}, y_max = {} violate the rule y_min < y_max",
                    exact(p.y_min, "m"),
                    exact(p.y_max, "m")
                ));
            }
            if !(p.V0 + p.S1 * p.y_min > 0.0) {
                return fail(
                    "y_min",
                    p.y_min,
                    &format!(
                        "y_min > -V0/S1 = {} (a dead volume V0 + S1*y_min > 0 in chamber 1)",
                        q(lo, "m")
                    ),
                );
            }
            if !(p.V0 - p.S2 * p.y_max > 0.0) {
                return fail(
                    "y_max",
                    p.y_max,
                    &format!(
                        "y_max < V0/S2 = {} (a dead volume V0 - S2*y_max > 0 in chamber 2)",
                        q(hi, "m")
                    ),
                );
            }
            if !(p.k_stop > 0.0) {
                return fail("k_stop", p.k_stop, "k_stop > 0");
            }
            if !(p.d_stop >= 0.0) {
                return fail("d_stop", p.d_stop, "d_stop >= 0");
            }
            if !(p.y_min..=p.y_max).contains(&y0) {
                return Err(format!(
                    "parameter y_start = {} violates the rule y_min <= y_start <= y_max \
                     ({} <= y_start <= {}) of the end stops: the rod cannot start beyond \
                     an end stop, and no equilibrium exists there",
                    exact(y0, "m"),
                    q(p.y_min, "m"),
                    q(p.y_max, "m")
                ));
            }
        }
        if p.cavitation {
            if !(p.air_fraction >= 0.0 && p.air_fraction < 1.0) {
                return fail("air_fraction", p.air_fraction, "0 <= air_fraction < 1");
            }
            if !(p.n_poly >= 1.0) {
                return fail(
                    "n_poly",
                    p.n_poly,
                    "n_poly >= 1 (1 isothermal, 1.4 adiabatic air)",
                );
            }
            if !(p.P_dissolve > P_ATM) {
                return fail(
                    "P_dissolve",
                    p.P_dissolve,
                    &format!("P_dissolve > {} (atmospheric)", exact(P_ATM, "Pa")),
                );
            }
        }
        let v = &self.valve;
        if !(v.bandwidth >= 0.0) {
            return fail(
                "valve_bandwidth",
                v.bandwidth,
                "valve_bandwidth >= 0 (0 = static valve)",
            );
        }
        if v.is_dynamic() {
            if !(v.damping > 0.0) {
                return fail("valve_damping", v.damping, "valve_damping > 0");
            }
            if !(v.u_rated > 0.0) {
                return fail("u_rated", v.u_rated, "u_rated > 0");
            }
        }
        let sn = &self.sensor;
        for (name, x) in [
            ("y_resolution", sn.y_resolution),
            ("y_noise", sn.y_noise),
            ("P_noise", sn.P_noise),
        ] {
            if !(x >= 0.0) {
                return fail(name, x, &format!("{name} >= 0"));
            }
        }
        if !(self.init_code == INIT_GIVEN || self.init_code == INIT_EQUILIBRIUM) {
            return Err(format!(
                "parameter init = {} violates the rule init in {{1 (given), 2 (equilibrium)}}",
                self.init_code
            ));
        }
        Ok(orifice)
    }

    fn fail_message(&self, f: &Failure, left_stroke: bool) -> String {
        let p = &self.params;
        let y = self.x[Y];
        let (lo, hi) = p.stroke();
        let (v1, v2) = p.volumes(y);
        let t = f.t();
        let upper = v2 / p.S2 < v1 / p.S1;
        let bound = if upper {
            format!(
                "upper stroke end: V0 - S2*y > 0, i.e. y < V0/S2 = {}",
                q(hi, "m")
            )
        } else {
            format!(
                "lower stroke end: V0 + S1*y > 0, i.e. y > -V0/S1 = {}",
                q(lo, "m")
            )
        };
        // Within 1e-6 of V0 of a stroke end counts as reaching it.
        let at_end = v1.min(v2) < 1e-6 * p.V0;
        let what = match *f {
            Failure::Domain { .. } => "the rod leaves the stroke".to_string(),
            _ if left_stroke || at_end => "the rod leaves the stroke".to_string(),
            Failure::NonFinite { .. } => "the state becomes non-finite".to_string(),
            Failure::StepUnderflow { h, .. } => {
                format!("integrator step size underflow (h = {})", exact(h, "s"))
            }
            Failure::BadStart { .. } => {
                "the state or its derivative is non-finite or out of the stroke".to_string()
            }
            Failure::WorkLimit { trials, .. } => format!(
                "the integrator needed more than {trials} internal steps in one communication \
                 step (average step below 0.1 us: the inputs drive the plant far outside its \
                 operating range, u = {})",
                exact(self.u, "A")
            ),
        };
        let (at, kept) = (tm(t), exact(t, "s"));
        // The exact y: the message describes the state that is kept.
        let y = exact(y, "m");
        if left_stroke || at_end || matches!(f, Failure::Domain { .. }) {
            format!(
                "{what} after t = {at} (y = {y}, chamber volumes {}, {}): \
                 violates the {bound}; state kept at t = {kept}",
                q(v1, "m3"),
                q(v2, "m3")
            )
        } else {
            format!(
                "{what} after t = {at} (y = {y}, stroke {} < y < {}); state kept at t = {kept}",
                q(lo, "m"),
                q(hi, "m")
            )
        }
    }

    /// Model Exchange: the inputs must be finite and the rod inside the open
    /// stroke (both chamber volumes positive), as in Co-Simulation.
    fn me_check(&self, x: &State) -> Result<(), String> {
        if self.u.is_finite()
            && self.d.is_finite()
            && self.f_load.is_finite()
            && self.params.in_stroke(x[Y])
        {
            Ok(())
        } else {
            Err(self.me_check_error(x))
        }
    }

    /// Why [`Plant::me_check`] refused (out of line: the Model Exchange
    /// calls only branch to it).
    #[cold]
    #[inline(never)]
    fn me_check_error(&self, x: &State) -> String {
        for (name, v) in [("u", self.u), ("d", self.d), ("F_load", self.f_load)] {
            if !v.is_finite() {
                return format!("input {name} = {v} is not finite");
            }
        }
        let p = &self.params;
        let (lo, hi) = p.stroke();
        let (v1, v2) = p.volumes(x[Y]);
        format!(
            "the rod leaves the stroke at t = {:e} s (y = {:e} m, chamber volumes {v1:e}, \
             {v2:e} m3): violates -V0/S1 < y < V0/S2 ({lo:e} < y < {hi:e} m)",
            self.t, x[Y]
        )
    }

    /// The analytic Jacobian of eqs. (1a)–(1d) at the current state and
    /// inputs ([`Params::jacobian`]).
    pub fn jacobian(&self) -> Jacobian {
        self.params.jacobian(&self.x, self.u, self.d, self.f_load)
    }

    /// The extended Jacobian ([`Valve::jacobian6`]) at the current state
    /// and inputs.
    pub fn jacobian6(&self) -> valve::Jacobian6 {
        self.valve
            .jacobian6(&self.params, &self.state6(), self.u, self.d, self.f_load)
    }

    /// The entries of `unknowns` by `knowns` of the extended Jacobian `j`,
    /// row-major into `jac` ([`fmi_layer::Model::jacobian`]).
    fn jacobian_of(
        &self,
        j: &valve::Jacobian6,
        unknowns: &[u32],
        knowns: &[u32],
        jac: &mut [f64],
    ) -> Result<(), String> {
        // The column of each known in [P1, P2, v, y, x_v, w_v, u, d, F_load]
        // (no allocation: the layer calls this between steps).
        let col = |k: u32| match k {
            VR_P1 => Ok(P1),
            VR_P2 => Ok(P2),
            VR_V => Ok(V),
            VR_Y => Ok(Y),
            VR_SPOOL => Ok(SPOOL),
            VR_SPOOL_RATE => Ok(SPOOL_RATE),
            VR_U => Ok(6 + U),
            VR_D => Ok(6 + D),
            VR_F_LOAD => Ok(6 + F_LOAD),
            _ => Err(format!(
                "no partial derivatives with respect to value reference {k}"
            )),
        };
        for &k in knowns {
            col(k)?;
        }
        for (row, &u) in jac.chunks_mut(knowns.len().max(1)).zip(unknowns) {
            // A state derivative's row is read from `j` in place; the
            // outputs' rows are built by output_row.
            let der = match u {
                VR_DER_P1 => Some(P1),
                VR_DER_P2 => Some(P2),
                VR_DER_V => Some(V),
                VR_DER_Y => Some(Y),
                VR_DER_SPOOL => Some(SPOOL),
                VR_DER_SPOOL_RATE => Some(SPOOL_RATE),
                _ => None,
            };
            if let Some(i) = der {
                for (e, &k) in row.iter_mut().zip(knowns) {
                    let c = col(k)?;
                    *e = if c < 6 {
                        j.fx[(i, c)]
                    } else {
                        j.fw[(i, c - 6)]
                    };
                }
            } else {
                let r = self.output_row(u)?;
                for (e, &k) in row.iter_mut().zip(knowns) {
                    *e = r[col(k)?];
                }
            }
        }
        Ok(())
    }

    /// The row of the Real output `vr` of the Jacobian with respect to
    /// `[P1, P2, v, y, x_v, w_v, u, d, F_load]` (the state derivatives' rows
    /// are those of the extended Jacobian, read in [`Plant::jacobian_of`]).
    fn output_row(&self, vr: u32) -> Result<[f64; 9], String> {
        let unit = |c: usize| {
            let mut r = [0.0; 9];
            r[c] = 1.0;
            r
        };
        let p = &self.params;
        let x = &self.x;
        // The column of the opening: u with a static valve, else x_v.
        let (op_col, op_gain) = if self.valve.is_dynamic() {
            (SPOOL, self.valve.dopening(self.spool[0]))
        } else {
            (6 + U, 1.0)
        };
        Ok(match vr {
            VR_Y => unit(Y),
            VR_V => unit(V),
            VR_P1 => unit(P1),
            VR_P2 => unit(P2),
            VR_SPOOL => unit(SPOOL),
            VR_SPOOL_RATE => unit(SPOOL_RATE),
            VR_Q1 => {
                let (dp, du) = p.dq1(x[P1], self.opening());
                let mut r = [0.0; 9];
                r[P1] = dp;
                r[op_col] = du * op_gain;
                r
            }
            VR_Q2 => {
                let (dp, du) = p.dq2(x[P2], self.opening());
                let mut r = [0.0; 9];
                r[P2] = dp;
                r[op_col] = du * op_gain;
                r
            }
            VR_F_HYD => [p.S1, -p.S2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            VR_F_STOP => {
                let (dy, dydot) = p.dstop_force(x[Y], x[V] + self.d);
                [0.0, 0.0, dydot, dy, 0.0, 0.0, 0.0, dydot, 0.0]
            }
            // The quantizer is a staircase: slope 0 between its steps.
            VR_Y_MEAS if self.sensor.y_resolution > 0.0 => [0.0; 9],
            VR_Y_MEAS => unit(Y),
            VR_P1_MEAS => unit(P1),
            VR_P2_MEAS => unit(P2),
            VR_N_STEPS | VR_N_RHS | VR_U_TRIM => [0.0; 9],
            _ => return Err(format!("no partial derivatives of value reference {vr}")),
        })
    }

    /// Excursions of a chamber pressure below 0 Pa since initialization.
    pub fn cavitation_events(&self) -> i32 {
        self.n_cavitation
    }

    /// Eq. (1) has no cavitation limit, so an absolute pressure below 0 is
    /// not physical: the step still succeeds (the equations are integrated
    /// as written), each new excursion below 0 Pa is counted and logged with
    /// status fmi2Warning, and the call returns fmi2OK (an informational
    /// warning: the result is the equations' exact solution, not degraded).
    #[inline]
    fn warn_below_zero(&mut self, t: f64, log: &mut dyn Log) {
        let (p1, p2) = (self.x[P1], self.x[P2]);
        let below = p1 < 0.0 || p2 < 0.0;
        // Nothing to do while the state stays on its side of 0 Pa.
        if below != self.cavitating {
            self.cavitation_changed(below, t, log);
        }
    }

    /// [`Plant::warn_below_zero`] when a pressure crossed 0 Pa.
    #[cold]
    #[inline(never)]
    fn cavitation_changed(&mut self, below: bool, t: f64, log: &mut dyn Log) {
        let (p1, p2) = (self.x[P1], self.x[P2]);
        if below && !self.cavitating {
            self.n_cavitation = self.n_cavitation.saturating_add(1);
        }
        if below && !self.cavitating && log.wants_warnings() {
            let (name, p) = if p1 < 0.0 { ("P1", p1) } else { ("P2", p2) };
            log.warning(&format!(
                "{name} = {} is below 0 Pa absolute at t = {}: eqs. (1a)-(1b) have \
                 no cavitation limit, so the pressures are not physical until they return \
                 above 0 (warned once per excursion)",
                q(p, "Pa"),
                tm(t)
            ));
        }
        self.cavitating = below;
    }

    /// Logs (under `logEvents`, status OK) when the rod comes to rest on, or
    /// leaves, an end stop: reaching a stop is normal operation, so it is
    /// not a warning.
    #[inline]
    fn log_stop(&mut self, t: f64, log: &mut dyn Log) {
        // Nothing to do while the rod stays on its side of a stop.
        if self.params.in_contact(self.x[Y]) != self.at_stop {
            self.contact_changed(t, log);
        }
    }

    /// [`Plant::log_stop`] when the rod reached or left a stop.
    #[cold]
    #[inline(never)]
    fn contact_changed(&mut self, t: f64, log: &mut dyn Log) {
        let p = &self.params;
        let now = p.in_contact(self.x[Y]);
        if now != self.at_stop && log.enabled("logEvents") {
            let y = self.x[Y];
            let which = if y < p.y_min || (!now && y < 0.5 * (p.y_min + p.y_max)) {
                format!("lower end stop y_min = {}", q(p.y_min, "m"))
            } else {
                format!("upper end stop y_max = {}", q(p.y_max, "m"))
            };
            let f = p.stop_force(y, self.x[V] + self.d);
            let what = if now { "reached the" } else { "left the" };
            log.event(
                "logEvents",
                &format!(
                    "the rod {what} {which} at t = {} (y = {}, stop force {})",
                    tm(t),
                    q(y, "m"),
                    q(f, "N")
                ),
            );
        }
        self.at_stop = now;
    }
}

impl Model for Plant {
    fn info() -> &'static ModelInfo<Self> {
        &INFO
    }

    fn blank() -> Self {
        let params = Params {
            B: 0.0,
            Ps: 0.0,
            Pr: 0.0,
            m0: 0.0,
            S1: 0.0,
            S2: 0.0,
            V0: 0.0,
            m: 0.0,
            b: 0.0,
            kl: 0.0,
            k: 0.0,
            alpha: 0.0,
            gamma: 0.0,
            orifice: Orifice::Paper,
            end_stops: false,
            y_min: 0.0,
            y_max: 0.0,
            k_stop: 0.0,
            d_stop: 0.0,
            cavitation: false,
            air_fraction: 0.0,
            n_poly: 0.0,
            P_dissolve: 0.0,
        };
        Plant {
            params: Tracked::new(params),
            orifice_code: 0,
            x_start: State::zeros(),
            settings: SolverSettings {
                rtol: 0.0,
                atol: 0.0,
                max_step: 0.0,
            },
            u: 0.0,
            d: 0.0,
            f_load: 0.0,
            x: State::zeros(),
            solver: Dopri5::new(0.0, 0.0, 0.0, State::zeros()),
            initialized: false,
            cavitating: false,
            n_cavitation: 0,
            master_tol: None,
            init_code: INIT_GIVEN,
            u_trim: 0.0,
            at_stop: false,
            t: 0.0,
            valve: Valve {
                bandwidth: 0.0,
                damping: 0.0,
                u_rated: 0.0,
            },
            sensor: Sensor {
                y_resolution: 0.0,
                y_noise: 0.0,
                P_noise: 0.0,
                seed: 0,
            },
            spool: [0.0, 0.0],
            solver6: Dopri5::new(0.0, 0.0, 0.0, State6::zeros()),
            sample: 0,
            jacobian_memo: MemoRef::default(),
        }
    }

    fn set_master_tolerance(&mut self, tolerance: Option<f64>) {
        self.master_tol = tolerance;
    }

    fn initialize(&mut self, log: &mut dyn Log) -> Result<(), String> {
        let orifice = self.check()?;
        self.params.orifice = orifice;
        self.x = self.x_start;
        self.u_trim = 0.0;
        if self.init_code == INIT_EQUILIBRIUM {
            // The still start: P1, P2 and u_trim at y_start with v = -d.
            let tr = trim(&self.params, self.x_start[Y], self.d, self.f_load)
                .map_err(|e| format!("init = equilibrium: {e}"))?;
            self.x = tr.x;
            self.u_trim = tr.u;
            if log.enabled("logEvents") {
                log.event(
                    "logEvents",
                    &format!(
                        "init = equilibrium at y_start = {}: P1 = {}, P2 = {}, v = {}, \
                         u_trim = {} ({} Newton iterations, residual {})",
                        q(tr.x[Y], "m"),
                        q(tr.x[P1], "Pa"),
                        q(tr.x[P2], "Pa"),
                        q(tr.x[V], "m/s"),
                        exact(tr.u, "A"),
                        tr.iterations,
                        q(tr.residual, "1")
                    ),
                );
            }
        }
        // The spool starts at rest at the holding current (closed with
        // init = given).
        self.spool = [0.0, 0.0];
        if self.valve.is_dynamic() {
            if !(self.u_trim.abs() <= self.valve.u_rated) {
                return Err(format!(
                    "init = equilibrium: the holding current u_trim = {} is beyond the rated \
                     current u_rated = {} of the spool",
                    exact(self.u_trim, "A"),
                    exact(self.valve.u_rated, "A")
                ));
            }
            self.spool = [self.u_trim, 0.0];
        }
        self.sample = 0;
        self.reset_solver();
        self.initialized = true;
        self.cavitating = false;
        self.n_cavitation = 0;
        self.at_stop = self.params.in_contact(self.x[Y]);
        if log.enabled("logEvents") {
            let (lo, hi) = self.params.stroke();
            let (rtol_eff, atol_eff) = self.effective_tolerances();
            log.event(
                "logEvents",
                &format!(
                    "initialized: orifice {:?}, stroke {} < y < {}, rtol {}, atol {} \
                     (effective {}, {} with the master's tolerance), max_step {}",
                    orifice,
                    q(lo, "m"),
                    q(hi, "m"),
                    q(self.settings.rtol, "1"),
                    q(self.settings.atol, "1"),
                    q(rtol_eff, "1"),
                    q(atol_eff, "1"),
                    tm(self.settings.max_step)
                ),
            );
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        // h in [0, MAX] and t finite by comparisons of floats (is_finite
        // compiles to a longer test of the bits).
        if !((0.0..=f64::MAX).contains(&h) && t.abs() <= f64::MAX) {
            return Err(StepError {
                t_good: t,
                message: format!(
                    "invalid communication step: t = {}, h = {}",
                    exact(t, "s"),
                    exact(h, "s")
                ),
            });
        }
        let finite = |x: f64| x.abs() <= f64::MAX;
        if !(finite(self.u) && finite(self.d) && finite(self.f_load)) {
            for (name, v) in [("u", self.u), ("d", self.d), ("F_load", self.f_load)] {
                if !v.is_finite() {
                    return Err(StepError {
                        t_good: t,
                        message: format!(
                            "input {name} = {v} is not finite; state kept at t = {}",
                            exact(t, "s")
                        ),
                    });
                }
            }
        }
        if h == 0.0 {
            return Ok(());
        }
        // A step of h needs at least h/max_step internal steps: above
        // MAX_INTERNAL_STEPS (the controller's limit too) the call would run
        // for hours, so it is refused before any work.
        let max_step = self.settings.max_step;
        if !(h / max_step <= MAX_INTERNAL_STEPS) {
            return Err(StepError {
                t_good: t,
                message: format!(
                    "h = {} needs more than {MAX_INTERNAL_STEPS:e} internal steps of \
                     max_step = {}; state kept at t = {}",
                    exact(h, "s"),
                    exact(max_step, "s"),
                    exact(t, "s")
                ),
            });
        }
        // The counts before the step, for the step's log message only.
        let before = log.enabled("logEvents").then(|| self.stats());
        let p = &self.params;
        let (u, d, fl) = (self.u, self.d, self.f_load);
        // Time of the latest right-hand-side call outside the stroke.
        let t_out = Cell::new(f64::NEG_INFINITY);
        let res = if self.valve.is_dynamic() {
            // The spool's states are integrated with the others.
            let vl = self.valve;
            let nan = State6::repeat(f64::NAN);
            let mut x6 = valve::join(&self.x, self.spool);
            let res = self.solver6.integrate(
                |tt, x: &State6| {
                    if p.in_stroke(x[Y]) {
                        vl.rhs6(p, x, u, d, fl)
                    } else {
                        t_out.set(tt);
                        nan
                    }
                },
                |x: &State6| p.in_stroke(x[Y]),
                t,
                t + h,
                &mut x6,
            );
            (self.x, self.spool) = valve::split(&x6);
            res
        } else {
            let nan = State::repeat(f64::NAN);
            let inside = |x: &State| p.in_stroke(x[Y]);
            match p.held(u, d, fl) {
                // The paper's equations prepared once for the step's stages:
                // the same bits as Params::rhs (below), beyond an end stop
                // that one.
                Some(held) if p.end_stops => self.solver.integrate(
                    #[inline(always)]
                    |tt, x: &State| match held.rhs::<true>(x) {
                        Ok(f) => f,
                        Err(_) => match beyond_stop(held.at(), *x) {
                            Some(f) => f,
                            None => {
                                t_out.set(tt);
                                nan
                            }
                        },
                    },
                    inside,
                    t,
                    t + h,
                    &mut self.x,
                ),
                Some(held) => self.solver.integrate(
                    #[inline(always)]
                    |tt, x: &State| match held.rhs::<false>(x) {
                        Ok(f) => f,
                        Err(_) => {
                            t_out.set(tt);
                            nan
                        }
                    },
                    inside,
                    t,
                    t + h,
                    &mut self.x,
                ),
                None => self.solver.integrate(
                    |tt, x: &State| {
                        if p.in_stroke(x[Y]) {
                            p.rhs(x, u, d, fl)
                        } else {
                            t_out.set(tt);
                            nan
                        }
                    },
                    inside,
                    t,
                    t + h,
                    &mut self.x,
                ),
            }
        };
        match res {
            Ok(()) => {
                // The next communication point: a new sample of the noise.
                self.sample = self.sample.wrapping_add(1);
                self.warn_below_zero(t + h, log);
                self.log_stop(t + h, log);
                if let Some(before) = before {
                    let s = self.stats();
                    log.event(
                        "logEvents",
                        &format!(
                            "step t = {}, h = {}: {} accepted, {} rejected, {} rhs \
                             (total {} / {} / {}), next internal step {}",
                            tm(t),
                            tm(h),
                            s.accepted - before.accepted,
                            s.rejected - before.rejected,
                            s.rhs - before.rhs,
                            s.accepted,
                            s.rejected,
                            s.rhs,
                            tm(self.step_guess())
                        ),
                    );
                }
                Ok(())
            }
            Err(f) => Err(StepError {
                t_good: f.t(),
                message: self.fail_message(&f, t_out.get() >= f.t()),
            }),
        }
    }

    const MODEL_EXCHANGE: bool = true;
    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = true;

    fn set_time(&mut self, t: f64) {
        self.t = t;
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        let x6 = State6::from_column_slice(x);
        let (x, spool) = valve::split(&x6);
        self.me_check(&x)?;
        self.set_state(x);
        self.set_spool(spool);
        Ok(())
    }

    /// Eqs. (1a)–(1d) and the spool: the same right-hand sides the
    /// Co-Simulation integrator steps ([`Params::rhs`] with a static valve,
    /// whose spool derivatives are 0; [`Valve::rhs6`] with a dynamic one).
    fn derivatives(&self, dx: &mut [f64]) -> Result<(), String> {
        self.me_check(&self.x)?;
        dx.copy_from_slice(self.rhs6().as_slice());
        Ok(())
    }

    fn nominals(&self, nominal: &mut [f64]) {
        // P1, P2, v, y, x_v, w_v
        nominal.copy_from_slice(&[1e7, 1e7, 1.0, 0.1, 0.02, 10.0]);
    }

    /// No event indicators: the end stops' contact force is continuous in
    /// the state, and leaving the open stroke is an error, not an event.
    /// Cavitation below 0 Pa and the contact changes are counted and logged
    /// here, as after a Co-Simulation step.
    fn completed_integrator_step(&mut self, log: &mut dyn Log) -> Result<bool, String> {
        self.sample = self.sample.wrapping_add(1);
        self.warn_below_zero(self.t, log);
        self.log_stop(self.t, log);
        Ok(false)
    }

    fn jacobian(&self, unknowns: &[u32], knowns: &[u32], jac: &mut [f64]) -> Result<(), String> {
        self.me_check(&self.x)?;
        let v = &self.valve;
        let (x, w) = (&self.x, &self.spool);
        let key = (
            self.params.generation(),
            [
                v.bandwidth,
                v.damping,
                v.u_rated,
                x[P1],
                x[P2],
                x[V],
                x[Y],
                w[0],
                w[1],
                self.u,
                self.d,
                self.f_load,
            ]
            .map(f64::to_bits),
        );
        self.jacobian_memo.with(
            key,
            || self.jacobian6(),
            |j| self.jacobian_of(j, unknowns, knowns, jac),
        )
    }

    /// Parameters, inputs and `x_start` are variables, saved by the layer;
    /// this is the rest: the state, the flags and the solver's history.
    fn save_state(&self, w: &mut Writer) {
        w.u32(SAVE_MAGIC);
        w.f64(self.u_trim);
        w.bool(self.at_stop);
        w.f64s(self.x.as_slice());
        w.bool(self.initialized);
        w.bool(self.cavitating);
        w.i32(self.n_cavitation);
        w.bool(self.master_tol.is_some());
        w.f64(self.master_tol.unwrap_or(0.0));
        self.solver.save(w);
        w.f64s(&self.spool);
        w.u64(self.sample);
        self.solver6.save(w);
    }

    fn load_state(&mut self, r: &mut Reader) -> Result<(), String> {
        let magic = r.u32()?;
        if magic != SAVE_MAGIC {
            return Err(format!("not a HydraulicServo state (tag {magic:#x})"));
        }
        let u_trim = r.f64()?;
        let at_stop = r.bool()?;
        let x: [f64; 4] = r.f64s()?;
        let initialized = r.bool()?;
        let cavitating = r.bool()?;
        let n_cavitation = r.i32()?;
        if n_cavitation < 0 {
            return Err(format!(
                "saved n_cavitation_events = {n_cavitation} is negative"
            ));
        }
        let has_master_tol = r.bool()?;
        let master_tol = r.f64()?;
        if has_master_tol && !(master_tol.is_finite() && master_tol > 0.0) {
            return Err(format!(
                "saved master tolerance {master_tol} is not finite and > 0"
            ));
        }
        self.u_trim = u_trim;
        self.at_stop = at_stop;
        self.x = State::from(x);
        self.initialized = initialized;
        self.cavitating = cavitating;
        self.n_cavitation = n_cavitation;
        self.master_tol = has_master_tol.then_some(master_tol);
        let (rtol_eff, atol_eff) = self.effective_tolerances();
        let max_step = self.settings.max_step;
        self.solver = Dopri5::new(rtol_eff, atol_eff, max_step, nominal_scale(&self.params));
        self.solver.load(r)?;
        let spool: [f64; 2] = r.f64s()?;
        self.sample = r.u64()?;
        self.solver6 = Dopri5::new(
            rtol_eff,
            atol_eff,
            max_step,
            nominal_scale6(&self.params, &self.valve),
        );
        self.solver6.load(r)?;
        if !spool.iter().all(|v| v.is_finite()) {
            return Err("saved state: the spool state is non-finite".into());
        }
        self.spool = spool;
        if initialized {
            self.check().map_err(|e| format!("saved state: {e}"))?;
            if !self.x.iter().all(|v| v.is_finite())
                || !self.params.in_stroke(self.x[Y])
                || !self.u_trim.is_finite()
            {
                return Err(
                    "saved state: the plant state is non-finite or out of the stroke".into(),
                );
            }
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// The variable table.

/// The value reference (table position) of the variable `name`, found at
/// compile time (a name the table does not have does not compile).
const fn vr(name: &str) -> u32 {
    fmi_layer::Vr::named(VARIABLES, name).0
}

/// Value references (table positions) of the variables in the Jacobian,
/// by name.
pub const VR_U: u32 = vr("u");
/// See [`VR_U`].
pub const VR_D: u32 = vr("d");
/// See [`VR_U`].
pub const VR_F_LOAD: u32 = vr("F_load");
/// See [`VR_U`].
pub const VR_Y: u32 = vr("y");
/// See [`VR_U`].
pub const VR_V: u32 = vr("v");
/// See [`VR_U`].
pub const VR_P1: u32 = vr("P1");
/// See [`VR_U`].
pub const VR_P2: u32 = vr("P2");
/// See [`VR_U`].
pub const VR_Q1: u32 = vr("Q1");
/// See [`VR_U`].
pub const VR_Q2: u32 = vr("Q2");
/// See [`VR_U`].
pub const VR_F_HYD: u32 = vr("F_hyd");
/// See [`VR_U`].
pub const VR_N_STEPS: u32 = vr("n_steps");
/// See [`VR_U`].
pub const VR_N_RHS: u32 = vr("n_rhs");
/// See [`VR_U`].
pub const VR_U_TRIM: u32 = vr("u_trim");
/// See [`VR_U`].
pub const VR_F_STOP: u32 = vr("F_stop");
/// See [`VR_U`].
pub const VR_DER_P1: u32 = vr("der(P1)");
/// See [`VR_U`].
pub const VR_DER_P2: u32 = vr("der(P2)");
/// See [`VR_U`].
pub const VR_DER_V: u32 = vr("der(v)");
/// See [`VR_U`].
pub const VR_DER_Y: u32 = vr("der(y)");
/// See [`VR_U`].
pub const VR_SPOOL: u32 = vr("spool");
/// See [`VR_U`].
pub const VR_SPOOL_RATE: u32 = vr("spool_rate");
/// See [`VR_U`].
pub const VR_DER_SPOOL: u32 = vr("der(spool)");
/// See [`VR_U`].
pub const VR_DER_SPOOL_RATE: u32 = vr("der(spool_rate)");
/// See [`VR_U`].
pub const VR_Y_MEAS: u32 = vr("y_meas");
/// See [`VR_U`].
pub const VR_P1_MEAS: u32 = vr("P1_meas");
/// See [`VR_U`].
pub const VR_P2_MEAS: u32 = vr("P2_meas");

/// What the chamber pressures' derivatives depend on at initialization
/// (from the start values, as the state outputs), besides the chamber's own
/// area and pressure start: the inputs and parameters of eqs. (1a)-(1b),
/// the bulk modulus with cavitation, and the end stops (beyond a stop the
/// chambers see v + d).
const CHAMBER_INITIAL: &[&str] = &[
    "u",
    "valve_bandwidth",
    "d",
    "B",
    "Ps",
    "Pr",
    "V0",
    "k",
    "alpha",
    "gamma",
    "v_start",
    "y_start",
    "orifice",
    "end_stops",
    "y_min",
    "y_max",
    "cavitation",
    "air_fraction",
    "n_poly",
    "P_dissolve",
];
/// See [`CHAMBER_INITIAL`].
const DER_P1_INITIAL: &[&str] = fmi_layer::names!(&["S1", "P1_start"], CHAMBER_INITIAL);
/// See [`CHAMBER_INITIAL`].
const DER_P2_INITIAL: &[&str] = fmi_layer::names!(&["S2", "P2_start"], CHAMBER_INITIAL);
/// What der(v) depends on at initialization: eq. (1c) and, beyond a stop,
/// the contact force.
const DER_V_INITIAL: &[&str] = &[
    "d",
    "F_load",
    "m0",
    "S1",
    "S2",
    "m",
    "b",
    "kl",
    "P1_start",
    "P2_start",
    "v_start",
    "y_start",
    "end_stops",
    "y_min",
    "y_max",
    "k_stop",
    "d_stop",
];

fn rhs_of(p: &Plant, i: usize) -> f64 {
    p.rhs6()[i]
}

const UNITS: &[Unit] = &[
    units::AMPERE,
    units::M_PER_S,
    units::NEWTON,
    units::PASCAL,
    units::KG,
    units::M2,
    units::M3,
    units::KG_PER_S,
    units::N_PER_M,
    units::FLOW_GAIN,
    units::M3_PER_S_PA,
    units::PER_AMPERE,
    units::METRE,
    units::M3_PER_S,
    units::SECOND,
    units::ONE,
    units::N_S_PER_M2,
    units::PA_PER_S,
    units::M_PER_S2,
    units::HERTZ,
    units::A_PER_S,
    units::A_PER_S2,
];

/// The `init` enumeration.
pub static INIT_TYPE: EnumType = EnumType {
    name: "Init",
    description: "How the plant starts",
    items: &[
        ("given", "From P1_start, P2_start, v_start and y_start"),
        (
            "equilibrium",
            "At rest at y_start: P1, P2 and u_trim solved at fmi2ExitInitializationMode, v = -d",
        ),
    ],
};

/// The `orifice` enumeration.
pub static ORIFICE_TYPE: EnumType = EnumType {
    name: "Orifice",
    description: "Valve orifice model when a chamber pressure leaves [Pr, Ps]",
    items: &[
        (
            "paper",
            "Eqs. (2)-(3) verbatim, sqrt arguments clamped at 0 (no reverse flow)",
        ),
        (
            "two_way",
            "Turbulent orifice with signed sqrt: flow reverses outside [Pr, Ps]",
        ),
    ],
};

/// Setter of the initial state `x_start[I]`: before initialization the
/// outputs show the start value.
fn set_start<const I: usize>(p: &mut Plant, v: f64) {
    p.x_start[I] = v;
    if !p.initialized {
        p.x[I] = v;
        p.solver.invalidate();
    }
}

fn set_orifice(p: &mut Plant, v: i32) {
    p.orifice_code = v;
    if let Some(o) = Orifice::from_code(v) {
        p.params.orifice = o;
    }
}

const NOM: Params = Params::NOMINAL;
const SOLVER: SolverSettings = SolverSettings::DEFAULT;

/// A solver counter as an FMI Integer (saturating at `i32::MAX`).
fn count(n: u64) -> i32 {
    i32::try_from(n).unwrap_or(i32::MAX)
}

#[rustfmt::skip]
static VARIABLES: &[Variable<Plant>] = &[
    input("u", "Servo-valve current (saturation is the controller's job)")
        .nominal(0.02).real("A", 0.0, Access { get: |p| p.u, set: Plant::set_u }),
    input("d", "Velocity perturbation of eq. (1d): dy/dt = v + d")
        .nominal(0.1).real("m/s", 0.0, Access { get: |p| p.d, set: Plant::set_d }),
    input("F_load", "External force on the rod, opposing extension; enters (1c) as -F_load")
        .nominal(1e4).real("N", 0.0, Access { get: |p| p.f_load, set: Plant::set_f_load }),
    parameter("B", "Effective bulk modulus of the fluid (> 0)")
        .min(1e6).real("Pa", NOM.B, field!(params.B)),
    parameter("Ps", "Supply pressure, absolute (> Pr)")
        .min(0.0).real("Pa", NOM.Ps, field!(params.Ps)),
    parameter("Pr", "Return pressure, absolute (>= 0)")
        .min(0.0).real("Pa", NOM.Pr, field!(params.Pr)),
    parameter("m0", "Rod mass (m + m0 > 0)")
        .min(0.0).real("kg", NOM.m0, field!(params.m0)),
    parameter("S1", "Piston area on the chamber-1 (cap) side (> 0)")
        .min(1e-6).real("m2", NOM.S1, field!(params.S1)),
    parameter("S2", "Piston area on the chamber-2 (rod) side (> 0)")
        .min(1e-6).real("m2", NOM.S2, field!(params.S2)),
    parameter("V0", "Chamber volume at y = 0 (> 0); chamber volumes are V0 + S1*y and V0 - S2*y")
        .min(1e-9).real("m3", NOM.V0, field!(params.V0)),
    parameter("m", "Load mass (m + m0 > 0)")
        .min(0.0).real("kg", NOM.m, field!(params.m)),
    parameter("b", "Viscous friction coefficient (>= 0)")
        .min(0.0).real("kg/s", NOM.b, field!(params.b)),
    parameter("kl", "Load spring stiffness (>= 0)")
        .min(0.0).real("N/m", NOM.kl, field!(params.kl)),
    parameter("k", "Servo-valve flow gain (>= 0)")
        .min(0.0).real("m3/(s.A.Pa0.5)", NOM.k, field!(params.k)),
    parameter("alpha", "Servo-valve leakage coefficient (>= 0)")
        .min(0.0).real("m3/(s.Pa)", NOM.alpha, field!(params.alpha)),
    parameter("gamma", "Leakage reduction with opening, 1/(1 + gamma*|u|) (>= 0; 1/A, the paper prints s-1)")
        .min(0.0).real("1/A", NOM.gamma, field!(params.gamma)),
    parameter("P1_start", "Initial chamber-1 pressure, in [0, 2*Ps]; default (Ps+Pr)/2 of the nominal Ps, Pr")
        .min(0.0).real("Pa", P_START_DEFAULT, Access { get: |p| p.x_start[P1], set: set_start::<P1> }),
    parameter("P2_start", "Initial chamber-2 pressure, in [0, 2*Ps]; default (Ps+Pr)/2 of the nominal Ps, Pr")
        .min(0.0).real("Pa", P_START_DEFAULT, Access { get: |p| p.x_start[P2], set: set_start::<P2> }),
    parameter("v_start", "Initial rod velocity")
        .real("m/s", 0.0, Access { get: |p| p.x_start[V], set: set_start::<V> }),
    parameter("y_start", "Initial rod position, inside the stroke -V0/S1 < y < V0/S2")
        .real("m", 0.0, Access { get: |p| p.x_start[Y], set: set_start::<Y> }),
    parameter("rtol", "Integrator relative tolerance (0 < rtol <= 0.1)")
        .min(1e-12).max(0.1).real("1", SOLVER.rtol, field!(settings.rtol)),
    parameter("atol", "Integrator absolute tolerance, relative to the nominal values Ps (pressures), 1 m/s, 1 m (> 0)")
        .min(1e-12).real("1", SOLVER.atol, field!(settings.atol)),
    parameter("max_step", "Largest internal integrator step (> 0)")
        .min(1e-9).real("s", SOLVER.max_step, field!(settings.max_step)),
    parameter("orifice", "Orifice model when a chamber pressure leaves [Pr, Ps]: 1 = paper, 2 = two_way")
        .enumeration(&ORIFICE_TYPE, 1, Access { get: |p| p.orifice_code, set: set_orifice }),
    // At initialization the state outputs depend only on their start values
    // (not on u), the flows (2)-(3) on u and the valve and supply
    // parameters, F_hyd on the areas and start pressures.
    output("y", "Rod position")
        .nominal(0.1).initial_depends_on(&["y_start"]).real_out("m", |p| p.x[Y]),
    output("v", "Rod velocity state of eq. (1c) (the rod moves at v + d)")
        .nominal(1.0).initial_depends_on(&["v_start"]).real_out("m/s", |p| p.x[V]),
    output("P1", "Chamber-1 pressure, absolute")
        .nominal(1e7).initial_depends_on(&["P1_start"]).real_out("Pa", |p| p.x[P1]),
    output("P2", "Chamber-2 pressure, absolute")
        .nominal(1e7).initial_depends_on(&["P2_start"]).real_out("Pa", |p| p.x[P2]),
    output("Q1", "Valve flow into chamber 1, eq. (2)")
        .depends_on(&["u"])
        .initial_depends_on(&["u", "Ps", "Pr", "k", "alpha", "gamma", "P1_start", "orifice", "valve_bandwidth"])
        .real_out("m3/s", Plant::q1),
    output("Q2", "Valve flow into chamber 2, eq. (3)")
        .depends_on(&["u"])
        .initial_depends_on(&["u", "Ps", "Pr", "k", "alpha", "gamma", "P2_start", "orifice", "valve_bandwidth"])
        .real_out("m3/s", Plant::q2),
    output("F_hyd", "Hydraulic force S1*P1 - S2*P2")
        .initial_depends_on(&["S1", "S2", "P1_start", "P2_start"]).real_out("N", Plant::f_hyd),
    output("n_steps", "Accepted internal integrator steps since initialization")
        .discrete().initial_depends_on(&[]).integer_out(|p| count(p.stats().accepted)),
    output("n_rhs", "Right-hand-side evaluations since initialization")
        .discrete().initial_depends_on(&[]).integer_out(|p| count(p.stats().rhs)),
    // Beyond the paper: end stops, cavitation and the still start (appended,
    // so the paper's variables keep their value references).
    parameter("end_stops", "End stops at y_min and y_max (Hunt-Crossley contact); false: the paper's open stroke, leaving it is an error")
        .boolean(true, field!(params.end_stops)),
    parameter("y_min", "Lower end stop; default leaves a dead volume V0 + S1*y_min = 5.5e-5 m3 in chamber 1 (-V0/S1 < y_min < y_max)")
        .real("m", NOM.y_min, field!(params.y_min)),
    parameter("y_max", "Upper end stop; default leaves a dead volume V0 - S2*y_max = 5.3e-5 m3 in chamber 2 (y_min < y_max < V0/S2)")
        .real("m", NOM.y_max, field!(params.y_max)),
    parameter("k_stop", "End-stop contact stiffness (> 0)")
        .min(0.0).real("N/m", NOM.k_stop, field!(params.k_stop)),
    parameter("d_stop", "End-stop Hunt-Crossley damping: contact force k_stop*delta + d_stop*delta*d(delta)/dt, never pulling (>= 0)")
        .min(0.0).real("N.s/m2", NOM.d_stop, field!(params.d_stop)),
    parameter("cavitation", "Pressure-dependent bulk modulus with entrained air (pressures stay > 0); false: the constant B of the paper")
        .boolean(false, field!(params.cavitation)),
    parameter("air_fraction", "Undissolved air per liquid volume at atmospheric pressure, used with cavitation (0 <= air_fraction < 1)")
        .min(0.0).max(1.0).real("1", NOM.air_fraction, field!(params.air_fraction)),
    parameter("n_poly", "Polytropic index of the entrained air, used with cavitation (>= 1)")
        .min(1.0).real("1", NOM.n_poly, field!(params.n_poly)),
    parameter("P_dissolve", "Absolute pressure at and above which all entrained air is dissolved: there the bulk modulus is B (> 101325 Pa)")
        .min(0.0).real("Pa", NOM.P_dissolve, field!(params.P_dissolve)),
    parameter("init", "Start: 1 = given (P1_start, P2_start, v_start, y_start), 2 = equilibrium at y_start (P1, P2, u_trim solved, v = -d)")
        .enumeration(&INIT_TYPE, INIT_GIVEN, field!(init_code)),
    output("u_trim", "Holding current of init = equilibrium: u = u_trim keeps the rod at y_start (0 with init = given)")
        .discrete().initial_depends_on(&[]).real_out("A", |p| p.u_trim),
    output("F_stop", "End-stop contact force on the rod (0 between the stops)")
        .initial_depends_on(&["y_start", "v_start", "d", "end_stops", "y_min", "y_max", "k_stop", "d_stop"])
        .real_out("N", |p| p.params.stop_force(p.x[Y], p.x[V] + p.d)),
    output("n_cavitation_events", "Excursions of P1 or P2 below 0 Pa absolute since initialization (each also \
                                   logged as a warning; eq. (1) has no cavitation limit)")
        .discrete().initial_depends_on(&[]).integer_out(|p| p.n_cavitation),
    // Model Exchange: the derivatives of the states P1, P2, v, y (the state
    // vector's order), appended so every other variable keeps its value
    // reference. d enters (1a)-(1c) beyond an end stop.
    derivative("der(P1)", "Eq. (1a): dP1/dt = E(P1)/(V0 + S1*y)*(Q1 - S1*v)", "P1")
        .depends_on(&["P1", "v", "y", "u", "d", "spool"]).initial_depends_on(DER_P1_INITIAL)
        .real_out("Pa/s", |p| rhs_of(p, P1)),
    derivative("der(P2)", "Eq. (1b): dP2/dt = E(P2)/(V0 - S2*y)*(Q2 + S2*v)", "P2")
        .depends_on(&["P2", "v", "y", "u", "d", "spool"]).initial_depends_on(DER_P2_INITIAL)
        .real_out("Pa/s", |p| rhs_of(p, P2)),
    derivative("der(v)", "Eq. (1c): dv/dt = (S1*P1 - S2*P2 - b*v - kl*y - F_load + F_stop)/(m + m0)", "v")
        .depends_on(&["P1", "P2", "v", "y", "d", "F_load"]).initial_depends_on(DER_V_INITIAL)
        .real_out("m/s2", |p| rhs_of(p, V)),
    derivative("der(y)", "Eq. (1d): dy/dt = v + d", "y")
        .depends_on(&["v", "d"]).initial_depends_on(&["d", "v_start"])
        .real_out("m/s", |p| rhs_of(p, Y)),
    // Beyond the paper: the servo valve's spool (two states, declared
    // whatever valve_bandwidth is: with 0, the paper's static valve, their
    // derivatives are 0 and the opening is u) and the sensors. Appended, so
    // every other variable keeps its value reference. In Initialization
    // Mode the spool is at rest and closed; it starts at u_trim at
    // fmi2ExitInitializationMode.
    output("spool", "Servo-valve spool position x_v, as the current that opens the valve as far \
                     (a state; constant with valve_bandwidth = 0)")
        .nominal(0.02).initial_depends_on(&[]).real_out("A", |p| p.spool[0]),
    output("spool_rate", "Servo-valve spool velocity w_v = dx_v/dt (a state; constant with valve_bandwidth = 0)")
        .nominal(10.0).initial_depends_on(&[]).real_out("A/s", |p| p.spool[1]),
    derivative("der(spool)", "dx_v/dt = w_v (0 with valve_bandwidth = 0)", "spool")
        .depends_on(&["spool_rate"]).initial_depends_on(&[])
        .real_out("A/s", |p| p.rhs6()[SPOOL]),
    derivative("der(spool_rate)", "dw_v/dt = w^2*(clamp(u, +-u_rated) - x_v) - 2*zeta*w*w_v, \
                                   w = 2*pi*valve_bandwidth (0 with valve_bandwidth = 0)", "spool_rate")
        .depends_on(&["spool", "spool_rate", "u"]).initial_depends_on(&["u", "valve_bandwidth", "u_rated"])
        .real_out("A/s2", |p| p.rhs6()[SPOOL_RATE]),
    parameter("valve_bandwidth", "Natural frequency of the servo-valve spool, a second-order lag from u to the \
                                  opening of eqs. (2)-(3) (>= 0; 0 = the paper's static valve, opening = u)")
        .min(0.0).real("Hz", Valve::DEFAULT.bandwidth, field!(valve.bandwidth)),
    parameter("valve_damping", "Damping ratio of the spool (> 0; used with valve_bandwidth > 0)")
        .min(0.0).real("1", Valve::DEFAULT.damping, field!(valve.damping)),
    parameter("u_rated", "Rated current: the spool's travel, |opening| <= u_rated and the command clamped \
                          to it (> 0; used with valve_bandwidth > 0)")
        .min(0.0).real("A", Valve::DEFAULT.u_rated, field!(valve.u_rated)),
    parameter("y_resolution", "Quantization step of y_meas, rounding to the nearest multiple (>= 0; 0 = exact)")
        .min(0.0).real("m", 0.0, field!(sensor.y_resolution)),
    parameter("y_noise", "Standard deviation of the white position noise of y_meas, one sample per \
                          communication point (>= 0)")
        .min(0.0).real("m", 0.0, field!(sensor.y_noise)),
    parameter("P_noise", "Standard deviation of the white pressure noise of P1_meas and P2_meas, one sample \
                          per communication point (>= 0)")
        .min(0.0).real("Pa", 0.0, field!(sensor.P_noise)),
    parameter("noise_seed", "Seed of the sensors' noise: the same seed gives the same samples")
        .integer(Sensor::EXACT.seed, field!(sensor.seed)),
    output("y_meas", "Measured rod position: y plus noise (y_noise), quantized to y_resolution")
        .nominal(0.1).initial_depends_on(&["y_start", "y_resolution", "y_noise", "noise_seed"])
        .real_out("m", Plant::y_meas),
    output("P1_meas", "Measured chamber-1 pressure: P1 plus noise (P_noise)")
        .nominal(1e7).initial_depends_on(&["P1_start", "P_noise", "noise_seed"])
        .real_out("Pa", |p| p.p_meas().0),
    output("P2_meas", "Measured chamber-2 pressure: P2 plus noise (P_noise)")
        .nominal(1e7).initial_depends_on(&["P2_start", "P_noise", "noise_seed"])
        .real_out("Pa", |p| p.p_meas().1),
];

/// The model's identity and table.
pub static INFO: ModelInfo<Plant> = ModelInfo {
    model_name: "HydraulicServo",
    model_identifier: "HydraulicServo",
    description: "Hydraulic servo plant (valve + single-rod cylinder + mass-spring load) of eqs. (1)-(3), \
                  integrated by an adaptive Dormand-Prince 5(4) inside each communication step",
    version: env!("CARGO_PKG_VERSION"),
    variables: VARIABLES,
    units: UNITS,
    enums: &[&ORIFICE_TYPE, &INIT_TYPE],
    log_categories: &[],
    // The same DefaultExperiment as the controller's: the paper's 3 s at a
    // communication step both FMUs support.
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 3.0,
        tolerance: SolverSettings::DEFAULT.rtol,
        step_size: 1e-4,
    },
};

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_layer::{NoLog, fresh};

    /// A restored FMU state may hold any noise sample index: at u64::MAX the
    /// next communication point (a Co-Simulation step, or a completed
    /// integrator step in Model Exchange) wraps to 0, as the noise's index
    /// does by definition, instead of overflowing (found by state-plant).
    #[test]
    fn the_sample_index_wraps_at_the_next_communication_point() {
        let mut plant = fresh::<Plant>();
        plant.initialize(&mut NoLog).unwrap();
        plant.sample = u64::MAX;
        plant.do_step(0.0, 1e-4, &mut NoLog).unwrap();
        assert_eq!(plant.sample, 0);
        assert!(plant.y_meas().is_finite());
        plant.sample = u64::MAX;
        plant.completed_integrator_step(&mut NoLog).unwrap();
        assert_eq!(plant.sample, 0);
    }
}
