//! The FMI model: [`Plant`] implements [`fmi2_export::Model`] over the
//! physics of [`crate::physics`] and the integrator of [`crate::solver`].

use crate::physics::{Orifice, P1, P2, Params, State, V, Y};
use crate::solver::{Dopri5, Failure, Stats};
use fmi2_export::units;
use fmi2_export::{
    Causality, DefaultExperiment, EnumType, Initial, Kind, Log, Model, ModelInfo, NoLog, Reader,
    StepError, Unit, Variability, Variable, Writer,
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
    /// The defaults: tuned so that the result at 1 s of the open-loop run of
    /// issue 3 agrees across communication steps 1e-5…1e-3 s and with a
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
    params: Params,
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
    /// The master's fmi2SetupExperiment tolerance, if it gave one.
    master_tol: Option<f64>,
}

/// The tightest relative tolerance a master's tolerance can ask for.
pub const MIN_MASTER_RTOL: f64 = 1e-13;

const SAVE_MAGIC: u32 = 0x4853_5033; // "HSP3"

fn nominal_scale(p: &Params) -> State {
    State::new(p.Ps, p.Ps, 1.0, 1.0)
}

impl Plant {
    /// A plant with the given parameters, initial state and solver settings,
    /// validated and initialized, ready to step (the in-process API: no FMI).
    pub fn new(params: Params, x0: State, settings: SolverSettings) -> Result<Plant, String> {
        let mut p = Plant::blank();
        p.params = params;
        p.orifice_code = params.orifice.code();
        p.x_start = x0;
        p.settings = settings;
        p.initialize(&mut NoLog)?;
        Ok(p)
    }

    /// The nominal plant at the default initial state.
    pub fn nominal() -> Plant {
        let mut p = Plant::blank();
        p.params = Params::NOMINAL;
        p.orifice_code = Params::NOMINAL.orifice.code();
        p.x_start = State::new(P_START_DEFAULT, P_START_DEFAULT, 0.0, 0.0);
        p.settings = SolverSettings::DEFAULT;
        p.x = p.x_start;
        p.reset_solver();
        p.initialized = true;
        p
    }

