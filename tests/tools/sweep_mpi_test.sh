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
