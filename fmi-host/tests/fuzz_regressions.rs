//! Reproducers of the defects the coverage-guided fuzz targets (fuzz/,
//! scripts/fuzz.sh) found, as tests on the shipped binaries. The fuzzers'
//! own inputs are kept in fuzz/regressions/ and replayed on every fuzz run.

mod common;
use common::*;
use fmi_host::fmi3::{Instance3, Library3};
use fmi_host::{Instance, Library};
use std::sync::Arc;

fn fix_checksum(b: &mut [u8]) {
    let sum = fmi_layer::export::fnv1a(fmi_layer::export::FNV_OFFSET, &b[20..]);
    b[12..20].copy_from_slice(&sum.to_le_bytes());
}

/// A serialized state of an instance after its first step, with the machine
/// state code set to `code` (the checksum made to match).
fn state_with_code(lib: &Arc<Library>, guid: &str, code: u32) -> Vec<u8> {
    let inst = Instance::new(lib, "saver", guid, false).unwrap();
    inst.init(None, &[], &[]).unwrap();
    assert!(inst.do_step(0.0, 1e-4) <= 1, "{}", inst.last_message());
    let mut s = inst.get_state().unwrap();
    let mut b = inst.serialize(s).unwrap();
    inst.free_state(&mut s).unwrap();
    // magic, version, checksum; the GUID (u64 length and bytes); the state.
    let at = 20 + 8 + guid.len();
    assert_eq!(&b[20..28], &(guid.len() as u64).to_le_bytes());
    b[at..at + 4].copy_from_slice(&code.to_le_bytes());
    fix_checksum(&mut b);
    b
}

/// Found by state-plant and state-controller: a state saved in StepFailed
/// (or StepInProgress, StepCanceled), states these synchronous FMUs never
/// enter, was accepted, and left the instance in a state no call sequence
/// of this FMU reaches. It is refused with fmi2Error and a message now.
#[test]
fn states_never_entered_are_refused() {
    // MachineState codes: StepInProgress 3, StepFailed 4, StepCanceled 5;
    // StepComplete (2) is the control.
    for (lib, guid) in [
        (plant_lib(), plant_guid()),
        (controller_lib(), controller_guid()),
    ] {
        let inst = Instance::new(&lib, "reader", &guid, false).unwrap();
        let good = state_with_code(&lib, &guid, 2);
        let mut s = inst
            .deserialize(&good)
            .expect("the StepComplete state is accepted");
        inst.free_state(&mut s).unwrap();
        for code in [3, 4, 5] {
            let bad = state_with_code(&lib, &guid, code);
            let err = inst
                .deserialize(&bad)
                .expect_err("a state never entered is refused");
            assert!(err.contains("is never entered by this FMU"), "{err}");
        }
    }
}

/// Found by calls-plant: fmi2DoStep(t, h = 1e300) ran for hours (the
/// solver's budget grew with the span). A step that needs more than 1e9
/// internal steps of max_step is refused at once with fmi2Error now, and the
/// instance keeps its state. The call runs on a thread with a deadline, so
/// that a regression fails instead of hanging.
#[test]
fn an_absurd_step_is_refused_at_once() {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let lib = plant_lib();
        let mut results = Vec::new();
        for h in [1e300, 1e7] {
            let inst = Instance::new(&lib, "huge", &plant_guid(), false).unwrap();
            inst.init(None, &[], &[]).unwrap();
            let st = inst.do_step(0.0, h);
            results.push((h, st, inst.last_message()));
        }
        tx.send(results).unwrap();
    });
    let results = rx
        .recv_timeout(std::time::Duration::from_secs(60))
        .expect("fmi2DoStep with a huge h did not return within 60 s");
    for (h, st, msg) in results {
        assert_eq!(st, 3, "h = {h}: {msg}");
        assert!(msg.contains("internal steps of max_step"), "h = {h}: {msg}");
    }
}

