#!/usr/bin/env bash
# Installs the Debian packages wetcd builds with, if any is missing (run as root, or with sudo).
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config git
          petsc-dev libopenmpi-dev openmpi-bin libcgal-dev libgmp-dev libmpfr-dev libhdf5-openmpi-dev libmetis-dev
          libeigen3-dev libyaml-cpp-dev libgtest-dev python3-venv
          clang-14 libfuzzer-14-dev
          slurm-wlm munge)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${missing[@]}"
fi
