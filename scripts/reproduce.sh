#!/usr/bin/env bash
# The main job: installs missing Debian packages, builds the `roterr` tool,
# and reproduces the paper's three experiments for every metric into
# out/paper/ (per-run CSVs, summary.csv/.md, run.json, figures/).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target roterr
out=out/paper
start_ms=$(($(date +%s%N) / 1000000))
build/release/tools/roterr reproduce --out "$out"
elapsed_ms=$(($(date +%s%N) / 1000000 - start_ms))
printf '\nreproduce took %d.%03d s (after the build)\n' $((elapsed_ms / 1000)) $((elapsed_ms % 1000))
echo "Summary: $(pwd)/$out/summary.md"
echo "Figures: $(pwd)/$out/figures/ (fig2_direction_change, fig3_yaw_step, fig4_diagonal, eR_*; .png and .svg)"
