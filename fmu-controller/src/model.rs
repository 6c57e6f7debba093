//! `Controller`: the FMI model `IntegralSMC` and its variable table.

use fmi_layer::decl::{calculated_parameter, input, output, parameter};
use fmi_layer::fmt::{exact, exact_of, time as tm};
use fmi_layer::table::fmt_real as num;
use fmi_layer::units;
use fmi_layer::{
    Access, DefaultExperiment, EnumType, Log, Model, ModelInfo, Reader, StepError, Unit, Variable,
    Writer, field,
};

use crate::gains::{Design, Gains};
use crate::implicit::{self, Discretization, EModel, Hydraulics, SpoolModel};
use crate::laws::{AntiWindup, Config, Law, Operating, Switching};
use crate::observer::{ObserverParams, ObserverState, StepFactors, TAU_Z1_DEFAULT, TAU_Z2_DEFAULT};
use crate::sensor;
use crate::yfilter;
use fmi_layer::memo::{Memo, Tracked};

/// Which (v, E) the sliding surface uses; the numbers are the FMI items.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feedback {
    /// Measured v and E = S1·P1 − S2·P2 from the inputs.
    FullState = 1,
    /// v̂ and Δ from the observer; the inputs v, P1, P2 are ignored.
    Observer = 2,
}

impl Feedback {
    pub const ALL: [Feedback; 2] = [Feedback::FullState, Feedback::Observer];

    /// The feedback with FMI enumeration item `i` (1-based).
    pub fn from_index(i: i32) -> Option<Feedback> {
        Feedback::ALL.into_iter().find(|f| *f as i32 == i)
    }

    /// The enumeration item's name.
    pub fn name(self) -> &'static str {
        match self {
            Feedback::FullState => "full_state",
            Feedback::Observer => "observer",
        }
    }
}

/// The inputs, sampled at each communication point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// y_ref [m].
    pub y_ref: f64,
    /// Measured rod position y [m].
    pub y: f64,
    /// Rod velocity v [m/s] (full-state feedback only).
    pub v: f64,
    /// Chamber pressure P1 [Pa] (full-state feedback only).
    pub p1: f64,
    /// Chamber pressure P2 [Pa] (full-state feedback only).
    pub p2: f64,
}

/// The parameters. Enumerations are kept as the raw FMI item numbers so that
/// an invalid value can be reported by [`Model::initialize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// [`Law`] item.
    pub law: i32,
    /// [`Switching`] item.
    pub switching: i32,
    /// [`Feedback`] item.
    pub feedback: i32,
    /// [`AntiWindup`] item.
    pub antiwindup: i32,
    /// [`Discretization`] item.
    pub discretization: i32,
    pub k0: f64,
    pub ki: f64,
    /// Back-calculation tracking time constant [s].
    pub tt: f64,
    pub lambda: f64,
    pub a: f64,
    pub phi: f64,
    pub u_max: f64,
    /// The nominal plant of the design.
    pub design: Design,
    pub l1: f64,
    pub l2: f64,
    pub l3: f64,
    pub y_hat_start: f64,
    pub v_hat_start: f64,
    pub e_hat_start: f64,
    pub tau_z2: f64,
    pub tau_z1: f64,
    pub internal_step: f64,
    /// Largest observer step with the implicit law [s].
    pub observer_step: f64,
    /// Shortest prediction horizon of the implicit law with the observer [s].
    pub observer_horizon: f64,
    /// The nominal hydraulics of the implicit law: B, Ps, Pr, V0, k.
    pub hydraulics: Hydraulics,
    /// Nominal servo-valve spool bandwidth of the implicit law [Hz]; 0 = a
    /// static valve (the paper's).
    pub valve_bandwidth: f64,
    /// Nominal damping ratio of the spool.
    pub valve_damping: f64,
    /// Shortest prediction horizon of the implicit law with a spool [s].
    pub valve_horizon: f64,
    /// Time constant of the first-order filter of y before the implicit
    /// law's observer [s]; 0 = none.
    pub y_filter: f64,
    /// Declared quantization step of the measured y [m]; 0 = exact.
    pub y_resolution: f64,
    /// Declared white-noise rms of the measured y [m]; 0 = none.
    pub y_noise: f64,
}

impl Params {
    /// The nominal design plant.
    pub fn design(&self) -> Design {
        self.design
    }

    /// C1..C4 from λ and the design plant.
    pub fn gains(&self) -> Gains {
        Gains::from_lambda(self.lambda, &self.design())
    }

    /// The law configuration, if the enumerations are valid (not otherwise checked).
    pub fn config(&self) -> Option<Config> {
        Some(Config {
            law: Law::from_index(self.law)?,
            switching: Switching::from_index(self.switching)?,
            anti_windup: AntiWindup::from_index(self.antiwindup)?,
            k0: self.k0,
            ki: self.ki,
            tt: self.tt,
            a: self.a,
            phi: self.phi,
            u_max: self.u_max,
            gains: self.gains(),
            design: self.design(),
        })
    }

    /// The observer's parameters.
    pub fn observer(&self) -> ObserverParams {
        ObserverParams {
            l1: self.l1,
            l2: self.l2,
            l3: self.l3,
            tau_z2: self.tau_z2,
            tau_z1: self.tau_z1,
            mass: self.design.mass(),
            b: self.design.b,
            kl: self.design.kl,
        }
    }

    /// The feedback, if the enumeration is valid.
    pub fn feedback(&self) -> Option<Feedback> {
        Feedback::from_index(self.feedback)
    }

    /// The nominal hydraulics of the implicit law.
    pub fn hydraulics(&self) -> Hydraulics {
        self.hydraulics
    }

    /// The implicit law's nominal spool, if `valve_bandwidth > 0`.
    pub fn spool_model(&self) -> Option<SpoolModel> {
        (self.valve_bandwidth > 0.0).then_some(SpoolModel {
            omega: 2.0 * std::f64::consts::PI * self.valve_bandwidth,
            zeta: self.valve_damping,
        })
    }

    /// Whether the law is computed by [`implicit`] (a sliding-mode law with
    /// discretization = implicit).
    pub fn is_implicit(&self) -> bool {
        self.discretization == Discretization::Implicit as i32
            && Law::from_index(self.law).is_some_and(Law::is_sliding)
    }
}

/// The controller's dynamic state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// ỹ_int [m·s]: the integral state of PI, PI_antiwindup, ISMC, ISMC_realizable.
    pub y_int: f64,
    pub observer: ObserverState,
    /// The y sample the observer consumed last (start of the interpolation).
    pub y_prev: f64,
    /// Whether `y_prev` holds a sample (false until the first step).
    pub have_prev: bool,
    /// The last communication step [s] (0 before the first): the implicit
    /// law's sampling period for the next u_k.
    pub h_prev: f64,
    /// Ė of the nominal model under the last command u_k: the known input
    /// of the implicit observer over the last step (zero before it).
    pub e_model_prev: EModel,
    /// Whether the explicit-discretization step warning was logged.
    pub warned_step: bool,
    /// The implicit law's model of the spool `(x_v, w_v)` at t_k, driven by
    /// its own commands (stays 0 without `valve_bandwidth`).
    pub spool: [f64; 2],
    /// The filtered y the implicit observer consumed last (`y_filter`).
    pub y_filt: f64,
    /// The observer's chamber pressures (P̂1, P̂2) at the last sample it
    /// consumed [Pa] (with a real sensor declared: [`implicit::ChamberModel`]).
    pub p_hat: [f64; 2],
    /// The mean valve opening the law assumed over the last step [A]: the
    /// chamber model's known input over the catch-up.
    pub opening_prev: f64,
    /// The law's answer at its last sample, held while `hold_left > 0`.
    pub held: implicit::Step,
    /// Communication steps left over which the law's last command is held
    /// (its sampling period is longer than the step: `sensor.rs`).
    pub hold_left: u64,
}

/// The paper's controller as an FMI 2.0 Co-Simulation model.
///
/// `u` is a direct-feedthrough output: it is computed, whenever it is read,
/// from the state at the current communication point and the current inputs,
/// and the plant holds it over the next step.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    pub inputs: Inputs,
    /// Tracked, so that the caches below key on its generation.
    pub params: Tracked<Params>,
    /// Tracked, so that the caches below key on its generation.
    state: Tracked<State>,
    /// The implicit law's last solution: `u`, `sigma` and `saturated`, read
    /// one after another at a communication point, and the step share it.
    law_memo: Memo<LawKey, Option<(implicit::Step, implicit::Prediction)>>,
    /// The observer's last step factors (two `exp_m1`) for (dt, τ_z2, τ_z1).
    factors_memo: Memo<(f64, f64, f64), StepFactors>,
    /// The law configuration of the parameters' last generation.
    config_memo: Memo<u64, Option<Config>>,
    /// The implicit observer brought up to the current sample of y.
    observer_memo: Memo<ObserverKey, (ObserverState, f64, [f64; 2])>,
    /// The sub-steps run so far (see [`Controller::substeps_run`]).
    work: Work,
}

