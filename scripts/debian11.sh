#!/usr/bin/env bash
# Builds, once, a Debian 11 "bullseye" root folder (glibc 2.31) with that
# system's own python3 and fmpy in a venv, where tests/test_old_glibc.py loads
# the shipped FMUs through chroot. Prints the folder's path on success.
#
#   folder   $HYDRAULIC_SERVO_DEBIAN11, default /var/cache/hydraulic-servo/debian11
#            (outside the checkout, so a fresh clone on the same machine reuses it)
#   base     debootstrap --variant=minbase bullseye, with python3-venv, from the
#            Debian mirror this machine's apt already uses (read from its config)
#   Python   /opt/venv: the pinned wheels of tests/debian11/requirements.txt
#
# Idempotent: a finished folder is reused; a changed requirements file only
# rebuilds the venv. Needs root (debootstrap, chroot) and the Debian package
# `debootstrap` (scripts/setup.sh installs it). A few minutes the first time.
set -euo pipefail
cd "$(dirname "$0")/.."

dir=${HYDRAULIC_SERVO_DEBIAN11:-/var/cache/hydraulic-servo/debian11}
reqs=tests/debian11/requirements.txt
say() { echo "debian11.sh: $*" >&2; }

[ "$(id -u)" = 0 ] || { say "needs root (debootstrap, chroot)"; exit 1; }
command -v debootstrap >/dev/null || { say "debootstrap is missing (apt-get install debootstrap)"; exit 1; }

# What the base is made of: a folder made otherwise is made anew.
. scripts/debootstrap-once.sh
base_folder "$dir" debootstrap.log --variant=minbase --include=python3-venv bullseye

fmpy_venv "$dir" "$reqs"
echo "$dir"
