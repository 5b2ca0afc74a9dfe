#!/usr/bin/env bash
# Installs the Debian 12 packages sievedem builds and plots with, when any is missing.
set -euo pipefail
packages=(cmake g++ make pkg-config ccache
  libsundials-dev libeigen3-dev libgsl-dev libhdf5-dev
  libgtest-dev libgmock-dev libbenchmark-dev libtoml11-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  openmpi-bin libopenmpi-dev
  python3 python3-numpy python3-scipy python3-matplotlib python3-h5py python3-pytest)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
