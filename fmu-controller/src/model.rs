//! `Controller`: the FMI model `IntegralSMC` and its variable table.

use fmi2_export::table::fmt_real as num;
use fmi2_export::units;
use fmi2_export::{
    Causality, DefaultExperiment, EnumType, Initial, Kind, Log, Model, ModelInfo, Reader,
    StepError, Unit, Variability, Variable, Writer,
};

use crate::gains::{Design, Gains};
use crate::implicit::{self, Discretization, Hydraulics};
use crate::laws::{AntiWindup, Config, Law, Operating, Switching};
use crate::observer::{ObserverParams, ObserverState, TAU_Z1_DEFAULT, TAU_Z2_DEFAULT};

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
    pub m: f64,
    pub m0: f64,
    pub s1: f64,
    pub s2: f64,
    pub b: f64,
    pub kl: f64,
    pub l1: f64,
    pub l2: f64,
    pub l3: f64,
    pub y_hat_start: f64,
    pub v_hat_start: f64,
    pub e_hat_start: f64,
    pub tau_z2: f64,
    pub tau_z1: f64,
    pub internal_step: f64,
    /// Nominal hydraulics of the implicit law: B, Ps, Pr, V0, k.
    pub bulk: f64,
    pub ps: f64,
    pub pr: f64,
    pub v0: f64,
    pub k: f64,
}

const N_REAL_PARAMS: usize = 27;

impl Params {
    fn reals(&self) -> [f64; N_REAL_PARAMS] {
        [
            self.k0,
            self.ki,
            self.tt,
            self.lambda,
            self.a,
            self.phi,
            self.u_max,
            self.m,
            self.m0,
            self.s1,
            self.s2,
            self.b,
            self.kl,
            self.l1,
            self.l2,
            self.l3,
            self.y_hat_start,
            self.v_hat_start,
            self.e_hat_start,
            self.tau_z2,
            self.tau_z1,
            self.internal_step,
            self.bulk,
            self.ps,
            self.pr,
            self.v0,
            self.k,
        ]
    }

    fn set_reals(&mut self, r: [f64; N_REAL_PARAMS]) {
        [
            self.k0,
            self.ki,
            self.tt,
            self.lambda,
            self.a,
            self.phi,
            self.u_max,
            self.m,
            self.m0,
            self.s1,
            self.s2,
            self.b,
            self.kl,
            self.l1,
            self.l2,
            self.l3,
            self.y_hat_start,
            self.v_hat_start,
            self.e_hat_start,
            self.tau_z2,
            self.tau_z1,
            self.internal_step,
            self.bulk,
            self.ps,
            self.pr,
            self.v0,
            self.k,
        ] = r;
    }

    /// The nominal design plant.
    pub fn design(&self) -> Design {
        Design {
            m: self.m,
            m0: self.m0,
            s1: self.s1,
            s2: self.s2,
            b: self.b,
            kl: self.kl,
        }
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
            mass: self.m + self.m0,
            b: self.b,
            kl: self.kl,
        }
    }

    /// The feedback, if the enumeration is valid.
    pub fn feedback(&self) -> Option<Feedback> {
        Feedback::from_index(self.feedback)
    }

    /// The nominal hydraulics of the implicit law.
    pub fn hydraulics(&self) -> Hydraulics {
        Hydraulics {
            bulk: self.bulk,
            ps: self.ps,
            pr: self.pr,
            v0: self.v0,
            k: self.k,
        }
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
    /// Whether the explicit-discretization step warning was logged.
    pub warned_step: bool,
}

/// The paper's controller as an FMI 2.0 Co-Simulation model.
///
/// `u` is a direct-feedthrough output: it is computed, whenever it is read,
/// from the state at the current communication point and the current inputs,
/// and the plant holds it over the next step.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    pub inputs: Inputs,
    pub params: Params,
    state: State,
}

impl Default for Controller {
    fn default() -> Self {
        Controller::new()
    }
}

