#!/usr/bin/env bash
# Installs what the build and the tests need on a fresh machine: cbindgen and
# cargo-zigbuild (crates.io), `cargo fmu` (cargo-fmu, from this checkout), the pinned Python packages in .venv (PyPI; zig
# among them, as `ziglang`), the cosim package in .venv (editable, with its
# `hydraulic-servo` command), Debian tools (chromium among them), and, as
# root, the Debian 11 folder in which tests/test_old_glibc.py loads the FMUs
# (scripts/debian11.sh), and the Debian 13 folder with Rust 1.85.1 and the
# aarch64 and Windows cross toolchains, qemu-user and wine (scripts/debian13.sh),
# and an arm64 Debian 13 folder with its python3 and fmpy, run by qemu-user
# through binfmt_misc (scripts/debian13-arm64.sh).
# Idempotent: it skips what is already there.
set -euo pipefail
cd "$(dirname "$0")/.."

CBINDGEN_VERSION=0.29.4
# Links the shipped binaries with zig against old glibc symbol versions
# (build-fmu.sh); the zig it drives is pinned in requirements.txt.
CARGO_ZIGBUILD_VERSION=0.25.0

if ! command -v cargo >/dev/null; then
  echo "setup: cargo is missing; install the Rust toolchain (rustup) first" >&2
  exit 1
fi
export PATH="$HOME/.cargo/bin:$PATH"
if ! cbindgen --version 2>/dev/null | grep -q "$CBINDGEN_VERSION"; then
  echo "setup: installing cbindgen $CBINDGEN_VERSION"
  cargo install --locked --quiet cbindgen --version "$CBINDGEN_VERSION"
fi
if ! cargo-zigbuild --version 2>/dev/null | grep -q "$CARGO_ZIGBUILD_VERSION"; then
  echo "setup: installing cargo-zigbuild $CARGO_ZIGBUILD_VERSION"
  cargo install --locked --quiet cargo-zigbuild --version "$CARGO_ZIGBUILD_VERSION"
fi
# `cargo fmu`, the exporter, from this checkout (its scaffolds and packer
# point at this checkout's fmi-layer and modelDescription).
echo "setup: installing cargo-fmu from $(pwd)/cargo-fmu"
cargo install --locked --quiet --force --path cargo-fmu --target-dir target/cargo-install

# Debian packages by the command they bring: objdump reads the binaries'
# glibc versions, debootstrap builds the Debian 11 folder (root only),
# chromium opens the FMUs' documentation pages (tests/test_doc_page.py), g++
# compiles libFuzzer for the fuzz targets (scripts/fuzz.sh).
missing=()
for tool in gcc:gcc g++:g++ valgrind:valgrind objdump:binutils debootstrap:debootstrap chromium:chromium; do
  [ "${tool%%:*}" = debootstrap ] && [ "$(id -u)" != 0 ] && continue
  command -v "${tool%%:*}" >/dev/null || missing+=("${tool#*:}")
done
if ((${#missing[@]})); then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "setup: installing Debian packages: ${missing[*]}"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
  else
    echo "setup: missing ${missing[*]}; install them (apt-get install ${missing[*]})" >&2
    exit 1
  fi
fi

if [ ! -x .venv/bin/python ] || ! cmp -s requirements.txt .venv/requirements.installed; then
  echo "setup: creating .venv with requirements.txt"
  python3 -m venv .venv
  .venv/bin/pip install --quiet --disable-pip-version-check -r requirements.txt
  cp requirements.txt .venv/requirements.installed
  rm -f .venv/pyproject.installed
fi
# The runner itself (cosim/, editable), with its console script `hydraulic-servo`.
if [ ! -x .venv/bin/hydraulic-servo ] || ! cmp -s pyproject.toml .venv/pyproject.installed; then
  echo "setup: installing the cosim package (pip install -e .)"
  .venv/bin/pip install --quiet --disable-pip-version-check --no-build-isolation --no-deps -e .
  cp pyproject.toml .venv/pyproject.installed
fi
# Debian 11 (glibc 2.31) in a cached folder, with its own python3 and fmpy:
# the old system tests/test_old_glibc.py loads the shipped binaries on. Root
# only; as another user that test says it is skipped, and why.
if [ "$(id -u)" = 0 ]; then
  bash scripts/debian11.sh >/dev/null
  bash scripts/debian13.sh >/dev/null
  bash scripts/debian13-arm64.sh >/dev/null ||
    echo "setup: no arm64 folder (see above): tests/test_platforms.py's fmpy run on arm64 will fail" >&2
else
  echo "setup: not root: no Debian 11 folder, tests/test_old_glibc.py will skip its load test" >&2
  echo "setup: not root: no Debian 13 folder: no aarch64 or Windows binaries, no build with Rust 1.85" >&2
fi
