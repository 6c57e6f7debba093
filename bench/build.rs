//! Compiles the hand-written C baseline of the doStep benchmark
//! (`c/rk4_plant.c`) with the system's C compiler (`$CC`, else `cc`) into a
//! static library linked into `fmu-bench`.

use std::path::PathBuf;
use std::process::Command;

fn main() {
    let src = "c/rk4_plant.c";
    println!("cargo:rerun-if-changed={src}");
    println!("cargo:rerun-if-env-changed=CC");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    let obj = out.join("rk4_plant.o");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    // -O2 without -ffast-math (IEEE results, as the Rust build); no errno
    // from sqrt, which Rust's sqrt does not set either.
    let ok = Command::new(&cc)
        .args(["-O2", "-fno-math-errno", "-fPIC", "-c", src, "-o"])
        .arg(&obj)
        .status()
        .unwrap_or_else(|e| panic!("{cc}: {e} (install gcc: scripts/setup.sh)"))
        .success();
    assert!(ok, "{cc} failed on {src}");
    let lib = out.join("librk4_plant.a");
    let _ = std::fs::remove_file(&lib);
    let ok = Command::new("ar")
        .arg("crs")
        .arg(&lib)
        .arg(&obj)
        .status()
        .expect("ar")
        .success();
    assert!(ok, "ar failed");
    println!("cargo:rustc-link-search=native={}", out.display());
    println!("cargo:rustc-link-lib=static=rk4_plant");
    println!("cargo:rustc-link-lib=m");
}
