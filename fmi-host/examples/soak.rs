//! Soak and scale runs of the shipped binaries (scripts/soak.sh; not part of
//! `cargo test`):
//!
//! 1. endurance: the closed loop of scenario 5 (plant and controller) for
//!    10^8 communication steps at h = 1e-5 s (1,000 s), the resident set
//!    sampled every 10^7 steps; after the first sample it must stay within
//!    ±1 MB;
//! 2. scale: 1,000 instances of each FMU alive at once, each initialized and
//!    stepped; the memory per instance, the time per instantiate/free pair;
//!    after all are freed the resident set must come back (within 1 MB, or
//!    5 % of what the instances took);
//! 3. threads: 16 threads, each with its own two instances, run scenario 5
//!    for 10^6 steps at the same time; every digest must be bit-identical to
//!    the single-threaded run's.
//!
//! `--quick` runs 10^6 steps (sampled every 10^5), 100 instances and 4
//! threads (10^6 steps each). Exit status 1 on any failed check. The
//! environment variables SOAK_ONLY (endurance, scale or threads),
//! SOAK_THREADS and SOAK_THREAD_STEPS select a part and size the threads.

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use fmi_host::closed_loop::{ClosedLoop, Digest};
use fmi_host::{Instance, Library, workspace_binary};
use fmi_layer::Model;
use fmu_dahlquist::Dahlquist;
use std::sync::{Arc, Barrier};
use std::time::Instant;

/// The resident set size [bytes] (/proc/self/statm).
fn rss() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: u64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|x| x.parse().ok())
        .unwrap_or(0);
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as u64;
    pages * page
}

/// Gives freed heap memory back to the system, so that the resident set
/// shows what is still allocated.
fn trim() {
    // SAFETY: malloc_trim has no preconditions.
    unsafe { libc::malloc_trim(0) };
}

fn mb(b: f64) -> String {
    format!("{:.2} MB", b / 1e6)
}

struct Sizes {
    steps: u64,
    every: u64,
    instances: usize,
    threads: usize,
    thread_steps: u64,
}

fn endurance(z: &Sizes, failures: &mut Vec<String>) {
    println!(
        "== endurance: scenario 5 closed loop, {} steps at h = 1e-5 s, RSS every {}",
        z.steps, z.every
    );
    let setup = scenario5();
    let mut lp = ClosedLoop::new(&setup, "soak").unwrap();
    let mut digest = Digest::default();
    let mut samples = Vec::new();
    let t0 = Instant::now();
    let mut done = 0;
    while done < z.steps {
        lp.run(z.every, &mut digest).unwrap();
        done += z.every;
        let r = rss();
        samples.push(r);
        println!(
            "  {done:>10} steps  t = {:>8.2} s  RSS {}  y = {:.6} m  ({:.1} s)",
            lp.time(),
            mb(r as f64),
            digest.last_sample().y,
            t0.elapsed().as_secs_f64()
        );
    }
    let wall = t0.elapsed().as_secs_f64();
    let after_first = &samples[1.min(samples.len() - 1)..];
    let (lo, hi) = (
        *after_first.iter().min().unwrap(),
        *after_first.iter().max().unwrap(),
    );
    let first = samples[0] as f64;
    let drift = after_first
        .iter()
        .map(|&r| (r as f64 - first).abs())
        .fold(0.0, f64::max);
    println!(
        "  {:.3} µs per closed-loop step (plant and controller), RSS range after the first sample {}, \
         largest distance from the first {}",
        wall / z.steps as f64 * 1e6,
        mb((hi - lo) as f64),
        mb(drift)
    );
    if drift > 1e6 {
        failures.push(format!(
            "endurance: RSS moved {} from the first sample",
            mb(drift)
        ));
    }
    let y = digest.last_sample().y;
    if (y - 0.2).abs() > 0.01 {
        failures.push(format!(
            "endurance: y = {y} at the end, not near y_ref = 0.2"
        ));
    }
}

