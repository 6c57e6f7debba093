#!/usr/bin/env bash
# Memory check of the FMUs: C-ABI tests of fmi-host run under
# valgrind against the shipped binaries target/x86_64-unknown-linux-gnu/release/*.so, failing on any
# leak (definite, indirect or possible) or invalid access:
#   memory          1,000 instantiate/step/free, 1,000 get/set/free FMU-state
#                   and 100 serialize/deserialize cycles per FMU, plus the
#                   error paths (refused calls, garbage states, double frees,
#                   foreign and NULL components);
#   random_calls    the randomized call sequences (25,000 calls per FMU, and
#                   100,000 Model Exchange calls each of the example FMU
#                   and of the plant);
#   state_mutation  4,000 mutated serialized states per FMU;
#   example_fmu     50 step/state cycles of the example FMU (Dahlquist);
#   model_exchange  the example FMU as Model Exchange: every function in
#                   every state, refusals, derivatives, FMU states;
#   plant_me        the plant as Model Exchange: derivatives and Jacobian
#                   at 200 random points, the stroke guard, non-finite input;
#   random_calls3   the FMI 3.0 randomized call sequences of every binary
#                   (Co-Simulation, and Model Exchange for the plant and the
#                   example FMU), 10,000 calls each here (100,000 in cargo test);
#   bad_input3      the FMI 3.0 bad-input cases of the plant.
# All at their full size except random_calls3 (a few minutes in total on 2 cores).
#
# Usage: scripts/memcheck.sh [test names, default: all eight]
# Needs: valgrind (Debian package `valgrind`), and ./build-fmu.sh run first.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"

if ! command -v valgrind >/dev/null; then
  echo "memcheck.sh: valgrind is missing (apt-get install valgrind)" >&2
  exit 1
fi
[ -x target/release/fmu-pack ] || { echo "memcheck.sh: run ./build-fmu.sh first" >&2; exit 1; }
while read -r _ lib _; do
  so=target/x86_64-unknown-linux-gnu/release/$lib
  [ -f "$so" ] || { echo "memcheck.sh: $so is missing: run ./build-fmu.sh first" >&2; exit 1; }
done < <(target/release/fmu-pack list)

tests=("$@")
[ ${#tests[@]} -gt 0 ] || tests=(memory random_calls state_mutation example_fmu model_exchange plant_me random_calls3 bad_input3)
for t in "${tests[@]}"; do
  bin=$(cargo test -p fmi-host --test "$t" --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == sys.argv[1] and m.get("executable"):
        print(m["executable"])' "$t")
  [ -n "$bin" ] || { echo "memcheck.sh: could not build the fmi-host test $t" >&2; exit 1; }
  echo "== valgrind: fmi-host test $t"
  # One test thread, so the harness's own threads do not blur the report;
  # the random-call watchdog allows for valgrind's slowdown.
  FMI_HOST_WATCHDOG_S=900 FMI_HOST_CALLS3=10000 valgrind --leak-check=full --show-leak-kinds=definite,indirect,possible \
    --errors-for-leak-kinds=definite,indirect,possible --error-exitcode=1 \
    --quiet --suppressions=scripts/memcheck.supp \
    "$bin" --test-threads=1
done
echo "memcheck.sh: no leak, no invalid access"