/// A count of the sub-steps an instance has run (the observer's catch-up
/// and the explicit law's internal steps): the work of its calls, which
/// [`MAX_SUBSTEPS`] bounds per call. Like a [`Memo`], not part of the
/// model's value: not saved in FMU states, and ignored by `==`.
#[derive(Debug, Clone, Default)]
struct Work(std::cell::Cell<u64>);

impl Work {
    fn add(&self, n: u64) {
        self.0.set(self.0.get().saturating_add(n));
    }
}

impl PartialEq for Work {
    fn eq(&self, _: &Work) -> bool {
        true
    }
}

/// Everything [`Controller::current_observer`] depends on: the parameters,
/// the state and the sample of y.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ObserverKey {
    params: u64,
    state: u64,
    y: f64,
}

/// Everything [`Controller::implicit_solution`] depends on.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LawKey {
    params: u64,
    state: u64,
    inputs: Inputs,
    h: f64,
}

impl Default for Controller {
    fn default() -> Self {
        Controller::new()
    }
}

impl Controller {
    /// A controller with the table's start values (not yet initialised).
    pub fn new() -> Controller {
        fmi_layer::fresh::<Controller>()
    }

    /// Sets all five inputs for the current communication point.
    pub fn set_inputs(&mut self, y_ref: f64, y: f64, v: f64, p1: f64, p2: f64) {
        self.inputs = Inputs {
            y_ref,
            y,
            v,
            p1,
            p2,
        };
    }

    pub fn set_law(&mut self, law: Law) {
        self.params.law = law as i32;
    }

    pub fn set_switching(&mut self, s: Switching) {
        self.params.switching = s as i32;
    }

    pub fn set_feedback(&mut self, f: Feedback) {
        self.params.feedback = f as i32;
    }

    pub fn set_discretization(&mut self, d: Discretization) {
        self.params.discretization = d as i32;
    }

    /// The law evaluated at the current state and inputs (None if an
    /// enumeration parameter is invalid).
    pub fn operating(&self) -> Option<Operating> {
        if self.params.is_implicit() {
            let step = if self.state.hold_left > 0 {
                // Between the law's samples: its last answer, held (its
                // horizon is not worked out).
                self.state.held
            } else {
                self.implicit_solution(self.horizon())?.0
            };
            return Some(Operating {
                y_tilde: self.inputs.y - self.inputs.y_ref,
                sigma: step.sigma,
                u_raw: step.u_raw,
                u: step.u,
            });
        }
        let cfg = self.config()?;
        let fb = self.params.feedback()?;
        let (v, e) = self.feedback_signals(fb, &self.state.observer);
        Some(cfg.evaluate(self.inputs.y_ref, self.inputs.y, v, e, self.state.y_int))
    }

    /// [`Params::config`], computed once per generation of the parameters.
    fn config(&self) -> Option<Config> {
        self.config_memo
            .get_or(self.params.generation(), || self.params.config())
    }

    /// The period the implicit law predicts over: the time since its last
    /// sample, or before the first step the DefaultExperiment's step times
    /// the law's samples at it.
    fn sampling_period(&self) -> f64 {
        if self.state.h_prev > 0.0 {
            self.state.h_prev
        } else {
            let h = INFO.default_experiment.step_size;
            h * self.law_samples(h) as f64
        }
    }

    /// The communication steps of `h` per sample of the implicit law: 1,
    /// except with a real sensor and a valve declared, where the law samples
    /// at the shortest multiple of h over which the told valve responds
    /// (`sensor.rs`).
    #[inline(always)]
    fn law_samples(&self, h: f64) -> u64 {
        if !self.declared() {
            return 1;
        }
        let p = &self.params;
        match p.spool_model() {
            Some(sm) if p.is_implicit() => {
                sensor::law_samples(&sm, h, p.feedback == Feedback::Observer as i32)
            }
            _ => 1,
        }
    }

    /// The implicit law's prediction horizon: the sampling period, and with
    /// feedback = observer at least `observer_horizon`; with a real sensor
    /// and a valve declared, and the observer, at least half the period of
    /// the hydraulic oscillator at the current y (`sensor.rs`).
    fn horizon(&self) -> f64 {
        let period = self.sampling_period();
        let p = &self.params;
        if self.real_sensor() && p.spool_model().is_some() {
            let half = implicit::half_period(&p.design, &p.hydraulics(), self.inputs.y);
            return period.max(p.observer_horizon).max(half);
        }
        let h = if self.params.feedback == Feedback::Observer as i32 {
            period.max(self.params.observer_horizon)
        } else {
            period
        };
        // With a spool, at least valve_horizon.
        match self.law_spool() {
            Some(_) => h.max(self.params.valve_horizon),
            None => h,
        }
    }

    /// The implicit law's samples at the current inputs and state.
    #[inline(always)]
    fn implicit_sample(&self, fb: Feedback, obs: &ObserverState) -> implicit::Sample {
        let (v, e) = self.feedback_signals(fb, obs);
        // With y_filter, the observer's estimates lag by the filter: the law
        // takes v at t_k from them (yfilter.rs), once the observer has seen
        // a sample (before, they are its start values, which do not lag).
        let tau = self.params.y_filter;
        let v = if fb == Feedback::Observer && tau > 0.0 && self.state.have_prev {
            yfilter::velocity(obs, &self.params.observer(), tau)
        } else {
            v
        };
        implicit::Sample {
            y_ref: self.inputs.y_ref,
            y: self.inputs.y,
            v,
            e,
            p: match fb {
                Feedback::FullState => Some((self.inputs.p1, self.inputs.p2)),
                // The observer's chamber pressures with a real sensor, else
                // the steady flow balance of each direction (implicit.rs).
                Feedback::Observer => self.chamber_model().map(|_| {
                    let p = self.catch_up().2;
                    (p[0], p[1])
                }),
            },
            y_int: self.state.y_int,
        }
    }

    /// u_k of the implicit law at one of its samples for a horizon `h`, and
    /// the prediction it came from (None if an enumeration is invalid;
    /// between the samples [`Controller::operating`] holds the last answer).
    fn implicit_solution(&self, h: f64) -> Option<(implicit::Step, implicit::Prediction)> {
        let key = LawKey {
            params: self.params.generation(),
            state: self.state.generation(),
            inputs: self.inputs,
            h,
        };
        self.law_memo.get_or(key, || {
            let obs = self.current_observer();
            let cfg = self.config()?;
            let sample = self.implicit_sample(self.params.feedback()?, &obs);
            Some(self.predict_law(&cfg, h, &sample))
        })
    }

    /// Whether a real position sensor is declared (the one test on the
    /// path of an ideal sensor, kept inline).
    #[inline(always)]
    fn declared(&self) -> bool {
        self.params.y_resolution > 0.0 || self.params.y_noise > 0.0
    }

    /// Whether a real position sensor is declared for the implicit law's
    /// observer feedback: then the observer keeps the chamber pressures
    /// (`sensor.rs`).
    #[inline(always)]
    fn real_sensor(&self) -> bool {
        self.declared()
            && self.params.feedback == Feedback::Observer as i32
            && self.params.is_implicit()
    }

    /// The spool model the law predicts with: the nominal spool, except
    /// with a real sensor declared and full state, where the law samples
    /// slowly enough for the static valve (`sensor.rs`).
    #[inline(always)]
    fn law_spool(&self) -> Option<SpoolModel> {
        if self.declared()
            && self.params.is_implicit()
            && self.params.feedback == Feedback::FullState as i32
        {
            None
        } else {
            self.params.spool_model()
        }
    }

    /// Whether the law predicts with the exact solution of its linearized
    /// model ([`implicit::predict_exact`]): with a real sensor and a valve
    /// declared (the realistic plant), where its horizon is long against
    /// the hydraulic oscillator (`sensor.rs`).
    #[inline(always)]
    fn exact_prediction(&self) -> bool {
        self.declared() && self.params.is_implicit() && self.params.spool_model().is_some()
    }

    /// The observer's model of the chamber pressures, with a real sensor.
    fn chamber_model(&self) -> Option<implicit::ChamberModel> {
        self.real_sensor().then_some(implicit::ChamberModel {
            design: self.params.design,
            hyd: self.params.hydraulics(),
        })
    }

    /// [`implicit::law`], with the nominal spool if the law knows one.
    fn predict_law(
        &self,
        cfg: &Config,
        h: f64,
        sample: &implicit::Sample,
    ) -> (implicit::Step, implicit::Prediction) {
        let p = self.predict(cfg, h, sample);
        (implicit::solve(cfg, &p), p)
    }

