#!/usr/bin/env bash
# Installs LAMMPS from Debian's packages when /usr/bin/lmp is missing (Debian 12: package lammps,
# "29 Sep 2021 - Update 2", GRANULAR package included). Prints the binary's path.
set -euo pipefail
if [ ! -x /usr/bin/lmp ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  echo "installing lammps (apt-get update first)" >&2
  $SUDO apt-get update >&2
  apt-cache policy lammps >&2
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends lammps >&2
fi
echo /usr/bin/lmp
