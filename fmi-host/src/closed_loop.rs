//! A native closed loop of a plant FMU and a controller FMU over the C ABI,
//! with the same coupling as the Python runner (`cosim/`): at each
//! communication point `t_k = k·h` the master reads the plant's outputs
//! y, v, P1, P2, sets them (and y_ref) as the controller's inputs, reads the
//! controller's direct-feedthrough output u, sets the plant's inputs u and d,
//! and steps both FMUs from t_k to t_k + h. The constant sources y_ref and d
//! are set once, after initialization (an FMU input keeps its value until it
//! is set again, and it is part of a saved FMU state), not at every step.
//!
//! Time is `k·h`, computed, never accumulated, so it matches the FMUs' own
//! drift-free clock exactly.

use crate::{Instance, Library};
use fmi_layer::types::fmi2FMUstate;
use std::sync::Arc;

/// Value references the loop uses in the plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlantVrs {
    pub u: u32,
    pub d: u32,
    pub y: u32,
    pub v: u32,
    pub p1: u32,
    pub p2: u32,
    /// The sensors `[y_meas, P1_meas, P2_meas]`: if given, the controller
    /// reads them as its y, P1, P2 (v stays the plant's v); the record keeps
    /// the true signals.
    pub meas: Option<[u32; 3]>,
}

/// Value references the loop uses in the controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ControllerVrs {
    pub y_ref: u32,
    pub y: u32,
    pub v: u32,
    pub p1: u32,
    pub p2: u32,
    pub u: u32,
}

/// One FMU of the loop: its binary, GUID and start-up parameters.
#[derive(Clone)]
pub struct Side {
    pub lib: Arc<Library>,
    pub guid: String,
    /// Real parameters set in initialization mode.
    pub reals: Vec<(u32, f64)>,
    /// Integer and Enumeration parameters set in initialization mode.
    pub ints: Vec<(u32, i32)>,
    /// Boolean parameters set in initialization mode.
    pub bools: Vec<(u32, bool)>,
}

/// Everything that defines a run.
#[derive(Clone)]
pub struct Setup {
    pub plant: Side,
    pub controller: Side,
    pub plant_vrs: PlantVrs,
    pub controller_vrs: ControllerVrs,
    /// Communication step [s].
    pub h: f64,
    /// The master's constant sources: controller input y_ref [m], plant input d [m/s].
    pub y_ref: f64,
    pub d: f64,
    /// Stop time passed to fmi2SetupExperiment, if any.
    pub stop_time: Option<f64>,
}

/// The signals at one communication point t_k, before the step from t_k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub y: f64,
    pub v: f64,
    pub p1: f64,
    pub p2: f64,
    pub u: f64,
}

impl Sample {
    /// The bit patterns, for exact comparisons.
    pub fn bits(&self) -> [u64; 6] {
        [self.t, self.y, self.v, self.p1, self.p2, self.u].map(f64::to_bits)
    }
}

/// A compact, exact fingerprint of a run: an FNV-1a hash over the bits of
/// every sample, the number of samples and the last one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Digest {
    pub hash: u64,
    pub samples: u64,
    pub last: [u64; 6],
}

impl Default for Digest {
    fn default() -> Self {
        Digest {
            hash: 0xcbf2_9ce4_8422_2325,
            samples: 0,
            last: [0; 6],
        }
    }
}

impl Digest {
    pub fn push(&mut self, s: &Sample) {
        self.last = s.bits();
        for b in self.last {
            self.hash = fmi_layer::export::fnv1a(self.hash, &b.to_le_bytes());
        }
        self.samples += 1;
    }

    /// The last sample, decoded.
    pub fn last_sample(&self) -> Sample {
        let [t, y, v, p1, p2, u] = self.last.map(f64::from_bits);
        Sample { t, y, v, p1, p2, u }
    }
}

/// The FMU states of both instances and the step counter: a point of the
/// loop to return to. Free it with [`ClosedLoop::free`].
pub struct LoopState {
    plant: fmi2FMUstate,
    controller: fmi2FMUstate,
    k: u64,
}

/// Two instances coupled as described in the module documentation.
pub struct ClosedLoop {
    pub setup: Setup,
    pub plant: Instance,
    pub controller: Instance,
    /// Index of the current communication point: t = k·h.
    pub k: u64,
}

impl ClosedLoop {
    /// Instantiates and initializes both FMUs.
    pub fn new(setup: &Setup, name: &str) -> Result<ClosedLoop, String> {
        let plant = Instance::new(
            &setup.plant.lib,
            &format!("{name}.plant"),
            &setup.plant.guid,
            false,
        )?;
        let controller = Instance::new(
            &setup.controller.lib,
            &format!("{name}.controller"),
            &setup.controller.guid,
            false,
        )?;
        let mut lp = ClosedLoop {
            setup: setup.clone(),
            plant,
            controller,
            k: 0,
        };
        lp.initialize()?;
        Ok(lp)
    }

    fn initialize(&mut self) -> Result<(), String> {
        let s = &self.setup;
        self.plant
            .init_with(s.stop_time, &s.plant.reals, &s.plant.ints, &s.plant.bools)
            .map_err(|e| format!("plant: {e}"))?;
        self.controller
            .init_with(
                s.stop_time,
                &s.controller.reals,
                &s.controller.ints,
                &s.controller.bools,
            )
            .map_err(|e| format!("controller: {e}"))?;
        let st = self
            .controller
            .set_real(&[s.controller_vrs.y_ref], &[s.y_ref]);
        self.controller
            .check(st)
            .map_err(|e| format!("controller fmi2SetReal(y_ref): {e}"))?;
        let st = self.plant.set_real(&[s.plant_vrs.d], &[s.d]);
        self.plant
            .check(st)
            .map_err(|e| format!("plant fmi2SetReal(d): {e}"))?;
        self.k = 0;
        Ok(())
    }

