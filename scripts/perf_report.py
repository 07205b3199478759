#!/usr/bin/python3
"""Measures and writes the numbers of docs/performance.md.

Runs the two benchmark programs (Google Benchmark, JSON output, 3
repetitions each), the two ratio benchmarks again in 4 runs pinned to each CPU,
`roterr reproduce` (both plants, with and without the figures) and a sweep
against the cascade benchmark and against itself with fresh builds (pinned
pairs), then replaces every block between
`<!-- BEGIN perf: NAME -->` and `<!-- END perf: NAME -->` of the doc with
tables made from what they printed, each stating the commit, the processor
(lscpu's model name) and the commands. Timings vary between machines and
sittings, so no test compares them; run this script on an otherwise idle
machine after a change that moves them.

Usage: scripts/perf_report.py [--build build/release] [--doc docs/performance.md]
                             [--only BLOCK ...]
"""
import argparse
import json
import os
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
PHASE_ROUNDS = 4  # runs per CPU in the phases block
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


SWEEP_ROUNDS = 2  # runs per CPU in the sweep block
SWEEP_RUNS = 1000


def sweep_rates(pl_cmd, roterr, where):
    """A sweep's rate per core against the same cascade in plant_bench, and
    against the same sweep with every run built afresh, each pair pinned to
    one CPU, the CPUs in turn. The sweep flies plant_bench's diagram
    (experiment 3, metric E, rigid body, 5 s) SWEEP_RUNS times: its axis is
    metric E's a_yaw, which that metric does not read, so every run is the
    benchmark's run."""
    cpus = sorted(os.sched_getaffinity(0))
    sweep = {"format": "roterr-sweep", "version": 1,
             "description": "plant_bench's cascade, run after run",
             "base": str(ROOT / "diagrams/paper/exp3_diagonal.json"),
             "set": {"plant.type": "rigid_body_quadrotor_plant", "metric.type": "E",
                     "simulation.duration_s": 5},
             "axes": [{"path": "metric.a_yaw",
                       "linspace": {"start": 0, "stop": 1, "count": SWEEP_RUNS}}]}
    rows = ["| run | CPU | cascade in plant_bench (steps/s) | sweep, runs from clones (steps/s) "
            "| sweep, fresh builds (steps/s) | clones / cascade (goal >= 0.9) "
            "| clones / fresh builds |", "|---|---|---|---|---|---|---|"]
    ratios = []
    runs = 0
    with tempfile.TemporaryDirectory() as work:
        sweep_file = pathlib.Path(work) / "cascade_sweep.json"
        sweep_file.write_text(json.dumps(sweep, indent=2) + "\n")
        for _ in range(SWEEP_ROUNDS):
            for cpu in cpus:
                pin = lambda c=cpu: os.sched_setaffinity(0, {c})  # noqa: E731
                out = subprocess.run(
                    [str(pl_cmd), "--benchmark_filter=CascadeVsHandWritten/0$",
                     "--benchmark_format=json"], check=True, capture_output=True, text=True,
                    preexec_fn=pin).stdout
                cascade = json.loads(out)["benchmarks"][0]["framework_steps_per_s"]
                got = {}
                for name, extra in (("clones", []), ("fresh", ["--fresh-builds"])):
                    d = pathlib.Path(work) / f"{name}{runs}"
                    subprocess.run([str(roterr), "sweep", str(sweep_file), "--jobs", "1",
                                    "--no-plot", "--worst", "0", "--progress", "never",
                                    "--out", str(d), *extra],
                                   check=True, capture_output=True, preexec_fn=pin)
                    got[name] = json.loads((d / "sweep.json").read_text())["steps_per_s_per_core"]
                runs += 1
                ratios.append(got["clones"] / cascade)
                rows.append(f"| {runs} | {cpu} | {rate(cascade)} | {rate(got['clones'])} "
                            f"| {rate(got['fresh'])} | {got['clones'] / cascade:.2f} "
                            f"| {got['clones'] / got['fresh']:.2f} |")
    met = sum(r >= 0.9 for r in ratios)
    return (f"Measured at {where} with `{pl_cmd.relative_to(ROOT)} "
            f"--benchmark_filter='CascadeVsHandWritten/0$'` and `roterr sweep FILE --jobs 1 "
            f"--no-plot --worst 0` (its sweep.json's steps_per_s_per_core), with and without "
            f"`--fresh-builds`, where FILE runs the benchmark's diagram {SWEEP_RUNS} times (an "
            f"axis over metric E's a_yaw, which E does not read); {runs} rounds one after the "
            f"other, each pinned to one CPU, the CPUs ({', '.join(map(str, cpus))}) in turn."
            "\n\n" + "\n".join(rows) + "\n\n"
            f"- The sweep's rate per core at least 0.9x the cascade's in plant_bench (the same "
            f"diagram, no logging, a monitor every step) in {met} of {runs} runs.\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=str(ROOT / "build/release"))
    ap.add_argument("--doc", default=str(ROOT / "docs/performance.md"))
    ap.add_argument("--only", nargs="+", metavar="BLOCK",
                    help="measure and rewrite only these blocks (framework, plants, cascade, "
                         "phases, reproduce, sweep)")
    args = ap.parse_args()

    def want(name):
        return not args.only or name in args.only
    build = pathlib.Path(args.build)
    fw_cmd = build / "tests/benchmarks/framework_bench"
    pl_cmd = build / "tests/benchmarks/plant_bench"
    roterr = build / "tools/roterr"
    where = (f"commit `{git_revision()}`, {cpu_model()}, {time.strftime('%Y-%m-%d')}")
    blocks = {}

    if want("framework"):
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

    if want("plants") or want("cascade"):
        pl = bench(pl_cmd)
        rows = ["| benchmark | steps/s |", "|---|---|"]
        plant_names = ["BM_RigidBodyPlant", "BM_SimbodyPlantForces", "BM_SimbodyPlantBodies",
                       "BM_RawSimbodyLoop", "BM_Cascade/0", "BM_Cascade/1"]
        for name in plant_names:
            reps = pl[name]
            label = reps[0].get("label", "")
            rows.append(f"| `{name}`{' (' + label + ')' if label else ''} | "
                        f"{spread([r['steps_per_s'] for r in reps], rate)} |")
        mean = {n: statistics.mean(r["steps_per_s"] for r in reps)
                for n, reps in pl.items() if "steps_per_s" in reps[0]}
        forces, raw, rigid = (mean["BM_SimbodyPlantForces"], mean["BM_RawSimbodyLoop"],
                              mean["BM_RigidBodyPlant"])
        paths = pl["BM_SimbodyDerivativePaths"]
        speedups = [r["speedup"] for r in paths]
        # Like for like: the plant in a diagram on the path that realizes
        # Stage::Acceleration, as the raw loop does (the default operator path
        # does less work, so against it the comparison could not fail).
        realize = statistics.mean(r["realize_steps_per_s"] for r in paths)
        overhead = raw / realize - 1
        goals = [
            f"- Simbody plant in a diagram, realizing Stage::Acceleration "
            f"(`BM_SimbodyDerivativePaths`' reference path), against the raw Simbody loop, which "
            f"does the same: {rate(realize)} vs {rate(raw)} steps/s, an overhead of "
            f"{100 * overhead:.0f} % (goal: at most 15 %): "
            f"**{'met' if overhead <= 0.15 else 'not met'}**.",
            f"- Rigid-body plant against the Simbody plant: {rigid / forces:.0f}x faster "
            f"({rate(rigid)} vs {rate(forces)} steps/s; goal: at least 100x, set when the Simbody "
            f"plant's operator path solved with `multiplyByMInv` and ran at half its present rate): "
            f"**{'met' if rigid / forces >= 100 else 'not met'}**.",
            f"- `BM_SimbodyDerivativePaths`, the Simbody plant's operator path against realizing "
            f"Stage::Acceleration in the same run: "
            f"{rate(statistics.mean(r['operators_steps_per_s'] for r in paths))} vs "
            f"{rate(statistics.mean(r['realize_steps_per_s'] for r in paths))} steps/s, "
            f"{' / '.join(f'{v:.2f}x' for v in speedups)} in the 3 repetitions "
            f"(goal: at least 1.5x): **{'met' if min(speedups) >= 1.5 else 'not met'}**.",
        ]
        blocks["plants"] = (f"Measured at {where} with "
                            f"`{pl_cmd.relative_to(ROOT)} --benchmark_repetitions=3`: mean "
                            "(lowest-highest) of the 3 repetitions.\n\n" + "\n".join(rows) +
                            "\n\n" + "\n".join(goals) + "\n")

        # The cascade against hand-written code, ratios measured in one run.
        hw0, hw1 = pl["BM_CascadeVsHandWritten/0"], pl["BM_CascadeVsHandWritten/1"]
        hw2 = pl["BM_CascadeVsHandWritten/2"]
        hover = pl["BM_CascadeVsHover"]
        build_us = [r["real_time"] for r in pl["BM_CascadeBuild"]]  # in the unit reported
        unit = pl["BM_CascadeBuild"][0]["time_unit"]

        def reps_of(runs, key, fmt="{:.2f}"):
            return " / ".join(fmt.format(r[key]) for r in runs)

        rows = ["| benchmark | framework steps/s | baseline steps/s | ratio in each repetition |",
                "|---|---|---|---|",
                f"| `BM_CascadeVsHandWritten/0`: no logger, monitor every step | "
                f"{spread([r['framework_steps_per_s'] for r in hw0], rate)} | "
                f"{spread([r['hand_steps_per_s'] for r in hw0], rate)} (hand-written) | "
                f"{reps_of(hw0, 'ratio')} |",
                f"| `BM_CascadeVsHandWritten/1`: logger every 1 ms | "
                f"{spread([r['framework_steps_per_s'] for r in hw1], rate)} | "
                f"{spread([r['hand_steps_per_s'] for r in hw1], rate)} (hand-written) | "
                f"{reps_of(hw1, 'ratio')} |",
                f"| `BM_CascadeVsHandWritten/2`: as /0 with the finite check off | "
                f"{spread([r['framework_steps_per_s'] for r in hw2], rate)} | "
                f"{spread([r['hand_steps_per_s'] for r in hw2], rate)} (hand-written) | "
                f"{reps_of(hw2, 'ratio')} |",
                f"| `BM_CascadeVsHover`: speed as a fraction of the hover loop's | "
                f"cascade {reps_of(hover, 'cascade_vs_hover')} | "
                f"{spread([r['hover_steps_per_s'] for r in hover], rate)} (hover loop) | "
                f"hand-written cascade {reps_of(hover, 'hand_vs_hover')} |"]
        r0 = max(r["ratio"] for r in hw0)
        r1 = max(r["ratio"] for r in hw1)
        h = min(r["cascade_vs_hover"] for r in hover)
        goals = [
            f"- Framework / hand-written, no logger, with the monitor: at most {r0:.2f} "
            f"(goal: at most 1.5 in every repetition): **{'met' if r0 <= 1.5 else 'not met'}**.",
            f"- The finite check (`check_finite`, on by default) costs "
            f"{statistics.mean(r['ratio'] for r in hw0) - statistics.mean(r['ratio'] for r in hw2):.2f} "
            f"of the no-logger ratio (mean of /0 minus mean of /2). A diagram's `simulation` can "
            f"set `check_finite` to false to save it; a NaN is then no longer caught where it "
            f"appears, with its block and value named.",
            f"- Framework / hand-written, logging every 1 ms: at most {r1:.2f} "
            f"(goal: at most 2.5): **{'met' if r1 <= 2.5 else 'not met'}**.",
            f"- Full cascade against the simple hover loop: at least {h:.2f} of its speed "
            f"(goal: at least 0.4): **{'met' if h >= 0.4 else 'not met'}**.",
            f"- Building the cascade and its first context (`BM_CascadeBuild`, paid once per "
            f"diagram, not per run): {spread(build_us, lambda v: f'{v:.1f}')} {unit}.",
        ]
        blocks["cascade"] = (f"Measured at {where} with "
                             f"`{pl_cmd.relative_to(ROOT)} --benchmark_repetitions=3`: each "
                             "iteration runs the baseline and the framework back to back on the "
                             "same 5 s run (experiment 3, metric E, rigid-body plant, diagram "
                             "built once).\n\n" + "\n".join(rows) + "\n\n" + "\n".join(goals) +
                             "\n")

    if want("phases"):
        # The two ratio goals again, in separate runs pinned to each CPU in
        # turn: on a shared VM one CPU can run slower than the other for a
        # while (something outside the VM), which one run's repetitions, all
        # on one CPU, do not show.
        phase_cmd = [str(pl_cmd), "--benchmark_filter=CascadeVsHandWritten/0$|CascadeVsHover",
                     "--benchmark_format=json"]
        cpus = sorted(os.sched_getaffinity(0))
        rows = ["| run | CPU | framework / hand-written (goal <= 1.5) | cascade / hover (goal >= 0.4) "
                "| hand-written / hover |", "|---|---|---|---|---|"]
        met_ratio = met_hover = met_both = runs = 0
        for _ in range(PHASE_ROUNDS):
            for cpu in cpus:
                out = subprocess.run(phase_cmd, check=True, capture_output=True, text=True,
                                     preexec_fn=lambda c=cpu: os.sched_setaffinity(0, {c})).stdout
                got = {b["run_name"]: b for b in json.loads(out)["benchmarks"]}
                ratio = got["BM_CascadeVsHandWritten/0"]["ratio"]
                cvh = got["BM_CascadeVsHover"]["cascade_vs_hover"]
                hvh = got["BM_CascadeVsHover"]["hand_vs_hover"]
                runs += 1
                rows.append(f"| {runs} | {cpu} | {ratio:.2f} | {cvh:.2f} | {hvh:.2f} |")
                met_ratio += ratio <= 1.5
                met_hover += cvh >= 0.4
                met_both += ratio <= 1.5 and cvh >= 0.4
        blocks["phases"] = (
            f"Measured at {where} with `{pl_cmd.relative_to(ROOT)} "
            f"--benchmark_filter='CascadeVsHandWritten/0$|CascadeVsHover'`, {runs} runs one after "
            f"the other, each pinned to one CPU, the CPUs ({', '.join(map(str, cpus))}) in turn."
            "\n\n" + "\n".join(rows) + "\n\n"
            f"- Framework / hand-written at most 1.5 in {met_ratio} of {runs} runs; "
            f"cascade / hover at least 0.4 in {met_hover}; both in {met_both}.\n")

    if want("reproduce"):
        rows = ["| command | simulations (s) | whole job (s) |", "|---|---|---|"]
        with tempfile.TemporaryDirectory() as work:
            for extra in (["--plant", "simbody"], ["--plant", "rigid_body"],
                          ["--plant", "simbody", "--no-plot"], ["--plant", "rigid_body", "--no-plot"]):
                out = pathlib.Path(work) / extra[1]
                subprocess.run([str(roterr), "reproduce", *extra, "--out", str(out)],
                               check=True, capture_output=True)
                j = json.loads((out / "run.json").read_text())
                rows.append(f"| `roterr reproduce {' '.join(extra)}` ({j['jobs']} threads) | "
                            f"{j['simulation_wall_time_s']:.2f} | {j['total_wall_time_s']:.2f} |")
        totals = {tuple(r.split("`")[1].split()[2:]): float(r.rsplit("|", 2)[1])
                  for r in rows[2:]}
        simbody, rigid = totals[("--plant", "simbody")], totals[("--plant", "rigid_body")]
        goals = [
            f"- With the Simbody plant and the figures: {simbody:.2f} s (goal: under 8 s on "
            "the 2.0 GHz Xeon, a machine 3-5 times slower than a desktop): "
            f"**{'met' if simbody < 8 else 'not met'} on this machine**.",
            f"- With the rigid-body plant and the figures: {rigid:.2f} s (goal: under 2 s on "
            f"that Xeon): **{'met' if rigid < 2 else 'not met'} on this machine**.",
        ]
        blocks["reproduce"] = (f"Measured at {where}, after the build; the times `roterr "
                               "reproduce` writes to its run.json.\n\n" + "\n".join(rows) +
                               "\n\n" + "\n".join(goals) + "\n")

    if want("sweep"):
        blocks["sweep"] = sweep_rates(pl_cmd, roterr, where)


    doc_path = pathlib.Path(args.doc)
    doc = doc_path.read_text()
    missing = [n for n in blocks if f"<!-- BEGIN perf: {n} -->" not in doc]
    if missing:
        sys.exit(f"perf_report: {doc_path} has no block {missing}")
    # Blocks not measured this time keep their text.
    doc = BLOCK.sub(lambda m: block(m.group(1), blocks[m.group(1)]) if m.group(1) in blocks
                    else m.group(0), doc)
    doc_path.write_text(doc)
    print(f"perf_report: wrote {len(blocks)} blocks of {doc_path} ({where})")


if __name__ == "__main__":
    main()
