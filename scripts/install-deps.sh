#!/usr/bin/env bash
# Installs the Debian packages roterr needs, and only those that are missing.
# Does nothing (and needs no network) when everything is already installed.
# Runs apt-get as root, or through sudo when not root.
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libsimbody-dev libspdlog-dev libgtest-dev
  nlohmann-json3-dev libcli11-dev libbenchmark-dev
  python3 python3-matplotlib python3-jsonschema graphviz
  libopenmpi-dev openmpi-bin
  pybind11-dev python3-dev python3-numpy python3-pytest
)
# clang and its sanitizer runtime build the fuzz target; scripts/test.sh
# skips fuzzing without them, everything else builds with g++.
optional=(clang libclang-rt-14-dev)

missing=()
for p in "${packages[@]}" "${optional[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