    /// [`implicit::predict_exact`] with the law's spool (kept out of line:
    /// only a real sensor with a valve takes it).
    #[cold]
    #[inline(never)]
    fn predict_exact(
        &self,
        cfg: &Config,
        h: f64,
        sample: &implicit::Sample,
    ) -> implicit::Prediction {
        let spool = self.law_spool().map(|sm| (sm, self.state.spool));
        implicit::predict_exact(cfg, &self.params.hydraulics(), h, sample, spool)
    }

    /// [`implicit::predict`], with the nominal spool if the law knows one.
    #[inline]
    fn predict(&self, cfg: &Config, h: f64, sample: &implicit::Sample) -> implicit::Prediction {
        if self.exact_prediction() {
            return self.predict_exact(cfg, h, sample);
        }
        let p = implicit::predict(cfg, &self.params.hydraulics(), h, sample);
        match self.law_spool() {
            Some(sm) => sm.prediction(&p, self.state.spool, cfg.design.s1),
            None => p,
        }
    }

    /// The observer's estimates at the current communication point. With
    /// the implicit law, the observer is brought from the last sample of y
    /// to the current one over the last step (y interpolated linearly
    /// between the two, the nominal model's Ė under the last command as its
    /// known input), so u_k uses estimates at t_k; otherwise it is the state.
    fn current_observer(&self) -> ObserverState {
        self.current_observer_filter().0
    }

    /// [`Controller::current_observer`] and the filtered y it consumed last
    /// (with `y_filter > 0`, the observer sees y through a first-order
    /// low-pass: the filter, stepped exactly on the interpolated samples).
    fn current_observer_filter(&self) -> (ObserverState, f64) {
        let (obs, y_f, _) = self.catch_up();
        (obs, y_f)
    }

    /// [`Controller::current_observer_filter`] and the chamber pressures
    /// (with a real sensor; the state's otherwise) at the current sample.
    fn catch_up(&self) -> (ObserverState, f64, [f64; 2]) {
        let s = &self.state;
        // Between the law's samples the observer keeps its last sample's
        // estimates; it consumes y again at the next one.
        if !(s.have_prev && self.params.is_implicit()) || s.hold_left > 0 {
            return (s.observer, s.y_filt, s.p_hat);
        }
        let key = ObserverKey {
            params: self.params.generation(),
            state: self.state.generation(),
            y: self.inputs.y,
        };
        self.observer_memo.get_or(key, || {
            let op = self.params.observer();
            // h_prev is a step do_step accepted, or one a restored state
            // holds, which load_state checks by the same rule: at most
            // MAX_SUBSTEPS sub-steps (the fallback is never taken).
            let n = substeps(s.h_prev, self.params.observer_step, "observer_step").unwrap_or(1);
            self.work.add(n);
            let dt = s.h_prev / n as f64;
            let f = self
                .factors_memo
                .get_or((dt, op.tau_z2, op.tau_z1), || op.factors(dt));
            let mut obs = s.observer;
            let y = self.inputs.y;
            let tau = self.params.y_filter;
            let gain = yfilter::gain(tau, dt);
            let mut y_f = s.y_filt;
            let chambers = self.chamber_model();
            let mut p_hat = s.p_hat;
            for i in 1..=n {
                let mut y_obs = s.y_prev + (y - s.y_prev) * (i as f64 / n as f64);
                if tau > 0.0 {
                    y_f += gain * (y_obs - y_f);
                    y_obs = y_f;
                }
                obs.step_with(&op, y_obs, &f, &s.e_model_prev);
                if let Some(cm) = &chambers {
                    p_hat = cm.advance(p_hat, obs.y_hat, s.opening_prev, obs.delta, dt);
                }
            }
            // The implicit law brings the loop exactly to rest, where the
            // observer's estimates decay into subnormal numbers that cost
            // about 100 times a normal operation; they are below any physical
            // meaning (< 2.2e-308), so they are set to 0.
            obs.flush_subnormals();
            (obs, y_f, p_hat)
        })
    }

    /// u_k [A], saturated per (4), for the current state and inputs.
    pub fn output_u(&self) -> f64 {
        self.operating().map_or(f64::NAN, |op| op.u)
    }

    /// σ [Pa] of (6) for the current state and inputs.
    pub fn sigma(&self) -> f64 {
        self.operating().map_or(f64::NAN, |op| op.sigma)
    }

    /// Whether the law's command is at or beyond ±u_max.
    pub fn is_saturated(&self) -> bool {
        match (self.config(), self.operating()) {
            (Some(cfg), Some(op)) => cfg.saturated(&op),
            _ => false,
        }
    }

    /// The sub-steps this instance has run since it was made: the
    /// observer's catch-up (implicit law) and the internal steps (explicit
    /// laws, P, PI). Every call adds at most [`MAX_SUBSTEPS`]; the count
    /// is the work of the calls, for tests and benchmarks (not saved in
    /// FMU states).
    pub fn substeps_run(&self) -> u64 {
        self.work.0.get()
    }

    /// The controller's state.
    pub fn state(&self) -> &State {
        &self.state
    }

    pub fn y_int(&self) -> f64 {
        self.state.y_int
    }
    pub fn y_hat(&self) -> f64 {
        self.current_observer().y_hat
    }
    /// v̂: estimate of v + d.
    pub fn v_hat(&self) -> f64 {
        self.current_observer().v_hat
    }
    /// Δ: estimate of E + b·d − δkl·y.
    pub fn e_hat(&self) -> f64 {
        self.current_observer().delta
    }
    /// z1 of (28).
    pub fn z1(&self) -> f64 {
        self.current_observer().z1
    }
    /// z2 of (29).
    pub fn z2(&self) -> f64 {
        self.current_observer().z2
    }
    /// C1..C4 for the current parameters.
    pub fn gains(&self) -> Gains {
        self.params.gains()
    }

    /// The (v, E) the surface uses.
    fn feedback_signals(&self, fb: Feedback, obs: &ObserverState) -> (f64, f64) {
        match fb {
            Feedback::FullState => (
                self.inputs.v,
                self.params.design.s1 * self.inputs.p1 - self.params.design.s2 * self.inputs.p2,
            ),
            // v̂ estimates v + d, the physical velocity (0 at rest); Δ estimates
            // E + b·d − δkl·y, which at the perturbed plant's rest equals kl·y.
            Feedback::Observer => (obs.v_hat, obs.delta),
        }
    }

