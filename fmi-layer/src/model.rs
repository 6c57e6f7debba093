//! The one trait a model implements. Everything else is the layer's job.

use crate::bytes::{Reader, Writer};
use crate::table::{Kind, ModelInfo};

/// Where a model sends its log messages. The layer filters by category.
pub trait Log {
    /// Whether messages of `category` would reach the master (to skip formatting).
    fn enabled(&self, category: &str) -> bool;
    /// An informational message (status OK) in `category`.
    fn event(&mut self, category: &str, message: &str);
    /// A condition that does not stop the computation: logged with status
    /// Warning (category `logStatusWarning`); the call returns OK.
    fn warning(&mut self, message: &str);
    /// A result that is degraded: logged like [`Log::warning`], and the call
    /// returns Warning. No model of this workspace has such a case today.
    fn degraded(&mut self, message: &str) {
        self.warning(message);
    }
    /// Whether warnings reach anyone (to skip formatting them).
    fn wants_warnings(&self) -> bool {
        true
    }
}

/// A log that drops everything: for pure-Rust use of a model.
pub struct NoLog;

impl Log for NoLog {
    fn enabled(&self, _: &str) -> bool {
        false
    }
    fn event(&mut self, _: &str, _: &str) {}
    fn warning(&mut self, _: &str) {}
    fn wants_warnings(&self) -> bool {
        false
    }
}

/// What a model's discrete-state update (fmi2NewDiscreteStates,
/// fmi3UpdateDiscreteStates) reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DiscreteUpdate {
    /// The continuous states were changed (reinitialized) by the event.
    pub values_of_continuous_states_changed: bool,
    /// The nominals of the continuous states changed.
    pub nominals_changed: bool,
    /// The model asks the master to stop.
    pub terminate: bool,
    /// The time of the next time event, if any.
    pub next_event_time: Option<f64>,
}

