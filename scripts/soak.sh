#!/usr/bin/env bash
# Soak and scale runs of the shipped binaries (fmi-host/examples/soak.rs):
# 10^8 closed-loop steps of scenario 5 with the resident set sampled every
# 10^7 (flat to ±1 MB), 1,000 instances of each FMU alive at once (memory
# per instance, time per instantiate/free pair, memory back after freeing),
# and 16 threads stepping scenario 5 for 10^6 steps each (bit-identical to
# the single-threaded run). About 15 minutes on a 2-vCPU machine.
#   scripts/soak.sh           the full run (not part of ./test.sh)
#   scripts/soak.sh --quick   10^6 steps, 100 instances, 4 threads (about
#                             20 s; ./test.sh runs it)
# Needs the shipped binaries (./build-fmu.sh). SOAK_ONLY=endurance|scale|threads
# runs one part.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
case "${1:-}" in
  ""|--quick) ;;
  *) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
esac
cargo build --release --quiet -p fmi-host --example soak
exec target/release/examples/soak "$@"