    /// Checks the parameters; the message names the parameter, value and rule.
    fn check(&self) -> Result<(Config, Feedback), String> {
        let p = &self.params;
        let law = Law::from_index(p.law)
            .ok_or_else(|| format!("law = {} is not an item of LawType (1..=5)", p.law))?;
        let switching = Switching::from_index(p.switching).ok_or_else(|| {
            format!(
                "switching = {} is not an item of SwitchingType (1..=3)",
                p.switching
            )
        })?;
        let feedback = Feedback::from_index(p.feedback).ok_or_else(|| {
            format!(
                "feedback = {} is not an item of FeedbackType (1..=2)",
                p.feedback
            )
        })?;
        let anti_windup = AntiWindup::from_index(p.antiwindup).ok_or_else(|| {
            format!(
                "antiwindup = {} is not an item of AntiWindupType (1..=2)",
                p.antiwindup
            )
        })?;
        let discretization = Discretization::from_index(p.discretization).ok_or_else(|| {
            format!(
                "discretization = {} is not an item of DiscretizationType (1..=2)",
                p.discretization
            )
        })?;
        if let Some((name, v)) = INFO.non_finite_parameter(self) {
            return Err(format!(
                "{name} = {} is not finite",
                exact_of(&INFO, name, v)
            ));
        }
        let positive = |v: f64, name: &str, why: &str| -> Result<(), String> {
            if v > 0.0 {
                Ok(())
            } else {
                Err(format!(
                    "{name} = {} violates {name} > 0{why}",
                    exact_of(&INFO, name, v)
                ))
            }
        };
        let non_negative = |v: f64, name: &str| -> Result<(), String> {
            if v >= 0.0 {
                Ok(())
            } else {
                Err(format!(
                    "{name} = {} violates {name} >= 0",
                    exact_of(&INFO, name, v)
                ))
            }
        };
        let d = &p.design;
        non_negative(d.m, "m")?;
        non_negative(d.m0, "m0")?;
        positive(d.m + d.m0, "m + m0", "")?;
        positive(d.s1, "S1", "")?;
        positive(d.s2, "S2", "")?;
        non_negative(d.b, "b")?;
        non_negative(d.kl, "kl")?;
        positive(p.u_max, "u_max", " (eq. 4)")?;
        positive(p.internal_step, "internal_step", "")?;
        positive(p.observer_step, "observer_step", "")?;
        non_negative(p.observer_horizon, "observer_horizon")?;
        non_negative(p.valve_bandwidth, "valve_bandwidth")?;
        if p.valve_bandwidth > 0.0 {
            let with = " (with valve_bandwidth > 0)";
            positive(p.valve_damping, "valve_damping", with)?;
            non_negative(p.valve_horizon, "valve_horizon")?;
        }
        non_negative(p.y_filter, "y_filter")?;
        non_negative(p.y_resolution, "y_resolution")?;
        non_negative(p.y_noise, "y_noise")?;
        let hyd = &p.hydraulics;
        let nominal = " (nominal model of discretization = implicit)";
        positive(hyd.bulk, "B", nominal)?;
        positive(hyd.v0, "V0", nominal)?;
        positive(hyd.k, "k", nominal)?;
        non_negative(hyd.pr, "Pr")?;
        if hyd.ps <= hyd.pr {
            return Err(format!(
                "Ps = {} violates Ps > Pr = {}{nominal}",
                exact(hyd.ps, "Pa"),
                exact(hyd.pr, "Pa")
            ));
        }
        positive(p.l1, "L1", " (eq. 25)")?;
        positive(p.l2, "L2", " (eq. 26)")?;
        positive(p.l3, "L3", " (eq. 27)")?;
        positive(
            p.tau_z2,
            "tau_z2",
            " (equivalent-injection filter of eq. 29)",
        )?;
        positive(
            p.tau_z1,
            "tau_z1",
            " (equivalent-injection filter of eq. 28)",
        )?;
        match switching {
            Switching::Tanh => positive(p.a, "A", " (required by switching = tanh)")?,
            Switching::Sat => positive(p.phi, "phi", " (required by switching = sat)")?,
            Switching::Sign => {}
        }
        match law {
            Law::P => positive(p.k0, "k0", " (required by law = P)")?,
            Law::Pi | Law::PiAntiWindup => {
                non_negative(p.k0, "k0")?;
                positive(p.ki, "ki", &format!(" (required by law = {})", law.name()))?;
                if law == Law::PiAntiWindup && anti_windup == AntiWindup::BackCalculation {
                    positive(
                        p.tt,
                        "Tt",
                        " (back-calculation tracking time, required by law = PI_antiwindup with antiwindup = back_calculation)",
                    )?;
                }
            }
            Law::Ismc | Law::IsmcRealizable => {
                positive(
                    p.lambda,
                    "lambda",
                    &format!(" (pole of eq. 12, required by law = {})", law.name()),
                )?;
            }
        }
        let gains = p.gains();
        if !gains.all_finite() {
            return Err(format!(
                "non-finite gains C1 = {}, C2 = {}, C3 = {}, C4 = {} from lambda = {} \
                 (eqs. 9, 13-15 need finite lambda^3*(m+m0)/S1)",
                exact_of(&INFO, "C1", gains.c1),
                exact_of(&INFO, "C2", gains.c2),
                exact_of(&INFO, "C3", gains.c3),
                exact_of(&INFO, "C4", gains.c4),
                exact_of(&INFO, "lambda", p.lambda)
            ));
        }
        if law == Law::IsmcRealizable {
            let lmin = p.design().lambda_min();
            let realizable = p.lambda > lmin && gains.c3 > 0.0;
            if !realizable {
                return Err(format!(
                    "lambda = {} violates eq. (21) lambda > sqrt(kl/(3*(m+m0))) = {} \
                     (C3 = {} must be > 0 so that C4/C3 > 0, eq. 20), required by law = ISMC_realizable",
                    exact_of(&INFO, "lambda", p.lambda),
                    exact(lmin, "1/s"),
                    exact_of(&INFO, "C3", gains.c3)
                ));
            }
            // Eq. (19) with sigma of (6) is der(y_int) = -(C4/C3)*y_int + ...;
            // the explicit sub-step is stable only for internal_step*C4/C3 < 2
            // (the implicit law takes sigma at the end of the step: no bound).
            let stiffness = p.internal_step * gains.c4 / gains.c3;
            if discretization == Discretization::Explicit
                && (stiffness.is_nan() || stiffness >= 2.0)
            {
                return Err(format!(
                    "internal_step*C4/C3 = {} must be < 2 for the explicit sub-steps of eq. (19) \
                     to be stable (internal_step = {}, C4/C3 = {} with lambda = {} close to the \
                     eq. (21) bound {}); reduce internal_step or raise lambda",
                    num(stiffness),
                    exact_of(&INFO, "internal_step", p.internal_step),
                    exact(gains.c4 / gains.c3, "1/s"),
                    exact_of(&INFO, "lambda", p.lambda),
                    exact(lmin, "1/s")
                ));
            }
        }
        if law == Law::PiAntiWindup && anti_windup == AntiWindup::BackCalculation && {
            let r = p.internal_step / p.tt;
            r.is_nan() || r >= 2.0
        } {
            return Err(format!(
                "internal_step/Tt = {} must be < 2 for the explicit sub-steps of the \
                 back-calculation integrator to be stable (internal_step = {}, Tt = {})",
                num(p.internal_step / p.tt),
                exact_of(&INFO, "internal_step", p.internal_step),
                exact_of(&INFO, "Tt", p.tt)
            ));
        }
        let cfg = Config {
            law,
            switching,
            anti_windup,
            k0: p.k0,
            ki: p.ki,
            tt: p.tt,
            a: p.a,
            phi: p.phi,
            u_max: p.u_max,
            gains,
            design: p.design(),
        };
        Ok((cfg, feedback))
    }

    /// One explicit step: the law and the observer together in
    /// ceil(h/internal_step) sub-steps, the inputs held at their t_k samples
    /// and y interpolated from the previous sample to this one.
    fn explicit_step(
        &mut self,
        cfg: &Config,
        feedback: Feedback,
        h: f64,
        log: &mut dyn Log,
    ) -> Result<(), String> {
        let n = substeps(h, self.params.internal_step, "internal_step")?;
        self.work.add(n);
        let dt = h / n as f64;
        let op = self.params.observer();
        let factors = self
            .factors_memo
            .get_or((dt, op.tau_z2, op.tau_z1), || op.factors(dt));
        let Inputs { y_ref, y, .. } = self.inputs;
        self.warn_explicit_step(cfg, feedback, h, log);
        // On a copy, written back once (each write of the state takes a new generation).
        let mut s = *self.state;
        let y_from = if s.have_prev { s.y_prev } else { y };
        for i in 1..=n {
            let (v, e) = self.feedback_signals(feedback, &s.observer);
            let at = cfg.evaluate(y_ref, y, v, e, s.y_int);
            s.y_int += dt * cfg.y_int_rate(&at);
            let y_obs = y_from + (y - y_from) * (i as f64 / n as f64);
            s.observer.step(&op, y_obs, &factors);
        }
        *self.state = s;
        Ok(())
    }

    /// One implicit step: u_k as output at t_k, then y_int(t_k + h)
    /// consistent with it; the observer keeps its estimates at t_k (brought
    /// up to this sample) and the model's Ė under u_k, for the next step.
    /// Returns the law's answer that u_k came from.
    fn implicit_step(
        &mut self,
        cfg: &Config,
        feedback: Feedback,
        h: f64,
    ) -> Result<implicit::Step, String> {
        substeps(h, self.params.observer_step, "observer_step")?;
        // Everything below comes from the state and inputs u_k was read from,
        // and the state is written only at the end: the law is solved once
        // per communication point (the memo's solution), and the u that
        // y_int, the spool model and the observer's known input take over the
        // step is the u read at t_k.
        let (obs, y_filt, p_hat) = self.catch_up();
        let (period, horizon) = (self.sampling_period(), self.horizon());
        let (step, pred) = self
            .implicit_solution(horizon)
            .ok_or_else(|| "invalid enumeration parameter".to_string())?;
        let hyd = self.params.hydraulics();
        let sample = self.implicit_sample(feedback, &obs);
        // y_int advances by h at the σ the law aims at: σ(t_k + h), predicted
        // again if the master changed the step, or σ(t_k + horizon) when the
        // observer's horizon is longer than the step.
        let target = if horizon == h || horizon > period {
            pred
        } else {
            self.predict(cfg, h, &sample)
        };
        let y_int = implicit::y_int_next(cfg, &target, h, &sample, step.u);
        // The observer's known input: Ė of the law's one-step model, from the
        // observer's own estimates (so it uses y and u only, whatever the feedback).
        let e_model = match feedback {
            Feedback::Observer if self.exact_prediction() => {
                implicit::e_model_of_gains(&pred, step.u)
            }
            Feedback::Observer => pred.e_model(step.u, cfg.design.s1),
            Feedback::FullState => implicit::e_model(cfg, &hyd, sample.y, obs.delta, step.u),
        };
        let spool = self.state.spool;
        let law_spool = self.law_spool();
        let e_model = match law_spool {
            None => e_model,
            Some(sm) => {
                let own = match feedback {
                    Feedback::Observer => pred,
                    Feedback::FullState => {
                        let own = self.implicit_sample(Feedback::Observer, &obs);
                        implicit::predict(cfg, &hyd, h, &own)
                    }
                };
                // The opening's mean over the step.
                sm.e_model(&own, spool, step.u, h)
            }
        };
        // The opening the chamber model takes over the step: the spool
        // model's mean where the law uses it, else u (the static valve).
        let opening = law_spool.map_or(step.u, |sm| sm.integral(spool, step.u, h) / h);
        let spool = self
            .params
            .spool_model()
            .map_or(spool, |sm| sm.advance(spool, step.u, h));
        let y_first = self.inputs.y;
        let s = &mut *self.state;
        s.p_hat = p_hat;
        s.opening_prev = if opening.is_finite() { opening } else { 0.0 };
        s.y_int = y_int;
        s.observer = obs;
        s.e_model_prev = e_model;
        s.spool = spool;
        // The filter starts at the first sample of y.
        s.y_filt = if s.have_prev { y_filt } else { y_first };
        Ok(step)
    }