impl Controller {
    /// A controller with the table's start values (not yet initialised).
    pub fn new() -> Controller {
        fmi2_export::fresh::<Controller>()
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
        let cfg = self.params.config()?;
        let fb = self.params.feedback()?;
        if self.params.is_implicit() {
            let (step, _) = self.implicit_law(&cfg, fb, self.sampling_period());
            return Some(Operating {
                y_tilde: self.inputs.y - self.inputs.y_ref,
                sigma: step.sigma,
                u_raw: step.u_raw,
                u: step.u,
            });
        }
        let (v, e) = self.feedback_signals(fb, &self.state.observer);
        Some(cfg.evaluate(self.inputs.y_ref, self.inputs.y, v, e, self.state.y_int))
    }

    /// The period the implicit law predicts over: the last communication
    /// step, or the DefaultExperiment's before the first step.
    fn sampling_period(&self) -> f64 {
        if self.state.h_prev > 0.0 {
            self.state.h_prev
        } else {
            INFO.default_experiment.step_size
        }
    }

    /// The implicit law's samples at the current inputs and state.
    fn implicit_sample(&self, fb: Feedback) -> implicit::Sample {
        let (v, e) = self.feedback_signals(fb, &self.state.observer);
        implicit::Sample {
            y_ref: self.inputs.y_ref,
            y: self.inputs.y,
            v,
            e,
            p: match fb {
                Feedback::FullState => Some((self.inputs.p1, self.inputs.p2)),
                Feedback::Observer => None,
            },
            y_int: self.state.y_int,
        }
    }

    /// u_k of the implicit law for a sampling period `h`.
    fn implicit_law(
        &self,
        cfg: &Config,
        fb: Feedback,
        h: f64,
    ) -> (implicit::Step, implicit::Prediction) {
        implicit::law(cfg, &self.params.hydraulics(), h, &self.implicit_sample(fb))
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
        match (self.params.config(), self.operating()) {
            (Some(cfg), Some(op)) => cfg.saturated(&op),
            _ => false,
        }
    }

    /// The controller's state.
    pub fn state(&self) -> &State {
        &self.state
    }

