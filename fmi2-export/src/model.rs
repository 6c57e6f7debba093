//! The one trait a model implements. Everything else is the layer's job.

use crate::bytes::{Reader, Writer};
use crate::table::{Kind, ModelInfo};

/// Where a model sends its log messages. The layer filters by category.
pub trait Log {
    /// Whether messages of `category` would reach the master (to skip formatting).
    fn enabled(&self, category: &str) -> bool;
    /// An informational message (status fmi2OK) in `category`.
    fn event(&mut self, category: &str, message: &str);
    /// A condition that does not stop the computation: logged with status
    /// fmi2Warning (category `logStatusWarning`); the call returns fmi2OK.
    fn warning(&mut self, message: &str);
    /// A result that is degraded: logged like [`Log::warning`], and the call
    /// returns fmi2Warning. No model of this workspace has such a case today.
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

/// A model served by the layer as an FMI 2.0 Co-Simulation slave.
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

    /// Called by `fmi2ExitInitializationMode` after the table's min/max checks,
    /// and again after a tunable parameter changes. Checks the model's own rules
    /// and computes derived quantities. The error names the parameter, its
    /// value and the rule.
    fn initialize(&mut self, log: &mut dyn Log) -> Result<(), String>;

    /// Called when the master changes tunable parameters between steps, on a
    /// copy of the model (an error leaves the instance as it was): checks the
    /// model's rules again and updates derived quantities, without resetting
    /// the state. Models without tunable parameters keep the default.
    fn retune(&mut self, log: &mut dyn Log) -> Result<(), String> {
        let _ = log;
        Err("this model has no tunable parameters".into())
    }

    /// The tolerance the master passed to fmi2SetupExperiment (`None` if
    /// not defined), before initialization. Models with an error-controlled
    /// solver may use it; the default ignores it.
    fn set_master_tolerance(&mut self, tolerance: Option<f64>) {
        let _ = tolerance;
    }

    /// Advances from `t` to `t + h`. On error the model must leave itself at
    /// its last good point and return that time with the message.
    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError>;

    /// Writes the state that is not a variable (the model's states, solver
    /// history, flags). The variables with a setter are saved by the layer
    /// through their accessors, see [`save`].
    fn save_state(&self, w: &mut Writer);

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
