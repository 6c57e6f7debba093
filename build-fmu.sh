#!/usr/bin/env bash
# Builds dist/<ModelIdentifier>.fmu for every model of the model list
# (modelDescription/src/models.rs, printed by `fmu-pack list`):
#   1. the release cdylibs,
#   2. the C header with cbindgen (include/hydraulic_servo_fmu.h, committed),
#      and the value-reference constants (include/fmu_value_references.h),
#   3. modelDescription.xml and documentation/ from the variable tables, and
#      the zip archives with fixed entry order and timestamps (fmu-pack);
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

cargo build --release --quiet -p model-description --bin fmu-pack
packages=()
while read -r package _; do packages+=(-p "$package"); done < <(target/release/fmu-pack list)
cargo build --release --quiet "${packages[@]}"
cbindgen --quiet --config cbindgen.toml --lang c fmi2-export/src/c_api.rs \
  -o include/hydraulic_servo_fmu.h
target/release/fmu-pack target/release dist modelDescription/generated README.md \
  include/fmu_value_references.h
cargo build --release --quiet -p fmi-host --bin cosim-loop
