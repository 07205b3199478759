#!/usr/bin/env bash
# Builds roterr and runs its tests: installs missing Debian packages,
# configures the `release` preset (Ninja, optimized), builds, runs ctest.
# This is the README's test command; .ci/run calls exactly this.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

scripts/install-deps.sh
cmake --preset release
cmake --build --preset release
ctest --preset release -j "$(nproc)"
