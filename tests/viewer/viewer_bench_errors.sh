#!/bin/sh
# scripts/viewer_bench.mjs refuses bad arguments before doing any work:
# exit code 2 and a message that names the argument and its value.
# Usage: viewer_bench_errors.sh NODE VIEWER_BENCH_MJS ROTERR_EXE
node=$1 bench=$2 roterr=$3
failures=0
expect() {  # expect MESSAGE ENV... -- ARGS...
  message=$1; shift
  out=$(env "$@" 2>&1); rc=$?
  case $out in
    *"$message"*) ;;
    *) echo "FAIL: expected '$message', got: $out"; failures=$((failures + 1)); return ;;
  esac
  if [ $rc -ne 2 ]; then echo "FAIL: exit $rc, not 2, for: $out"; failures=$((failures + 1)); return; fi
  echo "ok   $out"
}
expect "viewer_bench: --reps must be a positive integer, got 'x'" \
  "$node" "$bench" --roterr "$roterr" --reps x
expect "viewer_bench: --reps must be a positive integer, got '0'" \
  "$node" "$bench" --roterr "$roterr" --reps 0
expect "viewer_bench: /no/such/roterr does not exist" \
  "$node" "$bench" --roterr /no/such/roterr
expect "viewer_bench: no browser at /no/such/chromium" \
  ROTERR_CHROMIUM=/no/such/chromium "$node" "$bench" --roterr "$roterr"
exit $failures
