#!/usr/bin/env bash
# Coverage-guided fuzzing of the FMUs' C ABI (libFuzzer, fuzz/) and of the
# runner's readers of outside input (atheris, fuzz/python/).
#   scripts/fuzz.sh --list            the target names
#   scripts/fuzz.sh TARGET SECONDS [RUNS]
#                                     runs TARGET for SECONDS (or RUNS
#                                     executions, if sooner) from its seed
#                                     corpus (fuzz/corpus/TARGET), then
#                                     replays its regression inputs
#                                     (fuzz/regressions/TARGET)
#   scripts/fuzz.sh --all SECONDS     every target for SECONDS, two at a
#                                     time (FUZZ_JOBS), after fmt and clippy
#                                     of fuzz/ (.ci/run runs --all 60)
#   scripts/fuzz.sh --build           builds the Rust targets only
#   scripts/fuzz.sh --replay TARGET   replays the corpus and regressions only
# New inputs the fuzzer finds go to fuzz/work/TARGET (not committed); a crash
# is written to fuzz/work/TARGET/crash-* and fails the run: copy it into
# fuzz/regressions/TARGET once fixed, and it is replayed on every run.
#
# The Rust targets are built with the stable compiler: libFuzzer's
# instrumentation is plain LLVM passes (-Cpasses=sancov-module), and
# AddressSanitizer (-Zsanitizer=address, with its leak check) is enabled
# through RUSTC_BOOTSTRAP=1, which lets stable rustc accept that one
# unstable flag (FUZZ_ASAN=0 turns it off).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"

RUST_TARGETS=(state-plant state-controller state-dahlquist
  calls-plant calls-controller calls-dahlquist instantiate
  calls3-plant calls3-controller calls3-dahlquist instantiate3)
PY_TARGETS=(py-scenario py-args)

usage() { sed -n '2,/^set -euo/p' "$0" | sed -n 's/^# \{0,1\}//p' >&2; exit 2; }

build() {
  local flags="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4"
  flags+=" -Cllvm-args=-sanitizer-coverage-inline-8bit-counters"
  flags+=" -Cllvm-args=-sanitizer-coverage-pc-table"
  flags+=" -Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing"
  if [ "${FUZZ_ASAN:-1}" = 1 ]; then
    flags+=" -Zsanitizer=address"
    export RUSTC_BOOTSTRAP=1
  fi
  RUSTFLAGS="$flags" cargo build --quiet --release --manifest-path fuzz/Cargo.toml \
    --target x86_64-unknown-linux-gnu --target-dir "$TARGET_DIR"
}
# Separate folders, so that switching FUZZ_ASAN does not rebuild everything.
TARGET_DIR=fuzz/target
[ "${FUZZ_ASAN:-1}" = 1 ] || TARGET_DIR=fuzz/target-noasan
BIN=$TARGET_DIR/x86_64-unknown-linux-gnu/release

is_py() { [[ " ${PY_TARGETS[*]} " == *" $1 "* ]]; }
is_rust() { [[ " ${RUST_TARGETS[*]} " == *" $1 "* ]]; }

# Runs TARGET with libFuzzer arguments ARGS... (corpus directories last).
run() {
  local target=$1; shift
  if is_py "$target"; then
    .venv/bin/python "fuzz/python/${target//-/_}.py" "$@"
  else
    ASAN_OPTIONS=detect_leaks=1 "$BIN/$target" "$@"
  fi
}

replay() {
  local target=$1 files=()
  for d in "fuzz/corpus/$target" "fuzz/regressions/$target"; do
    [ -d "$d" ] && while IFS= read -r f; do files+=("$f"); done < <(find "$d" -type f | sort)
  done
  ((${#files[@]})) || return 0
  run "$target" -runs=0 "${files[@]}" >/dev/null 2>"fuzz/work/$target.replay.log" || {
    cat "fuzz/work/$target.replay.log" >&2
    echo "fuzz: $target: a corpus or regression input fails" >&2
    exit 1
  }
}

all() {
  local seconds=$1 jobs=${FUZZ_JOBS:-2} failed=0 pids=() names=()
  (cd fuzz && cargo fmt --check && cargo clippy --quiet --all-targets --target-dir target-clippy -- -D warnings)
  build
  mkdir -p fuzz/work
  for target in "${RUST_TARGETS[@]}" "${PY_TARGETS[@]}"; do
    while (($(jobs -rp | wc -l) >= jobs)); do sleep 1; done
    FUZZ_NO_BUILD=1 "$0" "$target" "$seconds" >"fuzz/work/$target.all.log" 2>&1 &
    pids+=($!); names+=("$target")
  done
  for i in "${!pids[@]}"; do
    if wait "${pids[$i]}"; then
      grep -h 'number_of_executed_units' "fuzz/work/${names[$i]}.all.log" |
        sed "s/^stat::number_of_executed_units: */fuzz: ${names[$i]} ok, executions: /" || true
    else
      cat "fuzz/work/${names[$i]}.all.log" >&2
      failed=1
    fi
  done
  return $failed
}

case "${1:-}" in
  --all) [[ "${2:-}" =~ ^[0-9]+$ ]] || usage; all "$2"; exit ;;
  --list) printf '%s\n' "${RUST_TARGETS[@]}" "${PY_TARGETS[@]}"; exit 0 ;;
  --build) build; exit 0 ;;
  --replay) target=${2:-}; [ -n "$target" ] || usage ;;
  -h|--help|"") usage ;;
  *) target=$1; seconds=${2:-}; runs=${3:--1}
     [[ "$seconds" =~ ^[0-9]+$ && "$runs" =~ ^-?[0-9]+$ ]] || usage ;;
esac
is_py "$target" || is_rust "$target" || { echo "fuzz: no target $target (--list)" >&2; exit 2; }
is_rust "$target" && [ "${FUZZ_NO_BUILD:-0}" != 1 ] && build
mkdir -p "fuzz/work/$target" "fuzz/corpus/$target"
if [ "${1:-}" = --replay ]; then replay "$target"; exit 0; fi

log="fuzz/work/$target.log"
echo "fuzz: $target for ${seconds}s$( ((runs < 0)) || echo " or $runs executions") (log $log)"
set +e
run "$target" -max_total_time="$seconds" -runs="$runs" -max_len=4096 -timeout=120 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="fuzz/work/$target/" \
  "fuzz/work/$target" "fuzz/corpus/$target" >"$log" 2>&1
rc=$?
set -e
grep -E '^(#[0-9]+[[:space:]]+(INITED|DONE)|stat::number_of_executed_units|stat::peak_rss)' "$log" >&2 || true
if [ $rc != 0 ]; then
  tail -n 40 "$log" >&2
  echo "fuzz: $target FAILED (exit $rc); the input is in fuzz/work/$target/" >&2
  exit 1
fi
replay "$target"
echo "fuzz: $target ok"
