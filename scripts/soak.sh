#!/usr/bin/env bash
# Soak and scale runs of the shipped binaries (fmi-host/examples/soak.rs):
# 10^8 closed-loop steps of scenario 5 with the resident set sampled every
# 10^7 (flat to ±1 MB), 1,000 instances of each FMU alive at once (memory
# per instance, time per instantiate/free pair, memory back after freeing),
# and 16 threads stepping scenario 5 for 10^6 steps each (bit-identical to
# the single-threaded run). About 3 minutes on a 2-vCPU machine.
#   scripts/soak.sh           the full run (not part of ./test.sh)
#   scripts/soak.sh --quick   10^6 steps, 100 instances, 4 threads (about
#                             20 s; ./test.sh runs it)
#   scripts/soak.sh --tsan    the threads part (16 threads, 10^6 steps each)
#                             under ThreadSanitizer: the FMU binaries and
#                             the soak program built with -Zsanitizer=thread
#                             (RUSTC_BOOTSTRAP=1 on the stable compiler) in
#                             target/tsan/; fails on any reported race
# Needs the shipped binaries (./build-fmu.sh). SOAK_ONLY=endurance|scale|threads
# runs one part.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
case "${1:-}" in
  ""|--quick) ;;
  --tsan)
    # The standard library is not rebuilt with the sanitizer (rust-src is not
    # installed), so its own code is not instrumented; TSan still sees every
    # access of the FMUs' and the master's code, and the pthread calls.
    export RUSTC_BOOTSTRAP=1 RUSTFLAGS="-Zsanitizer=thread -Cunsafe-allow-abi-mismatch=sanitizer"
    T=x86_64-unknown-linux-gnu
    cargo build --release --quiet --target $T --target-dir target/tsan \
      -p hydraulic-servo -p integral-smc -p dahlquist
    # The program holds the sanitizer's runtime; the FMU binaries it loads
    # find it through its dynamic symbol table.
    RUSTFLAGS="$RUSTFLAGS -Clink-arg=-rdynamic" cargo build --release --quiet --target $T \
      --target-dir target/tsan -p fmi-host --example soak
    export FMI_HOST_BINARIES=$PWD/target/tsan/$T/release SOAK_ONLY=threads
    export SOAK_THREADS=${SOAK_THREADS:-16} SOAK_THREAD_STEPS=${SOAK_THREAD_STEPS:-1000000}
    export TSAN_OPTIONS="halt_on_error=1 ${TSAN_OPTIONS:-}"
    exec target/tsan/$T/release/examples/soak ;;
  *) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
esac
cargo build --release --quiet -p fmi-host --example soak
exec target/release/examples/soak "$@"
