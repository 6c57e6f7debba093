//! Determinism of the closed loop of scenario 5 through the C ABI,
//! 3 s at h = 1e-5 s (300,000 communication steps), each bit-identical:
//! the same run twice, a run with a state restored halfway (in the same
//! instances and, serialized, in new ones), and a run after fmi2Reset.
//! A run compares by a digest over the bits of every sample (t, y, v, P1,
//! P2, u at every communication point), see `fmi_host::closed_loop::Digest`.

mod common;
use common::*;
use fmi_host::closed_loop::{ClosedLoop, Digest};

const HORIZON: f64 = 3.0;

fn fresh_run(name: &str) -> Digest {
    let mut lp = ClosedLoop::new(&scenario5(), name).expect("scenario 5 starts");
    lp.run_digest(steps(HORIZON)).expect("scenario 5 runs")
}

/// The run is the real closed loop, not something trivially repeatable: it
/// settles at y_ref within the 5 % band with u switching at ±u_max.
fn assert_plausible(d: &Digest) {
    let last = d.last_sample();
    assert_eq!(d.samples, steps(HORIZON));
    assert_eq!(last.t, (steps(HORIZON) - 1) as f64 * H);
    assert!((last.y - 0.2).abs() < 0.01, "y(3 s) = {}", last.y);
    assert!(last.u.abs() <= 0.02 && last.u.is_finite(), "u = {}", last.u);
}

#[test]
fn the_same_run_twice_is_bit_identical() {
    let a = fresh_run("a");
    let b = fresh_run("b");
    assert_plausible(&a);
    assert_eq!(a, b);
}

#[test]
fn the_digest_sees_a_one_ulp_change() {
    // The comparisons above could fail: d one ulp larger changes the run.
    let mut s = scenario5();
    s.d = f64::from_bits(s.d.to_bits() + 1);
    let mut lp = ClosedLoop::new(&s, "ulp").unwrap();
    let other = lp.run_digest(steps(HORIZON)).unwrap();
    assert_ne!(other, fresh_run("ref"));
}

#[test]
fn a_state_restored_halfway_continues_bit_identically() {
    let half = steps(HORIZON) / 2;
    // Uninterrupted: the second half's digest.
    let mut plain = ClosedLoop::new(&scenario5(), "plain").unwrap();
    plain.run_digest(half).unwrap();
    let tail = plain.run_digest(steps(HORIZON) - half).unwrap();

    // Get the state halfway, continue, set it back, continue again.
    let mut lp = ClosedLoop::new(&scenario5(), "restored").unwrap();
    lp.run_digest(half).unwrap();
    let saved = lp.save().unwrap();
    let first = lp.run_digest(steps(HORIZON) - half).unwrap();
    lp.restore(&saved).unwrap();
    assert_eq!(lp.time(), half as f64 * H);
    let second = lp.run_digest(steps(HORIZON) - half).unwrap();
    assert_eq!(first, tail, "fmi2GetFMUstate perturbed the run");
    assert_eq!(second, tail, "the restored run differs");

    // The same state, serialized, restored in two new instances.
    let (p, c, k) = lp.serialize(&saved).unwrap();
    lp.free(saved).unwrap();
    let mut other = ClosedLoop::new(&scenario5(), "deserialized").unwrap();
    other.run_digest(1000).unwrap(); // somewhere else entirely
    other.restore_bytes(&p, &c, k).unwrap();
    let third = other.run_digest(steps(HORIZON) - half).unwrap();
    assert_eq!(third, tail, "the deserialized run differs");
}

#[test]
fn a_run_after_reset_is_bit_identical_to_a_fresh_run() {
    let fresh = fresh_run("fresh");
    let mut lp = ClosedLoop::new(&scenario5(), "reset").unwrap();
    let first = lp.run_digest(steps(HORIZON)).unwrap();
    lp.reset().unwrap();
    let again = lp.run_digest(steps(HORIZON)).unwrap();
    assert_eq!(first, fresh);
    assert_eq!(again, fresh);
    // Also from the middle of a run, and after an error.
    lp.reset().unwrap();
    lp.run_digest(12_345).unwrap();
    assert_eq!(
        lp.plant.do_step(0.0, 1e-5),
        3,
        "a wrong communication point"
    );
    lp.reset().unwrap();
    assert_eq!(lp.run_digest(steps(HORIZON)).unwrap(), fresh);
}
