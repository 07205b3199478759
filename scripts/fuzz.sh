#!/usr/bin/env bash
# Builds the diagram loader's libFuzzer target (preset `fuzz`: clang,
# AddressSanitizer + UndefinedBehaviorSanitizer) and runs it for
# ROTERR_FUZZ_SECONDS (default 60) seconds, seeded with every diagram file in
# diagrams/ (and with what earlier runs found, in build/fuzz/corpus).
# Exits non-zero on a finding; the input that caused it is written to
# build/fuzz/findings/ and libFuzzer's report to build/fuzz/fuzz.log.
# ROTERR_FUZZ_BUILD_JOBS limits the build's parallel jobs (default: all cores).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

seconds="${ROTERR_FUZZ_SECONDS:-60}"
jobs="${ROTERR_FUZZ_BUILD_JOBS:-$(nproc)}"

configure_log=$(mktemp)
cmake --preset fuzz > "$configure_log" 2>&1 || { cat "$configure_log"; rm -f "$configure_log"; exit 1; }
rm -f "$configure_log"
cmake --build --preset fuzz --target loader_fuzz -j "$jobs"

corpus=build/fuzz/corpus
findings=build/fuzz/findings
mkdir -p "$corpus" "$findings"
find diagrams -name '*.json' -exec cp {} "$corpus"/ \;

echo "fuzz: running loader_fuzz for ${seconds} s (ASan + UBSan), seeds: $(ls "$corpus" | wc -l) files"
status=0
build/fuzz/tests/fuzz/loader_fuzz "$corpus" \
  -dict=tests/fuzz/loader.dict -max_total_time="$seconds" -timeout=10 \
  -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1 \
  -artifact_prefix="$findings/" > build/fuzz/fuzz.log 2>&1 || status=$?

# libFuzzer's last lines: a crash report, or the run's statistics.
grep -E "^(==[0-9]+==|SUMMARY|stat::number_of_executed_units|stat::peak_rss_mb|Done)" \
  build/fuzz/fuzz.log || true
executions=$(sed -n 's/^stat::number_of_executed_units: *//p' build/fuzz/fuzz.log | tail -1)
if [ "$status" -ne 0 ]; then
  tail -n 60 build/fuzz/fuzz.log
  echo "fuzz: loader_fuzz FOUND A PROBLEM (exit $status); input in $findings/, log in build/fuzz/fuzz.log"
  exit "$status"
fi
echo "fuzz: loader_fuzz ran ${executions:-?} inputs in ${seconds} s without findings"
