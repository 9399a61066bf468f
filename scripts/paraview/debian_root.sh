#!/usr/bin/env bash
# A throwaway Debian 12 root with Debian's ParaView (paraview, python3-paraview, xvfb), kept as a cache so
# that gouge's output can be opened in the ParaView that Debian ships without installing it on the host:
# python3-paraview conflicts with python3-vtk9, and the paraview package removes libvtk9-dev, which gouge
# builds against. Never installs anything into the host's own root.
#
#   bash scripts/paraview/debian_root.sh            # prints the root's path, creating it if missing
#   bash scripts/paraview/debian_root.sh --run CMD  # runs CMD inside the root (chroot), /proc mounted
#                                                   # for the command and unmounted after it
#   bash scripts/paraview/debian_root.sh --run-x CMD  # the same with an X server (Xvfb) for CMD
#
# The root lives in $GOUGE_PARAVIEW_ROOT (default /var/cache/gouge/paraview-bookworm). It is built in a
# sibling folder and renamed into place once complete, so an interrupted build is never used; a lock
# file serialises builders. Needs root, debootstrap (scripts/install-deps.sh) and the Debian mirror that
# the host's apt uses.
set -euo pipefail

root="${GOUGE_PARAVIEW_ROOT:-/var/cache/gouge/paraview-bookworm}"
packages=(paraview python3-paraview xvfb xauth)

# The first deb822 or one-line Debian source of the host's apt, which reaches Debian's main archive.
host_mirror() {
  local f uri
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    uri=$(awk '/^URIs:/ {print $2; exit}' "$f")
    if [ -n "$uri" ] && grep -q '^Suites:.*bookworm\b' "$f" && ! grep -q '^Suites:.*-security' "$f"; then
      echo "$uri"; return
    fi
  done
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    uri=$(awk '$1 == "deb" && $3 == "bookworm" {print $2; exit}' "$f")
    if [ -n "$uri" ]; then echo "$uri"; return; fi
  done
  echo "http://deb.debian.org/debian"
}

# Runs "$3..." chrooted into $2 with /proc mounted. The mount is made in a private mount namespace
# (unshare), so the host never sees it and it goes when the command ends, whatever way it ends; the trap
# unmounts it explicitly as well. apt's maintainer scripts and pvbatch's Python read /proc. $1 = net:
# the host's network (apt); nonet: a network namespace of its own with only a loopback, so that the
# root's X servers and their abstract sockets never meet the host's.
in_root() {
  local net="$1" dir="$2"; shift 2
  local isolate=()
  [ "$net" = nonet ] && isolate=(--net)
  GOUGE_ROOT_NONET=$([ "$net" = nonet ] && echo 1 || echo 0) \
    unshare --mount --propagation private "${isolate[@]}" /bin/bash -c '
    dir="$1"; shift
    # in a network namespace of its own: its loopback up, which pvbatch'"'"'s MPI start-up needs
    if [ "$GOUGE_ROOT_NONET" = 1 ]; then ip link set lo up; fi
    mount -t proc proc "$dir/proc"
    trap "umount \"$dir/proc\" 2>/dev/null || true" EXIT
    status=0
    chroot "$dir" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/tmp LANG=C.UTF-8 "$@" || status=$?
    exit "$status"' in_root "$dir" "$@"
}

build_root() {
  local tmp="$root.building.$$" mirror
  mirror=$(host_mirror)
  mkdir -p "$(dirname "$root")"
  rm -rf "$tmp"
  # A failed build leaves nothing half-made behind.
  trap 'rm -rf --one-file-system "$tmp"' EXIT
  echo "debian_root: debootstrap bookworm from $mirror into $tmp" >&2
  debootstrap --variant=minbase bookworm "$tmp" "$mirror" >&2
  # the host's Debian 12 suites (point releases, security), so that the root's ParaView and its libraries
  # are those an up-to-date Debian 12 has, not the release's first
  local f
  for f in /etc/apt/sources.list.d/*.sources; do
    if [ -f "$f" ] && grep -q '^Suites:.*bookworm' "$f"; then
      cp "$f" "$tmp/etc/apt/sources.list.d/"
      : > "$tmp/etc/apt/sources.list"
    fi
  done
  if [ -f /etc/apt/sources.list ] && grep -q '^deb .* bookworm' /etc/apt/sources.list; then
    grep '^deb .* bookworm' /etc/apt/sources.list > "$tmp/etc/apt/sources.list"
  fi
  in_root net "$tmp" apt-get update -qq >&2
  # unsafe-io: dpkg skips its fsyncs, which take most of the install on a busy disk; a root cut short
  # is never renamed into place, so nothing half-written is ever used
  in_root net "$tmp" /usr/bin/env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    -o Dpkg::Options::=--force-unsafe-io "${packages[@]}" >&2
  in_root net "$tmp" apt-get clean
  in_root net "$tmp" pvbatch --version >&2
  mv "$tmp" "$root"
  trap - EXIT
}

ensure_root() {
  [ -x "$root/usr/bin/pvbatch" ] && return
  [ "$(id -u)" -eq 0 ] || { echo "debian_root: building $root needs root" >&2; exit 2; }
  command -v debootstrap > /dev/null || { echo "debian_root: debootstrap missing: run scripts/install-deps.sh" >&2; exit 2; }
  mkdir -p "$(dirname "$root")"
  exec 9> "$root.lock"
  flock 9
  # what a builder killed outright left (none can be at work while the lock is held)
  rm -rf --one-file-system "$root".building.*
  [ -x "$root/usr/bin/pvbatch" ] || build_root
  flock -u 9
}

ensure_root
# Inside the root: starts Xvfb on a display it picks itself (-displayfd: it writes the number once it
# accepts clients, so there is neither a race for a display number nor a wait on a fixed delay), runs
# "$@" with DISPLAY set, stops the server. -noreset keeps the server as it is between pvbatch's
# connections (by default Xvfb resets when its last client leaves); under xvfb-run -a, which does not
# pass it, pvbatch now and then stopped at start-up with "bad X server connection".
with_x='
  x=$(mktemp -d /tmp/gouge-x.XXXXXX)
  Xvfb -displayfd 3 -screen 0 "${GOUGE_XVFB_SCREEN:-1600x1200x24}" -nolisten tcp -noreset 3> "$x/display" 2> "$x/log" &
  server=$!
  for _ in $(seq 300); do
    [ -s "$x/display" ] && break
    kill -0 "$server" 2> /dev/null || break
    sleep 0.1
  done
  if [ ! -s "$x/display" ]; then echo "debian_root: Xvfb did not start:" >&2; cat "$x/log" >&2; exit 2; fi
  status=0
  DISPLAY=":$(cat "$x/display")" "$@" || status=$?
  kill "$server"; wait "$server" 2> /dev/null
  rm -rf "$x"
  exit "$status"'

case "${1:-}" in
  --run) shift; in_root nonet "$root" "$@"; exit ;;
  --run-x) shift; in_root nonet "$root" /usr/bin/env GOUGE_XVFB_SCREEN="${GOUGE_XVFB_SCREEN:-1600x1200x24}" \
    /bin/bash -c "$with_x" with_x "$@"; exit ;;
esac
echo "$root"
