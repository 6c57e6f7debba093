//! Thread safety through FMI 3.0: 8 plant and 8 controller Co-Simulation
//! instances on 8 threads, each thread running a closed loop (y_ref =
//! 0.2 m, 1 s at h = 1e-5 s) through the fmi3* functions of the shipped
//! binaries at the same time. Every thread's record is bit-identical to a
//! single-threaded run. Half of the loops are instantiated on the main
//! thread and moved to their worker.

mod common;
use common::vr;
use fmi_host::fmi3::{Instance3, Library3, OK};
use fmi_host::workspace_binary;
use fmi_layer::Model;
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::sync::{Arc, Barrier};

const H: f64 = 1e-5;
const STEPS: usize = 100_000;

fn lib(file: &str) -> Arc<Library3> {
    Library3::load(&workspace_binary(file)).unwrap_or_else(|e| panic!("{e}: run ./build-fmu.sh"))
}

struct Loop {
    plant: Instance3,
    ctrl: Instance3,
}

impl Loop {
    fn new(libs: &(Arc<Library3>, Arc<Library3>), name: &str) -> Loop {
        let plant = Instance3::co_simulation(&libs.0, name, &fmi_layer::guid(Plant::info()), false)
            .unwrap();
        let ctrl =
            Instance3::co_simulation(&libs.1, name, &fmi_layer::guid(Controller::info()), false)
                .unwrap();
        plant.init(None, &[]).unwrap();
        ctrl.init(None, &[(vr::<Controller>("y_ref"), 0.2)])
            .unwrap();
        Loop { plant, ctrl }
    }

    /// The loop's record: every 1000th step's (y, v, P1, P2, u) as bits,
    /// folded into one hash, and the last sample.
    fn run(&self) -> (u64, [f64; 5]) {
        let pv = ["y", "v", "P1", "P2"].map(vr::<Plant>);
        let cv = ["y", "v", "P1", "P2"].map(vr::<Controller>);
        let (pu, cu) = (vr::<Plant>("u"), vr::<Controller>("u"));
        let mut x = [0.0; 4];
        let mut u = [0.0];
        let mut hash = 0xcbf2_9ce4_8422_2325u64;
        for k in 0..STEPS {
            let t = k as f64 * H;
            assert_eq!(self.plant.get_f64(&pv, &mut x), OK);
            assert_eq!(self.ctrl.set_f64(&cv, &x), OK);
            assert_eq!(
                self.ctrl.do_step(t, H).0,
                OK,
                "{}",
                self.ctrl.last_message()
            );
            assert_eq!(self.ctrl.get_f64(&[cu], &mut u), OK);
            assert_eq!(self.plant.set_f64(&[pu], &u), OK);
            assert_eq!(
                self.plant.do_step(t, H).0,
                OK,
                "{}",
                self.plant.last_message()
            );
            if k % 1000 == 0 {
                for b in x.iter().chain(&u).map(|v| v.to_bits()) {
                    hash = (hash ^ b).wrapping_mul(0x0100_0000_01b3);
                }
            }
        }
        (hash, [x[0], x[1], x[2], x[3], u[0]])
    }
}

#[test]
fn fmi3_eight_threads_give_the_single_threaded_result_bit_for_bit() {
    let libs = (lib("libhydraulic_servo.so"), lib("libintegral_smc.so"));
    let reference = Loop::new(&libs, "reference").run();
    assert!(reference.1.iter().all(|v| v.is_finite()));
    assert!(
        reference.1[0] > 0.0,
        "the rod moved towards y_ref: {:?}",
        reference.1
    );
    let barrier = Barrier::new(8);
    let results: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..8)
            .map(|i| {
                let premade = (i % 2 == 0).then(|| Loop::new(&libs, &format!("main{i}")));
                let (libs, barrier) = (&libs, &barrier);
                scope.spawn(move || {
                    let lp = premade.unwrap_or_else(|| Loop::new(libs, &format!("thread{i}")));
                    barrier.wait();
                    lp.run()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, r) in results.into_iter().enumerate() {
        assert_eq!(r.0, reference.0, "thread {i}");
        assert_eq!(
            r.1.map(f64::to_bits),
            reference.1.map(f64::to_bits),
            "thread {i}"
        );
    }
}
