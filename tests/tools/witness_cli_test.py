#!/usr/bin/python3
"""Witness functions through the tool: the ground block's contact time in
`roterr run` (stop and bounce), and the run measures' band times, which are
crossing times: the same at 1 ms and 5 ms steps to 1e-6 s, and off the
5 ms grid.

Usage: witness_cli_test.py ROTERR SOURCE_DIR WORK_DIR
"""
import json
import math
import pathlib
import shutil
import subprocess
import sys
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))
from checks import check, finish  # noqa: E402  (tests/checks.py)

roterr, source, work = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)


def run(out, *args):
    r = subprocess.run([roterr, "run", *args, "--out", str(work / out)], cwd=source,
                       capture_output=True, text=True, timeout=300)
    check(r.returncode == 0, f"roterr run {' '.join(args)} exits 0", r.stderr)
    return json.loads((work / out / "run.json").read_text()) if r.returncode == 0 else {}


g = 9.81
drop = "diagrams/examples/drop_on_ground.json"
j = run("stop", drop)
t1 = math.sqrt(2 * 2.0 / g)
check(abs(j.get("simulated_time_s", 0) - t1) < 1e-9,
      f"the drop stops at sqrt(2 h / g) within 1e-9 s ({j.get('simulated_time_s')} vs {t1})")
check("block 'ground'" in (j.get("stopped_by") or ""), "run.json says what stopped the run")
j = run("bounce", drop, "--set", "ground.contact=bounce")
# Bounces at 0.5^k v1 until one is below 0.05 m/s: the 7th contact.
v1 = g * t1
k = next(k for k in range(1, 40) if 0.5 ** k * v1 < 0.05)
t_end = t1 + 2 * sum(0.5 ** i for i in range(1, k)) * v1 / g
check(abs(j.get("simulated_time_s", 0) - t_end) < 1e-9,
      f"the bounces end at the closed-form time within 1e-9 s ({j.get('simulated_time_s')} vs {t_end})")
j = run("none", drop, "--set", "ground.height_m=-100")
check(j.get("stopped_by") is None and j.get("simulated_time_s") == 3,
      "a ground never reached leaves the run to its end")

# The settling times at two step sizes (control and log at 200 Hz in both,
# so only the integration step differs): crossing times, located by the
# band witnesses, where step ends would differ by up to a step.
exp1 = "diagrams/paper/exp1_direction_change.json"
common = ["--set", "metric.type=metric_A", "--set", "thrust_hold.period_s=0.005",
          "--set", "torque_hold.period_s=0.005", "--set", "log.period_s=0.005"]
fine = run("fine", exp1, *common, "--set", "simulation.step_s=0.001")["measures"]
coarse = run("coarse", exp1, *common, "--set", "simulation.step_s=0.005")["measures"]
for name in ("settling_time_s", "tilt_settling_time_s", "level_time_s", "tube_time_s"):
    a, b = fine[name], coarse[name]
    check(a is not None and b is not None and abs(a - b) < 1e-6,
          f"{name} is the same at 1 ms and 5 ms steps within 1e-6 s ({a} vs {b})")
    off_grid = abs(b / 0.005 - round(b / 0.005)) > 1e-3
    check(off_grid, f"{name} at 5 ms steps is a crossing time, not a step's end ({b})")
finish()
