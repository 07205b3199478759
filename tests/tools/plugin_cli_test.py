#!/usr/bin/env python3
"""`roterr --plugin` end to end (docs/plugins.md): the docs' example plugin
in blocks, validate, graph, run, reproduce --metrics and sweep (threads,
shards and their merge, MPI ranks when built with MPI), what run.json and
sweep.json record of it, and every way a plugin or its path can be wrong
(exit 2, a message naming the file).

usage: plugin_cli_test.py ROTERR PLUGIN_DIR BAD_PLUGIN_DIR SOURCE_DIR WORK_DIR HAVE_MPI
"""
import csv
import json
import os
import shutil
import subprocess
import sys

roterr, plugin_dir, bad_dir, source, work, have_mpi = sys.argv[1:7]
plugin = os.path.join(plugin_dir, "soft_yaw.so")
paper = os.path.join(source, "diagrams", "paper")
sweep_file = os.path.join(source, "tests", "plugins", "soft_yaw_sweep.json")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def run(args, env=None, code=0, cmd=None):
    full = (cmd or [roterr]) + args
    e = dict(os.environ)
    e.pop("ROTERR_PLUGIN_PATH", None)
    e.update(env or {})
    p = subprocess.run(full, capture_output=True, text=True, env=e, cwd=work)
    if p.returncode != code:
        failures.append(f"{' '.join(full)}: exit {p.returncode}, expected {code}\n{p.stderr}")
    return p


def check(cond, what):
    if not cond:
        failures.append(what)


def expect_error(args, *parts, env=None):
    p = run(args, env=env, code=2)
    for part in parts:
        check(part in p.stderr, f"{args}: stderr lacks {part!r}:\n{p.stderr}")


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


# --- every command knows the plugin's type
p = run(["--plugin", plugin, "blocks", "soft_yaw"])
check("from plugin soft_yaw 1.0" in p.stdout and "yaw_weight (real)  default 0.2" in p.stdout,
      "blocks soft_yaw:\n" + p.stdout)
p = run(["blocks", "--json", "--plugin", plugin])  # after the subcommand too
types = {t["name"]: t for t in json.loads(p.stdout)}
check(types["soft_yaw"]["plugin"]["name"] == "soft_yaw", "blocks --json: no plugin entry")
check("plugin" not in types["metric_so3_sin"], "blocks --json: a built-in type has a plugin")
exp2 = os.path.join(paper, "exp2_yaw_step.json")
p = run(["--plugin", plugin, "validate", exp2, "--set", "metric.type=soft_yaw"])
check("the file's parameters a_yaw, d_yaw are for the file's type and are left out" in p.stderr,
      "validate: no note on the parameters left out:\n" + p.stderr)
p = run(["graph", exp2, "--set", "metric.type=soft_yaw"], env={"ROTERR_PLUGIN_PATH": plugin_dir})
check("metric\\n(SoftYawRotationVector)" in p.stdout,
      "graph through ROTERR_PLUGIN_PATH: no SoftYawRotationVector in the graph:\n" + p.stdout)
out = os.path.join(work, "run")
run(["--plugin", plugin, "run", exp2, "--set", "metric.type=soft_yaw",
     "--set", "metric.yaw_weight=0.5", "--set", "plant.type=rigid_body_quadrotor_plant",
     "--set", "simulation.duration_s=1", "--out", out])
j = json.load(open(os.path.join(out, "run.json")))
rec = j["plugins"]
check(len(rec) == 1 and rec[0]["name"] == "soft_yaw" and rec[0]["version"] == "1.0" and
      rec[0]["path"] == os.path.realpath(plugin) and rec[0]["types"] == ["soft_yaw"] and
      rec[0]["content_hash"].startswith("fnv1a64:"), f"run.json plugins: {rec}")
metric = [b for b in j["diagram"]["blocks"] if b["name"] == "metric"][0]
check(metric["type"] == "soft_yaw" and metric["params"]["yaw_weight"] == 0.5,
      f"run.json's diagram: {metric}")
j = json.load(open(os.path.join(out, "run.json")))

# --- reproduce --metrics with the plugin's type
out = os.path.join(work, "reproduce")
run(["--plugin", plugin, "reproduce", "--metrics", "A,E,soft_yaw", "--plant", "rigid_body",
     "--no-plot", "--out", out])
r = rows(os.path.join(out, "summary.csv"))
check([x["metric"] for x in r] == ["A", "E", "soft_yaw"] * 3, f"summary.csv metrics: {r}")
check(all(os.path.exists(os.path.join(out, "runs", f"{k}_soft_yaw.csv"))
          for k in ("exp1_direction_change", "exp2_yaw_step", "exp3_diagonal")),
      "reproduce: no runs/*_soft_yaw.csv")