    pub fn y_int(&self) -> f64 {
        self.state.y_int
    }
    pub fn y_hat(&self) -> f64 {
        self.state.observer.y_hat
    }
    /// v̂: estimate of v + d.
    pub fn v_hat(&self) -> f64 {
        self.state.observer.v_hat
    }
    /// Δ: estimate of E + b·d − δkl·y.
    pub fn e_hat(&self) -> f64 {
        self.state.observer.delta
    }
    /// z1 of (28).
    pub fn z1(&self) -> f64 {
        self.state.observer.z1
    }
    /// z2 of (29).
    pub fn z2(&self) -> f64 {
        self.state.observer.z2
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
                self.params.s1 * self.inputs.p1 - self.params.s2 * self.inputs.p2,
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
        for (v, name) in p.reals().iter().zip(REAL_PARAM_NAMES) {
            if !v.is_finite() {
                return Err(format!("{name} = {} is not finite", num(*v)));
            }
        }
        let positive = |v: f64, name: &str, why: &str| -> Result<(), String> {
            if v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {} violates {name} > 0{why}", num(v)))
            }
        };
        let non_negative = |v: f64, name: &str| -> Result<(), String> {
            if v >= 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {} violates {name} >= 0", num(v)))
            }
        };
        non_negative(p.m, "m")?;
        non_negative(p.m0, "m0")?;
        positive(p.m + p.m0, "m + m0", "")?;
        positive(p.s1, "S1", "")?;
        positive(p.s2, "S2", "")?;
        non_negative(p.b, "b")?;
        non_negative(p.kl, "kl")?;
        positive(p.u_max, "u_max", " (eq. 4)")?;
        positive(p.internal_step, "internal_step", "")?;
        positive(p.bulk, "B", " (nominal model of discretization = implicit)")?;
        positive(p.v0, "V0", " (nominal model of discretization = implicit)")?;
        positive(p.k, "k", " (nominal model of discretization = implicit)")?;
        non_negative(p.pr, "Pr")?;
        if p.ps <= p.pr {
            return Err(format!(
                "Ps = {} violates Ps > Pr = {} (nominal model of discretization = implicit)",
                num(p.ps),
                num(p.pr)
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
                num(gains.c1),
                num(gains.c2),
                num(gains.c3),
                num(gains.c4),
                num(p.lambda)
            ));
        }
        if law == Law::IsmcRealizable {
            let lmin = p.design().lambda_min();
            let realizable = p.lambda > lmin && gains.c3 > 0.0;
            if !realizable {
                return Err(format!(
                    "lambda = {} violates eq. (21) lambda > sqrt(kl/(3*(m+m0))) = {} \
                     (C3 = {} must be > 0 so that C4/C3 > 0, eq. 20), required by law = ISMC_realizable",
                    num(p.lambda),
                    num(lmin),
                    num(gains.c3)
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
                    num(p.internal_step),
                    num(gains.c4 / gains.c3),
                    num(p.lambda),
                    num(lmin)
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
                num(p.internal_step),
                num(p.tt)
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

    /// Logs once, as advice (the step's status stays fmi2OK), that an
    /// explicit sliding-mode law is stepped above the limit where it chatters.
    fn warn_explicit_step(&mut self, cfg: &Config, h: f64, log: &mut dyn Log) {
        if self.state.warned_step || !cfg.law.is_sliding() {
            return;
        }
        let limit = implicit::explicit_step_limit(cfg, &self.params.hydraulics());
        if h > limit {
            self.state.warned_step = true;
            log.warning(&format!(
                "communication step h = {h} s is above {limit:.3e} s, the limit above which \
                 discretization = explicit chatters with law = {} (the valve's one-step \
                 change of sigma, h*G0*u_max/S1, exceeds {}); \
                 set discretization = implicit or reduce h",
                cfg.law.name(),
                implicit::LIMIT_RULE
            ));
        }
    }

    /// Resets the states to their start values.
    fn reset_state(&mut self) {
        let p = &self.params;
        self.state = State {
            y_int: 0.0,
            observer: ObserverState::start(p.y_hat_start, p.v_hat_start, p.e_hat_start),
            y_prev: self.inputs.y,
            have_prev: false,
            h_prev: 0.0,
            warned_step: false,
        };
    }
}

/// Names of [`Params::reals`], in order.
const REAL_PARAM_NAMES: [&str; N_REAL_PARAMS] = [
    "k0",
    "ki",
    "Tt",
    "lambda",
    "A",
    "phi",
    "u_max",
    "m",
    "m0",
    "S1",
    "S2",
    "b",
    "kl",
    "L1",
    "L2",
    "L3",
    "y_hat_start",
    "v_hat_start",
    "E_hat_start",
    "tau_z2",
    "tau_z1",
    "internal_step",
    "B",
    "Ps",
    "Pr",
    "V0",
    "k",
];

/// Names of the saved inputs and states, in the order of [`Model::save`].
const STATE_NAMES: [&str; 13] = [
    "y_ref", "y", "v", "P1", "P2", "y_int", "y_hat", "v_hat", "E_hat", "z2", "z1", "y_prev",
    "h_prev",
];

/// The largest number of internal steps in one communication step.
const MAX_SUBSTEPS: f64 = 1e9;

const STATE_MAGIC: &[u8; 8] = b"ISMCst02";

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
            params: Params {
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
                m: 0.0,
                m0: 0.0,
                s1: 0.0,
                s2: 0.0,
                b: 0.0,
                kl: 0.0,
                l1: 0.0,
                l2: 0.0,
                l3: 0.0,
                y_hat_start: 0.0,
                v_hat_start: 0.0,
                e_hat_start: 0.0,
                tau_z2: 0.0,
                tau_z1: 0.0,
                internal_step: 0.0,
                bulk: 0.0,
                ps: 0.0,
                pr: 0.0,
                v0: 0.0,
                k: 0.0,
            },
            state: State {
                y_int: 0.0,
                observer: ObserverState::start(0.0, 0.0, 0.0),
                y_prev: 0.0,
                have_prev: false,
                h_prev: 0.0,
                warned_step: false,
            },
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
                    g.c1,
                    g.c2,
                    g.c3,
                    g.c4,
                    self.params.lambda,
                    cfg.design.lambda_min()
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
            return Err(fail(format!("communication step h = {h} must be > 0")));
        }
        let (cfg, feedback) = match (self.params.config(), self.params.feedback()) {
            (Some(c), Some(f)) => (c, f),
            _ => return Err(fail("invalid enumeration parameter".to_string())),
        };
        let ratio = h / self.params.internal_step * (1.0 - 1e-12);
        if ratio.is_nan() || ratio > MAX_SUBSTEPS {
            return Err(fail(format!(
                "h = {h} needs more than {MAX_SUBSTEPS:e} internal steps of internal_step = {}",
                self.params.internal_step
            )));
        }
        let n = (ratio.ceil() as u64).max(1);
        let dt = h / n as f64;
        let op = self.params.observer();
        let factors = op.factors(dt);
        let saved = self.state;
        let Inputs { y_ref, y, .. } = self.inputs;
        let y_from = if self.state.have_prev {
            self.state.y_prev
        } else {
            y
        };
        if self.params.is_implicit() {
            // u_k as output at t_k, then y_int(t_k + h) consistent with it.
            let (step, _) = self.implicit_law(&cfg, feedback, self.sampling_period());
            let sample = self.implicit_sample(feedback);
            let pred = implicit::predict(&cfg, &self.params.hydraulics(), h, &sample);
            self.state.y_int = implicit::y_int_next(&cfg, &pred, h, &sample, step.u);
            for i in 1..=n {
                let y_obs = y_from + (y - y_from) * (i as f64 / n as f64);
                self.state.observer.step(&op, y_obs, &factors);
            }
            // The implicit law brings the loop exactly to rest, where the
            // observer's estimates decay into subnormal numbers that cost
            // about 100 times a normal operation; they are below any physical
            // meaning (< 2.2e-308), so they are set to 0.
            self.state.observer.flush_subnormals();
        } else {
            self.warn_explicit_step(&cfg, h, log);
            for i in 1..=n {
                // The law: inputs held at their t_k samples, states advancing.
                let (v, e) = self.feedback_signals(feedback, &self.state.observer);
                let at = cfg.evaluate(y_ref, y, v, e, self.state.y_int);
                self.state.y_int += dt * cfg.y_int_rate(&at);
                // The observer: y interpolated from the previous sample to this one.
                let y_obs = y_from + (y - y_from) * (i as f64 / n as f64);
                self.state.observer.step(&op, y_obs, &factors);
            }
        }
        self.state.y_prev = y;
        self.state.have_prev = true;
        self.state.h_prev = h;
        if !(self.state.y_int.is_finite() && self.state.observer.is_finite()) {
            self.state = saved;
            return Err(fail(format!(
                "controller state became non-finite in [{t}, {}]",
                t + h
            )));
        }
        Ok(())
    }

    fn save(&self, w: &mut Writer) {
        w.u64(u64::from_le_bytes(*STATE_MAGIC));
        let i = &self.inputs;
        w.f64s(&[i.y_ref, i.y, i.v, i.p1, i.p2]);
        w.i32(self.params.law);
        w.i32(self.params.switching);
        w.i32(self.params.feedback);
        w.i32(self.params.antiwindup);
        w.i32(self.params.discretization);
        w.f64s(&self.params.reals());
        let s = &self.state;
        let o = &s.observer;
        w.f64s(&[
            s.y_int, o.y_hat, o.v_hat, o.delta, o.z2, o.z1, s.y_prev, s.h_prev,
        ]);
        w.bool(s.have_prev);
        w.bool(s.warned_step);
    }

    fn load(&mut self, r: &mut Reader) -> Result<(), String> {
        if r.u64()? != u64::from_le_bytes(*STATE_MAGIC) {
            return Err("not an IntegralSMC state (bad magic)".to_string());
        }
        let [y_ref, y, v, p1, p2] = r.f64s()?;
        let mut params = self.params;
        params.law = r.i32()?;
        params.switching = r.i32()?;
        params.feedback = r.i32()?;
        params.antiwindup = r.i32()?;
        params.discretization = r.i32()?;
        params.set_reals(r.f64s()?);
        let [y_int, y_hat, v_hat, delta, z2, z1, y_prev, h_prev] = r.f64s()?;
        let have_prev = r.bool()?;
        let warned_step = r.bool()?;
        r.finish()?;
        let mut next = Controller {
            inputs: Inputs {
                y_ref,
                y,
                v,
                p1,
                p2,
            },
            params,
            state: State {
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
                warned_step,
            },
        };
        let all = [
            y_ref, y, v, p1, p2, y_int, y_hat, v_hat, delta, z2, z1, y_prev, h_prev,
        ];
        if let Some((x, name)) = all
            .iter()
            .chain(next.params.reals().iter())
            .zip(STATE_NAMES.iter().chain(REAL_PARAM_NAMES.iter()))
            .find(|(x, _)| !x.is_finite())
        {
            return Err(format!("state holds a non-finite {name} = {x}"));
        }
        std::mem::swap(self, &mut next);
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

macro_rules! input {
    ($vr:expr, $name:literal, $unit:literal, $start:expr, $field:ident, $desc:literal) => {
        Variable::real_input(
            $vr,
            $name,
            $desc,
            $unit,
            $start,
            |c: &Controller| c.inputs.$field,
            |c: &mut Controller, x| c.inputs.$field = x,
        )
    };
}

macro_rules! enum_param {
    ($vr:expr, $name:literal, $ty:expr, $start:expr, $field:ident, $desc:literal) => {
        Variable::enum_parameter(
            $vr,
            $name,
            $desc,
            &$ty,
            $start as i32,
            |c: &Controller| c.params.$field,
            |c: &mut Controller, x| c.params.$field = x,
        )
    };
}

macro_rules! param {
    ($vr:expr, $name:literal, $unit:literal, $start:expr, $min:expr, $field:ident, $desc:literal) => {
        param!(
            $vr,
            $name,
            $unit,
            $start,
            $min,
            $field,
            $desc,
            |_c: &mut Controller, _x: f64| {}
        )
    };
    ($vr:expr, $name:literal, $unit:literal, $start:expr, $min:expr, $field:ident, $desc:literal, $also:expr) => {
        Variable::real_parameter(
            $vr,
            $name,
            $desc,
            $unit,
            $start,
            ($min, None),
            |c: &Controller| c.params.$field,
            |c: &mut Controller, x| {
                c.params.$field = x;
                ($also)(c, x);
            },
        )
    };
}

macro_rules! output {
    ($vr:expr, $name:literal, $unit:literal, $get:expr, $deps:expr, $desc:literal) => {
        Variable::real_output(
            $vr,
            $name,
            $desc,
            $unit,
            Variability::Continuous,
            $deps,
            $get,
        )
    };
}

macro_rules! calculated {
    ($vr:expr, $name:literal, $unit:literal, $field:ident, $desc:literal) => {
        Variable::real_calculated($vr, $name, $desc, $unit, |c: &Controller| {
            c.params.gains().$field
        })
    };
}

const ALL_INPUTS: &[&str] = &["y_ref", "y", "v", "P1", "P2"];
const P_MID: f64 = 15.05e6;
const Z: Option<f64> = Some(0.0);

static VARIABLES: &[Variable<Controller>] = &[
    input!(0, "y_ref", "m", 0.2, y_ref, "Reference rod position y_ref."),
    input!(1, "y", "m", 0.0, y, "Measured rod position y."),
    input!(
        2,
        "v",
        "m/s",
        0.0,
        v,
        "Rod velocity v (state of eq. 1c); used only with feedback = full_state."
    ),
    input!(
        3,
        "P1",
        "Pa",
        P_MID,
        p1,
        "Chamber pressure P1 (absolute); used only with feedback = full_state."
    ),
    input!(
        4,
        "P2",
        "Pa",
        P_MID,
        p2,
        "Chamber pressure P2 (absolute); used only with feedback = full_state."
    ),
    enum_param!(5, "law", LAW_TYPE, Law::IsmcRealizable, law, "Control law."),
    enum_param!(
        6,
        "switching",
        SWITCHING_TYPE,
        Switching::Sign,
        switching,
        "Switching function of the sliding-mode laws."
    ),
    enum_param!(
        7,
        "feedback",
        FEEDBACK_TYPE,
        crate::model::Feedback::FullState,
        feedback,
        "Source of v and E in the sliding surface (6)."
    ),
    enum_param!(
        8,
        "antiwindup",
        ANTIWINDUP_TYPE,
        AntiWindup::Clamping,
        antiwindup,
        "Anti-windup scheme of law = PI_antiwindup: conditional integration (clamping) or back-calculation with tracking time Tt."
    ),
    param!(
        9,
        "k0",
        "A/m",
        0.5,
        Z,
        k0,
        "Proportional gain of P, PI, PI_antiwindup."
    )
    .tunable(),
    param!(
        10,
        "ki",
        "A/(m.s)",
        0.5,
        Z,
        ki,
        "Integral gain of PI, PI_antiwindup."
    )
    .tunable(),
    param!(
        11,
        "Tt",
        "s",
        1.0,
        Z,
        tt,
        "Tracking time constant Tt of antiwindup = back_calculation (law = PI_antiwindup): der(y_int) gets -(sat(u) - u)/(ki*Tt)."
    )
    .tunable(),
    param!(
        12,
        "lambda",
        "1/s",
        90.0,
        Z,
        lambda,
        "Triple pole -lambda of the sliding dynamics (12); ISMC_realizable needs lambda > sqrt(kl/(3*(m+m0))) (21)."
    )
    .tunable(),
    param!(
        13,
        "A",
        "1/Pa",
        2e-6,
        Z,
        a,
        "Slope of switching = tanh: tanh(A*sigma)."
    )
    .tunable(),
    param!(
        14,
        "phi",
        "Pa",
        5e5,
        Z,
        phi,
        "Boundary-layer width of switching = sat: sat(sigma/phi)."
    )
    .tunable(),
    param!(
        15,
        "u_max",
        "A",
        0.02,
        Z,
        u_max,
        "Valve current limit of the saturation (4)."
    )
    .tunable(),
    param!(16, "m", "kg", 20.0, Z, m, "Nominal load mass (design)."),
    param!(17, "m0", "kg", 50.0, Z, m0, "Nominal rod mass (design)."),
    param!(
        18,
        "S1",
        "m2",
        3.1e-3,
        Z,
        s1,
        "Piston area, chamber 1 (design)."
    ),
    param!(
        19,
        "S2",
        "m2",
        1.5e-3,
        Z,
        s2,
        "Piston area, chamber 2 (design)."
    ),
    param!(
        20,
        "b",
        "N.s/m",
        590.0,
        Z,
        b,
        "Nominal friction coefficient (design)."
    ),
    param!(
        21,
        "kl",
        "N/m",
        125000.0,
        Z,
        kl,
        "Nominal spring constant (design); E_e = kl*y_ref in sigma."
    ),
    param!(22, "L1", "N/s", 1e7, Z, l1, "Observer gain L1 of eq. (25)."),
    param!(
        23,
        "L2",
        "m/s2",
        3000.0,
        Z,
        l2,
        "Observer gain L2 of eq. (26)."
    ),
    param!(
        24,
        "L3",
        "m/s",
        30.0,
        Z,
        l3,
        "Observer gain L3 of eq. (27)."
    ),
    param!(
        25,
        "y_hat_start",
        "m",
        -0.1,
        None,
        y_hat_start,
        "Observer start y_hat(0).",
        |c: &mut Controller, x| c.state.observer.y_hat = x
    ),
    param!(
        26,
        "v_hat_start",
        "m/s",
        0.0,
        None,
        v_hat_start,
        "Observer start v_hat(0).",
        |c: &mut Controller, x| {
            c.state.observer.v_hat = x;
            c.state.observer.z2 = x;
        }
    ),
    param!(
        27,
        "E_hat_start",
        "N",
        0.0,
        None,
        e_hat_start,
        "Observer start Delta(0) (E_hat).",
        |c: &mut Controller, x| {
            c.state.observer.delta = x;
            c.state.observer.z1 = x;
        }
    ),
    param!(
        28,
        "tau_z2",
        "s",
        TAU_Z2_DEFAULT,
        Z,
        tau_z2,
        "Time constant of the first-order filter giving z2 = [v_hat + L3*sign(y - y_hat)]_eq (29), Utkin's equivalent-control method; choose >= the communication step."
    ),
    param!(
        29,
        "tau_z1",
        "s",
        TAU_Z1_DEFAULT,
        Z,
        tau_z1,
        "Time constant of the first-order filter giving z1 = [Delta + (m+m0)*L2*sign(z2 - v_hat)]_eq (28); choose >= the communication step."
    ),
    param!(
        30,
        "internal_step",
        "s",
        1e-6,
        Z,
        internal_step,
        "Largest internal integration step: each communication step h is split into ceil(h/internal_step) equal sub-steps."
    ),
    output!(
        31,
        "u",
        "A",
        |c: &Controller| c.output_u(),
        ALL_INPUTS,
        "Valve current u_k, saturated per (4); direct feedthrough, held over the communication step."
    ),
    output!(
        32,
        "sigma",
        "Pa",
        |c: &Controller| c.sigma(),
        ALL_INPUTS,
        "Sliding surface sigma of (6) at the current inputs."
    ),
    output!(
        33,
        "y_int",
        "m.s",
        |c: &Controller| c.y_int(),
        &[],
        "Integral state y_int (integral of y - y_ref, with the law's correction; 0 for P)."
    ),
    output!(
        34,
        "y_hat",
        "m",
        |c: &Controller| c.y_hat(),
        &[],
        "Observer estimate of y (27)."
    ),
    output!(
        35,
        "v_hat",
        "m/s",
        |c: &Controller| c.v_hat(),
        &[],
        "Observer estimate of v + d (26)."
    ),
    output!(
        36,
        "E_hat",
        "N",
        |c: &Controller| c.e_hat(),
        &[],
        "Observer state Delta (25): estimate of E = S1*P1 - S2*P2 up to b*d - dkl*y (36)."
    ),
    Variable {
        name: "saturated",
        vr: 37,
        description: "Whether the law's command is at or beyond +-u_max.",
        causality: Causality::Output,
        variability: Variability::Discrete,
        initial: Some(Initial::Calculated),
        kind: Kind::Boolean {
            start: None,
            get: |c: &Controller| c.is_saturated(),
            set: None,
        },
        depends_on: ALL_INPUTS,
    },
    calculated!(38, "C1", "1", c1, "Surface gain C1 = -S2/S1 (9).").tunable(),
    calculated!(
        39,
        "C2",
        "Pa.s/m",
        c2,
        "Surface gain C2 = (3*lambda*(m+m0) - b)/S1 (13)."
    )
    .tunable(),
    calculated!(
        40,
        "C3",
        "Pa/m",
        c3,
        "Surface gain C3 = (3*lambda^2*(m+m0) - kl)/S1 (14)."
    )
    .tunable(),
    calculated!(
        41,
        "C4",
        "Pa/(m.s)",
        c4,
        "Surface gain C4 = +lambda^3*(m+m0)/S1 (15, sign corrected)."
    )
    .tunable(),
    enum_param!(
        42,
        "discretization",
        DISCRETIZATION_TYPE,
        Discretization::Implicit,
        discretization,
        "Discretization of the sliding-mode laws (ISMC, ISMC_realizable): explicit u_k = -u_max*switch(sigma_k), or implicit u_k from sigma at t_k + h predicted with the nominal model (chattering-free at any step)."
    ),
    param!(
        43,
        "B",
        "Pa",
        2.2e9,
        Z,
        bulk,
        "Nominal bulk modulus (design; discretization = implicit)."
    ),
    param!(
        44,
        "Ps",
        "Pa",
        3e7,
        Z,
        ps,
        "Nominal supply pressure, absolute (design; discretization = implicit)."
    ),
    param!(
        45,
        "Pr",
        "Pa",
        1e5,
        Z,
        pr,
        "Nominal return pressure, absolute (design; discretization = implicit)."
    ),
    param!(
        46,
        "V0",
        "m3",
        0.458e-3,
        Z,
        v0,
        "Nominal chamber volume at y = 0 (design; discretization = implicit)."
    ),
    param!(
        47,
        "k",
        "m3/(s.A.Pa0.5)",
        1.46e-5,
        Z,
        k,
        "Nominal servo-valve flow gain (design; discretization = implicit)."
    ),
];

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
    initial_dependencies: INITIAL_DEPENDENCIES,
};

/// The knowns sigma (6) depends on at initialization (y_int = 0 there):
/// the inputs, the design plant and lambda (C1..C4), and, with feedback =
/// observer, the observer's starts v_hat(0) and Delta(0) instead of v, P1, P2.
const SIGMA_INIT: &[&str] = &[
    "y_ref",
    "y",
    "v",
    "P1",
    "P2",
    "feedback",
    "lambda",
    "m",
    "m0",
    "S1",
    "S2",
    "b",
    "kl",
    "v_hat_start",
    "E_hat_start",
];

/// u (4)-(5) and `saturated`: sigma's knowns, plus the law, its switching
/// and gains, the limit, and the discretization with the nominal hydraulics
/// the implicit law uses (ki multiplies y_int = 0 at initialization).
const U_INIT: &[&str] = &[
    "y_ref",
    "y",
    "v",
    "P1",
    "P2",
    "law",
    "switching",
    "feedback",
    "k0",
    "lambda",
    "A",
    "phi",
    "u_max",
    "discretization",
    "B",
    "Ps",
    "Pr",
    "V0",
    "k",
    "m",
    "m0",
    "S1",
    "S2",
    "b",
    "kl",
    "v_hat_start",
    "E_hat_start",
];

const INITIAL_DEPENDENCIES: &[fmi2_export::InitialDependency] = &[
    ("u", U_INIT),
    ("sigma", SIGMA_INIT),
    ("y_int", &[]),
    ("y_hat", &["y_hat_start"]),
    ("v_hat", &["v_hat_start"]),
    ("E_hat", &["E_hat_start"]),
    ("saturated", U_INIT),
    ("C1", &["S1", "S2"]),                      // (9)
    ("C2", &["lambda", "m", "m0", "S1", "b"]),  // (13)
    ("C3", &["lambda", "m", "m0", "S1", "kl"]), // (14)
    ("C4", &["lambda", "m", "m0", "S1"]),       // (15)
];
