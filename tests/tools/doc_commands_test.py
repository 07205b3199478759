#!/usr/bin/python3
"""Runs every command of the ```sh blocks in docs/diagrams.md, from a fresh
folder that links the repository's diagrams/, with the built roterr first on
PATH; each must exit 0. Also checks that the doc's complete example is the
shipped diagrams/examples/hover_step.json, so the two cannot drift apart.

Usage: doc_commands_test.py SOURCE_DIR TOOL_DIR WORK_DIR
"""
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))
from checks import check, finish  # noqa: E402  (tests/checks.py)

source, tool_dir, work = (pathlib.Path(a).resolve() for a in sys.argv[1:4])
doc = (source / "docs/diagrams.md").read_text()


blocks = re.findall(r"^```(\w+)\n(.*?)^```", doc, re.S | re.M)
commands = []
for lang, body in blocks:
    if lang == "sh":
        # `export PATH=...` lines put the built tool on PATH for a reader;
        # this test sets PATH itself.
        commands += [l for l in body.replace("\\\n", " ").splitlines()
                     if l.strip() and not l.startswith("#")
                     and not l.startswith("export PATH=")]

check('export PATH="$PWD/build/release/tools:$PATH"' in doc,
      "the doc tells the reader how to put the built roterr on PATH")
check(len(commands) >= 8, f"the doc shows at least 8 commands, found {len(commands)}")
for sub in ("run", "validate", "graph", "blocks"):
    check(any(c.startswith(f"roterr {sub}") for c in commands), f"the doc shows `roterr {sub}`")

examples = [json.loads(body) for lang, body in blocks
            if lang == "json" and body.lstrip().startswith('{\n  "format"')]
shipped = json.loads((source / "diagrams/examples/hover_step.json").read_text())
check(examples == [shipped], "the doc's complete example is diagrams/examples/hover_step.json")

shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)
(work / "diagrams").symlink_to(source / "diagrams")
env = dict(os.environ, PATH=f"{tool_dir}:{os.environ.get('PATH', '/usr/bin:/bin')}")
for c in commands:
    check(c.startswith("roterr "), f"`{c}` runs roterr")
    r = subprocess.run(["bash", "-c", c], cwd=work, env=env, capture_output=True, text=True,
                       timeout=600)
    check(r.returncode == 0, f"`{c}` exits 0 (got {r.returncode})", r.stdout + r.stderr)

# What the commands say they write.
check((work / "out/hover_step/log.csv").is_file(), "run wrote out/hover_step/log.csv")
check((work / "out/hover_step.svg").is_file(), "graph --svg wrote out/hover_step.svg")

finish()
