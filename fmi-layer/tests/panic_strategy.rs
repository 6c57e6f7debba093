//! `export_fmu!` refuses to compile with `panic = "abort"`: a model's
//! cdylib (Dahlquist's) checked with that profile fails with the macro's
//! message, which says what to set.

use std::process::Command;

#[test]
fn export_fmu_does_not_compile_with_panic_abort() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let workspace = concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.toml");
    let out = Command::new(cargo)
        .args(["check", "--offline", "--quiet", "-p", "dahlquist"])
        .args(["--manifest-path", workspace])
        .args(["--config", "profile.dev.panic=\"abort\""])
        .env("CARGO_TARGET_DIR", env!("CARGO_TARGET_TMPDIR"))
        .output()
        .expect("run cargo check");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "compiled with panic = abort:\n{stderr}"
    );
    assert!(
        stderr.contains("fmi_layer::export_fmu!: this crate is built with panic = \"abort\"")
            && stderr.contains("set panic = \"unwind\" in [profile.release]"),
        "{stderr}"
    );
}