    /// A communication step between the law's samples: u stays held, and
    /// the time since the last sample, which the observer catches up over
    /// at the next one, grows by `h` (refused past [`MAX_SUBSTEPS`]).
    fn hold_step(&mut self, h: f64) -> Result<(), String> {
        let span = self.state.h_prev + h;
        substeps(span, self.params.observer_step, "observer_step")?;
        let s = &mut *self.state;
        s.h_prev = span;
        s.hold_left -= 1;
        Ok(())
    }

    /// Logs once, as advice (the step's status stays fmi2OK), that the
    /// implicit law is stepped outside the steps where it is measured to
    /// settle without chattering.
    fn warn_implicit_step(&mut self, cfg: &Config, feedback: Feedback, h: f64, log: &mut dyn Log) {
        let (lo, hi) = IMPLICIT_STEPS;
        if self.state.warned_step || (lo * (1.0 - 1e-9)..=hi * (1.0 + 1e-9)).contains(&h) {
            return;
        }
        self.state.warned_step = true;
        log.warning(&format!(
            "communication step h = {} lies outside {lo:e} s ... {hi:e} s, the steps \
             where discretization = implicit is measured to settle without chattering \
             with law = {}, feedback = {} (the controller's README gives the figures)",
            exact(h, "s"),
            cfg.law.name(),
            feedback.name()
        ));
    }

    /// Logs once, as advice (the step's status stays fmi2OK), that an
    /// explicit sliding-mode law is stepped above the limit where it chatters,
    /// or with the observer above the step where it settles.
    fn warn_explicit_step(&mut self, cfg: &Config, feedback: Feedback, h: f64, log: &mut dyn Log) {
        if self.state.warned_step || !cfg.law.is_sliding() {
            return;
        }
        if feedback == Feedback::Observer && h > EXPLICIT_OBSERVER_STEP * (1.0 + 1e-9) {
            self.state.warned_step = true;
            log.warning(&format!(
                "communication step h = {} is above {}, the largest step where \
                 discretization = explicit settles with feedback = observer (its loop \
                 limit-cycles from 1e-4 s on); set discretization = implicit or reduce h",
                exact(h, "s"),
                tm(EXPLICIT_OBSERVER_STEP)
            ));
            return;
        }
        let limit = implicit::explicit_step_limit(cfg, &self.params.hydraulics());
        if h > limit {
            self.state.warned_step = true;
            log.warning(&format!(
                "communication step h = {} is above {}, the limit above which \
                 discretization = explicit chatters with law = {} (the valve's one-step \
                 change of sigma, h*G0*u_max/S1, exceeds {}); \
                 set discretization = implicit or reduce h",
                exact(h, "s"),
                tm(limit),
                cfg.law.name(),
                implicit::LIMIT_RULE
            ));
        }
    }

    /// Resets the states to their start values.
    fn reset_state(&mut self) {
        let p = &self.params;
        self.state = Tracked::new(State {
            y_int: 0.0,
            observer: ObserverState::start(p.y_hat_start, p.v_hat_start, p.e_hat_start),
            y_prev: self.inputs.y,
            have_prev: false,
            h_prev: 0.0,
            e_model_prev: EModel::default(),
            warned_step: false,
            spool: [0.0; 2],
            y_filt: self.inputs.y,
            p_hat: [0.5 * (p.hydraulics.ps + p.hydraulics.pr); 2],
            opening_prev: 0.0,
            held: implicit::Step::default(),
            hold_left: 0,
        });
    }
}

/// Names of the saved states, in the order of [`Model::save_state`].
const STATE_NAMES: [&str; 19] = [
    "y_int",
    "y_hat",
    "v_hat",
    "E_hat",
    "z2",
    "z1",
    "y_prev",
    "h_prev",
    "valve_prev",
    "stiffness_prev",
    "spool_hat",
    "spool_rate_hat",
    "y_filt",
    "P1_hat",
    "P2_hat",
    "opening_prev",
    "u_held",
    "sigma_held",
    "u_raw_held",
];

/// The communication steps where the implicit law is measured to settle
/// without chattering, with full state and with the observer [s].
const IMPLICIT_STEPS: (f64, f64) = (2e-6, 2e-3);

/// The largest step where the explicit law settles with the observer [s].
const EXPLICIT_OBSERVER_STEP: f64 = 1e-5;

/// The largest number of sub-steps one FMI call runs: the internal steps
/// of one communication step (`internal_step`, explicit laws, P, PI), or
/// the observer's catch-up over the last step (`observer_step`, implicit
/// law), which the first read of an output at a communication point, or
/// the step itself, runs. `fmi2DoStep` refuses a step that needs more, and
/// a restored FMU state whose `h_prev` would need more for its catch-up is
/// refused when it is set (deserialized), so no call runs more than this
/// (about 2 ms of the observer's sub-steps on the build machines).
pub const MAX_SUBSTEPS: f64 = 1e5;

/// ceil(h/step) sub-steps (at least 1), or why h needs too many.
#[inline]
fn substeps(h: f64, step: f64, name: &str) -> Result<u64, String> {
    let ratio = h / step * (1.0 - 1e-12);
    if ratio.is_nan() || ratio > MAX_SUBSTEPS {
        return Err(too_many_substeps(h, step, name));
    }
    Ok((ratio.ceil() as u64).max(1))
}

#[cold]
#[inline(never)]
fn too_many_substeps(h: f64, step: f64, name: &str) -> String {
    format!(
        "h = {} needs more than {MAX_SUBSTEPS:e} internal steps of {name} = {}",
        exact(h, "s"),
        exact(step, "s")
    )
}

const STATE_MAGIC: &[u8; 8] = b"ISMCst06";

