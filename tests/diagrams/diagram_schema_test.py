#!/usr/bin/python3
"""Validates every diagram file shipped in diagrams/ against
docs/diagram.schema.json (and every sweep file against
docs/sweep.schema.json), checks that deliberately bad files fail, and that
the schema's block types are the tool's (`roterr blocks --json`).

Usage: diagram_schema_test.py SOURCE_DIR ROTERR_EXE
Needs the Debian package python3-jsonschema (scripts/install-deps.sh).
"""
import copy
import json
import pathlib
import subprocess
import sys
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))
from checks import check, finish  # noqa: E402  (tests/checks.py)

try:
    import jsonschema
except ImportError:
    print("diagram_schema_test: the Python package jsonschema is missing for "
          f"{sys.executable}; install the Debian package python3-jsonschema "
          "(scripts/install-deps.sh does)")
    sys.exit(1)

source = pathlib.Path(sys.argv[1])
roterr = sys.argv[2]
# The committed schema is the tool's output, byte for byte: the block
# types' parameter schemas are its one source (regenerate with
# `roterr blocks --schema > docs/diagram.schema.json`).
committed = (source / "docs/diagram.schema.json").read_text()
generated = subprocess.run([roterr, "blocks", "--schema"], check=True, capture_output=True,
                           text=True).stdout
check(committed == generated,
      "docs/diagram.schema.json is `roterr blocks --schema`'s output; regenerate it with "
      "build/release/tools/roterr blocks --schema > docs/diagram.schema.json")
schema = json.loads(committed)
jsonschema.Draft7Validator.check_schema(schema)
validator = jsonschema.Draft7Validator(schema)



sweeps_dir = source / "diagrams" / "sweeps"
files = sorted(f for f in (source / "diagrams").rglob("*.json") if sweeps_dir not in f.parents)
check(len(files) >= 5, f"at least 5 shipped diagram files, found {len(files)}")

# Sweep files against docs/sweep.schema.json.
sweep_schema = json.loads((source / "docs/sweep.schema.json").read_text())
jsonschema.Draft7Validator.check_schema(sweep_schema)
sweep_validator = jsonschema.Draft7Validator(sweep_schema)
sweeps = sorted(sweeps_dir.rglob("*.json"))
check(len(sweeps) >= 3, f"at least 3 shipped sweep files, found {len(sweeps)}")
for f in sweeps:
    errors = [f"{'/'.join(map(str, e.path))}: {e.message}"
              for e in sweep_validator.iter_errors(json.loads(f.read_text()))]
    check(not errors, f"{f.relative_to(source)} is valid: {errors}")
good_sweep = json.loads(sweeps[0].read_text())
for name, edit in [
        ("unknown key", lambda d: d.update(axis=[])),
        ("two value kinds", lambda d: d["axes"][0].update(values=[1], linspace={})),
        ("a path without a dot", lambda d: d["axes"][0].update(path="metric")),
        ("zero count", lambda d: d["axes"][0].update(so3_uniform={"count": 0, "seed": 1})),
        ("other combine", lambda d: d.update(combine="cross"))]:
    doc = copy.deepcopy(good_sweep)
    edit(doc)
    check(not sweep_validator.is_valid(doc), f"bad sweep file '{name}' is rejected")
for f in files:
    errors = [f"{'/'.join(map(str, e.path))}: {e.message}"
              for e in validator.iter_errors(json.loads(f.read_text()))]
    check(not errors, f"{f.relative_to(source)} is valid: {errors}")

# Deliberately bad files: each edit of a good file must make it invalid.
good = json.loads((source / "diagrams/examples/hover_step.json").read_text())


def bad(name, edit):
    doc = copy.deepcopy(good)
    edit(doc)
    check(not validator.is_valid(doc), f"bad file '{name}' is rejected")


bad("unknown top-level key", lambda d: d.update(conections=[]))
bad("missing blocks", lambda d: d.pop("blocks"))
bad("version 2", lambda d: d.update(version=2))
bad("other format", lambda d: d.update(format="simulink"))
bad("unknown block key", lambda d: d["blocks"][0].update(parms={}))
bad("block without type", lambda d: d["blocks"][0].pop("type"))
bad("unknown block type", lambda d: d["blocks"][0].update(type="gian"))
bad("block name with a dot", lambda d: d["blocks"][0].update(name="a.b"))
bad("reserved block name", lambda d: d["blocks"][0].update(name="log"))
bad("connection of three", lambda d: d["connections"].append(["a.y", "b.u", "c.u"]))
bad("port without a dot", lambda d: d["connections"].append(["a", "b.u"]))
bad("unknown simulation key", lambda d: d["simulation"].update(step=1))
bad("unknown vehicle key", lambda d: d.update(vehicle={"mass": 1.0}))
bad("vehicle not an object", lambda d: d.update(vehicle=[1.0]))
bad("negative duration", lambda d: d["simulation"].update(duration_s=-1))
bad("unknown integrator", lambda d: d["simulation"].update(integrator="euler"))
bad("null parameter", lambda d: d["blocks"][0]["params"].update(t_step_s=None))
bad("rotation with two angles",
    lambda d: d["blocks"][8]["params"].update(initial_R_WB={"rpy_deg": [0, 0]}))
# Each block type's params hold only its own fields, each of its kind.
bad("a parameter its type does not have",
    lambda d: d["blocks"][0]["params"].update(kp_per_s2=[1, 1, 1]))
bad("a vector of the wrong size",
    lambda d: d["blocks"][8]["params"].update(initial_p_W=[0, 0]))
bad("a number for a choice",
    lambda d: d["blocks"][8]["params"].update(rotor_model=1))
bad("log signal with an unknown key",
    lambda d: d["log"]["signals"].append({"from": "plant.w_B", "unit": "rad/s"}))

# The schema's types are the registered ones with their aliases.
catalog = json.loads(subprocess.run([roterr, "blocks", "--json"], check=True,
                                    capture_output=True, text=True).stdout)
registered = sorted(n for t in catalog for n in [t["name"]] + t["aliases"])
in_schema = sorted(schema["definitions"]["block"]["properties"]["type"].get("enum", []))
check(registered == in_schema,
      "docs/diagram.schema.json lists the registered block types and aliases: "
      f"missing {sorted(set(registered) - set(in_schema))}, "
      f"extra {sorted(set(in_schema) - set(registered))}")

# The schema's vehicle keys are the vehicle fields the plant blocks take.
plant = next(t for t in catalog if t["name"] == "rigid_body_quadrotor_plant")
plant_params = {f["name"] for f in plant["params"]}
vehicle_keys = set(schema["properties"]["vehicle"]["properties"])
check(len(vehicle_keys) >= 10 and vehicle_keys <= plant_params,
      f"the schema's vehicle keys are plant parameters: {sorted(vehicle_keys - plant_params)}")

finish()