fn scale(z: &Sizes, failures: &mut Vec<String>) {
    let n = z.instances;
    println!("== scale: {n} instances of each FMU alive, initialized and stepped");
    let dahlquist = Library::load(&workspace_binary("libdahlquist.so")).unwrap();
    let fmus: [(&str, Arc<Library>, String); 3] = [
        ("HydraulicServo", plant_lib(), plant_guid()),
        ("IntegralSMC", controller_lib(), controller_guid()),
        ("Dahlquist", dahlquist, fmi_layer::guid(Dahlquist::info())),
    ];
    for (name, lib, guid) in &fmus {
        // Warm up (first-use allocations of the library and the logger).
        drop(Instance::new(lib, "warm", guid, false).unwrap());
        trim();
        let before = rss();
        let t0 = Instant::now();
        let mut all = Vec::with_capacity(n);
        for i in 0..n {
            let inst = Instance::new(lib, &format!("{name}{i}"), guid, false).unwrap();
            inst.init(None, &[], &[]).unwrap();
            let st = inst.do_step(0.0, 1e-5);
            if st > 1 {
                failures.push(format!("{name}: doStep {st}: {}", inst.last_message()));
                break;
            }
            all.push(inst);
        }
        let make = t0.elapsed().as_secs_f64();
        let peak = rss();
        let t1 = Instant::now();
        drop(all);
        let free = t1.elapsed().as_secs_f64();
        trim();
        let after = rss();
        // The pair alone, without initialization and stepping.
        let t2 = Instant::now();
        for i in 0..n {
            drop(Instance::new(lib, &format!("{name}{i}"), guid, false).unwrap());
        }
        let pair = t2.elapsed().as_secs_f64() / n as f64;
        let per = (peak as f64 - before as f64) / n as f64;
        println!(
            "  {name:<15} {:>8.1} kB per instance; instantiate/free pair {:.1} µs; \
             instantiate+initialize+step {:.1} µs, free {:.1} µs; RSS {} -> {} -> {} after freeing",
            per / 1e3,
            pair * 1e6,
            make / n as f64 * 1e6,
            free / n as f64 * 1e6,
            mb(before as f64),
            mb(peak as f64),
            mb(after as f64)
        );
        let kept = after as f64 - before as f64;
        let allowed = 1e6f64.max(0.05 * (peak as f64 - before as f64));
        if kept > allowed {
            failures.push(format!(
                "{name}: RSS {} above its level before the instances after freeing them",
                mb(kept)
            ));
        }
    }
}

fn threads(z: &Sizes, failures: &mut Vec<String>) {
    let (k, n) = (z.threads, z.thread_steps);
    println!("== threads: {k} threads, each its own loop of scenario 5, {n} steps");
    let setup = scenario5();
    let t0 = Instant::now();
    let reference = ClosedLoop::new(&setup, "reference")
        .unwrap()
        .run_digest(n)
        .unwrap();
    let single = t0.elapsed().as_secs_f64();
    let barrier = Barrier::new(k);
    let t1 = Instant::now();
    let digests: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..k)
            .map(|i| {
                let (setup, barrier) = (&setup, &barrier);
                scope.spawn(move || {
                    let mut lp = ClosedLoop::new(setup, &format!("thread{i}")).unwrap();
                    barrier.wait();
                    lp.run_digest(n)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let multi = t1.elapsed().as_secs_f64();
    let mut same = 0;
    for (i, d) in digests.into_iter().enumerate() {
        match d {
            Ok(d) if d == reference => same += 1,
            Ok(d) => failures.push(format!(
                "thread {i}: digest {:016x} after {} samples, single-threaded {:016x}",
                d.hash, d.samples, reference.hash
            )),
            Err(e) => failures.push(format!("thread {i}: {e}")),
        }
    }
    println!(
        "  {same}/{k} digests bit-identical to the single-threaded run ({:016x}); \
         single-threaded {single:.1} s, {k} threads {multi:.1} s",
        reference.hash
    );
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let z = if quick {
        Sizes {
            steps: 1_000_000,
            every: 100_000,
            instances: 100,
            threads: 4,
            thread_steps: 1_000_000,
        }
    } else {
        Sizes {
            steps: 100_000_000,
            every: 10_000_000,
            instances: 1_000,
            threads: 16,
            thread_steps: 1_000_000,
        }
    };
    let mut z = z;
    if let Some(n) = std::env::var("SOAK_THREAD_STEPS")
        .ok()
        .and_then(|x| x.parse().ok())
    {
        z.thread_steps = n;
    }
    if let Some(n) = std::env::var("SOAK_THREADS")
        .ok()
        .and_then(|x| x.parse().ok())
    {
        z.threads = n;
    }
    let only = std::env::var("SOAK_ONLY").unwrap_or_default();
    let mut failures = Vec::new();
    if only.is_empty() || only == "endurance" {
        endurance(&z, &mut failures);
    }
    if only.is_empty() || only == "scale" {
        scale(&z, &mut failures);
    }
    if only.is_empty() || only == "threads" {
        threads(&z, &mut failures);
    }
    if failures.is_empty() {
        println!("soak: all checks passed");
    } else {
        for f in &failures {
            eprintln!("soak: FAILED: {f}");
        }
        std::process::exit(1);
    }
}
