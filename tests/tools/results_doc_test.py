#!/usr/bin/python3
"""docs/results.md against a fresh run: every `roterr report` block in the
doc must equal the same block of `roterr reproduce --report` made now, on
the plant the doc's `plant` block names. Fails listing the blocks that
differ; scripts/update_results.py brings the doc up to date.

Usage: results_doc_test.py SOURCE_DIR ROTERR_EXE WORK_DIR
"""
import difflib
import pathlib
import shutil
import sys

source, roterr, work = sys.argv[1:4]
sys.path.insert(0, str(pathlib.Path(source) / "scripts"))
import update_results  # noqa: E402  (the same block parser and run)
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))
from checks import check, finish  # noqa: E402  (tests/checks.py)

doc = (pathlib.Path(source) / "docs/results.md").read_text()


in_doc = update_results.blocks(doc)
expected = {"plant", "exp1", "exp2", "exp3", "tilt_only", "convergence"}
check(set(in_doc) == expected, f"docs/results.md has the blocks {sorted(expected)}, "
      f"found {sorted(in_doc)}")
check(update_results.GENERATED.search(doc) is not None,
      "docs/results.md names the command, commit and processor of its numbers")
plant = update_results.doc_plant(doc)
shutil.rmtree(work, ignore_errors=True)
pathlib.Path(work).mkdir(parents=True)
fresh = update_results.blocks(update_results.fresh_report(roterr, plant, work))
for name, block in sorted(in_doc.items()):
    diff = "".join(difflib.unified_diff(block.splitlines(True), fresh.get(name, "").splitlines(True),
                                        "docs/results.md", "fresh run"))
    check(block == fresh.get(name), f"block '{name}' of docs/results.md is a fresh {plant} "
          "run's (run scripts/update_results.py)", diff)
finish()