impl Model for Controller {
    fn info() -> &'static ModelInfo<Self> {
        &INFO
    }

    fn blank() -> Self {
        Controller {
            inputs: Inputs {
                y_ref: 0.0,
                y: 0.0,
                v: 0.0,
                p1: 0.0,
                p2: 0.0,
            },
            params: Tracked::new(Params {
                law: 0,
                switching: 0,
                feedback: 0,
                antiwindup: 0,
                discretization: 0,
                k0: 0.0,
                ki: 0.0,
                tt: 0.0,
                lambda: 0.0,
                a: 0.0,
                phi: 0.0,
                u_max: 0.0,
                design: Design {
                    m: 0.0,
                    m0: 0.0,
                    s1: 0.0,
                    s2: 0.0,
                    b: 0.0,
                    kl: 0.0,
                },
                l1: 0.0,
                l2: 0.0,
                l3: 0.0,
                y_hat_start: 0.0,
                v_hat_start: 0.0,
                e_hat_start: 0.0,
                tau_z2: 0.0,
                tau_z1: 0.0,
                internal_step: 0.0,
                observer_step: 0.0,
                observer_horizon: 0.0,
                hydraulics: Hydraulics {
                    bulk: 0.0,
                    ps: 0.0,
                    pr: 0.0,
                    v0: 0.0,
                    k: 0.0,
                },
                valve_bandwidth: 0.0,
                valve_damping: 0.0,
                valve_horizon: 0.0,
                y_filter: 0.0,
                y_resolution: 0.0,
                y_noise: 0.0,
            }),
            state: Tracked::new(State {
                y_int: 0.0,
                observer: ObserverState::start(0.0, 0.0, 0.0),
                y_prev: 0.0,
                have_prev: false,
                h_prev: 0.0,
                e_model_prev: EModel::default(),
                warned_step: false,
                spool: [0.0; 2],
                y_filt: 0.0,
                p_hat: [0.0; 2],
                opening_prev: 0.0,
                held: implicit::Step::default(),
                hold_left: 0,
            }),
            law_memo: Memo::default(),
            observer_memo: Memo::default(),
            factors_memo: Memo::default(),
            config_memo: Memo::default(),
            work: Work::default(),
        }
    }

    fn initialize(&mut self, log: &mut dyn Log) -> Result<(), String> {
        let (cfg, feedback) = self.check()?;
        self.reset_state();
        if log.enabled("logEvents") {
            let g = cfg.gains;
            log.event(
                "logEvents",
                &format!(
                    "law = {}, switching = {}, feedback = {}; C1 = {}, C2 = {}, C3 = {}, C4 = {}; \
                     lambda = {} (eq. 21 bound {})",
                    cfg.law.name(),
                    cfg.switching.name(),
                    feedback.name(),
                    exact_of(&INFO, "C1", g.c1),
                    exact_of(&INFO, "C2", g.c2),
                    exact_of(&INFO, "C3", g.c3),
                    exact_of(&INFO, "C4", g.c4),
                    exact_of(&INFO, "lambda", self.params.lambda),
                    exact_of(&INFO, "lambda", cfg.design.lambda_min())
                ),
            );
        }
        Ok(())
    }

    /// The gains k0, ki, Tt, lambda, A, phi and u_max are tunable: a change
    /// between steps is checked by the same rules as at initialization and
    /// takes effect at the next step, without resetting any state.
    fn retune(&mut self, _log: &mut dyn Log) -> Result<(), String> {
        self.check().map(|_| ())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        let fail = |message: String| StepError { t_good: t, message };
        let good_h = h.is_finite() && h > 0.0;
        if !good_h {
            return Err(fail(format!(
                "communication step h = {} must be > 0",
                exact(h, "s")
            )));
        }
        let (cfg, feedback) = match (self.config(), self.params.feedback()) {
            (Some(c), Some(f)) => (c, f),
            _ => return Err(fail("invalid enumeration parameter".to_string())),
        };
        if self.state.hold_left > 0 {
            return self.hold_step(h).map_err(fail);
        }
        let saved = self.state;
        let y = self.inputs.y;
        if self.params.is_implicit() {
            // The law's sample: its command holds for n steps of h.
            let n = self.law_samples(h);
            let held = self
                .implicit_step(&cfg, feedback, h * n as f64)
                .map_err(|e| {
                    if n > 1 {
                        fail(format!(
                            "{e}: the law samples every {n} steps of h = {} (its period \
                             from valve_bandwidth = {}, sensor.rs)",
                            exact(h, "s"),
                            exact(self.params.valve_bandwidth, "Hz")
                        ))
                    } else {
                        fail(e)
                    }
                })?;
            self.warn_implicit_step(&cfg, feedback, h, log);
            let s = &mut *self.state;
            s.hold_left = n - 1;
            s.held = held;
        } else {
            self.explicit_step(&cfg, feedback, h, log).map_err(fail)?;
        }
        let s = &mut *self.state;
        s.y_prev = y;
        s.have_prev = true;
        s.h_prev = h;
        if !(self.state.y_int.is_finite() && self.state.observer.is_finite()) {
            self.state = saved;
            return Err(fail(format!(
                "controller state became non-finite in [{}, {}]",
                exact(t, "s"),
                exact(t + h, "s")
            )));
        }
        Ok(())
    }

    /// Inputs and parameters are variables, saved by the layer; this is
    /// the rest: the integral and observer states.
    ///
    /// Format `ISMCst06`: the magic, the 19 reals of [`STATE_NAMES`], two
    /// booleans and the count `hold_left` (`ISMCst05` had 16 reals and no
    /// count: the law's held answer joined it, with its own sampling
    /// period). What [`Model::load_state`] accepts: every real finite
    /// (`u_raw_held` may be ±∞, the command of a valve without authority),
    /// `h_prev >= 0`, with the implicit law `h_prev` within [`MAX_SUBSTEPS`]
    /// steps of `observer_step` (the catch-up the first read runs; while
    /// `hold_left > 0` each step checks the catch-up it adds), and
    /// `hold_left <= MAX_SUBSTEPS`; a state beyond is refused, not clipped,
    /// so the instance keeps the state it had. Every state this FMU writes
    /// meets the rule (`fmi2DoStep` refuses a longer step).
    fn save_state(&self, w: &mut Writer) {
        w.u64(u64::from_le_bytes(*STATE_MAGIC));
        let s = &self.state;
        let (o, m) = (&s.observer, &s.e_model_prev);
        w.f64s(&[
            s.y_int,
            o.y_hat,
            o.v_hat,
            o.delta,
            o.z2,
            o.z1,
            s.y_prev,
            s.h_prev,
            m.valve,
            m.stiffness,
            s.spool[0],
            s.spool[1],
            s.y_filt,
            s.p_hat[0],
            s.p_hat[1],
            s.opening_prev,
            s.held.u,
            s.held.sigma,
            s.held.u_raw,
        ]);
        w.bool(s.have_prev);
        w.bool(s.warned_step);
        w.u64(s.hold_left);
    }

    fn load_state(&mut self, r: &mut Reader) -> Result<(), String> {
        if r.u64()? != u64::from_le_bytes(*STATE_MAGIC) {
            return Err("not an IntegralSMC state (bad magic)".to_string());
        }
        let all: [f64; 19] = r.f64s()?;
        let have_prev = r.bool()?;
        let warned_step = r.bool()?;
        let hold_left = r.u64()?;
        r.finish()?;
        let bad = |(x, name): &(&f64, &str)| {
            if *name == "u_raw_held" {
                x.is_nan()
            } else {
                !x.is_finite()
            }
        };
        if let Some((x, name)) = all.iter().zip(STATE_NAMES).find(bad) {
            return Err(format!("state holds a non-finite {name} = {x}"));
        }
        if hold_left as f64 > MAX_SUBSTEPS {
            return Err(format!(
                "state holds hold_left = {hold_left}, more than {MAX_SUBSTEPS:e} steps of a held command"
            ));
        }
        if let Some((name, x)) = INFO.non_finite_settable(self) {
            return Err(format!("state holds a non-finite {name} = {x}"));
        }
        let [
            y_int,
            y_hat,
            v_hat,
            delta,
            z2,
            z1,
            y_prev,
            h_prev,
            valve,
            stiffness,
            spool_hat,
            spool_rate_hat,
            y_filt,
            p1_hat,
            p2_hat,
            opening_prev,
            u_held,
            sigma_held,
            u_raw_held,
        ] = all;
        // h_prev sets the sub-steps of the observer's next catch-up, which
        // the implicit law runs at the first read after the state is set:
        // a state asking for more than MAX_SUBSTEPS of them is refused (a
        // state this FMU wrote never does: do_step refuses such a step).
        if h_prev < 0.0 {
            return Err(format!(
                "state holds a negative h_prev = {}",
                exact(h_prev, "s")
            ));
        }
        if h_prev > 0.0 && self.params.is_implicit() {
            substeps(h_prev, self.params.observer_step, "observer_step").map_err(|e| {
                format!(
                    "state holds h_prev = {}, the observer's catch-up at the next read: {e}",
                    exact(h_prev, "s")
                )
            })?;
        }
        self.state = Tracked::new(State {
            y_int,
            observer: ObserverState {
                y_hat,
                v_hat,
                delta,
                z2,
                z1,
            },
            y_prev,
            have_prev,
            h_prev,
            e_model_prev: EModel { valve, stiffness },
            warned_step,
            spool: [spool_hat, spool_rate_hat],
            y_filt,
            p_hat: [p1_hat, p2_hat],
            opening_prev,
            held: implicit::Step {
                sigma: sigma_held,
                u_raw: u_raw_held,
                u: u_held,
            },
            hold_left,
        });
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// The variable table.

static UNITS: &[Unit] = &[
    units::ONE,
    units::METRE,
    units::M_PER_S,
    units::M_PER_S2,
    units::M_S,
    units::M2,
    units::SECOND,
    units::PER_SECOND,
    units::KG,
    units::NEWTON,
    units::N_PER_S,
    units::N_PER_M,
    units::N_S_PER_M,
    units::PASCAL,
    units::PER_PASCAL,
    units::PA_S_PER_M,
    units::PA_PER_M,
    units::PA_PER_M_S,
    units::AMPERE,
    units::A_PER_M,
    units::A_PER_M_S,
    units::M3,
    units::FLOW_GAIN,
    units::HERTZ,
];

static LAW_TYPE: EnumType = EnumType {
    name: "LawType",
    description: "Control law.",
    items: &[
        ("P", "u = k0*(y_ref - y)"),
        (
            "PI",
            "u = k0*(y_ref - y) - ki*y_int, der(y_int) = y - y_ref",
        ),
        (
            "PI_antiwindup",
            "PI with the anti-windup scheme chosen by the parameter antiwindup",
        ),
        (
            "ISMC",
            "integral sliding mode, eqs. (5)-(6): u = -u_max*switch(sigma), der(y_int) = y - y_ref",
        ),
        (
            "ISMC_realizable",
            "integral sliding mode with realizable reference, eq. (19): der(y_int) = y - y_ref - sigma/C3",
        ),
    ],
};

static SWITCHING_TYPE: EnumType = EnumType {
    name: "SwitchingType",
    description: "Function replacing sign(sigma) in eq. (5).",
    items: &[
        ("sign", "sign(sigma)"),
        ("tanh", "tanh(A*sigma)"),
        ("sat", "max(-1, min(1, sigma/phi))"),
    ],
};

static ANTIWINDUP_TYPE: EnumType = EnumType {
    name: "AntiWindupType",
    description: "Anti-windup scheme of law = PI_antiwindup.",
    items: &[
        (
            "clamping",
            "conditional integration: der(y_int) = 0 while u is saturated and integrating would drive it further out",
        ),
        (
            "back_calculation",
            "back-calculation: der(y_int) = y - y_ref - (sat(u) - u)/(ki*Tt)",
        ),
    ],
};

static DISCRETIZATION_TYPE: EnumType = EnumType {
    name: "DiscretizationType",
    description: "Discretization of the sliding-mode laws at the communication step.",
    items: &[
        (
            "explicit",
            "u_k = -u_max*switch(sigma_k), y_int in internal sub-steps; chatters above a step limit",
        ),
        (
            "implicit",
            "backward Euler (Acary-Brogliato): u_k puts sigma(t_k + h) of the nominal model on the switching law",
        ),
    ],
};

static FEEDBACK_TYPE: EnumType = EnumType {
    name: "FeedbackType",
    description: "Where the sliding surface takes the velocity and the force E.",
    items: &[
        ("full_state", "measured v and E = S1*P1 - S2*P2"),
        (
            "observer",
            "v_hat and E_hat of the sliding-mode observer (25)-(29); v, P1, P2 are ignored",
        ),
    ],
};

const ALL_INPUTS: &[&str] = &["y_ref", "y", "v", "P1", "P2"];
const P_MID: f64 = 15.05e6;

fn set_y_hat_start(c: &mut Controller, x: f64) {
    c.params.y_hat_start = x;
    c.state.observer.y_hat = x;
}

fn set_v_hat_start(c: &mut Controller, x: f64) {
    c.params.v_hat_start = x;
    c.state.observer.v_hat = x;
    c.state.observer.z2 = x;
}

fn set_e_hat_start(c: &mut Controller, x: f64) {
    c.params.e_hat_start = x;
    c.state.observer.delta = x;
    c.state.observer.z1 = x;
}

#[rustfmt::skip]
static VARIABLES: &[Variable<Controller>] = &[
    input("y_ref", "Reference rod position y_ref.").nominal(0.1).real("m", 0.2, field!(inputs.y_ref)),
    input("y", "Measured rod position y.").nominal(0.1).real("m", 0.0, field!(inputs.y)),
    input("v", "Rod velocity v (state of eq. 1c); used only with feedback = full_state.")
        .nominal(1.0).real("m/s", 0.0, field!(inputs.v)),
    input("P1", "Chamber pressure P1 (absolute); used only with feedback = full_state.")
        .nominal(1e7).real("Pa", P_MID, field!(inputs.p1)),
    input("P2", "Chamber pressure P2 (absolute); used only with feedback = full_state.")
        .nominal(1e7).real("Pa", P_MID, field!(inputs.p2)),
    parameter("law", "Control law.")
        .enumeration(&LAW_TYPE, Law::IsmcRealizable as i32, field!(params.law)),
    parameter("switching", "Switching function of the sliding-mode laws.")
        .enumeration(&SWITCHING_TYPE, Switching::Sign as i32, field!(params.switching)),
    parameter("feedback", "Source of v and E in the sliding surface (6).")
        .enumeration(&FEEDBACK_TYPE, Feedback::FullState as i32, field!(params.feedback)),
    parameter("antiwindup", "Anti-windup scheme of law = PI_antiwindup: conditional integration (clamping) or back-calculation with tracking time Tt.")
        .enumeration(&ANTIWINDUP_TYPE, AntiWindup::Clamping as i32, field!(params.antiwindup)),
    parameter("k0", "Proportional gain of P, PI, PI_antiwindup.")
        .min(0.0).tunable().real("A/m", 0.5, field!(params.k0)),
    parameter("ki", "Integral gain of PI, PI_antiwindup.")
        .min(0.0).tunable().real("A/(m.s)", 0.5, field!(params.ki)),
    parameter("Tt", "Tracking time constant Tt of antiwindup = back_calculation (law = PI_antiwindup): der(y_int) gets -(sat(u) - u)/(ki*Tt).")
        .min(0.0).tunable().real("s", 1.0, field!(params.tt)),
    parameter("lambda", "Triple pole -lambda of the sliding dynamics (12); ISMC_realizable needs lambda > sqrt(kl/(3*(m+m0))) (21).")
        .min(0.0).tunable().real("1/s", 90.0, field!(params.lambda)),
    parameter("A", "Slope of switching = tanh: tanh(A*sigma).")
        .min(0.0).tunable().real("1/Pa", 2e-6, field!(params.a)),
    parameter("phi", "Boundary-layer width of switching = sat: sat(sigma/phi).")
        .min(0.0).tunable().real("Pa", 5e5, field!(params.phi)),
    parameter("u_max", "Valve current limit of the saturation (4).")
        .min(1e-6).tunable().real("A", 0.02, field!(params.u_max)),
    parameter("m", "Nominal load mass (design).").min(0.0).real("kg", 20.0, field!(params.design.m)),
    parameter("m0", "Nominal rod mass (design).").min(0.0).real("kg", 50.0, field!(params.design.m0)),
    parameter("S1", "Piston area, chamber 1 (design).").min(1e-6).real("m2", 3.1e-3, field!(params.design.s1)),
    parameter("S2", "Piston area, chamber 2 (design).").min(1e-6).real("m2", 1.5e-3, field!(params.design.s2)),
    parameter("b", "Nominal friction coefficient (design).").min(0.0).real("N.s/m", 590.0, field!(params.design.b)),
    parameter("kl", "Nominal spring constant (design); E_e = kl*y_ref in sigma.")
        .min(0.0).real("N/m", 125000.0, field!(params.design.kl)),
    parameter("L1", "Observer gain L1 of eq. (25).").min(0.0).real("N/s", 1e7, field!(params.l1)),
    parameter("L2", "Observer gain L2 of eq. (26).").min(0.0).real("m/s2", 3000.0, field!(params.l2)),
    parameter("L3", "Observer gain L3 of eq. (27).").min(0.0).real("m/s", 30.0, field!(params.l3)),
    parameter("y_hat_start", "Observer start y_hat(0).")
        .real("m", -0.1, Access { get: |c| c.params.y_hat_start, set: set_y_hat_start }),
    parameter("v_hat_start", "Observer start v_hat(0).")
        .real("m/s", 0.0, Access { get: |c| c.params.v_hat_start, set: set_v_hat_start }),
    parameter("E_hat_start", "Observer start Delta(0) (E_hat).")
        .real("N", 0.0, Access { get: |c| c.params.e_hat_start, set: set_e_hat_start }),
    parameter("tau_z2", "Time constant of the first-order filter giving z2 = [v_hat + L3*sign(y - y_hat)]_eq (29), Utkin's equivalent-control method; choose >= the communication step.")
        .min(0.0).real("s", TAU_Z2_DEFAULT, field!(params.tau_z2)),
    parameter("tau_z1", "Time constant of the first-order filter giving z1 = [Delta + (m+m0)*L2*sign(z2 - v_hat)]_eq (28); choose >= the communication step.")
        .min(0.0).real("s", TAU_Z1_DEFAULT, field!(params.tau_z1)),
    parameter("internal_step", "Largest internal integration step: each communication step h is split into ceil(h/internal_step) equal sub-steps.")
        .min(1e-9).real("s", 1e-6, field!(params.internal_step)),
    output("u", "Valve current u_k, saturated per (4); direct feedthrough, held over the communication step. With the implicit law and a real sensor and valve declared (y_resolution or y_noise > 0, valve_bandwidth > 0), the law samples at the shortest multiple of the step over which the told valve responds and u is held between its samples.")
        .depends_on(ALL_INPUTS).initial_depends_on(U_INIT).real_out("A", Controller::output_u),
    output("sigma", "Sliding surface sigma of (6) at the current inputs (at the law's last sample, where it samples slower than the step).")
        .depends_on(ALL_INPUTS).initial_depends_on(SIGMA_INIT).real_out("Pa", Controller::sigma),
    output("y_int", "Integral state y_int (integral of y - y_ref, with the law's correction; 0 for P).")
        .initial_depends_on(&[]).real_out("m.s", Controller::y_int),
    output("y_hat", "Observer estimate of y (27); with discretization = implicit, brought up to the current sample of y (the law's last sample, where it samples slower than the step).")
        .depends_on(&["y"]).nominal(0.1).initial_depends_on(&["y_hat_start"]).real_out("m", Controller::y_hat),
    output("v_hat", "Observer estimate of v + d (26), at the current sample of y with discretization = implicit.")
        .depends_on(&["y"]).nominal(1.0).initial_depends_on(&["v_hat_start"]).real_out("m/s", Controller::v_hat),
    output("E_hat", "Observer state Delta (25): estimate of E = S1*P1 - S2*P2 up to b*d - dkl*y (36), at the current sample of y with discretization = implicit.")
        .depends_on(&["y"]).nominal(1e4).initial_depends_on(&["E_hat_start"]).real_out("N", Controller::e_hat),
    output("saturated", "Whether the law's command is at or beyond +-u_max.")
        .discrete().depends_on(ALL_INPUTS).initial_depends_on(U_INIT)
        .boolean_out(Controller::is_saturated),
    calculated_parameter("C1", "Surface gain C1 = -S2/S1 (9).")
        .tunable().initial_depends_on(&["S1", "S2"]).real_out("1", |c| c.params.gains().c1),
    calculated_parameter("C2", "Surface gain C2 = (3*lambda*(m+m0) - b)/S1 (13).")
        .tunable().initial_depends_on(&["lambda", "m", "m0", "S1", "b"])
        .real_out("Pa.s/m", |c| c.params.gains().c2),
    calculated_parameter("C3", "Surface gain C3 = (3*lambda^2*(m+m0) - kl)/S1 (14).")
        .tunable().initial_depends_on(&["lambda", "m", "m0", "S1", "kl"])
        .real_out("Pa/m", |c| c.params.gains().c3),
    calculated_parameter("C4", "Surface gain C4 = +lambda^3*(m+m0)/S1 (15, sign corrected).")
        .tunable().initial_depends_on(&["lambda", "m", "m0", "S1"])
        .real_out("Pa/(m.s)", |c| c.params.gains().c4),
    // The implicit discretization and its nominal hydraulics (appended, so
    // the earlier variables keep their value references).
    parameter("discretization", "Discretization of the sliding-mode laws (ISMC, ISMC_realizable): explicit u_k = -u_max*switch(sigma_k), or implicit u_k from sigma at t_k + h predicted with the nominal model (chattering-free at any step).")
        .enumeration(&DISCRETIZATION_TYPE, Discretization::Implicit as i32, field!(params.discretization)),
    parameter("B", "Nominal bulk modulus (design; discretization = implicit).")
        .min(1e6).real("Pa", 2.2e9, field!(params.hydraulics.bulk)),
    parameter("Ps", "Nominal supply pressure, absolute (design; discretization = implicit).")
        .min(0.0).real("Pa", 3e7, field!(params.hydraulics.ps)),
    parameter("Pr", "Nominal return pressure, absolute (design; discretization = implicit).")
        .min(0.0).real("Pa", 1e5, field!(params.hydraulics.pr)),
    parameter("V0", "Nominal chamber volume at y = 0 (design; discretization = implicit).")
        .min(1e-9).real("m3", 0.458e-3, field!(params.hydraulics.v0)),
    parameter("k", "Nominal servo-valve flow gain (design; discretization = implicit).")
        .min(1e-12).real("m3/(s.A.Pa0.5)", 1.46e-5, field!(params.hydraulics.k)),
    parameter("observer_step", "Largest step of the observer with discretization = implicit (ISMC, ISMC_realizable): each communication step h is split into ceil(h/observer_step) observer sub-steps. Otherwise the observer shares the law's internal_step.")
        .min(1e-9).real("s", 1e-5, field!(params.observer_step)),
    parameter("observer_horizon", "Shortest prediction horizon of the implicit law with feedback = observer: u_k puts sigma on the switching law at t_k + max(h, observer_horizon), so that steps shorter than the observer's own time scale do not pass its injection on to u.")
        .min(0.0).real("s", 1e-4, field!(params.observer_horizon)),
    // Beyond the paper: the servo valve's spool in the implicit law's model
    // (appended, so every other variable keeps its value reference).
    parameter("valve_bandwidth", "Nominal bandwidth of the servo-valve spool, a second-order lag from u to the opening, in the implicit law's one-step model and its observer's known input (design; discretization = implicit; >= 0, 0 = a static valve, the paper's).")
        .min(0.0).real("Hz", 0.0, field!(params.valve_bandwidth)),
    parameter("valve_damping", "Nominal damping ratio of the spool (design; used with valve_bandwidth > 0; > 0).")
        .min(0.0).real("1", 0.7, field!(params.valve_damping)),
    parameter("valve_horizon", "Shortest prediction horizon of the implicit law with valve_bandwidth > 0: u_k puts sigma on the switching law at t_k + max(h, valve_horizon), with the opening following the spool's lag over it. Not used with a declared sensor (y_resolution or y_noise > 0): the law then samples at its own period and predicts over it, with the observer over at least half a period of the hydraulic oscillator.")
        .min(0.0).real("s", VALVE_HORIZON, field!(params.valve_horizon)),

    parameter("y_filter", "Time constant of a first-order low-pass filter of y before the observer of the implicit law (discretization = implicit; >= 0, 0 = none): it spreads a quantization step or a noise sample of y over y_filter, instead of differentiating it within one sample.")
        .min(0.0).real("s", 0.0, field!(params.y_filter)),
    // The position sensor the controller is told (appended, so every other
    // variable keeps its value reference).
    parameter("y_resolution", "Declared quantization step of the measured y (design; >= 0, 0 = exact). With y_resolution or y_noise > 0 and discretization = implicit: with feedback = observer the observer keeps the chamber pressures; with valve_bandwidth > 0 the law samples at T = n*h, the least multiple of the communication step h with 2*pi*valve_bandwidth*T >= 1/4 (observer) or >= 1 (full state), holds u over the n steps and predicts with the exact solution of its linearized model: with full state over T with the static valve, with the observer over max(T, pi/omega_h), half the period of the hydraulic oscillator omega_h = sqrt(B*(S1^2/V1 + S2^2/V2)/(m+m0)) at the current y, through the spool's lag. 0 and y_noise = 0: as without these parameters.")
        .min(0.0).real("m", 0.0, field!(params.y_resolution)),
    parameter("y_noise", "Declared white-noise rms of the measured y, one sample per communication step (design; >= 0, 0 = none); see y_resolution.")
        .min(0.0).real("m", 0.0, field!(params.y_noise)),
];

/// The default `valve_horizon` [s].
pub const VALVE_HORIZON: f64 = 3e-3;

/// The static table of `IntegralSMC`.
pub static INFO: ModelInfo<Controller> = ModelInfo {
    model_name: "IntegralSMC",
    model_identifier: "IntegralSMC",
    description: "Integral sliding-mode position controller with realizable reference and sliding-mode observer for a hydraulic servo (also P, PI, PI with anti-windup).",
    version: env!("CARGO_PKG_VERSION"),
    variables: VARIABLES,
    units: UNITS,
    enums: &[
        &LAW_TYPE,
        &SWITCHING_TYPE,
        &FEEDBACK_TYPE,
        &ANTIWINDUP_TYPE,
        &DISCRETIZATION_TYPE,
    ],
    log_categories: &[],
    // The same DefaultExperiment as the plant's (whose solver tolerance it
    // is; the controller has no error-controlled solver).
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 3.0,
        tolerance: 1e-8,
        step_size: 1e-4,
    },
};

/// The knowns sigma (6) depends on at initialization (y_int = 0 there):
/// the inputs, the design plant and lambda (C1..C4), and, with feedback =
/// observer, the observer's starts v_hat(0) and Delta(0) instead of v, P1, P2.
const SIGMA_INIT: &[&str] = fmi_layer::names!(
    ALL_INPUTS,
    &["feedback", "lambda", "m", "m0", "S1", "S2", "b", "kl"],
    &["v_hat_start", "E_hat_start"],
);

/// u (4)-(5) and `saturated`: sigma's knowns, plus the law, its switching
/// and gains, the limit, and the discretization with the nominal hydraulics
/// and the observer's horizon the implicit law uses (ki multiplies y_int = 0
/// at initialization).
const U_INIT: &[&str] = fmi_layer::names!(
    SIGMA_INIT,
    &["law", "switching", "k0", "A", "phi", "u_max"],
    &[
        "discretization",
        "B",
        "Ps",
        "Pr",
        "V0",
        "k",
        "observer_horizon",
        "valve_bandwidth",
        "valve_damping",
        "valve_horizon",
        "y_resolution",
        "y_noise"
    ],
);
