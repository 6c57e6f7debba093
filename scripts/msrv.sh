#!/usr/bin/env bash
# Builds and tests the workspace with its declared oldest Rust (Cargo.toml's
# rust-version, 1.85), Debian 13's rustc 1.85.1 in the folder of
# scripts/debian13.sh: the FMUs' release cdylibs, then `cargo test
# --workspace --locked` against those binaries (FMI_HOST_BINARIES). Cargo
# itself refuses a crate whose rust-version is above the compiler's. Root only.
set -euo pipefail
cd "$(dirname "$0")/.."

want=$(sed -n 's/^rust-version = "\(.*\)"/\1/p' Cargo.toml)
dir=$(bash scripts/debian13.sh)
# One checkout at a time uses the folder's /build/src (another waits here).
exec 9>"$dir/.build.lock"
flock 9
bash scripts/debian13.sh sync
bash scripts/debian13.sh run "
  cd src
  export CARGO_TARGET_DIR=/build/target-msrv
  have=\$(rustc -V)
  echo \"msrv.sh: \$have, declared rust-version $want\"
  case \"\$have\" in \"rustc $want\".*) ;; *) echo 'msrv.sh: not the declared version' >&2; exit 1 ;; esac
  cargo build --release --locked --quiet -p model-description --bin fmu-pack
  packages=\$(\$CARGO_TARGET_DIR/release/fmu-pack list | awk '{ printf \" -p %s\", \$1 }')
  cargo build --release --locked --quiet \$packages
  FMI_HOST_BINARIES=\$CARGO_TARGET_DIR/release cargo test --workspace --locked --quiet \
    >/build/msrv-test.log 2>&1 || { tail -60 /build/msrv-test.log; echo 'msrv.sh: cargo test failed' >&2; exit 1; }
  awk '/^test result:/ { n++; p += \$4 } END { printf \"msrv.sh: cargo test with %s: %d test binaries, %d tests passed\\n\", \"'\"\$have\"'\", n, p }' \
    /build/msrv-test.log"
