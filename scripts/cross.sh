#!/usr/bin/env bash
# Builds the FMUs' binaries for the other platforms, in the Debian 13 folder
# of scripts/debian13.sh, with its rustc 1.85.1 (the host's binaries are
# build-fmu.sh's own):
#   aarch64-unknown-linux-gnu  Debian's prebuilt arm64 std, linked by zig
#                              (cargo-zigbuild, the host's pins) against glibc
#                              2.17 symbol versions, as the x86-64 binaries are
#   x86_64-pc-windows-gnu      the std built from Debian's rust-src
#                              (-Zbuild-std, which needs RUSTC_BOOTSTRAP=1 on a
#                              stable compiler), linked by mingw-w64's gcc; the
#                              C runtime is msvcrt.dll, part of Windows, and
#                              libgcc is linked statically
# For each: every model's cdylib and cosim-loop, the native master the
# platform tests run under qemu-user and wine, copied to
# target/<triple>/release/, with fmu-build.txt saying what built them (the
# packager puts it in each FMU). Root only. Usage: scripts/cross.sh [TRIPLE...]
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
say() { echo "cross.sh: $*" >&2; }

triples=("$@")
((${#triples[@]})) || triples=(aarch64-unknown-linux-gnu x86_64-pc-windows-gnu)
dir=$(bash scripts/debian13.sh)
# One checkout at a time uses the folder's /build/src (another waits here).
exec 9>"$dir/.build.lock"
flock 9

# zig and cargo-zigbuild, as the host pins them (requirements.txt, setup.sh).
zig=$(.venv/bin/python -c 'import ziglang, os; print(os.path.dirname(ziglang.__file__))')
if ! cmp -s "$zig/../ziglang-"*.dist-info/RECORD "$dir/opt/ziglang.RECORD"; then
  say "copying zig from .venv into the folder"
  rm -rf "$dir/opt/ziglang"
  cp -a "$zig" "$dir/opt/ziglang"
  ln -sf /opt/ziglang/zig "$dir/usr/local/bin/zig"
  cp "$zig/../ziglang-"*.dist-info/RECORD "$dir/opt/ziglang.RECORD"
fi
cmp -s "$(command -v cargo-zigbuild)" "$dir/usr/local/bin/cargo-zigbuild" ||
  cp "$(command -v cargo-zigbuild)" "$dir/usr/local/bin/cargo-zigbuild"

packages=$(target/release/fmu-pack list | awk '{ printf " -p %s", $1 }')
bash scripts/debian13.sh sync
for triple in "${triples[@]}"; do
  case $triple in
    aarch64-unknown-linux-gnu)
      build="cargo-zigbuild build --target $triple.2.17"
      linker="zig $("$dir/opt/ziglang/zig" version) cc, glibc 2.17 symbol versions"
      ext=.so pre=lib exe= ;;
    x86_64-pc-windows-gnu)
      # --no-insert-timestamp: the PE header's link time would make every
      # build's DLL differ (reproducible builds).
      build="env RUSTC_BOOTSTRAP=1 CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc"
      build+=" CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS=-Clink-arg=-Wl,--no-insert-timestamp"
      build+=" cargo build -Zbuild-std=std,panic_unwind --target $triple"
      linker="x86_64-w64-mingw32-gcc (mingw-w64), C runtime msvcrt.dll, libgcc static"
      ext=.dll pre= exe=.exe ;;
    *) say "unknown target $triple"; exit 2 ;;
  esac
  say "building$packages and cosim-loop for $triple"
  bash scripts/debian13.sh run "cd src
    export CARGO_TARGET_DIR=/build/target-cross
    $build --release --locked --quiet$packages
    $build --release --locked --quiet -p fmi-host --bin cosim-loop"
  out=target/$triple/release
  mkdir -p "$out"
  while read -r _ lib _; do
    base=${lib#lib}; base=$pre${base%.so}$ext
    cp "$dir/build/target-cross/$triple/release/$base" "$out/$base"
  done < <(target/release/fmu-pack list)
  cp "$dir/build/target-cross/$triple/release/cosim-loop$exe" "$out/cosim-loop$exe"
  rustc=$(bash scripts/debian13.sh run 'rustc -V')
  printf '%s\n' "target: $triple" "compiler: $rustc, Debian 13" "linker: $linker" >"$out/fmu-build.txt"
done