/// A model the layer serves as a Co-Simulation FMU of FMI 2.0 and of
/// FMI 3.0 (one binary answers both), and, if it opts in
/// ([`Model::MODEL_EXCHANGE`]), as a Model Exchange FMU of both versions.
/// The methods are version-neutral; where the docs name an FMI 2.0
/// function, the FMI 3.0 one named beside it calls the method the same way.
///
/// The layer does: the C ABI, the call-sequence rules, value-reference
/// dispatch through [`ModelInfo::variables`], start values, min/max checks,
/// non-finite checks, logging, time keeping and FMU-state framing.
/// The model does: its physics, its own parameter rules, and its step.
pub trait Model: Clone + Send + 'static {
    /// The static variable table and identity.
    fn info() -> &'static ModelInfo<Self>;

    /// A model with every field zeroed or defaulted; the layer then applies the
    /// table's start values through the setters.
    fn blank() -> Self;

    /// Called by `fmi2ExitInitializationMode` or `fmi3ExitInitializationMode`
    /// (once per initialization: again only after fmi2Reset or fmi3Reset),
    /// after the table's min/max checks, on a copy of the model (an error
    /// leaves the instance as it was). Checks the model's own rules, computes
    /// derived quantities and sets the initial state. The error names the
    /// parameter, its value and the rule. A tunable parameter set later calls
    /// [`Model::retune`], not this.
    fn initialize(&mut self, log: &mut dyn Log) -> Result<(), String>;

    /// Called when the master sets tunable parameters after initialization
    /// (in Co-Simulation between steps), in either version, on a copy of the
    /// model (an error leaves the instance as it was): checks the
    /// model's rules again and updates derived quantities, without resetting
    /// the state. Models without tunable parameters keep the default.
    fn retune(&mut self, log: &mut dyn Log) -> Result<(), String> {
        let _ = log;
        Err("this model has no tunable parameters".into())
    }

    /// The tolerance the master passed to fmi2SetupExperiment or
    /// fmi3EnterInitializationMode (`None` if not defined), before
    /// initialization. Models with an error-controlled solver may use it; the
    /// default ignores it.
    fn set_master_tolerance(&mut self, tolerance: Option<f64>) {
        let _ = tolerance;
    }

    /// fmi2DoStep, fmi3DoStep (Co-Simulation): advances from `t` to `t + h`.
    /// On error the model must leave itself at
    /// its last good point and return that time with the message.
    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError>;

    /// Writes the state that is not a variable (the model's states, solver
    /// history, flags). The variables with a setter are saved by the layer
    /// through their accessors, see [`save`].
    fn save_state(&self, w: &mut Writer);

    // ------------------------------------------------ Model Exchange (opt-in)

    /// Whether the FMU also offers Model Exchange. Its continuous states are
    /// the variables the table declares a [`crate::decl::derivative`] of, in
    /// the order of those declarations; the defaults below read states and
    /// derivatives through the table's getters.
    const MODEL_EXCHANGE: bool = false;

    /// The number of event indicators (Model Exchange:
    /// `numberOfEventIndicators`).
    const N_EVENT_INDICATORS: usize = 0;

    /// Whether [`Model::jacobian`] is implemented: FMI 2.0's
    /// `providesDirectionalDerivative`, FMI 3.0's
    /// `providesDirectionalDerivatives`.
    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = false;

    /// The current time in Model Exchange: the start time at
    /// fmi2ExitInitializationMode or fmi3ExitInitializationMode, then every
    /// fmi2SetTime or fmi3SetTime (finite).
    fn set_time(&mut self, t: f64) {
        let _ = t;
    }

    /// The continuous states, `x.len()` = [`ModelInfo::n_states`].
    fn continuous_states(&self, x: &mut [f64]) {
        let info = Self::info();
        for (xi, vr) in x.iter_mut().zip(info.state_vrs()) {
            if let Some(Kind::Real { get, .. }) = info.variable(vr).map(|v| &v.kind) {
                *xi = get(self);
            }
        }
    }

    /// Sets the continuous states (every element finite, checked by the
    /// layer). An error leaves the model unchanged.
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        let _ = x;
        Err("this model does not accept continuous states".into())
    }

    /// The state derivatives at the current time, states and inputs. The
    /// default reads the table's derivative variables.
    fn derivatives(&self, dx: &mut [f64]) -> Result<(), String> {
        for (d, (_, v)) in dx.iter_mut().zip(Self::info().derivatives()) {
            if let Kind::Real { get, .. } = &v.kind {
                *d = get(self);
            }
        }
        Ok(())
    }

    /// The nominal values of the continuous states (default 1).
    fn nominals(&self, nominal: &mut [f64]) {
        nominal.fill(1.0);
    }

    /// The event indicators, `z.len()` = [`Model::N_EVENT_INDICATORS`].
    fn event_indicators(&self, z: &mut [f64]) {
        let _ = z;
    }

    /// fmi2NewDiscreteStates, fmi3UpdateDiscreteStates at time `t`: the
    /// model's event iteration.
    fn update_discrete_states(
        &mut self,
        t: f64,
        log: &mut dyn Log,
    ) -> Result<DiscreteUpdate, String> {
        let _ = (t, log);
        Ok(DiscreteUpdate::default())
    }

    /// fmi2CompletedIntegratorStep, fmi3CompletedIntegratorStep: `Ok(true)`
    /// asks for event mode.
    fn completed_integrator_step(&mut self, log: &mut dyn Log) -> Result<bool, String> {
        let _ = log;
        Ok(false)
    }

    /// The partial derivatives of `unknowns` with respect to `knowns` at
    /// the current point, row-major into `jac` (`unknowns.len()` rows of
    /// `knowns.len()`). The layer has checked the value references: in
    /// Model Exchange unknowns are derivatives or outputs and knowns states
    /// or inputs; in Co-Simulation outputs and inputs. A model names them
    /// by [`crate::Vr`] handles found by name (`const X: Vr =
    /// Vr::named(VARIABLES, "x")`), and [`crate::fill_jacobian`] fills `jac`
    /// from one partial derivative per pair.
    fn jacobian(&self, unknowns: &[u32], knowns: &[u32], jac: &mut [f64]) -> Result<(), String> {
        let _ = (unknowns, knowns, jac);
        Err("directional derivatives are not provided".into())
    }

    /// Reads what [`Model::save_state`] wrote. `self` is a blank model with
    /// the saved variables already applied through their setters; on error
    /// the layer discards it.
    fn load_state(&mut self, r: &mut Reader) -> Result<(), String>;
}