soft2 = [x for x in r if x["metric"] == "soft_yaw" and x["experiment"] == "2"][0]
check(abs(float(soft2["max_abs_x_m"]) - 0.352) < 0.0005, f"soft_yaw exp. 2: {soft2}")
check(json.load(open(os.path.join(out, "run.json")))["plugins"][0]["name"] == "soft_yaw",
      "reproduce's run.json: no plugin")
expect_error(["reproduce", "--metrics", "A,soft_yaw", "--out", os.path.join(work, "x")],
             "--metrics: 'soft_yaw' is neither a metric of Table I",
             "(no plugin is loaded: --plugin PATH)")
expect_error(["--plugin", plugin, "reproduce", "--metrics", "A,mine", "--out",
              os.path.join(work, "x")], "the plugins' types are: soft_yaw")
expect_error(["--plugin", plugin, "reproduce", "--controllers", "paper,soft_yaw", "--plant",
              "rigid_body", "--out", os.path.join(work, "x")],
             "controller.type=soft_yaw: a block type of one's own takes the paper controller's "
             "place, so it needs an input e_R_B and an output torque_Nm_B")
expect_error(["reproduce", "--metrics", "A,E,A", "--out", os.path.join(work, "x")],
             "--metrics: 'A' is listed twice")
expect_error(["reproduce", "--metrics", "A", "--report", os.path.join(work, "r.md"),
              "--out", os.path.join(work, "x")], "--report writes docs/results.md's tables")

# --- sweeps: threads, shards and their merge, MPI ranks
threads = os.path.join(work, "sweep")
run(["--plugin", plugin, "sweep", sweep_file, "--out", threads, "--no-plot", "--jobs", "2"])
whole = open(os.path.join(threads, "sweep.csv")).read()
sj = json.load(open(os.path.join(threads, "sweep.json")))
check(sj["plugins"][0]["types"] == ["soft_yaw"], f"sweep.json plugins: {sj['plugins']}")
types_run = [x["metric.type"] for x in rows(os.path.join(threads, "sweep.csv"))]
check(types_run == ["E", "soft_yaw"] * 3, f"sweep rows: {types_run}")
shards = []
for k in (1, 2):
    d = os.path.join(work, f"shard{k}")
    run(["--plugin", plugin, "sweep", sweep_file, "--out", d, "--no-plot", "--shard", f"{k}/2"])
    shards.append(d)
merged = os.path.join(work, "merged")
run(["--plugin", plugin, "sweep", "merge", *shards, "--out", merged, "--no-plot"])
check(open(os.path.join(merged, "sweep.csv")).read() == whole,
      "the merged shards differ from the threaded sweep")
# A shard whose plugin is another build (another content hash) is refused.
other = os.path.join(work, "shard2_other")
shutil.copytree(shards[1], other)
oj = json.load(open(os.path.join(other, "sweep.json")))
oj["plugins"][0]["content_hash"] = "fnv1a64:0000000000000000"
json.dump(oj, open(os.path.join(other, "sweep.json"), "w"))
expect_error(["--plugin", plugin, "sweep", "merge", shards[0], other, "--out",
              os.path.join(work, "bad_merge"), "--no-plot"],
             "shard2_other: ran with other plugins than", "run every shard with the same --plugin")
oj["plugins"] = []
json.dump(oj, open(os.path.join(other, "sweep.json"), "w"))
expect_error(["--plugin", plugin, "sweep", "merge", shards[0], other, "--out",
              os.path.join(work, "bad_merge"), "--no-plot"], "(no plugins against soft_yaw 1.0")
expect_error(["sweep", sweep_file, "--out", os.path.join(work, "x"), "--no-plot"],
             "unknown block type 'soft_yaw'", "roterr --plugin PATH")
