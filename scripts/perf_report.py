#!/usr/bin/python3
"""Measures and writes the numbers of docs/performance.md.

Runs the two benchmark programs (Google Benchmark, JSON output, 3
repetitions each) and `roterr reproduce` (Simbody plant with the figures,
and the rigid-body plant without), then replaces every block between
`<!-- BEGIN perf: NAME -->` and `<!-- END perf: NAME -->` of the doc with
tables made from what they printed, each stating the commit, the processor
(lscpu's model name) and the commands. Timings vary between machines and
sittings, so no test compares them; run this script on an otherwise idle
machine after a change that moves them.

Usage: scripts/perf_report.py [--build build/release] [--doc docs/performance.md]
"""
import argparse
import json
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
BLOCK = re.compile(r"<!-- BEGIN perf: (\w+) -->\n.*?<!-- END perf: \1 -->\n", re.S)


def cpu_model():
    for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return "unknown processor"


def git_revision():
    rev = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short=12", "HEAD"],
                         capture_output=True, text=True).stdout.strip() or "unknown"
    dirty = subprocess.run(["git", "-C", str(ROOT), "diff", "--quiet", "HEAD", "--"]).returncode
    return rev + ("-dirty" if dirty else "")


def bench(program):
    out = subprocess.run([str(program), "--benchmark_repetitions=3",
                          "--benchmark_format=json"], check=True, capture_output=True,
                         text=True).stdout
    runs = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        runs.setdefault(b["run_name"], []).append(b)
    return runs


def spread(values, fmt):
    lo, hi, mean = min(values), max(values), statistics.mean(values)
    return f"{fmt(mean)} ({fmt(lo)}-{fmt(hi)})"


def rate(v):
    return f"{v / 1e6:.2f} M" if v >= 1e6 else f"{v / 1e3:.1f} k"


def block(name, body):
    return f"<!-- BEGIN perf: {name} -->\n{body}<!-- END perf: {name} -->\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=str(ROOT / "build/release"))
    ap.add_argument("--doc", default=str(ROOT / "docs/performance.md"))
    args = ap.parse_args()
    build = pathlib.Path(args.build)
    fw_cmd = build / "tests/benchmarks/framework_bench"
    pl_cmd = build / "tests/benchmarks/plant_bench"
    roterr = build / "tools/roterr"
    where = (f"commit `{git_revision()}`, {cpu_model()}, {time.strftime('%Y-%m-%d')}")
    blocks = {}

    fw = bench(fw_cmd)
    rows = ["| benchmark | ns per block per RK4 step | steps/s |", "|---|---|---|"]
    for name, reps in fw.items():
        # The counter is an inverted rate: seconds per block step.
        ns = [1e9 * r["ns_per_block_step"] for r in reps]
        rows.append(f"| `{name}` | {spread(ns, lambda v: f'{v:.1f}')}"
                    f" | {spread([r['steps_per_s'] for r in reps], rate)} |")
    blocks["framework"] = (f"Measured at {where} with "
                           f"`{fw_cmd.relative_to(ROOT)} --benchmark_repetitions=3`: mean "
                           "(lowest-highest) of the 3 repetitions.\n\n" + "\n".join(rows) + "\n")

    pl = bench(pl_cmd)
    rows = ["| benchmark | steps/s |", "|---|---|"]
    for name, reps in pl.items():
        label = reps[0].get("label", "")
        rows.append(f"| `{name}`{' (' + label + ')' if label else ''} | "
                    f"{spread([r['steps_per_s'] for r in reps], rate)} |")
    mean = {n: statistics.mean(r["steps_per_s"] for r in reps) for n, reps in pl.items()}
    forces, raw, rigid = (mean["BM_SimbodyPlantForces"], mean["BM_RawSimbodyLoop"],
                          mean["BM_RigidBodyPlant"])
    overhead = raw / forces - 1
    goals = [
        f"- Simbody plant in a diagram against the raw Simbody loop: "
        f"{rate(forces)} vs {rate(raw)} steps/s, an overhead of {100 * overhead:.0f} % "
        f"(goal: at most 15 %): **{'met' if overhead <= 0.15 else 'not met'}**.",
        f"- Rigid-body plant against the Simbody plant: {rigid / forces:.0f}x faster "
        f"(goal: at least 100x): **{'met' if rigid / forces >= 100 else 'not met'}**.",
    ]
    blocks["plants"] = (f"Measured at {where} with "
                        f"`{pl_cmd.relative_to(ROOT)} --benchmark_repetitions=3`: mean "
                        "(lowest-highest) of the 3 repetitions.\n\n" + "\n".join(rows) +
                        "\n\n" + "\n".join(goals) + "\n")

    rows = ["| command | simulations (s) | whole job (s) |", "|---|---|---|"]
    with tempfile.TemporaryDirectory() as work:
        for extra in (["--plant", "simbody"], ["--plant", "rigid_body", "--no-plot"]):
            out = pathlib.Path(work) / extra[1]
            subprocess.run([str(roterr), "reproduce", *extra, "--out", str(out)],
                           check=True, capture_output=True)
            j = json.loads((out / "run.json").read_text())
            rows.append(f"| `roterr reproduce {' '.join(extra)}` ({j['jobs']} threads) | "
                        f"{j['simulation_wall_time_s']:.2f} | {j['total_wall_time_s']:.2f} |")
    blocks["reproduce"] = (f"Measured at {where}, after the build; the times `roterr "
                           "reproduce` writes to its run.json.\n\n" + "\n".join(rows) + "\n")

    doc_path = pathlib.Path(args.doc)
    doc = doc_path.read_text()
    missing = [n for n in blocks if f"<!-- BEGIN perf: {n} -->" not in doc]
    if missing:
        sys.exit(f"perf_report: {doc_path} has no block {missing}")
    doc = BLOCK.sub(lambda m: block(m.group(1), blocks.get(m.group(1), "")), doc)
    doc_path.write_text(doc)
    print(f"perf_report: wrote {len(blocks)} blocks of {doc_path} ({where})")


if __name__ == "__main__":
    main()
