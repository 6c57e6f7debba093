#!/usr/bin/env bash
# The test command (README, and .ci/run): setup, formatting, lints, the Rust
# tests, the FMUs, the check that the committed header and generated XML are
# current, and the pytest suite through fmpy.
set -euo pipefail
cd "$(dirname "$0")"
bash scripts/setup.sh
export PATH="$HOME/.cargo/bin:$PATH"

echo "== cargo fmt / clippy"
cargo fmt --all --check
rustfmt --edition 2024 --check fmi-layer/src/fmi2/c_api.rs fmi-layer/src/fmi3/c_api.rs
(cd fuzz && cargo fmt --check)
cargo clippy --workspace --all-targets --quiet -- -D warnings
# Every unsafe block says why it is sound, and holds one unsafe operation.
cargo clippy --workspace --quiet -- -D clippy::undocumented_unsafe_blocks \
  -D clippy::multiple_unsafe_ops_per_block
# fmi-layer's API docs build without a warning (no broken or private links).
RUSTDOCFLAGS="-D warnings" cargo doc -p fmi-layer --no-deps --quiet

echo "== build the FMUs"
./build-fmu.sh

echo "== cargo test (the C-ABI tests load the shipped target/x86_64-unknown-linux-gnu/release/*.so)"
cargo test --workspace --quiet

echo "== the oldest Rust: build and cargo test with Debian 13's rustc 1.85.1 (scripts/msrv.sh)"
if [ "$(id -u)" = 0 ]; then
  bash scripts/msrv.sh
else
  echo "test.sh: not root: scripts/msrv.sh skipped (it needs the Debian 13 folder)" >&2
fi

echo "== memcheck (valgrind)"
bash scripts/memcheck.sh

echo "== soak, quick (scripts/soak.sh --quick)"
bash scripts/soak.sh --quick

stale=$(git status --porcelain -- include modelDescription/generated docs/guide/variables.md)
if [ -n "$stale" ]; then
  echo "test.sh: the committed header or generated model descriptions are stale:" >&2
  echo "$stale" >&2
  git --no-pager diff --stat -- include modelDescription/generated >&2
  exit 1
fi

echo "== pytest"
.venv/bin/python -m pytest tests/ -q -p no:cacheprovider "$@"