if have_mpi == "1" and shutil.which("mpirun"):
    mpi = os.path.join(work, "sweep_mpi")
    run(["--plugin", plugin, "sweep", sweep_file, "--out", mpi, "--no-plot", "--jobs", "1"],
        cmd=["mpirun", "--oversubscribe", "--allow-run-as-root", "-np", "2", roterr])
    check(open(os.path.join(mpi, "sweep.csv")).read() == whole,
          "the sweep on 2 MPI ranks differs from the threaded one")
    # A rank with another build of the plugin (the same file with a byte
    # more: another content hash) stops the sweep.
    other_build = os.path.join(work, "other_build", "soft_yaw.so")
    os.makedirs(os.path.dirname(other_build))
    shutil.copy(plugin, other_build)
    with open(other_build, "ab") as f:
        f.write(b"\0")
    args = ["sweep", sweep_file, "--out", os.path.join(work, "sweep_mpi_bad"), "--no-plot",
            "--jobs", "1"]
    p = run([], code=2, cmd=["mpirun", "--oversubscribe", "--allow-run-as-root",
                             "-np", "1", roterr, "--plugin", plugin, *args, ":",
                             "-np", "1", roterr, "--plugin", other_build, *args])
    check("this rank loaded other plugins (soft_yaw 1.0 fnv1a64:" in p.stderr and
          "give every rank the same --plugin files" in p.stderr,
          "MPI ranks with other plugins:\n" + p.stderr)
else:
    print("plugin_cli_test: no MPI in this build; the MPI run is skipped")

# --- every way a plugin or its path can be wrong: exit 2, the file named
missing = os.path.join(bad_dir, "nothing_here.so")
expect_error(["--plugin", missing, "blocks"], f"--plugin: plugin '{missing}': no such file")
text = os.path.join(work, "text.so")
open(text, "w").write("not a library\n")
expect_error(["--plugin", text, "blocks"], f"plugin '{text}': not a shared library that can be "
             "loaded")
for kind, part in [("no_entry", "has no roterr_plugin_register"),
                   ("api_mismatch", "built for plugin API version 2; this roterr has version 1"),
                   ("build_mismatch", "(ROTERR_CHECKS): rebuild the plugin against this roterr"),
                   ("abi_mismatch", "built against roterr headers whose types differ from "
                    "this roterr's (layout fingerprint"),
                   ("builtin_name", "block type 'gain' is already a built-in type"),
                   ("throws", "its registration failed: the licence file is missing"),
                   ("empty", "registered no block type")]:
    path = os.path.join(bad_dir, kind + ".so")
    expect_error(["--plugin", path, "blocks"], f"plugin '{path}'", part)
twice = os.path.join(bad_dir, "twice_type.so")
expect_error(["--plugin", plugin, "--plugin", twice, "blocks"],
             f"plugin '{twice}' (soft_yaw_copy 0.1): block type 'soft_yaw' is already registered "
             "by plugin 'soft_yaw'")
expect_error(["blocks"], "ROTERR_PLUGIN_PATH: '/no/such/dir' does not exist",
             env={"ROTERR_PLUGIN_PATH": plugin_dir + ":/no/such/dir"})
# The environment's plugins come first: a --plugin of the same file is no
# second load.
run(["--plugin", plugin, "blocks", "soft_yaw"], env={"ROTERR_PLUGIN_PATH": plugin})

# --- docs/plugins.md's commands, as they stand (all but the build's,
# which install_consumer runs against an installed package), from a folder
# that looks like the repository's top, PLUGIN at the built plugin.
doc = open(os.path.join(source, "docs", "plugins.md")).read()
import re  # noqa: E402
blocks = re.findall(r"^```sh\n(.*?)^```", doc, re.S | re.M)
commands = []
for body in blocks:
    for line in body.replace("\\\n", " ").splitlines():
        if line.strip() and not line.startswith(("#", "cmake ", "export PLUGIN=")):
            commands.append(line)
check(len(commands) >= 5 and any("reproduce --metrics" in c for c in commands) and
      any(" sweep " in c for c in commands), f"docs/plugins.md's commands: {commands}")
top = os.path.join(work, "doc_top")
os.makedirs(os.path.join(top, "tests"))
os.symlink(os.path.join(source, "diagrams"), os.path.join(top, "diagrams"))
os.symlink(os.path.join(source, "tests", "plugins"), os.path.join(top, "tests", "plugins"))
env = dict(os.environ, PLUGIN=plugin,
           PATH=os.path.dirname(roterr) + ":" + os.environ.get("PATH", "/usr/bin:/bin"))
env.pop("ROTERR_PLUGIN_PATH", None)
for c in commands:
    r = subprocess.run(["bash", "-c", c], cwd=top, env=env, capture_output=True, text=True)
    check(r.returncode == 0, f"docs/plugins.md: `{c}` exits {r.returncode}:\n{r.stderr}")
check(os.path.exists(os.path.join(top, "out", "soft_yaw_sweep", "sweep.json")),
      "docs/plugins.md's sweep wrote no sweep.json")

if failures:
    print("\n\n".join(failures), file=sys.stderr)
    sys.exit(1)
print("plugin_cli_test: all checks passed")
