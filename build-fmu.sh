#!/usr/bin/env bash
# Builds, for every model of the model list (modelDescription/src/models.rs,
# printed by `fmu-pack list`), dist/<ModelIdentifier>.fmu (FMI 2.0,
# binaries/linux64/ and win64/), dist/aarch64-linux/<ModelIdentifier>.fmu
# (FMI 2.0, the aarch64 binary in binaries/linux64/) and
# dist/fmi3/<ModelIdentifier>.fmu (FMI 3.0, binaries/x86_64-linux/,
# aarch64-linux/ and x86_64-windows/), all with the same documentation:
#   1. the release cdylibs (cargo fmu build, as below), linked by zig (cargo-zigbuild) against glibc 2.17
#      symbol versions, so that they load on glibc 2.17 and newer. These are
#      the shipped binaries: target/x86_64-unknown-linux-gnu/release/lib*.so
#      (the directory of the triple; the host tools stay in target/release/),
#      and, as root, those of aarch64 Linux and x86-64 Windows, built with
#      Rust 1.85.1 in the Debian 13 folder (scripts/cross.sh) into
#      target/<triple>/release/; not root, only the x86-64 Linux ones are
#      built and packed (HYDRAULIC_SERVO_CROSS=0 skips the others as root),
#   2. the C headers with cbindgen (include/hydraulic_servo_fmu.h for FMI 2.0,
#      include/hydraulic_servo_fmu3.h for FMI 3.0, committed),
#      and the value-reference constants (include/fmu_value_references.h),
#   3. both versions' modelDescription.xml and documentation/ from the
#      variable tables (copies kept in modelDescription/generated/<id>/, the
#      FMI 3.0 XML as modelDescription-fmi3.xml), and the zip archives with
#      fixed entry order and timestamps: `cargo fmu build` (cargo-fmu/), one
#      model at a time, the path any model crate takes; `fmu-pack docs` then
#      writes the guide's variables tables (docs/guide/variables.md) and the value-reference header;
#   4. target/release/cosim-loop, the native master `python -m cosim sweep` runs
#      (a separate cargo call, so it cannot change the FMUs' feature set).
set -euo pipefail
cd "$(dirname "$0")"
export PATH="$HOME/.cargo/bin:$PATH"

need() {
  command -v "$1" >/dev/null || { echo "build-fmu.sh: '$1' is missing: $2" >&2; exit 1; }
}
need cargo "install the Rust toolchain (rustup)"
need cbindgen "run scripts/setup.sh (cargo install --locked cbindgen --version 0.29.4)"
need cargo-zigbuild "run scripts/setup.sh (cargo install --locked cargo-zigbuild)"
# zig itself is the PyPI package `ziglang` in .venv (requirements.txt).
[ -x .venv/bin/python ] && .venv/bin/python -c 'import ziglang' 2>/dev/null ||
  { echo "build-fmu.sh: zig is missing: run scripts/setup.sh (ziglang in .venv)" >&2; exit 1; }
export CARGO_ZIGBUILD_PYTHON_PATH="$PWD/.venv/bin/python"

# The glibc whose symbol versions the shipped binaries may import at most
# (manylinux2014's level); tests/test_old_glibc.py checks them against it.
GLIBC_BASELINE=2.17
TRIPLE=x86_64-unknown-linux-gnu

cargo build --release --quiet -p model-description --bin fmu-pack
cargo build --release --quiet -p cargo-fmu
packages=()
while read -r package _; do packages+=("$package"); done < <(target/release/fmu-pack list)
also=()
if [ "$(id -u)" = 0 ] && [ "${HYDRAULIC_SERVO_CROSS:-1}" != 0 ]; then
  bash scripts/cross.sh
  for t in aarch64-unknown-linux-gnu x86_64-pc-windows-gnu; do
    also+=(--binaries "$t=target/$t/release")
  done
else
  echo "build-fmu.sh: only the x86-64 Linux binaries (the others need root: scripts/cross.sh)" >&2
fi
# One model at a time, the same command a user runs for their own model:
# `cargo fmu build -p PACKAGE` builds that cdylib alone (here linked by zig
# against glibc 2.17 symbol versions) and packs its FMUs.
for package in "${packages[@]}"; do
  target/release/cargo-fmu fmu build --manifest-path Cargo.toml --package "$package" \
    --target "$TRIPLE" --glibc "$GLIBC_BASELINE" "${also[@]}" \
    --out dist --keep modelDescription/generated
done
cbindgen --quiet --config cbindgen.toml --lang c fmi-layer/src/fmi2/c_api.rs \
  -o include/hydraulic_servo_fmu.h
cbindgen --quiet --config cbindgen3.toml --lang c fmi-layer/src/fmi3/c_api.rs \
  -o include/hydraulic_servo_fmu3.h
target/release/fmu-pack docs docs/guide/variables.md include/fmu_value_references.h
cargo build --release --quiet -p fmi-host --bin cosim-loop
# 5. dist/python/*.whl: the runner, the FMUs above and the C headers in one
#    py3-none-any wheel, reproducible (scripts/wheel.py, docs/wheel.md).
.venv/bin/python scripts/wheel.py
