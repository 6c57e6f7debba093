//! The example FMU (target/x86_64-unknown-linux-gnu/release/libdahlquist.so) through its C ABI:
//! stepping against the analytic solution, FMU-state get/set/serialize
//! cycles, and a refused parameter. Run under valgrind by scripts/memcheck.sh.

mod common;

use common::{dahlquist_guid as guid, dahlquist_lib as lib};
use fmu_dahlquist::Dahlquist;

fn vr(name: &str) -> u32 {
    common::vr::<Dahlquist>(name)
}

#[test]
fn steps_match_the_analytic_solution_and_states_round_trip() {
    let lib = lib();
    for _ in 0..50 {
        let inst = fmi_host::Instance::new(&lib, "d", &guid(), false).unwrap();
        inst.init(None, &[(vr("k"), 0.5), (vr("x_start"), 2.0)], &[])
            .unwrap();
        let h = 0.01;
        let mut x = [0.0];
        for n in 0..100 {
            assert_eq!(inst.do_step(n as f64 * h, h), 0, "{}", inst.last_message());
        }
        inst.get_real(&[vr("x")], &mut x);
        let exact = 2.0 * (-0.5f64).exp();
        assert!((x[0] - exact).abs() < 1e-13, "{} vs {exact}", x[0]);

        let mut s = inst.get_state().unwrap();
        let bytes = inst.serialize(s).unwrap();
        assert_eq!(inst.do_step(1.0, h), 0);
        inst.set_state(s).unwrap();
        let mut back = [0.0];
        inst.get_real(&[vr("x")], &mut back);
        assert_eq!(back[0].to_bits(), x[0].to_bits());
        let mut d = inst.deserialize(&bytes).unwrap();
        inst.set_state(d).unwrap();
        let mut steps = [0];
        inst.get_integer(&[vr("steps")], &mut steps);
        assert_eq!(steps[0], 100);
        inst.free_state(&mut s).unwrap();
        inst.free_state(&mut d).unwrap();
    }
}

#[test]
fn a_negative_rate_is_refused_at_initialization() {
    let lib = lib();
    let inst = fmi_host::Instance::new(&lib, "d", &guid(), true).unwrap();
    let e = inst.init(None, &[(vr("k"), -1.0)], &[]).unwrap_err();
    assert!(e.contains("k = -1"), "{e}");
}
