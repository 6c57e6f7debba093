//! Deserialization under mutation, with `cargo test` (the coverage-guided
//! targets state-* of fuzz/ explore the same from scripts/fuzz.sh): a fixed-seed
//! xorshift PRNG mutates good serialized states of each FMU (bit flips, byte
//! overwrites with special values, truncation, insertion) and, in most cases,
//! recomputes the checksum, so that the bytes get past the framing and reach
//! the layer's and the model's own validation. For every mutant:
//! - fmi2DeSerializeFMUstate returns fmi2OK or fmi2Error (with a message),
//!   never anything else, never crashes; a refusal leaves the instance's data
//!   unchanged;
//! - an accepted state restores (fmi2SetFMUstate) into an instance whose
//!   state the standard allows to be saved, with finite time keeping, and
//!   the instance then survives a few steps and reads: no crash, no hang,
//!   no fmi2Fatal, no non-finite value returned with fmi2OK.

mod common;
use common::rng::Rng;
use common::*;
use fmi_host::{Instance, Library};
use fmi_layer::Model;
use fmi_layer::export::deserialize;
use fmi_layer::types::fmi2FMUstate;
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::sync::Arc;

const MUTANTS: usize = 4000;

fn fix_checksum(b: &mut [u8]) {
    if b.len() >= 20 {
        let sum = fmi_layer::export::fnv1a(0xcbf2_9ce4_8422_2325, &b[20..]);
        b[12..20].copy_from_slice(&sum.to_le_bytes());
    }
}

/// Good states of an instance: freshly instantiated, in initialization
/// mode, after some steps, terminated and after an error.
fn seeds(lib: &Arc<Library>, guid: &str) -> Vec<Vec<u8>> {
    let inst = Instance::new(lib, "seed", guid, false).unwrap();
    let mut out = Vec::new();
    let mut take = |inst: &Instance| {
        let mut s = inst.get_state().unwrap();
        out.push(inst.serialize(s).unwrap());
        inst.free_state(&mut s).unwrap();
    };
    take(&inst);
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(
            (lib.fns.fmi2SetupExperiment)(inst.c, 1, 1e-6, 0.0, 1, 1.0),
            0
        );
        assert_eq!((lib.fns.fmi2EnterInitializationMode)(inst.c), 0);
    }
    take(&inst);
    // SAFETY: a live instance.
    assert_eq!(unsafe { (lib.fns.fmi2ExitInitializationMode)(inst.c) }, 0);
    for k in 0..20 {
        assert_eq!(inst.do_step(k as f64 * 1e-4, 1e-4), 0);
    }
    take(&inst);
    assert_eq!(inst.do_step(5.0, 1e-4), 3);
    take(&inst);
    assert_eq!(inst.reset(), 0);
    inst.init(None, &[], &[]).unwrap();
    assert_eq!(inst.do_step(0.0, 1e-3), 0);
    // SAFETY: a live instance.
    assert_eq!(unsafe { (lib.fns.fmi2Terminate)(inst.c) }, 0);
    take(&inst);
    out
}

fn mutate(rng: &mut Rng, good: &[u8]) -> Vec<u8> {
    let mut b = good.to_vec();
    let specials: [[u8; 8]; 8] = [
        f64::NAN.to_le_bytes(),
        f64::INFINITY.to_le_bytes(),
        (-1.0f64).to_le_bytes(),
        0.0f64.to_le_bytes(),
        1e300f64.to_le_bytes(),
        u64::MAX.to_le_bytes(),
        (1u64 << 40).to_le_bytes(),
        [2, 0, 0, 0, 0, 0, 0, 0],
    ];
    for _ in 0..1 + rng.below(3) {
        let body = b.len().saturating_sub(20).max(1);
        let at = 20 + rng.below(body);
        match rng.below(6) {
            0 | 1 => {
                if at < b.len() {
                    b[at] ^= 1 << rng.below(8);
                }
            }
            2 => {
                // An aligned-looking 8-byte field overwritten with a special value.
                let v = specials[rng.below(specials.len())];
                for (k, x) in v.iter().enumerate() {
                    if let Some(y) = b.get_mut(at + k) {
                        *y = *x;
                    }
                }
            }
            3 => {
                if at < b.len() {
                    b[at] = rng.next() as u8;
                }
            }
            4 => b.truncate(at.min(b.len())),
            _ => {
                let n = 1 + rng.below(9);
                let at = at.min(b.len());
                let ins: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
                b.splice(at..at, ins);
            }
        }
    }
    if rng.below(10) != 0 {
        fix_checksum(&mut b);
    }
    b
}