/// Why a step failed, and where the model stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct StepError {
    /// The last time at which the model's state is good.
    pub t_good: f64,
    /// What went wrong: the layer logs it, and the step returns Error.
    pub message: String,
}

/// A model with the table's start values applied through the setters: the
/// state of a freshly instantiated FMU, usable without any FFI.
pub fn fresh<M: Model>() -> M {
    let mut m = M::blank();
    for v in M::info().variables {
        match &v.kind {
            Kind::Real {
                start: Some(s),
                set: Some(f),
                ..
            } => f(&mut m, *s),
            Kind::Integer {
                start: Some(s),
                set: Some(f),
                ..
            }
            | Kind::Enumeration {
                start: Some(s),
                set: Some(f),
                ..
            } => f(&mut m, *s),
            Kind::Boolean {
                start: Some(s),
                set: Some(f),
                ..
            } => f(&mut m, *s),
            _ => {}
        }
    }
    m
}

/// Panics with every fault of `M`'s table ([`ModelInfo::faults`]), one
/// per line, if it has any: the test every model crate carries, so that
/// `cargo test` finds what would otherwise stop the FMU at packing or at
/// instantiation.
///
/// ```ignore
/// #[test]
/// fn table_is_consistent() {
///     fmi_layer::assert_table_ok::<MyModel>();
/// }
/// ```
#[track_caller]
pub fn assert_table_ok<M: Model>() {
    let info = M::info();
    let faults = info.faults();
    if !faults.is_empty() {
        panic!(
            "the variable table of {} has {} fault(s):\n{}",
            info.model_identifier,
            faults.len(),
            faults.join("\n")
        );
    }
}

/// Writes the complete model: every variable with a setter (parameters and
/// inputs), in table order, through its getter, then [`Model::save_state`].
pub fn save<M: Model>(m: &M, w: &mut Writer) {
    for v in M::info().variables {
        match &v.kind {
            Kind::Real {
                get, set: Some(_), ..
            } => w.f64(get(m)),
            Kind::Integer {
                get, set: Some(_), ..
            }
            | Kind::Enumeration {
                get, set: Some(_), ..
            } => w.i32(get(m)),
            Kind::Boolean {
                get, set: Some(_), ..
            } => w.bool(get(m)),
            _ => {}
        }
    }
    m.save_state(w);
}

/// Reads what [`save`] wrote into `m`: the variables are applied to a blank
/// model through their setters, then [`Model::load_state`] reads the rest
/// and judges the whole (which values it accepts, and when, is the
/// model's rule, as at initialization). On error `m` is unchanged.
pub fn load<M: Model>(m: &mut M, r: &mut Reader) -> Result<(), String> {
    let mut n = M::blank();
    for v in M::info().variables {
        match &v.kind {
            Kind::Real { set: Some(f), .. } => f(&mut n, r.f64()?),
            Kind::Integer { set: Some(f), .. } | Kind::Enumeration { set: Some(f), .. } => {
                f(&mut n, r.i32()?)
            }
            Kind::Boolean { set: Some(f), .. } => f(&mut n, r.bool()?),
            _ => {}
        }
    }
    n.load_state(r)?;
    *m = n;
    Ok(())
}
