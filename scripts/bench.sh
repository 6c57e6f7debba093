#!/usr/bin/env bash
# Runs every benchmark (sections 1-8: the RHS, doStep, the closed loop, work-precision, the controller at sampled
# rates, Model Exchange of the example and the plant; fmpy ME vs CS; doStep against the FMU's DOPRI5 in C
# (the anchor) and a hand-written C RK4;
# instruction counts under callgrind) and writes results/bench.md (with the machine and the date),
# results/work_precision.{csv,png}, results/bench_fmpy.json, results/bench_fmpy_me.md and
# results/bench_sweep.md (sweep throughput).
#
#   scripts/bench.sh            # full run (about 1 minute on 2 cores)
#   scripts/bench.sh --quick    # fewer repetitions, for a smoke test
#
# Benchmarks report figures; nothing here fails on a slow result. Run it on
# an otherwise idle machine: other processes on the same cores show up as
# spread (the max of each figure).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"

QUICK=""
FMPY_RUNS=5
SWEEP_RUNS=3
if [[ "${1:-}" == "--quick" ]]; then
  QUICK="--quick"
  FMPY_RUNS=2
  SWEEP_RUNS=1
fi
PY=.venv/bin/python
# Wall figures on one core (taskset -c 0), so the alternating runs of a ratio
# share it; instruction counts (section 8) need valgrind.
PIN=()
command -v taskset >/dev/null && PIN=(taskset -c 0)
[[ -x "$PY" ]] || { echo "bench.sh: $PY is missing: run scripts/setup.sh" >&2; exit 1; }
mkdir -p results

echo "bench.sh: building the FMUs and the benchmark (release)" >&2
./build-fmu.sh
cargo build --release --quiet -p fmu-bench

# The binary the C-ABI benchmarks dlopen is the one packed into dist/.
same_binary() {
  local fmu=$1 so=$2 member=$3
  if command -v unzip >/dev/null; then
    if cmp -s <(unzip -p "$fmu" "$member") "$so"; then echo "identical"; else echo "DIFFERENT"; fi
  else
    "$PY" - "$fmu" "$so" "$member" <<'EOF'
import sys, zipfile
fmu, so, member = sys.argv[1:]
print("identical" if zipfile.ZipFile(fmu).read(member) == open(so, "rb").read() else "DIFFERENT")
EOF
  fi
}
PLANT_SAME=$(same_binary dist/HydraulicServo.fmu target/x86_64-unknown-linux-gnu/release/libhydraulic_servo.so binaries/linux64/HydraulicServo.so)
CTRL_SAME=$(same_binary dist/IntegralSMC.fmu target/x86_64-unknown-linux-gnu/release/libintegral_smc.so binaries/linux64/IntegralSMC.so)

echo "bench.sh: no-allocation tests (counting global allocator)" >&2
if cargo test --release --quiet -p fmu-bench --test noalloc_plant --test noalloc_controller \
     >/tmp/bench-noalloc.$$ 2>&1; then
  NOALLOC="passed"
else
  NOALLOC="**FAILED** (see cargo test -p fmu-bench)"
fi
rm -f /tmp/bench-noalloc.$$

LOAD_BEFORE=$(cut -d' ' -f1-3 /proc/loadavg)
echo "bench.sh: fmpy runner, scenario 5 ($FMPY_RUNS runs)" >&2
"$PY" bench/fmpy_bench.py --runs "$FMPY_RUNS" --cli --out results/bench_fmpy.json

echo "bench.sh: fmpy, the plant's open-loop second as Model Exchange and Co-Simulation" >&2
"$PY" bench/fmpy_me_bench.py --runs "$FMPY_RUNS" --out results/bench_fmpy_me.md >/dev/null
echo "bench.sh: fmu-bench (RHS, doStep, closed loop, work-precision, FMI 3.0 against FMI 2.0)" >&2
BODY=$("${PIN[@]}" target/release/fmu-bench $QUICK --fmpy results/bench_fmpy.json \
  --wp-csv results/work_precision.csv --rk4-csv results/rk4_sub.csv \
  rhs dostep closed wp sampled me me-plant fmi3 rk4)
if command -v valgrind >/dev/null; then
  echo "bench.sh: instruction counts (valgrind --tool=callgrind)" >&2
  COUNTS=$(scripts/bench-counts.sh results/rk4_sub.csv)
else
  COUNTS="## 8. Instruction counts: not measured (valgrind is missing)"
fi
"$PY" bench/work_precision.py results/work_precision.csv results/work_precision.png >&2
echo "bench.sh: sweep throughput (python -m cosim sweep, 40 samples)" >&2
"$PY" bench/sweep_bench.py --samples 40 --runs "$SWEEP_RUNS" --out results/bench_sweep.md >/dev/null
LOAD_AFTER=$(cut -d' ' -f1-3 /proc/loadavg)

CPU=$(grep -m1 '^model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')
MHZ=$(grep -m1 '^cpu MHz' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//' || true)
COMMIT=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
DIRTY=$(git status --porcelain 2>/dev/null | grep -q . && echo " (with uncommitted changes)" || true)

{
  echo "# Benchmarks"
  echo
  echo "Written by \`scripts/bench.sh${QUICK:+ --quick}\` on $(date -u '+%Y-%m-%d %H:%M UTC')."
  echo
  echo "- Machine: ${CPU}${MHZ:+ (${MHZ} MHz reported)}, \`nproc\` = $(nproc), $(uname -sr)"
  echo "- Load average (1, 5, 15 min) before / after the timed runs: ${LOAD_BEFORE} / ${LOAD_AFTER}"
  echo "- $(rustc --version); release profile: opt-level 3, fat LTO, codegen-units 1, no target-cpu flags"
  echo "- Source: commit ${COMMIT}${DIRTY}"
  echo "- Binaries timed through the C ABI: target/x86_64-unknown-linux-gnu/release/libhydraulic_servo.so (${PLANT_SAME} to"
  echo "  the one in dist/HydraulicServo.fmu) and libintegral_smc.so (${CTRL_SAME} to dist/IntegralSMC.fmu)"
  echo "- Figures: median [min–max] over repeated runs; each section says what one run is."
  echo
  echo "${BODY}"
  echo
  echo "${COUNTS}"
  echo
  cat results/bench_fmpy_me.md
  echo
  cat results/bench_sweep.md
  echo
  echo "## No heap allocation after initialization"
  echo
  echo "\`cargo test --release -p fmu-bench --test noalloc_plant --test noalloc_controller\`: ${NOALLOC}."
  echo "Each test binary compiles the C ABI (\`fmi_layer::export_fmu!\`) under a counting"
  echo "\`#[global_allocator]\` and asserts zero allocations on the calling thread over 20 000+"
  echo "fmi2SetReal / fmi2DoStep / fmi2GetReal rounds after initialization (plant: h = 1e-5 s and"
  echo "1e-3 s; controller: scenario 5 and the observer law, each with both discretizations),"
  echo "with debug logging off."
} > results/bench.md
echo "bench.sh: wrote results/bench.md" >&2
