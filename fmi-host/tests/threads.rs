//! Thread safety: 8 plant and 8 controller instances on 8 threads,
//! each thread running the closed loop of scenario 5 (3 s at
//! h = 1e-5 s) through the C ABI at the same time. Every thread's result is
//! bit-identical to a single-threaded run. Half of the loops are created on
//! the main thread and moved to their worker (the standard lets an instance
//! be used from another thread than the one that created it).

mod common;
use common::*;
use fmi_host::closed_loop::ClosedLoop;
use std::sync::Barrier;

#[test]
fn eight_threads_give_the_single_threaded_result_bit_for_bit() {
    let setup = scenario5();
    let n = steps(3.0);
    let reference = ClosedLoop::new(&setup, "reference")
        .unwrap()
        .run_digest(n)
        .unwrap();
    let last = reference.last_sample();
    assert!((last.y - 0.2).abs() < 0.01, "y(3 s) = {}", last.y);

    let barrier = Barrier::new(8);
    let digests: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..8)
            .map(|i| {
                let premade =
                    (i % 2 == 0).then(|| ClosedLoop::new(&setup, &format!("main{i}")).unwrap());
                let (setup, barrier) = (&setup, &barrier);
                scope.spawn(move || {
                    let mut lp = premade
                        .unwrap_or_else(|| ClosedLoop::new(setup, &format!("thread{i}")).unwrap());
                    barrier.wait();
                    lp.run_digest(n)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, d) in digests.into_iter().enumerate() {
        assert_eq!(d.unwrap(), reference, "thread {i}");
    }
}
