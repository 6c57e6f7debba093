# The parts the folder scripts share, sourced by scripts/debian11.sh,
# debian13.sh and debian13-arm64.sh (which define say()).
#
# base_folder DIR LOG ARGS... makes DIR with `debootstrap
# ARGS... DIR MIRROR` unless DIR/.base-done says it was made with the same
# ARGS. MIRROR is this machine's own Debian mirror (label "Debian", not the
# security archive), as apt resolved it. The folder is made as DIR.partial
# and renamed when done; /proc or /sys that a failed debootstrap left mounted
# in it are unmounted first, so the next try can remove it. The output goes
# to LOG beside DIR.

unmount_in() {
  local m
  for m in "$1/proc" "$1/sys"; do
    if mountpoint -q "$m" 2>/dev/null; then umount "$m"; fi
  done
}

base_folder() {
  local dir=$1 log
  log=$(dirname "$1")/$2
  shift 2
  local base="debootstrap $*"
  [ "$(cat "$dir/.base-done" 2>/dev/null)" = "$base" ] && return 0
  local mirror
  mirror=$(apt-get indextargets --format '$(REPO_URI) $(LABEL)' |
    awk '$2 == "Debian" { print $1; exit }')
  [ -n "$mirror" ] || { say "no Debian mirror in this machine's apt sources"; return 1; }
  say "$base from $mirror"
  unmount_in "$dir.partial"
  rm -rf "$dir.partial"
  mkdir -p "$(dirname "$dir")"
  if ! debootstrap "$@" "$dir.partial" "$mirror" >"$log" 2>&1; then
    unmount_in "$dir.partial"
    say "debootstrap failed; see $log"
    return 1
  fi
  unmount_in "$dir.partial"
  rm -rf "$dir"
  mv "$dir.partial" "$dir"
  echo "$base" >"$dir/.base-done"
}

# fmpy_venv DIR REQS: DIR/opt/venv with the pinned wheels of REQS (binary
# wheels only, no dependencies beyond the list), unless REQS is installed
# already. pip inside the folder reaches PyPI as pip does here: the same name
# servers and certificate bundle, and pip's index and proxy settings if any.
fmpy_venv() {
  local dir=$1 reqs=$2
  cmp -s "$reqs" "$dir/opt/requirements.installed" && return 0
  say "installing $reqs into $dir/opt/venv"
  cp /etc/resolv.conf "$dir/etc/resolv.conf"
  cp "${PIP_CERT:-/etc/ssl/certs/ca-certificates.crt}" "$dir/opt/host-ca.crt"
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
}
