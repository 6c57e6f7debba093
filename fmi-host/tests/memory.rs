//! Memory cycles, for each FMU through the C ABI: 1,000
//! instantiate/step/free cycles, 1,000 get/set/free FMU-state cycles and 100
//! serialize/deserialize cycles, plus the error paths that allocate (refused
//! calls, garbage states, double frees, foreign components). On their own
//! these check the results; `scripts/memcheck.sh` runs this binary under
//! valgrind, which fails on any leak or invalid access.

mod common;
use common::*;
use fmi_host::{Instance, Library};
use fmi_layer::Model;
use fmi_layer::types::fmi2FMUstate;
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::ptr;
use std::sync::Arc;

fn both() -> [(&'static str, Arc<Library>, String); 2] {
    [
        ("plant", plant_lib(), plant_guid()),
        ("controller", controller_lib(), controller_guid()),
    ]
}

/// Inputs to set before each step, by FMU: (value reference, value).
fn inputs(which: &str, k: usize) -> Vec<(u32, f64)> {
    let t = k as f64 * 1e-5;
    if which == "plant" {
        vec![
            (vr::<Plant>("u"), 0.01 * (t * 50.0).sin()),
            (vr::<Plant>("d"), 0.1),
        ]
    } else {
        vec![
            (vr::<Controller>("y"), 0.1 * t),
            (vr::<Controller>("v"), 0.1),
        ]
    }
}

fn step(inst: &Instance, which: &str, k: usize) {
    for (r, x) in inputs(which, k) {
        assert_eq!(inst.set_real(&[r], &[x]), 0);
    }
    assert_eq!(
        inst.do_step(k as f64 * 1e-5, 1e-5),
        0,
        "{}",
        inst.last_message()
    );
}

fn outputs<M: Model>(inst: &Instance) -> Vec<f64> {
    let vrs: Vec<u32> = M::info()
        .indexed()
        .filter(|(_, v)| v.causality == fmi_layer::Causality::Output)
        .filter(|(_, v)| v.base_type() == fmi_layer::BaseType::Real)
        .map(|(vr, _)| vr)
        .collect();
    let mut x = vec![0.0; vrs.len()];
    assert_eq!(inst.get_real(&vrs, &mut x), 0, "{}", inst.last_message());
    x
}

#[test]
fn instantiate_step_free_cycles() {
    for (which, lib, guid) in both() {
        for i in 0..1000 {
            let inst = Instance::new(&lib, &format!("cycle{i}"), &guid, i % 7 == 0).unwrap();
            match i % 5 {
                // Freed right after instantiation, or in initialization mode.
                0 => {}
                1 => {
                    // SAFETY: a live instance.
                    assert_eq!(unsafe { (lib.fns.fmi2EnterInitializationMode)(inst.c) }, 0);
                }
                _ => {
                    inst.init(None, &[], &[]).unwrap();
                    for k in 0..5 {
                        step(&inst, which, k);
                    }
                    let out = if which == "plant" {
                        outputs::<Plant>(&inst)
                    } else {
                        outputs::<Controller>(&inst)
                    };
                    assert!(out.iter().all(|x| x.is_finite()));
                    match i % 5 {
                        // An FMU state left for fmi2FreeInstance to free.
                        3 => drop(inst.get_state().unwrap()),
                        // Freed in the Error state, after a refused step.
                        4 => {
                            assert_eq!(inst.do_step(1.0, 1e-5), 3);
                            assert!(inst.logged("currentCommunicationPoint"));
                        }
                        _ => {}
                    }
                }
            }
            if i % 11 == 0 {
                assert_eq!(inst.reset(), 0);
            }
            drop(inst); // fmi2FreeInstance
        }
    }
}

#[test]
fn get_set_free_fmu_state_cycles() {
    for (which, lib, guid) in both() {
        let inst = Instance::new(&lib, "states", &guid, false).unwrap();
        inst.init(None, &[], &[]).unwrap();
        let mut k = 0;
        for i in 0..1000 {
            let mut s = inst.get_state().unwrap();
            step(&inst, which, k);
            if i % 10 == 0 {
                // Into the existing state (reused, not reallocated).
                inst.update_state(&mut s).unwrap();
                k += 1;
            }
            inst.set_state(s).unwrap();
            inst.free_state(&mut s).unwrap();
            assert!(s.is_null(), "fmi2FreeFMUstate sets the state to NULL");
        }
        // A double free through fmi2FreeFMUstate: the second call gets the
        // stale pointer value and must refuse it without touching it.
        let mut s = inst.get_state().unwrap();
        let mut stale: fmi2FMUstate = s;
        inst.free_state(&mut s).unwrap();
        assert!(inst.free_state(&mut stale).is_err());
        assert!(inst.logged("already freed"), "{which}");
        // A NULL state is fine, a NULL pointer to it is refused.
        let mut null: fmi2FMUstate = ptr::null_mut();
        assert!(inst.reset() == 0 && inst.free_state(&mut null).is_ok());
        // SAFETY: a live instance; NULL is what is being tested.
        assert_eq!(
            unsafe { (lib.fns.fmi2FreeFMUstate)(inst.c, ptr::null_mut()) },
            3
        );
    }
}

#[test]
fn serialize_deserialize_cycles() {
    for (which, lib, guid) in both() {
        let a = Instance::new(&lib, "a", &guid, false).unwrap();
        let b = Instance::new(&lib, "b", &guid, false).unwrap();
        a.init(None, &[], &[]).unwrap();
        b.init(None, &[], &[]).unwrap();
        for i in 0..100 {
            step(&a, which, i);
            let mut s = a.get_state().unwrap();
            let blob = a.serialize(s).unwrap();
            a.free_state(&mut s).unwrap();
            // Into the other instance, and back into the same one.
            for inst in [&b, &a] {
                let mut t = inst.deserialize(&blob).unwrap();
                inst.set_state(t).unwrap();
                inst.free_state(&mut t).unwrap();
            }
            let same = |x: &Instance, y: &Instance| {
                let (ox, oy) = if which == "plant" {
                    (outputs::<Plant>(x), outputs::<Plant>(y))
                } else {
                    (outputs::<Controller>(x), outputs::<Controller>(y))
                };
                ox.iter()
                    .map(|v| v.to_bits())
                    .eq(oy.iter().map(|v| v.to_bits()))
            };
            assert!(same(&a, &b), "{which}: the deserialized state differs");
            // Garbage: refused (fmi2Error), then recovered with a good state.
            let mut keep = b.get_state().unwrap();
            let cut = &blob[..blob.len() * (i % 10) / 10];
            assert!(b.deserialize(cut).is_err());
            let mut noise = blob.clone();
            noise[20 + i % (blob.len() - 20)] ^= 0x5a;
            assert!(b.deserialize(&noise).is_err());
            b.set_state(keep).unwrap();
            b.free_state(&mut keep).unwrap();
            assert_eq!(
                b.do_step(i as f64 * 1e-5 + 1e-5, 1e-5),
                0,
                "{}",
                b.last_message()
            );
            assert_eq!(b.set_real(&[], &[]), 0);
        }
    }
}

#[test]
fn foreign_and_null_components_are_refused() {
    let p = Instance::new(&plant_lib(), "p", &plant_guid(), false).unwrap();
    let c = Instance::new(&controller_lib(), "c", &controller_guid(), false).unwrap();
    p.init(None, &[], &[]).unwrap();
    c.init(None, &[], &[]).unwrap();
    for (me, other) in [(&p, &c), (&c, &p)] {
        let f = me.fns();
        for comp in [other.c, ptr::null_mut()] {
            let vr = [0u32];
            let mut x = [0.0f64];
            let mut s: fmi2FMUstate = ptr::null_mut();
            // SAFETY: `comp` is NULL or a live instance (of the other FMU).
            unsafe {
                assert_eq!((f.fmi2GetReal)(comp, vr.as_ptr(), 1, x.as_mut_ptr()), 3);
                assert_eq!((f.fmi2SetReal)(comp, vr.as_ptr(), 1, x.as_ptr()), 3);
                assert_eq!((f.fmi2DoStep)(comp, 0.0, 1e-5, 0), 3);
                assert_eq!((f.fmi2Reset)(comp), 3);
                assert_eq!((f.fmi2Terminate)(comp), 3);
                assert_eq!((f.fmi2GetFMUstate)(comp, &mut s), 3);
                assert_eq!((f.fmi2SetDebugLogging)(comp, 1, 0, ptr::null()), 3);
                (f.fmi2FreeInstance)(comp); // ignored
            }
            assert!(s.is_null());
        }
        // The other instance is untouched and still works.
        assert_eq!(other.do_step(0.0, 1e-5), 0, "{}", other.last_message());
        assert!(other.messages.lock().unwrap().is_empty());
    }
}
