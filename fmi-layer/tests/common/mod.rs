//! The layer's test model, shared by the FMI 2.0 and FMI 3.0 tests: one
//! state integrated as x' = k·u, with an enumeration that makes a step
//! panic, fail, warn or degrade, and a boolean with a rule of its own.
#![allow(dead_code)]

use fmi_layer::decl::{input, local, output, parameter};
use fmi_layer::{
    DefaultExperiment, EnumType, Log, Model, ModelInfo, Reader, StepError, Unit, Variable, Writer,
    field,
};

#[derive(Clone)]
pub struct Tiny {
    k: f64,
    u: f64,
    x: f64,
    mode: i32,
    flag: bool,
}

pub static MODE: EnumType = EnumType {
    name: "Mode",
    description: "What a step does",
    items: &[
        ("normal", "integrate"),
        ("panic", "panic"),
        ("fail", "fail at half step"),
        ("warn", "integrate, with an informational warning"),
        ("degraded", "integrate, with a degraded result"),
    ],
};

pub static VARS: &[Variable<Tiny>] = &[
    parameter("k", "gain")
        .min(0.0)
        .max(10.0)
        .real("1/s", 2.0, field!(k)),
    input("u", "input").real("1", 0.0, field!(u)),
    output("x", "state")
        .initial_depends_on(&[])
        .real_out("1", |m| m.x),
    parameter("mode", "step behaviour").enumeration(&MODE, 1, field!(mode)),
    parameter("flag", "a boolean parameter").boolean(false, field!(flag)),
    local("ku", "the rate k*u, a local").real_out("1/s", |m| m.k * m.u),
    local("x_positive", "whether x > 0, a discrete local")
        .discrete()
        .boolean_out(|m| m.x > 0.0),
];

/// The value references of the locals `ku` and `x_positive`.
pub const VR_KU: u32 = 5;
/// See [`VR_KU`].
pub const VR_X_POSITIVE: u32 = 6;

pub static INFO: ModelInfo<Tiny> = ModelInfo {
    model_name: "Tiny",
    model_identifier: "Tiny",
    description: "test model",
    version: "1",
    variables: VARS,
    units: &[
        Unit {
            name: "1",
            base: Some([0, 0, 0, 0]),
        },
        Unit {
            name: "1/s",
            base: Some([0, 0, -1, 0]),
        },
    ],
    enums: &[&MODE],
    log_categories: &[],
    default_experiment: DefaultExperiment::from_zero(1.0, 1e-6, 0.1),
};

impl Model for Tiny {
    fn info() -> &'static ModelInfo<Self> {
        &INFO
    }
    fn blank() -> Self {
        Tiny {
            k: 0.0,
            u: 0.0,
            x: 0.0,
            mode: 1,
            flag: false,
        }
    }
    fn initialize(&mut self, _: &mut dyn Log) -> Result<(), String> {
        if self.flag && self.k == 0.0 {
            return Err("k = 0 is not allowed with flag = true".into());
        }
        self.x = 0.0;
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        match self.mode {
            4 => log.warning(&format!("informational warning at t = {t}")),
            5 => log.degraded(&format!("degraded result at t = {t}")),
            _ => {}
        }
        match self.mode {
            2 => panic!("deliberate panic at t = {t}"),
            3 => {
                self.x += self.k * self.u * h / 2.0;
                Err(StepError {
                    t_good: t + h / 2.0,
                    message: "deliberate failure".into(),
                })
            }
            _ => {
                self.x += self.k * self.u * h;
                Ok(())
            }
        }
    }
    fn save_state(&self, w: &mut Writer) {
        w.f64(self.x);
    }
    fn load_state(&mut self, r: &mut Reader) -> Result<(), String> {
        self.x = r.f64()?;
        Ok(())
    }
}