    fn reset_solver(&mut self) {
        let (rtol, atol) = self.effective_tolerances();
        let s = self.settings;
        self.solver = Dopri5::new(rtol, atol, s.max_step, nominal_scale(&self.params));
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
        self.solver.invalidate();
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
            self.solver.invalidate();
        }
    }
    fn set_d(&mut self, d: f64) {
        if d.to_bits() != self.d.to_bits() {
            self.d = d;
            self.solver.invalidate();
        }
    }
    fn set_f_load(&mut self, f: f64) {
        if f.to_bits() != self.f_load.to_bits() {
            self.f_load = f;
            self.solver.invalidate();
        }
    }

    /// Cumulative solver statistics since initialization.
    pub fn stats(&self) -> Stats {
        self.solver.stats
    }

    /// The solver's current step-size guess [s].
    pub fn step_guess(&self) -> f64 {
        self.solver.step_guess()
    }

    /// Flow into chamber 1 at the current state and input [m³/s].
    pub fn q1(&self) -> f64 {
        self.params.q1(self.x[P1], self.u)
    }

    /// Flow into chamber 2 at the current state and input [m³/s].
    pub fn q2(&self) -> f64 {
        self.params.q2(self.x[P2], self.u)
    }

    /// `S1·P1 − S2·P2` [N].
    pub fn f_hyd(&self) -> f64 {
        self.params.f_hyd(&self.x)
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
            Err(format!("parameter {name} = {v:e} violates the rule {rule}"))
        };
        let named = [
            ("B", p.B),
            ("Ps", p.Ps),
            ("Pr", p.Pr),
            ("m0", p.m0),
            ("S1", p.S1),
            ("S2", p.S2),
            ("V0", p.V0),
            ("m", p.m),
            ("b", p.b),
            ("kl", p.kl),
            ("k", p.k),
            ("alpha", p.alpha),
            ("gamma", p.gamma),
            ("P1_start", self.x_start[P1]),
            ("P2_start", self.x_start[P2]),
            ("v_start", self.x_start[V]),
            ("y_start", self.x_start[Y]),
            ("rtol", self.settings.rtol),
            ("atol", self.settings.atol),
            ("max_step", self.settings.max_step),
        ];
        for (name, v) in named {
            if !v.is_finite() {
                return fail(name, v, "must be finite");
            }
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
                "parameters m = {:e}, m0 = {:e} violate the rule m + m0 > 0",
                p.m, p.m0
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
                "parameter Ps = {:e} violates the rule Ps > Pr (Pr = {:e})",
                p.Ps, p.Pr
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
                    "parameter {name} = {v:e} violates the rule 0 <= {name} <= 2*Ps = {:e}",
                    2.0 * p.Ps
                ));
            }
        }
        let y0 = self.x_start[Y];
        let (lo, hi) = p.stroke();
        if !p.in_stroke(y0) {
            return Err(format!(
                "parameter y_start = {y0:e} violates the rule -V0/S1 < y_start < V0/S2 \
                 ({lo:e} < y_start < {hi:e}: both chamber volumes positive)"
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
            format!("upper stroke end: V0 - S2*y > 0, i.e. y < V0/S2 = {hi:e} m")
        } else {
            format!("lower stroke end: V0 + S1*y > 0, i.e. y > -V0/S1 = {lo:e} m")
        };
        // Within 1e-6 of V0 of a stroke end counts as reaching it.
        let at_end = v1.min(v2) < 1e-6 * p.V0;
        let what = match *f {
            Failure::Domain { .. } => "the rod leaves the stroke".to_string(),
            _ if left_stroke || at_end => "the rod leaves the stroke".to_string(),
            Failure::NonFinite { .. } => "the state becomes non-finite".to_string(),
            Failure::StepUnderflow { h, .. } => {
                format!("integrator step size underflow (h = {h:e} s)")
            }
            Failure::BadStart { .. } => {
                "the state or its derivative is non-finite or out of the stroke".to_string()
            }
            Failure::WorkLimit { trials, .. } => format!(
                "the integrator needed more than {trials} internal steps in one communication \
                 step (average step below 0.1 us: the inputs drive the plant far outside its \
                 operating range, u = {:e} A)",
                self.u
            ),
        };
        if left_stroke || at_end || matches!(f, Failure::Domain { .. }) {
            format!(
                "{what} after t = {t:e} s (y = {y:e} m, chamber volumes {v1:e}, {v2:e} m3): \
                 violates the {bound}; state kept at t = {t:e} s"
            )
        } else {
            format!(
                "{what} after t = {t:e} s (y = {y:e} m, stroke {lo:e} < y < {hi:e} m); \
                 state kept at t = {t:e} s"
            )
        }
    }

    /// Eq. (1) has no cavitation limit, so an absolute pressure below 0 is
    /// not physical: the step still succeeds (the equations are integrated
    /// as written), but each new excursion below 0 Pa returns fmi2Warning
    /// with a message.
    fn warn_below_zero(&mut self, t: f64, log: &mut dyn Log) {
        let (p1, p2) = (self.x[P1], self.x[P2]);
        let below = p1 < 0.0 || p2 < 0.0;
        if below && !self.cavitating && log.wants_warnings() {
            let (name, p) = if p1 < 0.0 { ("P1", p1) } else { ("P2", p2) };
            log.warning(&format!(
                "{name} = {p:e} Pa is below 0 Pa absolute at t = {t:e} s: eqs. (1a)-(1b) have \
                 no cavitation limit, so the pressures are not physical until they return \
                 above 0 (warned once per excursion)"
            ));
        }
        self.cavitating = below;
    }

    fn write(&self, w: &mut Writer) {
        let p = &self.params;
        w.u32(SAVE_MAGIC);
        w.f64s(&[
            p.B, p.Ps, p.Pr, p.m0, p.S1, p.S2, p.V0, p.m, p.b, p.kl, p.k, p.alpha, p.gamma,
        ]);
        w.i32(self.orifice_code);
        w.f64s(self.x_start.as_slice());
        w.f64s(&[
            self.settings.rtol,
            self.settings.atol,
            self.settings.max_step,
        ]);
        w.f64s(&[self.u, self.d, self.f_load]);
        w.f64s(self.x.as_slice());
        w.bool(self.initialized);
        w.bool(self.cavitating);
        w.bool(self.master_tol.is_some());
        w.f64(self.master_tol.unwrap_or(0.0));
        self.solver.save(w);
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
        };
        Plant {
            params,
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
            master_tol: None,
        }
    }

    fn set_master_tolerance(&mut self, tolerance: Option<f64>) {
        self.master_tol = tolerance;
    }

    fn initialize(&mut self, log: &mut dyn Log) -> Result<(), String> {
        let orifice = self.check()?;
        self.params.orifice = orifice;
        self.x = self.x_start;
        self.reset_solver();
        self.initialized = true;
        self.cavitating = false;
        if log.enabled("logEvents") {
            let (lo, hi) = self.params.stroke();
            let (rtol_eff, atol_eff) = self.effective_tolerances();
            log.event(
                "logEvents",
                &format!(
                    "initialized: orifice {:?}, stroke {lo:e} < y < {hi:e} m, rtol {:e}, atol {:e} \
                     (effective {:e}, {:e} with the master's tolerance), max_step {:e} s",
                    orifice,
                    self.settings.rtol,
                    self.settings.atol,
                    rtol_eff,
                    atol_eff,
                    self.settings.max_step
                ),
            );
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        if !(h >= 0.0) || !t.is_finite() || !h.is_finite() {
            return Err(StepError {
                t_good: t,
                message: format!("invalid communication step: t = {t:e}, h = {h:e}"),
            });
        }
        for (name, v) in [("u", self.u), ("d", self.d), ("F_load", self.f_load)] {
            if !v.is_finite() {
                return Err(StepError {
                    t_good: t,
                    message: format!("input {name} = {v} is not finite; state kept at t = {t:e}"),
                });
            }
        }
        if h == 0.0 {
            return Ok(());
        }
        let before = self.solver.stats;
        let p = self.params;
        let (u, d, fl) = (self.u, self.d, self.f_load);
        let nan = State::repeat(f64::NAN);
        // Time of the latest right-hand-side call outside the stroke.
        let t_out = Cell::new(f64::NEG_INFINITY);
        let res = self.solver.integrate(
            |tt, x: &State| {
                if p.in_stroke(x[Y]) {
                    p.rhs(x, u, d, fl)
                } else {
                    t_out.set(tt);
                    nan
                }
            },
            |x: &State| p.in_stroke(x[Y]),
            t,
            t + h,
            &mut self.x,
        );
        match res {
            Ok(()) => {
                self.warn_below_zero(t + h, log);
                if log.enabled("logEvents") {
                    let s = self.solver.stats;
                    log.event(
                        "logEvents",
                        &format!(
                            "step t = {t:e} s, h = {h:e} s: {} accepted, {} rejected, {} rhs \
                             (total {} / {} / {}), next internal step {:e} s",
                            s.accepted - before.accepted,
                            s.rejected - before.rejected,
                            s.rhs - before.rhs,
                            s.accepted,
                            s.rejected,
                            s.rhs,
                            self.solver.step_guess()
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

    fn save(&self, w: &mut Writer) {
        self.write(w);
    }

    #[allow(non_snake_case)]
    fn load(&mut self, r: &mut Reader) -> Result<(), String> {
        let magic = r.u32()?;
        if magic != SAVE_MAGIC {
            return Err(format!("not a HydraulicServo state (tag {magic:#x})"));
        }
        let [B, Ps, Pr, m0, S1, S2, V0, m, b, kl, k, alpha, gamma] = r.f64s::<13>()?;
        let code = r.i32()?;
        let orifice = Orifice::from_code(code)
            .ok_or_else(|| format!("saved orifice = {code} is not 1 (paper) or 2 (two_way)"))?;
        let x_start: [f64; 4] = r.f64s()?;
        let [rtol, atol, max_step] = r.f64s::<3>()?;
        let [u, d, f_load] = r.f64s::<3>()?;
        let x: [f64; 4] = r.f64s()?;
        let initialized = r.bool()?;
        let cavitating = r.bool()?;
        let has_master_tol = r.bool()?;
        let master_tol = r.f64()?;
        if has_master_tol && !(master_tol.is_finite() && master_tol > 0.0) {
            return Err(format!(
                "saved master tolerance {master_tol} is not finite and > 0"
            ));
        }
        let mut n = Plant::blank();
        n.params = Params {
            B,
            Ps,
            Pr,
            m0,
            S1,
            S2,
            V0,
            m,
            b,
            kl,
            k,
            alpha,
            gamma,
            orifice,
        };
        n.orifice_code = code;
        n.x_start = State::from(x_start);
        n.settings = SolverSettings {
            rtol,
            atol,
            max_step,
        };
        n.u = u;
        n.d = d;
        n.f_load = f_load;
        n.x = State::from(x);
        n.initialized = initialized;
        n.cavitating = cavitating;
        n.master_tol = has_master_tol.then_some(master_tol);
        let (rtol_eff, atol_eff) = n.effective_tolerances();
        n.solver = Dopri5::new(rtol_eff, atol_eff, max_step, nominal_scale(&n.params));
        n.solver.load(r)?;
        if initialized {
            n.check().map_err(|e| format!("saved state: {e}"))?;
            if !n.x.iter().all(|v| v.is_finite()) || !n.params.in_stroke(n.x[Y]) {
                return Err(
                    "saved state: the plant state is non-finite or out of the stroke".into(),
                );
            }
        }
        *self = n;
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// The variable table.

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
];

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

macro_rules! input {
    ($vr:expr, $name:literal, $desc:literal, $unit:literal, $setter:ident, |$p:ident| $get:expr) => {
        Variable::real_input(
            $vr,
            $name,
            $desc,
            $unit,
            0.0,
            |$p: &Plant| $get,
            |p: &mut Plant, v: f64| p.$setter(v),
        )
    };
}

macro_rules! param {
    ($vr:expr, $name:literal, $desc:literal, $unit:literal, $start:expr, $min:expr, $max:expr,
     |$p:ident| $field:expr) => {
        Variable::real_parameter(
            $vr,
            $name,
            $desc,
            $unit,
            $start,
            ($min, $max),
            |$p: &Plant| $field,
            |$p: &mut Plant, v: f64| $field = v,
        )
    };
}

macro_rules! start {
    ($vr:expr, $name:literal, $desc:literal, $unit:literal, $start:expr, $min:expr, $max:expr,
     $i:expr) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::Real {
                unit: $unit,
                start: Some($start),
                min: $min,
                max: $max,
                get: |p: &Plant| p.x_start[$i],
                set: Some(|p: &mut Plant, v: f64| {
                    p.x_start[$i] = v;
                    if !p.initialized {
                        // Outputs read during initialization show the start.
                        p.x[$i] = v;
                        p.solver.invalidate();
                    }
                }),
            },
            depends_on: &[],
        }
    };
}

macro_rules! output {
    ($vr:expr, $name:literal, $desc:literal, $unit:literal, $var:ident, $deps:expr,
     |$p:ident| $get:expr) => {
        Variable::real_output(
            $vr,
            $name,
            $desc,
            $unit,
            Variability::$var,
            $deps,
            |$p: &Plant| $get,
        )
    };
}

const ZERO: Option<f64> = Some(0.0);

static VARIABLES: [Variable<Plant>; 33] = [
    input!(
        0,
        "u",
        "Servo-valve current (saturation is the controller's job)",
        "A",
        set_u,
        |p| p.u
    ),
    input!(
        1,
        "d",
        "Velocity perturbation of eq. (1d): dy/dt = v + d",
        "m/s",
        set_d,
        |p| p.d
    ),
    input!(
        2,
        "F_load",
        "External force on the rod, opposing extension; enters (1c) as -F_load",
        "N",
        set_f_load,
        |p| p.f_load
    ),
    param!(
        3,
        "B",
        "Effective bulk modulus of the fluid (> 0)",
        "Pa",
        2.2e9,
        ZERO,
        None,
        |p| p.params.B
    ),
    param!(
        4,
        "Ps",
        "Supply pressure, absolute (> Pr)",
        "Pa",
        300e5,
        ZERO,
        None,
        |p| p.params.Ps
    ),
    param!(
        5,
        "Pr",
        "Return pressure, absolute (>= 0)",
        "Pa",
        1e5,
        ZERO,
        None,
        |p| p.params.Pr
    ),
    param!(
        6,
        "m0",
        "Rod mass (m + m0 > 0)",
        "kg",
        50.0,
        ZERO,
        None,
        |p| p.params.m0
    ),
    param!(
        7,
        "S1",
        "Piston area on the chamber-1 (cap) side (> 0)",
        "m2",
        3.1e-3,
        ZERO,
        None,
        |p| p.params.S1
    ),
    param!(
        8,
        "S2",
        "Piston area on the chamber-2 (rod) side (> 0)",
        "m2",
        1.5e-3,
        ZERO,
        None,
        |p| p.params.S2
    ),
    param!(
        9,
        "V0",
        "Chamber volume at y = 0 (> 0); chamber volumes are V0 + S1*y and V0 - S2*y",
        "m3",
        0.458e-3,
        ZERO,
        None,
        |p| p.params.V0
    ),
    param!(
        10,
        "m",
        "Load mass (m + m0 > 0)",
        "kg",
        20.0,
        ZERO,
        None,
        |p| p.params.m
    ),
    param!(
        11,
        "b",
        "Viscous friction coefficient (>= 0)",
        "kg/s",
        590.0,
        ZERO,
        None,
        |p| p.params.b
    ),
    param!(
        12,
        "kl",
        "Load spring stiffness (>= 0)",
        "N/m",
        125000.0,
        ZERO,
        None,
        |p| p.params.kl
    ),
    param!(
        13,
        "k",
        "Servo-valve flow gain (>= 0)",
        "m3/(s.A.Pa0.5)",
        1.46e-5,
        ZERO,
        None,
        |p| p.params.k
    ),
    param!(
        14,
        "alpha",
        "Servo-valve leakage coefficient (>= 0)",
        "m3/(s.Pa)",
        4.605e-13,
        ZERO,
        None,
        |p| p.params.alpha
    ),
    param!(
        15,
        "gamma",
        "Leakage reduction with opening, 1/(1 + gamma*|u|) (>= 0; 1/A, the paper prints s-1)",
        "1/A",
        10622.0,
        ZERO,
        None,
        |p| p.params.gamma
    ),
    start!(
        16,
        "P1_start",
        "Initial chamber-1 pressure, in [0, 2*Ps]; default (Ps+Pr)/2 of the nominal Ps, Pr",
        "Pa",
        P_START_DEFAULT,
        ZERO,
        None,
        P1
    ),
    start!(
        17,
        "P2_start",
        "Initial chamber-2 pressure, in [0, 2*Ps]; default (Ps+Pr)/2 of the nominal Ps, Pr",
        "Pa",
        P_START_DEFAULT,
        ZERO,
        None,
        P2
    ),
    start!(
        18,
        "v_start",
        "Initial rod velocity",
        "m/s",
        0.0,
        None,
        None,
        V
    ),
    start!(
        19,
        "y_start",
        "Initial rod position, inside the stroke -V0/S1 < y < V0/S2",
        "m",
        0.0,
        None,
        None,
        Y
    ),
    param!(
        20,
        "rtol",
        "Integrator relative tolerance (0 < rtol <= 0.1)",
        "1",
        SolverSettings::DEFAULT.rtol,
        ZERO,
        Some(0.1),
        |p| p.settings.rtol
    ),
    param!(
        21,
        "atol",
        "Integrator absolute tolerance, relative to the nominal values Ps (pressures), 1 m/s, 1 m (> 0)",
        "1",
        SolverSettings::DEFAULT.atol,
        ZERO,
        None,
        |p| p.settings.atol
    ),
    param!(
        22,
        "max_step",
        "Largest internal integrator step (> 0)",
        "s",
        SolverSettings::DEFAULT.max_step,
        ZERO,
        None,
        |p| p.settings.max_step
    ),
    Variable {
        name: "orifice",
        vr: 23,
        description: "Orifice model when a chamber pressure leaves [Pr, Ps]: 1 = paper, 2 = two_way",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Enumeration {
            ty: &ORIFICE_TYPE,
            start: Some(1),
            get: |p: &Plant| p.orifice_code,
            set: Some(|p: &mut Plant, v: i32| {
                p.orifice_code = v;
                if let Some(o) = Orifice::from_code(v) {
                    p.params.orifice = o;
                }
            }),
        },
        depends_on: &[],
    },
    output!(24, "y", "Rod position", "m", Continuous, &[], |p| p.x[Y]),
    output!(
        25,
        "v",
        "Rod velocity state of eq. (1c) (the rod moves at v + d)",
        "m/s",
        Continuous,
        &[],
        |p| p.x[V]
    ),
    output!(
        26,
        "P1",
        "Chamber-1 pressure, absolute",
        "Pa",
        Continuous,
        &[],
        |p| p.x[P1]
    ),
    output!(
        27,
        "P2",
        "Chamber-2 pressure, absolute",
        "Pa",
        Continuous,
        &[],
        |p| p.x[P2]
    ),
    output!(
        28,
        "Q1",
        "Valve flow into chamber 1, eq. (2)",
        "m3/s",
        Continuous,
        &["u"],
        |p| p.q1()
    ),
    output!(
        29,
        "Q2",
        "Valve flow into chamber 2, eq. (3)",
        "m3/s",
        Continuous,
        &["u"],
        |p| p.q2()
    ),
    output!(
        30,
        "F_hyd",
        "Hydraulic force S1*P1 - S2*P2",
        "N",
        Continuous,
        &[],
        |p| p.f_hyd()
    ),
    output!(
        31,
        "n_steps",
        "Accepted internal integrator steps since initialization",
        "1",
        Discrete,
        &[],
        |p| p.solver.stats.accepted as f64
    ),
    output!(
        32,
        "n_rhs",
        "Right-hand-side evaluations since initialization",
        "1",
        Discrete,
        &[],
        |p| p.solver.stats.rhs as f64
    ),
];

/// The model's identity and table.
pub static INFO: ModelInfo<Plant> = ModelInfo {
    model_name: "HydraulicServo",
    model_identifier: "HydraulicServo",
    description: "Hydraulic servo plant (valve + single-rod cylinder + mass-spring load) of eqs. (1)-(3), \
                  integrated by an adaptive Dormand-Prince 5(4) inside each communication step",
    version: env!("CARGO_PKG_VERSION"),
    variables: &VARIABLES,
    units: UNITS,
    enums: &[&ORIFICE_TYPE],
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