/// The model payload and the clock, to check a refusal changed nothing.
fn data<M: Model>(inst: &Instance, guid: &str) -> (Vec<u8>, [u64; 3]) {
    let mut s = inst.get_state().unwrap();
    let blob = inst.serialize(s).unwrap();
    inst.free_state(&mut s).unwrap();
    let snap = deserialize::<M>(guid, &blob).unwrap();
    let mut w = fmi_layer::Writer::default();
    fmi_layer::save(&snap.model, &mut w);
    let t = [
        snap.sim.time,
        snap.sim.start_time,
        snap.sim.last_successful_time,
    ];
    (w.buf, t.map(f64::to_bits))
}

fn exercise<M: Model>(lib: &Arc<Library>, guid: &str, seed: u64) -> (usize, usize) {
    let mut rng = Rng(seed);
    let good = seeds(lib, guid);
    let inst = Instance::new(lib, "victim", guid, false).unwrap();
    let reals: Vec<u32> = M::info()
        .indexed()
        .filter(|(_, v)| v.base_type() == fmi_layer::BaseType::Real)
        .map(|(vr, _)| vr)
        .collect();
    let (mut accepted, mut refused) = (0, 0);
    for i in 0..MUTANTS {
        assert_eq!(inst.reset(), 0, "{}", inst.last_message());
        let before = data::<M>(&inst, guid);
        let bytes = mutate(&mut rng, &good[i % good.len()]);
        let n_msgs = inst.messages.lock().unwrap().len();
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: a live instance, a buffer of the stated length.
        let st = unsafe {
            (lib.fns.fmi2DeSerializeFMUstate)(
                inst.c,
                bytes.as_ptr() as *const libc::c_char,
                bytes.len(),
                &mut s,
            )
        };
        match st {
            3 => {
                refused += 1;
                assert!(s.is_null());
                let msgs = inst.messages.lock().unwrap();
                assert!(
                    msgs[n_msgs..].iter().any(|m| m.0 == 3
                        && m.2.starts_with("fmi2DeSerializeFMUstate: ")
                        && m.2.contains("the instance keeps its own state")),
                    "mutant {i}: {:?}",
                    &msgs[n_msgs..]
                );
                drop(msgs);
                assert_eq!(
                    data::<M>(&inst, guid),
                    before,
                    "mutant {i}: a refusal changed data"
                );
            }
            0 => {
                accepted += 1;
                inst.set_state(s).unwrap();
                inst.free_state(&mut s).unwrap();
                // The restored instance is in a state that can have been saved.
                let mut t = f64::NAN;
                // SAFETY: a live instance, a valid out pointer.
                let st = unsafe { (lib.fns.fmi2GetRealStatus)(inst.c, 2, &mut t) };
                assert!(matches!(st, 0 | 3), "mutant {i}: GetRealStatus {st}");
                if st == 0 {
                    assert!(t.is_finite(), "mutant {i}: time {t}");
                }
                for k in 0..3 {
                    let st = inst.do_step(t + k as f64 * 1e-4, 1e-4);
                    assert!(
                        matches!(st, 0 | 1 | 3),
                        "mutant {i}: DoStep {st}: {}",
                        inst.last_message()
                    );
                }
                let mut x = vec![0.0; reals.len()];
                for (k, &r) in reals.iter().enumerate() {
                    let st = inst.get_real(&[r], &mut x[k..k + 1]);
                    assert!(matches!(st, 0 | 3), "mutant {i}: GetReal {st}");
                    if st == 0 {
                        assert!(
                            x[k].is_finite(),
                            "mutant {i}: vr {r} = {} with fmi2OK",
                            x[k]
                        );
                    }
                }
            }
            other => panic!(
                "mutant {i}: fmi2DeSerializeFMUstate returned {other}: {}",
                inst.last_message()
            ),
        }
    }
    (accepted, refused)
}

#[test]
fn mutated_plant_states_are_refused_or_safe() {
    let (a, r) = exercise::<Plant>(&plant_lib(), &plant_guid(), 0x0bad_5eed_0001);
    eprintln!("HydraulicServo: {a} mutants accepted, {r} refused");
    assert!(r > MUTANTS / 2, "the mutants must mostly be wrong");
}

#[test]
fn mutated_controller_states_are_refused_or_safe() {
    let (a, r) = exercise::<Controller>(&controller_lib(), &controller_guid(), 0x0bad_5eed_0002);
    eprintln!("IntegralSMC: {a} mutants accepted, {r} refused");
    assert!(r > MUTANTS / 2, "the mutants must mostly be wrong");
}
