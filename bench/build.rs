//! Compiles the hand-written C baselines of the doStep benchmark
//! (`c/rk4_plant.c`, `c/dopri5_plant.c`) with the system's C compiler
//! (`$CC`, else `cc`) into a static library linked into `fmu-bench`.

use std::path::PathBuf;
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-env-changed=CC");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    println!("cargo:rerun-if-changed=c/plant_nomenclature.h");
    let mut objs = Vec::new();
    for name in ["rk4_plant", "dopri5_plant"] {
        let src = format!("c/{name}.c");
        println!("cargo:rerun-if-changed={src}");
        let obj = out.join(format!("{name}.o"));
        // -O2 without -ffast-math (IEEE results, as the Rust build), no
        // fused multiply-add (Rust never contracts); no errno from sqrt,
        // which Rust's sqrt does not set either.
        let ok = Command::new(&cc)
            .args(["-O2", "-fno-math-errno", "-ffp-contract=off", "-fPIC", "-c"])
            .arg(&src)
            .arg("-o")
            .arg(&obj)
            .status()
            .unwrap_or_else(|e| panic!("{cc}: {e} (install gcc: scripts/setup.sh)"))
            .success();
        assert!(ok, "{cc} failed on {src}");
        objs.push(obj);
    }
    let lib = out.join("librk4_plant.a");
    let _ = std::fs::remove_file(&lib);
    let ok = Command::new("ar")
        .arg("crs")
        .arg(&lib)
        .args(&objs)
        .status()
        .expect("ar")
        .success();
    assert!(ok, "ar failed");
    println!("cargo:rustc-link-search=native={}", out.display());
    println!("cargo:rustc-link-lib=static=rk4_plant");
    println!("cargo:rustc-link-lib=m");
}
