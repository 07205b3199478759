#!/usr/bin/env bash
# Builds roterr and runs its tests: installs missing Debian packages,
# configures the `release` preset (Ninja, optimized), builds, runs ctest.
# This is the README's test command; .ci/run calls exactly this.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

scripts/install-deps.sh
cmake --preset release
cmake --build --preset release

# Contexts of one diagram in parallel threads, under ThreadSanitizer: only
# the two threaded test programs are built in this configuration.
cmake --preset tsan
cmake --build --preset tsan
ctest --preset tsan

# The diagram loader's fuzz target, 60 s under ASan + UBSan, when clang is
# there (install-deps.sh installs it with its runtime as optional extras).
# It runs before ctest so the test summary is the last thing printed.
if command -v clang++ > /dev/null 2>&1; then
  scripts/fuzz.sh
else
  echo "test.sh: clang++ not found, skipping scripts/fuzz.sh"
fi

ctest --preset release -j "$(nproc)"
