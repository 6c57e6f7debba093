#!/usr/bin/env bash
# Instructions per communication step under valgrind --tool=callgrind: the
# difference of two run lengths divided by the difference of their steps
# (start-up cancels). Writes a Markdown section on stdout.
#
#   scripts/bench-counts.sh RK4_CSV    # RK4_CSV: fmu-bench --rk4-csv output (h,sub,...)
set -euo pipefail
cd "$(dirname "$0")/.."
RK4_CSV=$1
PY=.venv/bin/python
BENCH=target/release/fmu-bench

# Ir of one run of the command.
ir() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 >/dev/null |
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p'; }
# Per step: ir(N2 run) - ir(N1 run), over N2 - N1. Args: N1 N2 CMD1... -- CMD2...
per_step() {
  local n1=$1 n2=$2; shift 2
  local a=() ; while [[ $1 != -- ]]; do a+=("$1"); shift; done; shift
  local i1 i2; i1=$(ir "${a[@]}"); i2=$(ir "$@")
  echo $(( (i2 - i1) / (n2 - n1) ))
}
# The cosim-loop command of scenario 5 over STOP seconds, discretization DISC.
loop_cmd() {
  "$PY" - "$1" "$2" <<'PYEOF'
import sys
from cosim import native, scenarios
(sc,) = scenarios.select(scenarios.load(), ["realizable_sign"])
sc = scenarios.override(sc, {"stop_time": float(sys.argv[1]), "controller.discretization": sys.argv[2]})
print("\0".join(native.command(sc)), end="")
PYEOF
}

echo "## 8. Instruction counts (valgrind --tool=callgrind)"
echo
echo "Instructions per communication step: the difference of two runs of different"
echo "length (start-up cancels), \`scripts/bench-counts.sh\`. Open-loop case of section 7 over"
echo "its second half (0.5 → 1 s); scenario 5 over 0.2 → 0.4 s (20 000 steps of 1e-5 s)."
echo "The anchor is the FMU's own algorithm in C (\`bench/c/dopri5_plant.c\`: the same"
echo "Dormand–Prince 5(4) at the same tolerances, giving the FMU's bits and step counts);"
echo "the C RK4 is the hand-written baseline with the sub-steps of equal error in y."
echo
echo "| what | h [s] | FMU through the C ABI | FMU in process | C DOPRI5 (anchor) | FMU (C ABI) / C DOPRI5 | C RK4 (sub-steps) | FMU (C ABI) / C RK4 |"
echo "|---|---|---|---|---|---|---|---|"
while IFS=, read -r h sub _; do
  [[ $h == h ]] && continue
  n=$("$PY" -c "print(round(1 / $h))"); n1=$((n / 2))
  f=$(per_step "$n1" "$n" $BENCH count fmi "$h" "$n1" -- $BENCH count fmi "$h" "$n")
  i=$(per_step "$n1" "$n" $BENCH count inproc "$h" "$n1" -- $BENCH count inproc "$h" "$n")
  a=$(per_step "$n1" "$n" $BENCH count c-dopri5 "$h" "$n1" -- $BENCH count c-dopri5 "$h" "$n")
  c=$(per_step "$n1" "$n" $BENCH count c "$h" "$n1" "$sub" -- $BENCH count c "$h" "$n" "$sub")
  echo "| plant doStep, open loop | $h | $f | $i | $a | $("$PY" -c "print(f'{$f / $a:.2f}')") | $c ($sub) | $("$PY" -c "print(f'{$f / $c:.2f}')") |"
done < "$RK4_CSV"
echo
echo "The right-hand side per call: 100 000 calls minus 100 000 of an out-of-line"
echo "function that does nothing (the loop's own instructions), \`fmu-bench count"
echo "rhs-plant|rhs-c|rhs-none 0 N\`; the plant's as its Co-Simulation step calls it per"
echo "stage (parameters read from memory), the C DOPRI5's out of line."
echo
rhs_call() { local a b; a=$(ir $BENCH count "$1" 0 100000); b=$(ir $BENCH count "$1" 0 200000); echo $(( b - a )); }
r0=$(rhs_call rhs-none); rp=$(rhs_call rhs-plant); rc=$(rhs_call rhs-c)
echo "| right-hand side | plant | C DOPRI5 | plant / C |"
echo "|---|---|---|---|"
"$PY" -c "p, c = ($rp - $r0) / 1e5, ($rc - $r0) / 1e5; print(f'| instructions per call | {p:.1f} | {c:.1f} | {p / c:.2f} |')"
echo
echo "| scenario 5, h = 1e-5 s | native master \`cosim-loop\` (fmi-host) | native master of \`fmu-bench\` (section 3) | in process | cosim-loop / in process | fmu-bench / in process |"
echo "|---|---|---|---|---|---|"
for disc in explicit implicit; do
  mapfile -d '' -t c1 < <(loop_cmd 0.2 "$disc")
  mapfile -d '' -t c2 < <(loop_cmd 0.4 "$disc")
  l=$(per_step 20000 40000 "${c1[@]}" -- "${c2[@]}")
  f=$(per_step 20000 40000 $BENCH count closed-fmi 1e-5 20000 "$disc" -- $BENCH count closed-fmi 1e-5 40000 "$disc")
  i=$(per_step 20000 40000 $BENCH count closed-inproc 1e-5 20000 "$disc" -- $BENCH count closed-inproc 1e-5 40000 "$disc")
  echo "| $disc | $l | $f | $i | $("$PY" -c "print(f'{$l / $i:.3f}')") | $("$PY" -c "print(f'{$f / $i:.3f}')") |"
done
echo
echo "### The FMI 3.0 front against the FMI 2.0 front, instructions per call"
echo
echo "One run of \`fmu-bench --quick fmi3\` (section 6b) under callgrind: each function's"
echo "inclusive instructions over its number of calls (callgrind's call counts)."
echo
CG=$(mktemp)
valgrind --tool=callgrind --callgrind-out-file="$CG" $BENCH --quick fmi3 >/dev/null 2>&1
callgrind_annotate --inclusive=yes --tree=caller "$CG" | "$PY" -c '
import re, sys
pairs = [("get derivatives (Dahlquist)", "fmi2GetDerivatives", "fmi3GetContinuousStateDerivatives"),
         ("set states (Dahlquist)", "fmi2SetContinuousStates", "fmi3SetContinuousStates"),
         ("set one input (plant)", "fmi2SetReal", "fmi3SetFloat64"),
         ("get one output (plant)", "fmi2GetReal", "fmi3GetFloat64"),
         ("one step of 1e-5 s (plant)", "fmi2DoStep", "fmi3DoStep")]
cost, calls, pending = {}, {}, 0
for line in sys.stdin:
    m = re.match(r"\s*([\d,]+) .*<.*\(([\d,]+)x\)", line)
    if m:
        pending += int(m.group(2).replace(",", ""))
        continue
    m = re.match(r"\s*([\d,]+) .*\*\s+\S*?:(fmi[23]\w+) \[", line)
    if m:
        cost[m.group(2)] = int(m.group(1).replace(",", ""))
        calls[m.group(2)] = pending
    if not line.strip():
        pending = 0
print("| call | FMI 2.0 | FMI 3.0 | 3.0 / 2.0 |\n|---|---|---|---|")
for what, a, b in pairs:
    pa, pb = cost[a] / calls[a], cost[b] / calls[b]
    print(f"| {what} | {pa:.1f} | {pb:.1f} | {pb / pa:.3f} |")
'
rm -f "$CG"
echo
