#!/usr/bin/python3
"""`roterr linearize`: docs/analysis.md's commands as they stand, the
outputs, and every bad input named with exit 2 and no file written.

Usage: linearize_cli_test.py ROTERR SOURCE_DIR WORK_DIR
"""
import csv
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))
from checks import check, finish  # noqa: E402  (tests/checks.py)

roterr, source, work = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)
(work / "diagrams").symlink_to(source / "diagrams")
env = dict(os.environ, PATH=str(pathlib.Path(roterr).parent) + os.pathsep + os.environ["PATH"])
EXP1 = "diagrams/paper/exp1_direction_change.json"


def run(*args):
    return subprocess.run([roterr, "linearize", *args], cwd=work, env=env,
                          capture_output=True, text=True, timeout=120)


# The doc's commands, from a folder with the repository's diagrams.
doc = (source / "docs/analysis.md").read_text()
commands = []
for body in re.findall(r"^```sh\n(.*?)^```", doc, re.S | re.M):
    commands += [l for l in body.replace("\\\n", " ").splitlines() if l.strip()]
check(len(commands) >= 4, f"docs/analysis.md shows at least 4 commands, found {len(commands)}")
for c in commands:
    r = subprocess.run(c, shell=True, cwd=work, env=env, capture_output=True, text=True,
                       timeout=120)
    check(r.returncode == 0, f"doc command exits 0: {c}", r.stderr)
check((work / "poles.csv").exists(), "the doc's --out poles.csv is written")

# The sampled loop at hover.
r = run(EXP1, "--about", "hover")
check(r.returncode == 0, "hover exits 0", r.stderr)
check("16 states" in r.stdout and "4 more at z = 0" in r.stdout,
      "the sampled loop has 16 states, 4 of them the holds", r.stdout)
check("-2.003 ± 1.415j" in r.stdout, "the altitude pair is shown once with ±", r.stdout)

# JSON and CSV.
r = run(EXP1, "--about", "hover", "--holds", "passthrough", "--metrics", "A,F",
        "--outputs", "plant.position_W", "--out", "m.json")
check(r.returncode == 0, "--out m.json exits 0", r.stderr)
j = json.loads((work / "m.json").read_text())
check([m["label"] for m in j["models"]] == ["A", "F"], "one model per metric, in order")
m = j["models"][0]
check(len(m["A"]) == 12 and len(m["A"][0]) == 12 and len(m["C"]) == 3,
      "A is 12 x 12 and C has the output's 3 rows")
check(j["machine"] and j["git_revision"], "the JSON names the machine and the commit")
check(m["error_estimate"] < 1e-6, f"the error estimate is small ({m['error_estimate']})")
r = run(EXP1, "--about", "hover", "--out", "p.csv")
rows = list(csv.DictReader(open(work / "p.csv")))
check(len(rows) == 16 and sum(r["overwritten"] == "true" for r in rows) == 4,
      "the CSV has every eigenvalue, the holds marked")

# Bad inputs: exit 2, the culprit named, nothing written.
bad = [
    ([EXP1], "plant.w_W.x", "no equilibrium at t = 0 names the largest rate"),
    ([EXP1], "--about hover", "and suggests --about hover"),
    ([EXP1, "--about", "level"], "'level'", "--about another name"),
    ([EXP1, "--at", "1", "--about", "hover"], "give one", "--at with --about"),
    ([EXP1, "--at", "-1"], "--at -1", "a negative time"),
    ([EXP1, "--at", "nan"], "--at nan", "a time that is not a number"),
    ([EXP1, "--at", "1e9"], "beyond the run's duration", "a time past the run's end"),
    ([EXP1, "--holds", "wires"], "'wires'", "--holds another mode"),
    ([EXP1, "--about", "hover", "--metrics", "Q"], "Q", "an unknown metric"),
    ([EXP1, "--about", "hover", "--metrics", "A,A"], "listed twice", "a metric twice"),
    ([EXP1, "--about", "hover", "--variant", "nolabel"], "LABEL", "a variant without a label"),
    ([EXP1, "--about", "hover", "--variant", "x:"], "no block.key=value", "an empty variant"),
    ([EXP1, "--about", "hover", "--variant", "x: attitude_controller.kR_per_s2=[1]"],
     "kR_per_s2", "a variant's bad value names the field"),
    ([EXP1, "--about", "hover", "--outputs", "plant.nope"], "nope", "an unknown output port"),
    ([EXP1, "--about", "hover", "--outputs", "ghost.y"], "ghost", "an unknown block"),
    ([EXP1, "--about", "hover", "--out", "bad.txt"], ".json or .csv", "--out of another kind"),
    (["diagrams/examples/mass_spring_damper.json", "--about", "hover"], "quadrotor plant",
     "hover without a plant"),
    (["missing.json"], "missing.json", "a missing file"),
    ([EXP1, "--set", "attitude_controller.kR_per_s2=[1,2]", "--about", "hover"], "kR_per_s2",
     "a bad --set"),
]
for args, needle, what in bad:
    before = set(p.name for p in work.iterdir())
    r = run(*args)
    check(r.returncode == 2, f"{what}: exit 2 (got {r.returncode})", r.stderr)
    check(needle in r.stderr, f"{what}: the message names {needle!r}", r.stderr)
    check("Traceback" not in r.stderr and "terminate" not in r.stderr, f"{what}: no crash")
    check(set(p.name for p in work.iterdir()) == before, f"{what}: no file written")

# The mass-spring-damper file is linear: its poles are its closed form.
r = run("diagrams/examples/mass_spring_damper.json", "--taylor")
check(r.returncode == 0, "the mass-spring-damper linearizes", r.stderr)
# s^2 + c/m s + k/m = s^2 + 0.4 s + 4: -0.2 +- 1.99j
check("-0.2 ± 1.99j" in r.stdout, "its poles are the roots of s^2 + 0.4 s + 4", r.stdout)
finish()
