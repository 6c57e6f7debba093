#!/usr/bin/env bash
# The README's first command. On a fresh machine with the Rust toolchain and
# python3: installs what is needed (scripts/setup.sh), builds both FMUs,
# writes the SSP archive of scenario 5 and the figures of end stops,
# cavitation and the still start (limits.md), runs the 18 scenarios of
# cosim/scenarios.toml (the paper's seven, seven at 0.1 ms to 2 ms, and four with
# a real valve and sensors) in
# parallel (one process per core) and prints the summary table and the
# FMUs' warnings.
# Everything lands in results/ (CSV, PNG, summary.md, limits.md, hydraulic_servo_loop.ssp).
set -euo pipefail
cd "$(dirname "$0")"
bash scripts/setup.sh
./build-fmu.sh
jobs=$(nproc 2>/dev/null || getconf _NPROCESSORS_ONLN 2>/dev/null || echo 1)
.venv/bin/python -m cosim ssp --out results
.venv/bin/python -m cosim limits --out results > /dev/null
.venv/bin/python -m cosim run --jobs "$jobs" --out results