/// Found by state-controller, which slowed to tens of executions per second:
/// a restored state's h_prev asked the implicit law's observer for up to
/// 10^9 sub-steps of catch-up at the first read after fmi2SetFMUstate
/// (minutes of work in one call). A state asking for more than 10^5 (the
/// controller's bound on the sub-steps of one call) is refused at
/// fmi2DeSerializeFMUstate with fmi2Error and a message naming h_prev, the
/// instance keeping its state; the largest accepted one is read at once.
#[test]
fn a_state_asking_for_a_long_catch_up_is_refused() {
    let lib = controller_lib();
    let guid = controller_guid();
    let inst = Instance::new(&lib, "saver", &guid, false).unwrap();
    inst.init(None, &[], &[]).unwrap();
    assert!(inst.do_step(0.0, 1e-4) <= 1, "{}", inst.last_message());
    let mut s = inst.get_state().unwrap();
    let good = inst.serialize(s).unwrap();
    inst.free_state(&mut s).unwrap();
    // h_prev is the 8th of the 19 reals that, with two booleans and a
    // count, end the model's payload, the last thing in the serialized state.
    let at = good.len() - 8 - 2 - 12 * 8;
    assert_eq!(
        f64::from_le_bytes(good[at..at + 8].try_into().unwrap()),
        1e-4
    );
    let with = move |h: f64| {
        let mut b = good.clone();
        b[at..at + 8].copy_from_slice(&h.to_le_bytes());
        fix_checksum(&mut b);
        b
    };
    let vr_u = vr::<fmu_controller::Controller>("u");
    // observer_step = 1e-5 s: 1 s is the largest catch-up, 1.001 s too long.
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let reader = Instance::new(&lib, "reader", &guid, false).unwrap();
        let mut s = reader
            .deserialize(&with(1.0))
            .expect("1e5 sub-steps are accepted");
        reader.set_state(s).unwrap();
        reader.free_state(&mut s).unwrap();
        let mut u = [f64::NAN];
        let read = reader.get_real(&[vr_u], &mut u);
        let refused = [1.001, 1e4].map(|h| reader.deserialize(&with(h)).map(|_| ()).unwrap_err());
        // A refusal is an fmi2Error, so the instance is in the Error
        // state now, where outputs can still be read: the same u, from the
        // state kept.
        let mut again = [f64::NAN];
        let reread = reader.get_real(&[vr_u], &mut again);
        tx.send((read, u[0], refused, reread, again[0])).unwrap();
    });
    let (read, u, refused, reread, again) = rx
        .recv_timeout(std::time::Duration::from_secs(60))
        .expect("the first read after a restored state did not return within 60 s");
    assert_eq!(read, 0);
    assert!(u.is_finite() && u.abs() <= 0.02, "u = {u}");
    for e in refused {
        assert!(e.contains("h_prev") && e.contains("more than 1e5"), "{e}");
    }
    assert_eq!((reread, again.to_bits()), (0, u.to_bits()));
}

/// Found while measuring the long campaign: the state seeds of state-plant
/// and state-controller carried an old GUID and payload, so every one was
/// refused at its header and the targets reached little beyond the reader.
/// The serialized states in fuzz/corpus/state-*/raw-* (`fuzz/make_seeds.py`
/// writes them, behind one mode byte) must be accepted by the shipped
/// binaries.
#[test]
fn the_state_seeds_are_current() {
    let corpus = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus");
    for (lib, guid, target) in [
        (plant_lib(), plant_guid(), "state-plant"),
        (controller_lib(), controller_guid(), "state-controller"),
    ] {
        let mut seen = 0;
        for entry in std::fs::read_dir(corpus.join(target)).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            let inst = if name.starts_with("raw-cs-") {
                Instance::new(&lib, "seed", &guid, false)
            } else if name.starts_with("raw-me-") {
                Instance::new_me(&lib, "seed", &guid, false)
            } else {
                continue;
            };
            let inst = inst.unwrap();
            let bytes = std::fs::read(&path).unwrap();
            let mut s = inst.deserialize(&bytes[1..]).unwrap_or_else(|e| {
                panic!("{target}/{name} is refused (run fuzz/make_seeds.py): {e}")
            });
            inst.free_state(&mut s).unwrap();
            seen += 1;
        }
        assert!(seen >= 5, "{target}: {seen} raw-* seeds");
    }
}

fn lib3(file: &str) -> Arc<Library3> {
    Library3::load(&fmi_host::workspace_binary(file))
        .unwrap_or_else(|e| panic!("{e}: run ./build-fmu.sh"))
}

