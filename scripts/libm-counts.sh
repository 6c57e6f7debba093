#!/usr/bin/env bash
# Instructions per doStep under valgrind --tool=callgrind, of each FMU's
# fmi2DoStep (its inclusive count over its calls, callgrind_annotate), for
# docs/libm.md: the plant alone (fmu-bench's open loop, h = 1e-4 and 1e-3),
# scenario 5 at h = 1e-5 with the explicit and the implicit law (plant and
# controller), and realistic_1ms (cosim-loop: valve, sensors with noise, the
# implicit law with the spool model). Then, with `math`, each elementary
# function's instructions per call, the system's and the libm crate's
# (fmu-bench count math), the loop alone subtracted. Markdown on stdout.
#
#   scripts/libm-counts.sh [math]
#
# Another build: FMU_BENCH (the fmu-bench binary), FMU_BENCH_LIB_DIR (its
# lib*.so), HYDRAULIC_SERVO_DIST (its dist/) and COSIM_LOOP (its cosim-loop).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
BENCH=${FMU_BENCH:-target/release/fmu-bench}
CG=$(mktemp)
trap 'rm -f "$CG"' EXIT

# One callgrind run of the command.
run() { valgrind --tool=callgrind --callgrind-out-file="$CG" "$@" >/dev/null 2>&1; }
# Inclusive instructions per call of fmi2DoStep in the binary named LIB, in
# the last run.
per_call() {
  "$PY" - "$CG" "$1" fmi2DoStep <<'PYEOF'
# callgrind's own file (callgrind_annotate merges functions of one name in
# different objects): every call of FN in the object ending in /LIB, its
# count and inclusive cost (the line after "calls=").
import sys
path, lib, fn = sys.argv[1:]
names = {"ob": {}, "fn": {}}
def name(kind, text):
    text = text.strip()
    if text.startswith("("):
        i = text.index(")")
        key, rest = text[:i + 1], text[i + 1:].strip()
        if rest:
            names[kind][key] = rest
        return names[kind].get(key, rest)
    return text
ob = cob = cfn = None
calls = cost = 0
lines = open(path).read().splitlines()
i = 0
while i < len(lines):
    line = lines[i]
    if line.startswith("ob="):
        ob = name("ob", line[3:]); cob = ob
    elif line.startswith("fn="):
        name("fn", line[3:]); cob = ob
    elif line.startswith(("cob=", "cfi=", "cfl=")):
        if line.startswith("cob="):
            cob = name("ob", line[4:])
    elif line.startswith("cfn="):
        cfn = name("fn", line[4:])
    elif line.startswith("calls="):
        n = int(line[6:].split()[0])
        i += 1
        if cfn == fn and cob is not None and cob.endswith("/" + lib):
            calls += n
            cost += int(lines[i].split()[1])
        cob = ob
    i += 1
if not calls:
    sys.exit(f"{fn} of {lib} not found")
print(round(cost / calls))
PYEOF
}

# The cosim-loop command of scenario NAME over STOP seconds, with the
# settings COMPONENT.NAME=VALUE.
loop_cmd() {
  "$PY" - "$@" <<'PYEOF'
import sys
from cosim import native, scenarios
(sc,) = scenarios.select(scenarios.load(), [sys.argv[1]])
sets = dict(scenarios.parse_assignment(a) for a in sys.argv[3:])
sc = scenarios.override(sc, {"stop_time": float(sys.argv[2]), **sets})
from cosim.runner import fmus_in
print("\0".join(native.command(sc, fmus_in(None))), end="")
PYEOF
}

PLANT=libhydraulic_servo.so
CTRL=libintegral_smc.so
if [[ ${1:-} != math ]]; then
  echo "| case | plant doStep | controller doStep |"
  echo "|---|---|---|"
  for h in 1e-4 1e-3; do
    n=$("$PY" -c "print(round(0.5 / $h))")
    run "$BENCH" count fmi "$h" "$n"
    echo "| plant alone, open loop, h = $h s ($n steps) | $(per_call $PLANT) | |"
  done
  for disc in explicit implicit; do
    run "$BENCH" count closed-fmi 1e-5 20000 "$disc"
    echo "| scenario 5, $disc, h = 1e-5 s (20000 steps) | $(per_call $PLANT) | $(per_call $CTRL) |"
  done
  # cosim-loop loads the binaries extracted from the .fmu files, by their
  # model identifiers.
  for sets in "" plant.cavitation=true; do
    mapfile -d '' -t cmd < <(loop_cmd realistic_1ms 0.5 $sets)
    run "${cmd[@]}"
    echo "| realistic_1ms (cosim-loop)${sets:+, $sets}, h = 1e-3 s (500 steps) | $(per_call HydraulicServo.so) | $(per_call IntegralSMC.so) |"
  done
else
  echo "| function | range | system libm | libm crate |"
  echo "|---|---|---|---|"
  n1=100000 n2=200000
  "$BENCH" count math list | while IFS=$'\t' read -r i name range; do
    ir() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$BENCH" count math "$1" "$i" "$2" 2>&1 >/dev/null |
      sed -n 's/.*Collected : \([0-9]*\).*/\1/p'; }
    per() { echo $(( ($(ir "$1" $n2) - $(ir "$1" $n1)) )); }
    base=$(per none)
    s=$(( ($(per std) - base) / (n2 - n1) ))
    l=$(( ($(per libm) - base) / (n2 - n1) ))
    echo "| $name | $range | $s | $l |"
  done
fi
