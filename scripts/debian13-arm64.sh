#!/usr/bin/env bash
# Builds, once, an arm64 Debian 13 "trixie" root folder with its own python3
# and fmpy in a venv, where tests/test_platforms.py runs the aarch64 FMUs
# through fmpy, every arm64 program in it emulated by qemu-user. Prints the
# folder's path on success.
#
#   folder   $HYDRAULIC_SERVO_DEBIAN13_ARM64, default
#            /var/cache/hydraulic-servo/debian13-arm64
#   qemu     the static qemu-aarch64 of the Debian 13 folder
#            (scripts/debian13.sh), registered with the kernel's binfmt_misc
#            as hydraulic-servo-aarch64, with the F flag (the kernel keeps the
#            interpreter open, so it serves inside chroots too); registered
#            anew after a reboot
#   base     debootstrap --arch=arm64 --variant=minbase --include=python3-venv
#            trixie, its second stage emulated
#   Python   /opt/venv: the pinned wheels of tests/aarch64/requirements.txt
#
# Idempotent. Needs root. Several minutes the first time (emulated dpkg).
set -euo pipefail
cd "$(dirname "$0")/.."

dir=${HYDRAULIC_SERVO_DEBIAN13_ARM64:-/var/cache/hydraulic-servo/debian13-arm64}
reqs=tests/aarch64/requirements.txt
say() { echo "debian13-arm64.sh: $*" >&2; }
[ "$(id -u)" = 0 ] || { say "needs root (binfmt_misc, debootstrap, chroot)"; exit 1; }

d13=$(bash scripts/debian13.sh)
qemu=$d13/usr/bin/qemu-aarch64
binfmt=/proc/sys/fs/binfmt_misc
if ! [ -e "$binfmt/register" ]; then
  mount -t binfmt_misc binfmt_misc "$binfmt" || { say "cannot mount binfmt_misc"; exit 1; }
fi
if ! [ -e "$binfmt/hydraulic-servo-aarch64" ]; then
  say "registering $qemu for aarch64 ELF programs (binfmt_misc)"
  magic='\x7fELF\x02\x01\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x02\x00\xb7\x00'
  mask='\xff\xff\xff\xff\xff\xff\xff\x00\xff\xff\xff\xff\xff\xff\xff\xff\xfe\xff\xff\xff'
  echo ":hydraulic-servo-aarch64:M::$magic:$mask:$qemu:F" >"$binfmt/register"
fi

. scripts/debootstrap-once.sh
base_folder "$dir" debootstrap13-arm64.log --arch=arm64 --variant=minbase --include=python3-venv trixie

fmpy_venv "$dir" "$reqs"
echo "$dir"