/// Found by calls3-plant: fmi3DeserializeFMUState accepted a serialized
/// state whose machine state is Error, FMI 2.0's error state, which an FMI
/// 3.0 instance never enters (an fmi3Error leads to Terminated). Restored
/// with fmi3SetFMUState, it left the instance where every function was
/// refused, fmi3Reset and fmi3FreeInstance too (so the instance could be
/// neither recovered nor freed). It is refused now, and the instance
/// recovers by fmi3Reset; Terminated (the control) is accepted, and an
/// FMI 2.0 instance still takes the Error state, one of its own.
#[test]
fn fmi3_refuses_a_state_saved_in_fmi2_error() {
    for (file, lib, guid) in [
        ("libhydraulic_servo.so", plant_lib(), plant_guid()),
        ("libintegral_smc.so", controller_lib(), controller_guid()),
    ] {
        let lib3 = lib3(file);
        let inst = Instance3::co_simulation(&lib3, "reader", &guid, false).unwrap();
        inst.init(None, &[]).unwrap();
        assert!(inst.do_step(0.0, 1e-4).0 <= 1, "{}", inst.last_message());
        let mut b = inst.snapshot().unwrap();
        // magic, version, checksum; the GUID (u64 length and bytes); the state.
        let at = 20 + 8 + guid.len();
        // MachineState codes: Terminated 6, Error 7.
        b[at..at + 4].copy_from_slice(&6u32.to_le_bytes());
        fix_checksum(&mut b);
        let mut s = inst
            .deserialize(&b)
            .expect("a Terminated state is accepted");
        assert_eq!(inst.free_state(&mut s), 0);
        b[at..at + 4].copy_from_slice(&7u32.to_le_bytes());
        fix_checksum(&mut b);
        let err = inst.deserialize(&b).expect_err("an Error state is refused");
        assert!(err.contains("FMI 2.0's Error state"), "{err}");
        // SAFETY: a live instance.
        assert_eq!(
            unsafe { (inst.fns().fmi3Reset)(inst.c) },
            0,
            "{}",
            inst.last_message()
        );

        let inst2 = Instance::new(&lib, "reader2", &guid, false).unwrap();
        let mut s = inst2
            .deserialize(&state_with_code(&lib, &guid, 7))
            .expect("an FMI 2.0 instance takes its own Error state");
        inst2.free_state(&mut s).unwrap();
    }
}

/// Found by calls3-dahlquist: at t = 1.8e308 (a start time of the master's
/// choosing) a step of 1.8e308 was taken, and the clock and
/// lastSuccessfulTime became +inf with fmi3OK. A step whose end is beyond
/// the largest f64 is refused now, in both versions, and the time stays.
#[test]
fn a_step_past_the_largest_time_is_refused() {
    use fmu_dahlquist::Dahlquist;
    let guid = fmi_layer::guid(<Dahlquist as fmi_layer::Model>::info());
    let t = f64::MAX;
    let lib3 = lib3("libdahlquist.so");
    let inst = Instance3::co_simulation(&lib3, "edge", &guid, false).unwrap();
    let f = inst.fns();
    // SAFETY: a live instance.
    assert_eq!(
        unsafe { (f.fmi3EnterInitializationMode)(inst.c, 0, 0.0, t, 0, 0.0) },
        0
    );
    // SAFETY: a live instance.
    assert_eq!(unsafe { (f.fmi3ExitInitializationMode)(inst.c) }, 0);
    let (st, last) = inst.do_step(t, t);
    assert_eq!(st, 3, "lastSuccessfulTime {last}");
    assert!(
        inst.last_message().contains("beyond the largest time"),
        "{}",
        inst.last_message()
    );

    let lib = Arc::new(Library::load(&fmi_host::workspace_binary("libdahlquist.so")).unwrap());
    let inst2 = Instance::new(&lib, "edge2", &guid, false).unwrap();
    let f = inst2.fns();
    // SAFETY: a live instance.
    unsafe {
        assert_eq!((f.fmi2SetupExperiment)(inst2.c, 0, 0.0, t, 0, 0.0), 0);
        assert_eq!((f.fmi2EnterInitializationMode)(inst2.c), 0);
        assert_eq!((f.fmi2ExitInitializationMode)(inst2.c), 0);
    }
    assert_eq!(inst2.do_step(t, t), 3);
    assert!(
        inst2.last_message().contains("beyond the largest time"),
        "{}",
        inst2.last_message()
    );
}

/// Found by calls3-dahlquist: a serialized state whose time was not the end
/// of its clock's run of equal steps (t_base + n·h, as the layer counts
/// them) was accepted, and the next step of the same size jumped to the
/// run's next point: fmi3DoStep(0.0014372, 0.001) answered
/// lastSuccessfulTime 0.00201. Such a state is refused now; the state as
/// written (the control) is accepted.
#[test]
fn a_state_whose_clock_does_not_add_up_is_refused() {
    for (lib, guid) in [
        (plant_lib(), plant_guid()),
        (controller_lib(), controller_guid()),
    ] {
        let inst = Instance::new(&lib, "reader", &guid, false).unwrap();
        let mut b = state_with_code(&lib, &guid, 2);
        let mut s = inst
            .deserialize(&b)
            .expect("the state as written is accepted");
        inst.free_state(&mut s).unwrap();
        // After the GUID: the machine state (4 bytes), startTime (8),
        // stopTime and tolerance (a flag byte and 8 each), then the time.
        let at = 20 + 8 + guid.len() + 4 + 8 + 9 + 9;
        assert_eq!(
            b[at..at + 8],
            1e-4f64.to_le_bytes(),
            "the time after one step"
        );
        b[at..at + 8].copy_from_slice(&4.3e-4f64.to_le_bytes());
        fix_checksum(&mut b);
        let err = inst
            .deserialize(&b)
            .expect_err("a time off its run is refused");
        assert!(err.contains("do not add up"), "{err}");
    }
}