    /// fmi2Reset on both FMUs, then the same initialization as [`ClosedLoop::new`].
    pub fn reset(&mut self) -> Result<(), String> {
        let (p, c) = (self.plant.reset(), self.controller.reset());
        self.plant
            .check(p)
            .map_err(|e| format!("plant reset: {e}"))?;
        self.controller
            .check(c)
            .map_err(|e| format!("controller reset: {e}"))?;
        self.initialize()
    }

    /// The current communication point.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.setup.h
    }

    /// One communication step from t_k; returns the signals at t_k.
    pub fn step(&mut self) -> Result<Sample, String> {
        let (h, t) = (self.setup.h, self.time());
        let (pv, cv) = (self.setup.plant_vrs, self.setup.controller_vrs);
        let mut x = [0.0; 4];
        let st = self.plant.get_real(&[pv.y, pv.v, pv.p1, pv.p2], &mut x);
        self.plant
            .check(st)
            .map_err(|e| format!("t = {t}: plant fmi2GetReal: {e}"))?;
        let [y, v, p1, p2] = x;
        let [_, seen @ ..] = self
            .controller_inputs(x)
            .map_err(|e| format!("t = {t}: {e}"))?;
        let st = self.controller.set_real(&[cv.y, cv.v, cv.p1, cv.p2], &seen);
        self.controller
            .check(st)
            .map_err(|e| format!("t = {t}: controller fmi2SetReal: {e}"))?;
        let mut u = [0.0];
        let st = self.controller.get_real(&[cv.u], &mut u);
        self.controller
            .check(st)
            .map_err(|e| format!("t = {t}: controller fmi2GetReal: {e}"))?;
        let u = u[0];
        let st = self.plant.set_real(&[pv.u], &[u]);
        self.plant
            .check(st)
            .map_err(|e| format!("t = {t}: plant fmi2SetReal: {e}"))?;
        let st = self.plant.do_step(t, h);
        self.plant
            .check(st)
            .map_err(|e| format!("t = {t}: plant fmi2DoStep: {e}"))?;
        let st = self.controller.do_step(t, h);
        self.controller
            .check(st)
            .map_err(|e| format!("t = {t}: controller fmi2DoStep: {e}"))?;
        self.k += 1;
        Ok(Sample { t, y, v, p1, p2, u })
    }

    /// What the controller receives as `[y_ref, y, v, P1, P2]` when the
    /// plant's true `[y, v, P1, P2]` are `x`: those, or the sensors'.
    pub fn controller_inputs(&self, x: [f64; 4]) -> Result<[f64; 5], String> {
        let [y, v, p1, p2] = x;
        let y_ref = self.setup.y_ref;
        match self.setup.plant_vrs.meas {
            None => Ok([y_ref, y, v, p1, p2]),
            Some(vrs) => {
                let mut m = [0.0; 3];
                let st = self.plant.get_real(&vrs, &mut m);
                self.plant
                    .check(st)
                    .map_err(|e| format!("plant fmi2GetReal(y_meas, P1_meas, P2_meas): {e}"))?;
                Ok([y_ref, m[0], v, m[1], m[2]])
            }
        }
    }

    /// `n` steps, each sample added to `digest`.
    pub fn run(&mut self, n: u64, digest: &mut Digest) -> Result<(), String> {
        for _ in 0..n {
            let s = self.step()?;
            digest.push(&s);
        }
        Ok(())
    }

    /// `n` steps from the current point; the digest of their samples.
    pub fn run_digest(&mut self, n: u64) -> Result<Digest, String> {
        let mut d = Digest::default();
        self.run(n, &mut d)?;
        Ok(d)
    }

    /// Saves both FMUs' states (fmi2GetFMUstate) and the step counter.
    pub fn save(&self) -> Result<LoopState, String> {
        Ok(LoopState {
            plant: self.plant.get_state()?,
            controller: self.controller.get_state()?,
            k: self.k,
        })
    }

    /// Returns both FMUs to a saved point (fmi2SetFMUstate).
    pub fn restore(&mut self, s: &LoopState) -> Result<(), String> {
        self.plant.set_state(s.plant)?;
        self.controller.set_state(s.controller)?;
        self.k = s.k;
        Ok(())
    }

    /// Frees a saved point (fmi2FreeFMUstate).
    pub fn free(&self, mut s: LoopState) -> Result<(), String> {
        self.plant.free_state(&mut s.plant)?;
        self.controller.free_state(&mut s.controller)
    }

    /// A saved point as bytes (fmi2SerializeFMUstate): (plant, controller, k).
    pub fn serialize(&self, s: &LoopState) -> Result<(Vec<u8>, Vec<u8>, u64), String> {
        Ok((
            self.plant.serialize(s.plant)?,
            self.controller.serialize(s.controller)?,
            s.k,
        ))
    }

    /// Restores bytes from [`ClosedLoop::serialize`], possibly of another loop
    /// (fmi2DeSerializeFMUstate, then fmi2SetFMUstate).
    pub fn restore_bytes(&mut self, plant: &[u8], controller: &[u8], k: u64) -> Result<(), String> {
        let s = LoopState {
            plant: self.plant.deserialize(plant)?,
            controller: self.controller.deserialize(controller)?,
            k,
        };
        let r = self.restore(&s);
        self.free(s)?;
        r
    }
}
