#!/usr/bin/env bash
# The main job: installs missing Debian packages, builds the `roterr` tool
# and runs it. Until the paper's experiments land this runs the example
# simulation (a mass-spring-damper built from primitive blocks) into
# out/example/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target roterr
out=out/example
build/release/tools/roterr example --out "$out"
echo "Output: $(pwd)/$out/mass_spring_damper.csv (the log) and $(pwd)/$out/mass_spring_damper.dot (the diagram)"
