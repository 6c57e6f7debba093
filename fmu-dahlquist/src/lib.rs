//! Dahlquist's test equation `der(x) = -k·x` as an FMI 2.0 model for
//! Co-Simulation (stepped by the exact solution) and Model Exchange (with
//! its exact Jacobian): the smallest model on the generic layer, and the
//! template for a new one (see ARCHITECTURE.md, "Adding a model").

// `!(x >= 0.0)` is deliberate: it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use fmi_layer::decl::{derivative, output, parameter};
use fmi_layer::{
    Access, DefaultExperiment, Log, Model, ModelInfo, Reader, StepError, Variable, Vr, Writer,
    field, math, units,
};

/// The model: its parameters and its state.
#[derive(Debug, Clone, PartialEq)]
pub struct Dahlquist {
    /// Decay rate k [1/s].
    pub k: f64,
    /// Initial value of x.
    pub x_start: f64,
    /// The state x.
    pub x: f64,
    /// Communication steps since initialization.
    pub steps: i32,
}

/// The variables of the Jacobian, found in the table by name.
const X: Vr = Vr::named(VARIABLES, "x");
/// See [`X`].
const DER_X: Vr = Vr::named(VARIABLES, "der(x)");

impl Dahlquist {
    /// The right-hand side der(x) = -k·x.
    pub fn rhs(&self) -> f64 {
        -self.k * self.x
    }

    /// The exact partial derivative of `unknown` (der(x) or the output x)
    /// with respect to `known` (the state x).
    pub fn partial(&self, unknown: Vr, known: Vr) -> f64 {
        match (unknown, known) {
            (DER_X, X) => -self.k,
            (X, X) => 1.0,
            _ => 0.0,
        }
    }

    fn check(&self) -> Result<(), String> {
        if let Some((name, v)) = INFO.non_finite_parameter(self) {
            return Err(format!("parameter {name} = {v} is not finite"));
        }
        if !(self.k >= 0.0) {
            return Err(format!("parameter k = {} violates the rule k >= 0", self.k));
        }
        Ok(())
    }
}

impl Model for Dahlquist {
    fn info() -> &'static ModelInfo<Self> {
        &INFO
    }

    fn blank() -> Self {
        Dahlquist {
            k: 0.0,
            x_start: 0.0,
            x: 0.0,
            steps: 0,
        }
    }

    fn initialize(&mut self, _log: &mut dyn Log) -> Result<(), String> {
        self.check()?;
        self.x = self.x_start;
        self.steps = 0;
        Ok(())
    }

    fn retune(&mut self, _log: &mut dyn Log) -> Result<(), String> {
        self.check()
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &mut dyn Log) -> Result<(), StepError> {
        // The exact solution over the step.
        let x = self.x * math::exp(-self.k * h);
        if !x.is_finite() {
            return Err(StepError {
                t_good: t,
                message: format!("x = {x} after the step from t = {t} (h = {h}); state kept"),
            });
        }
        self.x = x;
        self.steps = self.steps.saturating_add(1);
        Ok(())
    }

    const MODEL_EXCHANGE: bool = true;
    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = true;

    fn continuous_states(&self, x: &mut [f64]) {
        x[0] = self.x;
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.x = x[0];
        Ok(())
    }

    fn derivatives(&self, dx: &mut [f64]) -> Result<(), String> {
        dx[0] = self.rhs();
        Ok(())
    }

    fn jacobian(&self, unknowns: &[u32], knowns: &[u32], jac: &mut [f64]) -> Result<(), String> {
        fmi_layer::fill_jacobian(unknowns, knowns, jac, |u, k| Ok(self.partial(u, k)))
    }

    fn save_state(&self, w: &mut Writer) {
        w.f64(self.x);
        w.i32(self.steps);
    }

    fn load_state(&mut self, r: &mut Reader) -> Result<(), String> {
        let x = r.f64()?;
        let steps = r.i32()?;
        if !x.is_finite() || steps < 0 {
            return Err(format!("saved x = {x}, steps = {steps} are not a state"));
        }
        self.x = x;
        self.steps = steps;
        Ok(())
    }
}

static VARIABLES: &[Variable<Dahlquist>] = &[
    parameter("k", "Decay rate (>= 0)")
        .min(0.0)
        .tunable()
        .real("1/s", 1.0, field!(k)),
    parameter("x_start", "Initial value of x").real(
        "1",
        1.0,
        Access {
            get: |m| m.x_start,
            // Before initialization the output shows the start value.
            set: |m, v| {
                m.x_start = v;
                m.x = v;
            },
        },
    ),
    output("x", "The state x = x_start*exp(-k*t)")
        .initial_depends_on(&["x_start"])
        .real_out("1", |m| m.x),
    output("steps", "Communication steps since initialization")
        .discrete()
        .initial_depends_on(&[])
        .integer_out(|m| m.steps),
    derivative("der(x)", "The state derivative der(x) = -k*x", "x")
        .depends_on(&["x"])
        .initial_depends_on(&["k", "x_start"])
        .real_out("1/s", Dahlquist::rhs),
];

/// The model's identity and table.
pub static INFO: ModelInfo<Dahlquist> = ModelInfo {
    model_name: "Dahlquist",
    model_identifier: "Dahlquist",
    description: "Dahlquist's test equation der(x) = -k*x (Co-Simulation: stepped by its exact solution; Model Exchange)",
    version: env!("CARGO_PKG_VERSION"),
    variables: VARIABLES,
    units: &[units::ONE, units::PER_SECOND],
    enums: &[],
    log_categories: &[],
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 5.0,
        tolerance: 1e-6,
        step_size: 0.1,
    },
};
