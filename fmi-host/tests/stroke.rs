//! The rod driven out of the stroke (bad input), through the C
//! ABI, for a range of valve currents from u_max to far beyond it, in both
//! directions: each run must end in fmi2Error within a bounded number of
//! steps and a bounded time (a watchdog catches a hang at the stroke end),
//! with a message giving t and y, and the last good state kept: finite and
//! inside the stroke, at the time the message names.

mod common;
use common::*;
use fmi_host::Instance;
use fmu_plant::Plant;
use std::sync::mpsc;
use std::time::Duration;

fn drive_out(u: f64) -> Result<String, String> {
    let lib = plant_lib();
    let p = Instance::new(&lib, &format!("stroke{u}"), &plant_guid(), false)?;
    // The paper's open stroke: without end stops, leaving it is an error.
    p.init_with(
        None,
        &[(vr::<Plant>("kl"), 0.0)],
        &[],
        &[(vr::<Plant>("end_stops"), false)],
    )?;
    let mut par = [0.0; 3];
    assert_eq!(
        p.get_real(
            &[vr::<Plant>("V0"), vr::<Plant>("S1"), vr::<Plant>("S2")],
            &mut par
        ),
        0
    );
    let [v0, s1, s2] = par;
    let (vu, vd) = (vr::<Plant>("u"), vr::<Plant>("d"));
    let out = [
        vr::<Plant>("y"),
        vr::<Plant>("v"),
        vr::<Plant>("P1"),
        vr::<Plant>("P2"),
    ];
    let h = 1e-3;
    for k in 0..5000u32 {
        assert_eq!(p.set_real(&[vu, vd], &[u, 0.0]), 0);
        let t = k as f64 * h;
        match p.do_step(t, h) {
            // fmi2OK (a pressure below 0 Pa is only logged as a warning).
            0 => continue,
            3 => {
                let msg = p.last_message();
                let mut x = [0.0; 4];
                assert_eq!(p.get_real(&out, &mut x), 0, "outputs after the failure");
                let [y, ..] = x;
                if !x.iter().all(|v| v.is_finite()) {
                    return Err(format!("u = {u}: non-finite outputs {x:?}"));
                }
                if !(-v0 / s1 < y && y < v0 / s2) {
                    return Err(format!("u = {u}: y = {y} outside the stroke"));
                }
                // The message gives the kept y exactly (and readably).
                let y_text = format!("y = {}", fmi_layer::fmt::exact(y, "m"));
                if !(msg.contains(" t = ") && msg.contains(&y_text)) {
                    return Err(format!("u = {u}: the message lacks t or {y_text}: {msg}"));
                }
                // The kept time is the last good point the message names,
                // inside the failing step.
                let mut s = p.get_state()?;
                let blob = p.serialize(s)?;
                p.free_state(&mut s)?;
                let snap = fmi_layer::export::deserialize::<Plant>(&plant_guid(), &blob)?;
                let t_good = snap.sim.time;
                if !(t <= t_good
                    && t_good < t + h
                    && msg.contains(&format!(
                        "last good point t = {}",
                        fmi_layer::fmt::exact(t_good, "s")
                    )))
                {
                    return Err(format!(
                        "u = {u}: kept time {t_good} vs step [{t}, {}]: {msg}",
                        t + h
                    ));
                }
                if p.do_step(t_good, h) != 3 || !p.logged("fmi2DoStep: not allowed in state Error")
                {
                    return Err(format!("u = {u}: stepped on after the failure"));
                }
                return Ok(msg);
            }
            st => return Err(format!("u = {u}: status {st}: {}", p.last_message())),
        }
    }
    Err(format!("u = {u}: the rod never left the stroke in 5 s"))
}

/// Runs `drive_out` for each current, each under a watchdog.
fn check_all(currents: &[f64], limit: Duration) {
    for &u in currents {
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(drive_out(u));
        });
        match rx.recv_timeout(limit) {
            Ok(Ok(msg)) => eprintln!("u = {u}: {msg}"),
            Ok(Err(e)) => panic!("{e}"),
            Err(_) => panic!("u = {u}: no result in {limit:?} (a hang at the stroke end?)"),
        }
    }
}

#[test]
fn the_rod_driven_out_of_the_stroke_fails_cleanly_and_promptly() {
    // From u_max = 0.02 A to 1000 times it, and far beyond (1e6 A, where the
    // first step fails at once).
    check_all(
        &[
            0.02, -0.02, 0.1, 0.5, -0.5, 1.0, 2.0, 5.0, -5.0, 20.0, -20.0, 1e6, -1e6,
        ],
        Duration::from_secs(60),
    );
}

/// For valve currents of about 1e2..1e5 A the chamber pressures pin at Ps
/// and Pr, the square roots of the orifice law make the right-hand side
/// extremely stiff, and the explicit integrator would crawl at 1e-8 s steps
/// (minutes per communication step). The plant's per-call work budget
/// (`fmu_plant::solver::work_budget`) makes such a step fail promptly.
#[test]
fn a_huge_valve_current_fails_promptly() {
    check_all(
        &[200.0, -200.0, 1e3, -1e3, 1e4, -1e4],
        Duration::from_secs(20),
    );
}
