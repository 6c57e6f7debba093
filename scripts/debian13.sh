#!/usr/bin/env bash
# The Debian 13 "trixie" root folder: Debian's own Rust 1.85.1 (the
# workspace's declared oldest Rust, see Cargo.toml) with the Rust sources and
# the prebuilt aarch64 standard library, the aarch64 GNU and the mingw-w64
# cross compilers, qemu-user and wine. In it the workspace is built and
# tested with its oldest Rust (scripts/msrv.sh), and the FMUs' aarch64 Linux
# and x86-64 Windows binaries are built and run (scripts/cross.sh).
#
#   scripts/debian13.sh                builds the folder once, prints its path
#   scripts/debian13.sh sync           copies this checkout's files (tracked and
#                                      untracked, not ignored) to /build/src in it
#   scripts/debian13.sh run 'COMMAND'  runs COMMAND with sh inside it, in /build
#
#   folder   $HYDRAULIC_SERVO_DEBIAN13, default /var/cache/hydraulic-servo/debian13
#            (outside the checkout, so a fresh clone on the same machine reuses it)
#   base     debootstrap --variant=minbase trixie, from the Debian mirror this
#            machine's apt already uses, then the packages below from trixie
#   Windows  the two start-up objects Rust's windows-gnu target links
#            (rsbegin.o, rsend.o) are compiled from Debian's rust-src, since
#            Debian ships no std for that target; the std itself is built
#            with the binaries (-Zbuild-std), and cached with them
#   wine     its prefix, made once, in /opt/wineprefix
#
# Idempotent: each stage leaves a marker and is skipped when done. Needs root
# (debootstrap, chroot, a private mount namespace for /proc) and the Debian
# package debootstrap (scripts/setup.sh installs it). About 1 GB of packages,
# 2-4 minutes the first time; cargo's registry and build folders are kept in
# the folder between runs.
set -euo pipefail
cd "$(dirname "$0")/.."

dir=${HYDRAULIC_SERVO_DEBIAN13:-/var/cache/hydraulic-servo/debian13}
say() { echo "debian13.sh: $*" >&2; }

[ "$(id -u)" = 0 ] || { say "needs root (debootstrap, chroot)"; exit 1; }

# Runs sh -c "$1" inside the folder: /proc mounted in a private mount
# namespace (wine and cargo read it; nothing stays mounted afterwards),
# cargo reaching crates.io through the host's certificates, proxies passed.
inside() {
  local cert=${CARGO_HTTP_CAINFO:-${SSL_CERT_FILE:-/etc/ssl/certs/ca-certificates.crt}}
  cp /etc/resolv.conf "$dir/etc/resolv.conf"
  [ -f "$cert" ] && cp "$cert" "$dir/opt/host-ca.crt"
  mkdir -p "$dir/build"
  env -i PATH=/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 \
    CARGO_HTTP_CAINFO=/opt/host-ca.crt SSL_CERT_FILE=/opt/host-ca.crt \
    WINEPREFIX=/opt/wineprefix WINEDEBUG=-all DEBIAN_FRONTEND=noninteractive \
    ${https_proxy:+https_proxy=$https_proxy} ${HTTPS_PROXY:+HTTPS_PROXY=$HTTPS_PROXY} \
    unshare --mount --fork sh -c 'mount -t proc proc "$0/proc" && exec chroot "$0" sh -ec "cd /build && $1"' \
    "$dir" "$1"
}

if [ "${1:-}" = sync ]; then
  [ -f "$dir/.wine-done" ] || { say "the folder is not built: run scripts/debian13.sh first"; exit 1; }
  # Modification times are kept, so cargo rebuilds only what changed.
  rm -rf "$dir/build/src"
  mkdir -p "$dir/build/src"
  git ls-files -z -co --exclude-standard | tar --null --ignore-failed-read -cf - -T - 2>/dev/null |
    tar -xf - -C "$dir/build/src"
  exit
fi
if [ "${1:-}" = run ]; then
  [ -f "$dir/.wine-done" ] || { say "the folder is not built: run scripts/debian13.sh first"; exit 1; }
  inside "$2"
  exit
fi

command -v debootstrap >/dev/null || { say "debootstrap is missing (apt-get install debootstrap)"; exit 1; }

. scripts/debootstrap-once.sh
base_folder "$dir" debootstrap13.log --variant=minbase trixie

# rustc 1.85.1 is trixie's; its arm64 std comes with libstd-rust-dev:arm64.
packages="ca-certificates gcc libc6-dev rustc cargo rust-src libstd-rust-dev:arm64 gcc-aarch64-linux-gnu
  libc6-dev-arm64-cross gcc-mingw-w64-x86-64 qemu-user wine wine64"
if ! [ "$(cat "$dir/.packages-done" 2>/dev/null)" = "$packages" ]; then
  say "installing $(echo $packages)"
  rm -f "$dir/.windows-done" "$dir/.wine-done"
  inside "dpkg --add-architecture arm64
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends $(echo $packages) >/tmp/apt.log 2>&1 ||
      { tail -20 /tmp/apt.log; exit 1; }"
  echo "$packages" >"$dir/.packages-done"
fi

if ! [ -f "$dir/.windows-done" ]; then
  say "compiling rsbegin.o and rsend.o for x86_64-pc-windows-gnu from rust-src"
  inside 'lib=/usr/lib/rustlib/x86_64-pc-windows-gnu/lib
    mkdir -p $lib
    for o in rsbegin rsend; do
      RUSTC_BOOTSTRAP=1 rustc --target x86_64-pc-windows-gnu --emit=obj -C panic=abort -O \
        -o $lib/$o.o /usr/lib/rustlib/src/rust/library/rtstartup/$o.rs
    done'
  touch "$dir/.windows-done"
fi

if ! [ -f "$dir/.wine-done" ]; then
  say "making the wine prefix"
  inside 'wineboot -i >/tmp/wineboot.log 2>&1 || { tail -20 /tmp/wineboot.log; exit 1; }
    wineserver -w'
  touch "$dir/.wine-done"
fi
echo "$dir"
