#!/usr/bin/env bash
# Installs what the build and the tests need on a fresh machine: cbindgen
# (crates.io), the pinned Python packages in .venv (PyPI), the cosim package
# in .venv (editable, with its `hydraulic-servo` command), and Debian tools.
# Idempotent: it skips what is already there.
set -euo pipefail
cd "$(dirname "$0")/.."

CBINDGEN_VERSION=0.29.4

if ! command -v cargo >/dev/null; then
  echo "setup: cargo is missing; install the Rust toolchain (rustup) first" >&2
  exit 1
fi
export PATH="$HOME/.cargo/bin:$PATH"
if ! cbindgen --version 2>/dev/null | grep -q "$CBINDGEN_VERSION"; then
  echo "setup: installing cbindgen $CBINDGEN_VERSION"
  cargo install --locked --quiet cbindgen --version "$CBINDGEN_VERSION"
fi

missing=()
for tool in gcc valgrind; do command -v "$tool" >/dev/null || missing+=("$tool"); done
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
