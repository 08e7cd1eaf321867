#!/usr/bin/env bash
# Installs the Debian packages liedyn builds with, if any is missing.
# Idempotent, and silent when everything is already there.
set -euo pipefail

packages=(cmake ninja-build g++ clang make libeigen3-dev libceres-dev libgtest-dev libgmock-dev libbenchmark-dev
          libboost-dev nlohmann-json3-dev libcli11-dev libtbb-dev
          python3 python3-dev python3-numpy python3-matplotlib python3-pytest pybind11-dev
          python3-dask python3-distributed)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
