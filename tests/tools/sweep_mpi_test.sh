#!/usr/bin/env bash
# A small sweep on 2 MPI ranks (mpirun, oversubscribed so that it runs on
# any machine, as root too) must write the threaded run's sweep.csv byte
# for byte. Arguments: the roterr program, a sweep file, a work folder.
set -euo pipefail
roterr=$1 sweep=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
args=(sweep "$sweep" --set simulation.duration_s=2 --limit 300 --no-plot --worst 0
      --progress never)
"$roterr" "${args[@]}" --jobs 2 --out "$work/threads"
mpirun --oversubscribe --allow-run-as-root -np 2 "$roterr" "${args[@]}" --jobs 1 \
  --out "$work/mpi"
cmp "$work/threads/sweep.csv" "$work/mpi/sweep.csv"
grep -q '"processes": 2' "$work/mpi/sweep.json"
echo "sweep_mpi: 2 ranks wrote the threaded run's sweep.csv ($(wc -l < "$work/mpi/sweep.csv") lines)"

# An error on one rank ends every rank with its message and exit 2, at once
# (before: a bad --out hung forever, rank 0 sleeping and rank 1 spinning).
touch "$work/a_file"
set +e
timeout 120 mpirun --oversubscribe --allow-run-as-root -np 2 "$roterr" "${args[@]}" --jobs 1 \
  --out "$work/a_file" > "$work/bad_out.txt" 2>&1
code=$?
set -e
if [ "$code" -ne 2 ] || ! grep -q "cannot create output folder '$work/a_file'" "$work/bad_out.txt"; then
  echo "sweep_mpi: a bad --out under mpirun gave exit $code:" >&2
  cat "$work/bad_out.txt" >&2
  exit 1
fi
echo "sweep_mpi: a bad --out on 2 ranks exits 2 naming it"

# A signal stops every rank after its current runs: rank 0 says what was
# kept and --resume under mpirun finishes the sweep with the threaded run's
# bytes. The sweep is long enough (20,000 short runs; ROTERR_MPI_LONG_RUNS,
# fewer in the slower sanitizer builds) to be caught midway.
long_runs=${ROTERR_MPI_LONG_RUNS:-20000}
long=(sweep "$sweep" --set simulation.duration_s=2 --limit "$long_runs" --no-plot --worst 0
      --progress never)
"$roterr" "${long[@]}" --jobs 2 --out "$work/long_threads"

# The pid of rank $1 of the mpirun whose pid is $2.
rank_pid() {
  local p
  for p in $(pgrep -P "$2" -x roterr); do
    if tr '\0' '\n' < "/proc/$p/environ" | grep -qx "OMPI_COMM_WORLD_RANK=$1"; then
      echo "$p"
      return
    fi
  done
}

# Starts the long sweep into $1 in the background, waits until it has 500
# rows, then sends signal $2 to $3 (rank0, rank1 or mpirun).
interrupt() {
  local out=$1 sig=$2 whom=$3
  mpirun --oversubscribe --allow-run-as-root -np 2 "$roterr" "${long[@]}" --jobs 1 \
    --out "$out" > "$out.log" 2>&1 &
  local launcher=$!
  for _ in $(seq 600); do
    [ -f "$out/sweep.partial.csv" ] && [ "$(wc -l < "$out/sweep.partial.csv")" -gt 500 ] && break
    sleep 0.1
  done
  local target=$launcher
  case $whom in
    rank0) target=$(rank_pid 0 "$launcher") ;;
    rank1) target=$(rank_pid 1 "$launcher") ;;
  esac
  if [ -z "$target" ] || [ -f "$out/sweep.json" ]; then
    echo "sweep_mpi: the sweep into $out finished before the signal could be sent" >&2
    exit 1
  fi
  kill "-$sig" "$target"
  set +e
  wait "$launcher"
  code=$?
  set -e
}

check_stopped() {
  local out=$1 want=$2 what=$3
  if [ "$code" -ne "$want" ] || ! grep -q "interrupted.*runs done, kept in $out/sweep.partial.csv" "$out.log" ||
     [ -f "$out/sweep.json" ]; then
    echo "sweep_mpi: $what gave exit $code (want $want and rank 0's message):" >&2
    cat "$out.log" >&2
    exit 1
  fi
  echo "sweep_mpi: $what: exit $code, $(($(wc -l < "$out/sweep.partial.csv") - 1)) rows kept"
}

interrupt "$work/term1" TERM rank1
check_stopped "$work/term1" 130 "SIGTERM to rank 1"
grep -q "rank 1 had a signal" "$work/term1.log"
interrupt "$work/term0" TERM rank0
check_stopped "$work/term0" 130 "SIGTERM to rank 0"
# Ctrl-C reaches mpirun alone (each rank has its own process group): it
# sends SIGTERM to the ranks and exits 1 itself, whatever they return.
interrupt "$work/int" INT mpirun
check_stopped "$work/int" 1 "SIGINT to mpirun"

mpirun --oversubscribe --allow-run-as-root -np 2 "$roterr" "${long[@]}" --jobs 1 \
  --out "$work/term1" --resume > "$work/resume.log" 2>&1
grep -q "resuming: .* of $long_runs runs done" "$work/resume.log"
cmp "$work/long_threads/sweep.csv" "$work/term1/sweep.csv"
echo "sweep_mpi: --resume under mpirun finished the interrupted sweep with the threaded run's bytes"
