//! Shared by the C-ABI tests: the release binaries of both FMUs, their GUIDs
//! and value references (from the models' own tables), and the paper's
//! scenario 5 as a [`Setup`].
#![allow(dead_code)]

pub mod rng;

use fmi_host::closed_loop::{ControllerVrs, PlantVrs, Setup, Side};
use fmi_host::{Library, vr_of, workspace_binary};
use fmi_layer::{Kind, Model};
use fmu_controller::Controller;
use fmu_dahlquist::Dahlquist;
use fmu_plant::Plant;
use std::sync::{Arc, OnceLock};

fn load(file: &str) -> Arc<Library> {
    let path = workspace_binary(file);
    Library::load(&path).unwrap_or_else(|e| panic!("{e}: run ./build-fmu.sh first"))
}

/// target/x86_64-unknown-linux-gnu/release/libhydraulic_servo.so, loaded once per process.
pub fn plant_lib() -> Arc<Library> {
    static L: OnceLock<Arc<Library>> = OnceLock::new();
    L.get_or_init(|| load("libhydraulic_servo.so")).clone()
}

/// target/x86_64-unknown-linux-gnu/release/libintegral_smc.so, loaded once per process.
pub fn controller_lib() -> Arc<Library> {
    static L: OnceLock<Arc<Library>> = OnceLock::new();
    L.get_or_init(|| load("libintegral_smc.so")).clone()
}

/// target/x86_64-unknown-linux-gnu/release/libdahlquist.so, the example FMU, loaded once per process.
pub fn dahlquist_lib() -> Arc<Library> {
    static L: OnceLock<Arc<Library>> = OnceLock::new();
    L.get_or_init(|| load("libdahlquist.so")).clone()
}

pub fn dahlquist_guid() -> String {
    fmi_layer::guid(<Dahlquist as Model>::info())
}

pub fn plant_guid() -> String {
    fmi_layer::guid(<Plant as Model>::info())
}

pub fn controller_guid() -> String {
    fmi_layer::guid(<Controller as Model>::info())
}

/// The value reference of `name` in model `M`; panics if there is none.
pub fn vr<M: Model>(name: &str) -> u32 {
    vr_of::<M>(name).unwrap_or_else(|| panic!("no variable {name} in {}", M::info().model_name))
}

/// The FMI value (1-based) of enumeration item `item` of variable `var`.
pub fn item<M: Model>(var: &str, item: &str) -> i32 {
    let v = M::info()
        .by_name(var)
        .unwrap_or_else(|| panic!("no variable {var}"));
    let Kind::Enumeration { ty, .. } = &v.kind else {
        panic!("{var} is not an enumeration")
    };
    let i = ty
        .items
        .iter()
        .position(|(n, _)| *n == item)
        .unwrap_or_else(|| panic!("{var} has no item {item}"));
    i as i32 + 1
}

pub fn plant_vrs() -> PlantVrs {
    let v = vr::<Plant>;
    PlantVrs {
        u: v("u"),
        d: v("d"),
        y: v("y"),
        v: v("v"),
        p1: v("P1"),
        p2: v("P2"),
        meas: None,
    }
}

pub fn controller_vrs() -> ControllerVrs {
    let v = vr::<Controller>;
    ControllerVrs {
        y_ref: v("y_ref"),
        y: v("y"),
        v: v("v"),
        p1: v("P1"),
        p2: v("P2"),
        u: v("u"),
    }
}

/// Communication step of the paper's scenarios.
pub const H: f64 = 1e-5;

/// Scenario 5 (cosim/scenarios.toml, `realizable_sign`): plant
/// kl = 150000 N/m, y = v = 0 and P1 = P2 = (Ps + Pr)/2 at t = 0, d = 0.1 m/s;
/// controller ISMC_realizable, lambda = 90, sign switching, full-state
/// feedback, u_max = 0.02 A, nominal kl = 125000 N/m; y_ref = 0.2 m; h = 1e-5 s.
pub fn scenario5() -> Setup {
    let p = vr::<Plant>;
    let c = vr::<Controller>;
    Setup {
        plant: Side {
            lib: plant_lib(),
            guid: plant_guid(),
            reals: vec![
                (p("kl"), 150_000.0),
                (p("y_start"), 0.0),
                (p("v_start"), 0.0),
                (p("P1_start"), 15.05e6),
                (p("P2_start"), 15.05e6),
            ],
            ints: vec![],
            bools: vec![],
        },
        controller: Side {
            lib: controller_lib(),
            guid: controller_guid(),
            reals: vec![
                (c("lambda"), 90.0),
                (c("u_max"), 0.02),
                (c("kl"), 125_000.0),
            ],
            ints: vec![
                (c("law"), item::<Controller>("law", "ISMC_realizable")),
                (c("switching"), item::<Controller>("switching", "sign")),
                (c("feedback"), item::<Controller>("feedback", "full_state")),
            ],
            bools: vec![],
        },
        plant_vrs: plant_vrs(),
        controller_vrs: controller_vrs(),
        h: H,
        y_ref: 0.2,
        d: 0.1,
        stop_time: None,
    }
}

/// Steps of a horizon of `seconds` at step [`H`].
pub fn steps(seconds: f64) -> u64 {
    (seconds / H).round() as u64
}

/// The data of an instance, for "nothing changed" checks: the model's own
/// payload and the layer's time keeping, from its serialized FMU state
/// (the machine state aside).
#[derive(Debug, PartialEq)]
pub struct Data {
    pub model: Vec<u8>,
    pub times: [u64; 5],
    pub stop: Option<u64>,
    pub tolerance: Option<u64>,
    pub n_const: u64,
}

impl Data {
    /// The data of `blob`, a serialized state of the FMU of `guid`.
    pub fn decode<M: Model>(guid: &str, blob: &[u8]) -> Data {
        let snap = fmi_layer::export::deserialize::<M>(guid, blob)
            .unwrap_or_else(|e| panic!("the FMU's own serialized state does not decode: {e}"));
        let mut w = fmi_layer::Writer::default();
        fmi_layer::save(&snap.model, &mut w);
        let s = snap.sim;
        Data {
            model: w.buf,
            times: [
                s.start_time,
                s.time,
                s.t_base,
                s.h_const,
                s.last_successful_time,
            ]
            .map(f64::to_bits),
            stop: s.stop_time.map(f64::to_bits),
            tolerance: s.tolerance.map(f64::to_bits),
            n_const: s.n_const,
        }
    }
}

/// The instance a random call passes: the other FMU's (`foreign`), NULL,
/// or its own (`own`).
pub fn component(
    foreign: bool,
    null: bool,
    witness: *mut libc::c_void,
    own: *mut libc::c_void,
) -> *mut libc::c_void {
    if foreign {
        witness
    } else if null {
        std::ptr::null_mut()
    } else {
        own
    }
}

/// An `fmi2EventInfo` with every flag set and `next_event_time`, for
/// fmi2NewDiscreteStates to overwrite.
pub fn event_info_all_set(next_event_time: f64) -> fmi_layer::types::fmi2EventInfo {
    fmi_layer::types::fmi2EventInfo {
        newDiscreteStatesNeeded: 1,
        terminateSimulation: 1,
        nominalsOfContinuousStatesChanged: 1,
        valuesOfContinuousStatesChanged: 1,
        nextEventTimeDefined: 1,
        nextEventTime: next_event_time,
    }
}
