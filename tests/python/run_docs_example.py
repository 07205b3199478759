#!/usr/bin/python3
"""Runs every python block of docs/python.md as pasted, from a folder that looks
like the repository's top (diagrams/ linked), and checks it wrote its
figure. Usage: run_docs_example.py SOURCE_DIR WORK_DIR (PYTHONPATH set)."""
import os
import pathlib
import re
import shutil
import subprocess
import sys

source, work = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
text = (source / "docs/python.md").read_text()
blocks = re.findall(r"```python\n(.*?)```", text, re.S)
if not blocks:
    sys.exit("docs/python.md has no python block")
shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)
(work / "diagrams").symlink_to(source / "diagrams")
# Every block, each as a script of its own, in the page's order.
outputs = []
for i, block in enumerate(blocks):
    script = work / f"example_{i}.py"
    script.write_text(block)
    r = subprocess.run([sys.executable, script.name], cwd=work, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"docs/python.md's python block {i} failed ({r.returncode}):\n{block}\n"
                 f"{r.stdout}{r.stderr}")
    outputs.append(r.stdout)
png = work / "fig3_top_view.png"
if not png.exists() or png.stat().st_size < 1000:
    sys.exit("the example did not write fig3_top_view.png")
# The Python block's example prints exp. 2's largest |x| for A, E and
# SoftYaw: the soft-yaw metric's is the plugin's 0.352 m (docs/own_metric.md).
own = [o for o in outputs if "SoftYaw" in o]
if len(own) != 1 or "exp. 2, SoftYaw: largest |x| 0.352 m" not in own[0]:
    sys.exit("the LeafSystem example printed something else:\n" + "".join(own))
print(f"docs/python.md's {len(blocks)} python blocks ran; the first wrote {png}")
