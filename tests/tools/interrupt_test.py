#!/usr/bin/python3
"""Ctrl-C while `roterr reproduce` writes its folder: the program dies of
SIGINT, removes its half-written temporary files, and leaves the folder
marked INCOMPLETE without run.json; a second run into the same folder
completes and clears the mark, and removes temporary files that a killed
run (SIGKILL, which no program can catch) left behind.

Usage: interrupt_test.py ROTERR_EXE WORK_DIR
"""
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))
from checks import check, finish  # noqa: E402  (tests/checks.py)

roterr, work = sys.argv[1], pathlib.Path(sys.argv[2])


def temporaries(out):
    return [p for p in out.rglob("*") if ".tmp." in p.name]


shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)
out = work / "out"
cmd = [roterr, "reproduce", "--plant", "rigid_body", "--jobs", "2", "--out", str(out)]

# Interrupt while a temporary file exists (the 28 run CSVs are written in
# parallel for most of a second); the window can be missed, so try again.
caught = False
for attempt in range(5):
    shutil.rmtree(out, ignore_errors=True)
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while proc.poll() is None and time.monotonic() < deadline:
        if out.exists() and temporaries(out):
            caught = True
            break
        time.sleep(0.001)
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    code = proc.wait(timeout=120)
    if caught and code == 0:
        # The temporary file seen was the last one (run.json's) and the run
        # finished before the signal came: the window was missed, try again.
        caught = False
        continue
    if caught:
        break
check(caught, "a temporary file was seen while the run wrote its folder")
check(code == -signal.SIGINT, f"the interrupted run died of SIGINT (returncode {code})")
check(not temporaries(out), f"no temporary file is left: {temporaries(out)}")
check((out / "INCOMPLETE").exists(), "the folder is marked INCOMPLETE")
check(not (out / "run.json").exists(), "the interrupted folder has no run.json")

# A killed run's leftover, then a complete run into the same folder.
leftover = out / "runs" / "exp1_direction_change_A.csv.tmp.99999"
leftover.parent.mkdir(parents=True, exist_ok=True)
leftover.write_text("time,x\n0,")
done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
check(done.returncode == 0, f"the second run completes: {done.stderr[-500:]}")
check((out / "run.json").exists(), "the completed folder has run.json")
check(not (out / "INCOMPLETE").exists(), "the completed folder is not marked INCOMPLETE")
check(not temporaries(out), f"the killed run's leftover is gone: {temporaries(out)}")

finish()
