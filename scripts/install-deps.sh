#!/usr/bin/env bash
# Installs, with apt-get, the Debian 12 packages grancorr needs that are not yet installed.
# Idempotent: a second run installs nothing. Usage: scripts/install-deps.sh [--with-tests]
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libhdf5-dev libeigen3-dev libfftw3-dev libgsl-dev catch2 libcli11-dev libfmt-dev
  nlohmann-json3-dev libtomlplusplus-dev libcairo2-dev
  libplplot-dev plplot-driver-cairo
  libopenmpi-dev openmpi-bin
  zlib1g-dev
  python3   # scripts/reproduce.sh writes its tables and page with it (standard library only)
  hdf5-tools  # h5dump: reproduce's tables read the contact fabric with it; the tests check other readers
)
# Tools the tests use to check that other readers open our files.
test_packages=(python3-h5py clang-format clang-tidy)

want=("${packages[@]}")
if [[ "${1:-}" == "--with-tests" ]]; then
  want+=("${test_packages[@]}")
fi

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#want[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  sudo_cmd=(sudo)
fi
echo "install-deps: installing ${missing[*]}"
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
