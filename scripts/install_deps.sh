#!/usr/bin/env bash
# Installs the Debian packages wetcd builds with, if any is missing (run as root, or with sudo).
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config git
          petsc-dev libopenmpi-dev openmpi-bin libcgal-dev libgmp-dev libmpfr-dev libhdf5-openmpi-dev libmetis-dev
          libeigen3-dev libyaml-cpp-dev libgtest-dev python3-venv
          clang-14 libfuzzer-14-dev
          slurm-wlm munge)
# ParaView for tests/scenes/test_paraview.py, without its recommends (documentation, examples):
# 116 MB of archives instead of several hundred.
lean_packages=(paraview python3-paraview xvfb xauth)
sudo_cmd=""
[ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
updated=""
install_missing() {  # install_missing [apt-get options...] -- packages...
  local options=() missing=()
  while [ "$1" != "--" ]; do options+=("$1"); shift; done
  shift
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "installing: ${missing[*]}"
  [ -n "$updated" ] || { $sudo_cmd apt-get update -qq; updated=yes; }
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${options[@]}" "${missing[@]}"
}
install_missing -- "${packages[@]}"
install_missing --no-install-recommends -- "${lean_packages[@]}"
