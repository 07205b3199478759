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
  chromium
)
# clang and its sanitizer runtime build the fuzz target; scripts/test.sh
# skips fuzzing without them, everything else builds with g++. llvm brings
# llvm-symbolizer, which names the functions in sanitizer reports.
optional=(clang libclang-rt-14-dev llvm)

missing=()
# Node.js and npm for roterr view (Debian's, unless the machine has them).
if ! command -v npm > /dev/null 2>&1; then
  missing+=(nodejs npm)
fi
for p in "${packages[@]}" "${optional[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# roterr view's libraries (three.js, uPlot) and its browser tests'
# playwright-core, pinned by tools/viewer/package-lock.json; no browser is
# downloaded (the tests use Debian's chromium).
npm_install() {
  if [ -f tools/viewer/node_modules/.package-lock.json ] &&
     cmp -s tools/viewer/package-lock.json tools/viewer/node_modules/.package-lock.json 2>/dev/null; then
    return 0
  fi
  if [ -f tools/viewer/node_modules/three/build/three.min.js ] &&
     [ -f tools/viewer/node_modules/playwright-core/package.json ] &&
     [ -f tools/viewer/node_modules/uplot/dist/uPlot.iife.min.js ]; then
    return 0
  fi
  echo "install-deps: npm ci in tools/viewer"
  (cd tools/viewer && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --ignore-scripts)
}
cd "$(dirname "${BASH_SOURCE[0]}")/.."

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all packages present"
  npm_install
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
npm_install
