#!/usr/bin/env bash
# Installs everything gouge needs to build, test and plot on Debian 12, non-interactively.
# Idempotent: running it again installs nothing new. Needs root (or sudo).
# Never installs ParaView here: Debian's paraview package removes libvtk9-dev. The ParaView test builds
# a Debian 12 root of its own with debootstrap (scripts/paraview/debian_root.sh) and runs ParaView there.
# clang-14 with libFuzzer (libclang-rt-14-dev) and its OpenMP (libomp-14-dev) build the fuzzers of
# tests/fuzz/; without them the build skips the fuzzers.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
packages=(
  build-essential cmake pkg-config git python3 ca-certificates
  libeigen3-dev petsc-dev libhdf5-dev hdf5-tools libvtk9-dev
  libgtest-dev googletest libcli11-dev libtoml11-dev nlohmann-json3-dev
  openmpi-bin libopenmpi-dev
  python3-numpy python3-matplotlib python3-h5py
  python3-sphinx python3-sphinx-rtd-theme python3-myst-parser libjs-mathjax
  xvfb xauth
  debootstrap iproute2
  clang-14 libclang-rt-14-dev libomp-14-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
