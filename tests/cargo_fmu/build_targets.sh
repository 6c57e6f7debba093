# Run inside the Debian 13 folder (scripts/debian13.sh run), after
# scripts/debian13.sh sync, by tests/test_cargo_fmu_targets.py: builds
# cargo-fmu with the folder's Rust 1.85.1, scaffolds a model crate with
# `cargo-fmu new`, runs its tests and exports it with `cargo-fmu build` for
# the three targets, as a user with these cross tools would. The FMUs land in
# /build/cargo-fmu-targets/out. cargo's build folders stay in the folder
# between runs (/build/target-cargo-fmu, /build/target-cargo-fmu-msd).
set -eu
here=/build/cargo-fmu-targets
tool=/build/target-cargo-fmu/release/cargo-fmu

cd /build/src
CARGO_TARGET_DIR=/build/target-cargo-fmu cargo build --release --locked --quiet -p cargo-fmu

rm -rf "$here"
mkdir -p "$here"
cd "$here"
"$tool" fmu new msd
cd msd
# The workspace's lock: the versions this checkout is tested with, which
# Rust 1.85 compiles (newer releases of a dependency may need a newer Rust).
cp /build/src/Cargo.lock .
export CARGO_TARGET_DIR=/build/target-cargo-fmu-msd
# The crate's own tests (its physics against the exact solution, the
# table's check), with this Rust.
cargo test --quiet

# The two Linux targets: Debian's std for both, aarch64 linked by its GNU
# cross linker.
CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc \
  "$tool" fmu build --target x86_64-unknown-linux-gnu --target aarch64-unknown-linux-gnu \
  --out "$here/linux"
# Windows: Debian ships no std for it, so cargo builds one from rust-src
# (build-std, an unstable cargo feature: RUSTC_BOOTSTRAP=1 on a stable
# compiler); linked by mingw-w64.
RUSTC_BOOTSTRAP=1 CARGO_UNSTABLE_BUILD_STD="std panic_unwind" \
  CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc \
  "$tool" fmu build --target x86_64-pc-windows-gnu --out "$here/windows"
# All three binaries in one set of FMUs, without building again.
"$tool" fmu build --out "$here/out" \
  --binaries "x86_64-unknown-linux-gnu=$CARGO_TARGET_DIR/x86_64-unknown-linux-gnu/release" \
  --binaries "aarch64-unknown-linux-gnu=$CARGO_TARGET_DIR/aarch64-unknown-linux-gnu/release" \
  --binaries "x86_64-pc-windows-gnu=$CARGO_TARGET_DIR/x86_64-pc-windows-gnu/release"
