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
base="debootstrap --variant=minbase --include=python3-venv bullseye"
if ! [ "$(cat "$dir/.base-done" 2>/dev/null)" = "$base" ]; then
  # The mirror of this machine's own Debian sources (label "Debian", not the
  # security archive), as apt resolved it.
  mirror=$(apt-get indextargets --format '$(REPO_URI) $(LABEL)' |
    awk '$2 == "Debian" { print $1; exit }')
  [ -n "$mirror" ] || { say "no Debian mirror in this machine's apt sources"; exit 1; }
  say "$base from $mirror (a few minutes)"
  rm -rf "$dir.partial"
  mkdir -p "$(dirname "$dir")"
  $base "$dir.partial" "$mirror" \
    >"$(dirname "$dir")/debootstrap.log" 2>&1 ||
    { say "debootstrap failed; see $(dirname "$dir")/debootstrap.log"; exit 1; }
  rm -rf "$dir"
  mv "$dir.partial" "$dir"
  echo "$base" >"$dir/.base-done"
fi

if ! cmp -s "$reqs" "$dir/opt/requirements.installed"; then
  say "installing $reqs into $dir/opt/venv"
  # pip inside the folder reaches PyPI as pip does here: the same name
  # servers and certificate bundle, and pip's index/proxy settings if any.
  cp /etc/resolv.conf "$dir/etc/resolv.conf"
  cert=${PIP_CERT:-/etc/ssl/certs/ca-certificates.crt}
  cp "$cert" "$dir/opt/host-ca.crt"
  cp "$reqs" "$dir/opt/requirements.txt"
  rm -rf "$dir/opt/venv"
  env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 \
    ${PIP_INDEX_URL:+PIP_INDEX_URL=$PIP_INDEX_URL} \
    ${PIP_EXTRA_INDEX_URL:+PIP_EXTRA_INDEX_URL=$PIP_EXTRA_INDEX_URL} \
    ${https_proxy:+https_proxy=$https_proxy} ${HTTPS_PROXY:+HTTPS_PROXY=$HTTPS_PROXY} \
    chroot "$dir" /bin/sh -ec '
      python3 -m venv /opt/venv
      /opt/venv/bin/pip install --quiet --disable-pip-version-check --no-cache-dir \
        --cert /opt/host-ca.crt --only-binary=:all: --no-deps -r /opt/requirements.txt
      /opt/venv/bin/python -c "import fmpy, numpy"'
  cp "$reqs" "$dir/opt/requirements.installed"
fi
echo "$dir"
