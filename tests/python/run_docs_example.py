#!/usr/bin/python3
"""Runs docs/python.md's example block as pasted, from a folder that looks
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
(work / "example.py").write_text(blocks[0])
subprocess.run([sys.executable, "example.py"], cwd=work, check=True)
png = work / "fig3_top_view.png"
if not png.exists() or png.stat().st_size < 1000:
    sys.exit("the example did not write fig3_top_view.png")
print("docs/python.md's example ran and wrote", png)
