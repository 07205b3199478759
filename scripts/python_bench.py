#!/usr/bin/python3
"""Benchmarks of the Python module, written into docs/python.md.

1. roterr.metrics.error on 10^6 rotation pairs (one call, vectorised):
   pairs per second, per metric E and A, against the same call on 1 pair
   repeated (the per-call overhead).
2. A Python-driven run against the CLI (and with a metric written in
   Python): roterr.simulate on the paper's
   experiment 2 (rigid body, 5 s, logged every 1 ms) against `roterr run`
   of the same file (its own "wall_time_s" in run.json, the simulation
   alone, and the whole process's time).
3. A block written in Python (roterr.LeafSystem) and the same metric from
   a plugin against the built-in metric C, in that run: the cost of one
   call of the Python block (the extra time over the built-in run, divided
   by the calls the block counted), and a sweep of 8 runs on 1 and on 2
   threads (what the GIL does to Python blocks on threads).
Each timing is the best of 5. With --doc, replaces the block between
`<!-- BEGIN python: bench -->` and `<!-- END python: bench -->` of
docs/python.md. Needs PYTHONPATH at build/release/python.

Usage: PYTHONPATH=build/release/python scripts/python_bench.py [--roterr PATH] [--doc]
"""
import argparse
import json
import pathlib
import re
import subprocess
import sys
import tempfile
import time

import numpy as np

import roterr

ROOT = pathlib.Path(__file__).resolve().parent.parent


def best(f, n=5):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


class SoftYaw(roterr.LeafSystem):
    """The soft-yaw rotation vector (docs/own_metric.md) in NumPy; counts
    its calls."""
    calls = 0

    def __init__(self):
        super().__init__()
        self.declare_parameter("yaw_weight", 0.2, low=0.0, high=1.0)
        self.declare_rotation_input("R_WB")
        self.declare_rotation_input("R_WD")
        self.declare_vector_output("e_R_B", 3, self.calc_error)

    def calc_error(self, context):
        SoftYaw.calls += 1
        R_e = context.input("R_WD").T @ context.input("R_WB")
        angle = np.arccos(np.clip((np.trace(R_e) - 1.0) / 2.0, -1.0, 1.0))
        v = np.array([R_e[2, 1] - R_e[1, 2], R_e[0, 2] - R_e[2, 0], R_e[1, 0] - R_e[0, 1]])
        e = v * (angle / (2.0 * np.sin(angle))) if angle > 1e-7 else 0.5 * v
        e[2] *= context.param("yaw_weight")
        return e


def python_blocks(exp2, plugin):
    rows = []
    roterr.load_plugin(plugin)
    roterr.register_block(SoftYaw, "py_soft_yaw")
    rigid = {"plant.type": "rigid_body_quadrotor_plant"}
    runs = {m: roterr.load_diagram(exp2, set=dict(rigid, **{"metric.type": m}))
            for m in ("C", "soft_yaw", "py_soft_yaw")}
    t = {m: best(lambda: roterr.simulate(d), 5) for m, d in runs.items()}
    SoftYaw.calls = 0
    roterr.simulate(runs["py_soft_yaw"])
    calls = SoftYaw.calls
    rows.append(("experiment 2 with the built-in metric C (`roterr.simulate`)",
                 f"{t['C']:.4f} s", ""))
    rows.append(("the same with the soft-yaw metric from the plugin (docs/plugins.md)",
                 f"{t['soft_yaw']:.4f} s", f"{t['soft_yaw'] / t['C']:.2f}x the built-in C's run"))
    per_call = (t["py_soft_yaw"] - t["C"]) / calls
    rows.append((f"the same with it as a `roterr.LeafSystem` in Python ({calls} calls)",
                 f"{t['py_soft_yaw']:.4f} s",
                 f"{t['py_soft_yaw'] / t['C']:.0f}x; {per_call * 1e6:.1f} µs per call more than "
                 "the built-in block"))
    for metric in ("soft_yaw", "py_soft_yaw"):
        spec = {"format": "roterr-sweep", "version": 1, "base": str(exp2),
                "set": dict(rigid, **{"metric.type": metric}),
                "axes": [{"path": "metric.yaw_weight",
                          "values": [0.1 * k for k in range(1, 9)]}]}
        t1 = best(lambda: roterr.sweep(spec, jobs=1), 3)
        t2 = best(lambda: roterr.sweep(spec, jobs=2), 3)
        what = "plugin" if metric == "soft_yaw" else "Python block"
        rows.append((f"a sweep of 8 such runs, the {what}, 1 thread", f"{t1:.3f} s",
                     f"{8 / t1:.3g} runs/s"))
        rows.append((f"the same on 2 threads", f"{t2:.3f} s",
                     f"{8 / t2:.3g} runs/s: {t1 / t2:.2f}x one thread"))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--roterr", default=str(ROOT / "build/release/tools/roterr"))
    ap.add_argument("--doc", action="store_true")
    ap.add_argument("--plugin", default=str(ROOT / "build/release/tests/plugins/soft_yaw.so"),
                    help="the soft_yaw plugin (docs/plugins.md)")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    q = rng.normal(size=(1_000_000, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q2 = rng.normal(size=(1_000_000, 4))
    q2 /= np.linalg.norm(q2, axis=1, keepdims=True)
    rows = []
    for m in ("E", "A"):
        t = best(lambda: roterr.metrics.error(m, q, q2), 3)
        rows.append((f"`metrics.error(\"{m}\", q, q2)`, 10^6 quaternion pairs, one call",
                     f"{t:.3f} s", f"{1e6 / t:.3g} pairs/s"))
    eye = np.eye(3)
    t = best(lambda: [roterr.metrics.error("E", eye, eye) for _ in range(10000)], 3)
    rows.append(("`metrics.error(\"E\", I, I)` called 10^4 times from Python",
                 f"{t:.3f} s", f"{t / 1e4 * 1e6:.2g} µs per call"))
    exp2 = ROOT / "diagrams/paper/exp2_yaw_step.json"
    d = roterr.load_diagram(exp2, set={"plant.type": "rigid_body_quadrotor_plant"})
    t_py = best(lambda: roterr.simulate(d))
    with tempfile.TemporaryDirectory() as tmp:
        walls, procs = [], []
        for _ in range(5):
            t0 = time.perf_counter()
            subprocess.run([args.roterr, "-q", "run", str(exp2), "--out", tmp, "--set",
                            "plant.type=rigid_body_quadrotor_plant"], check=True)
            procs.append(time.perf_counter() - t0)
            walls.append(json.loads((pathlib.Path(tmp) / "run.json").read_text())["wall_time_s"])
    rows.append(("`roterr.simulate` of experiment 2 (rigid body, 5 s, log every 1 ms), "
                 "arrays returned", f"{t_py:.4f} s", ""))
    rows.append(("`roterr run` of the same: its simulation (run.json's wall_time_s)",
                 f"{min(walls):.4f} s", f"Python / CLI simulation: {t_py / min(walls):.2f}"))
    rows.append(("`roterr run` of the same: the whole process (load, run, write CSV)",
                 f"{min(procs):.4f} s", ""))
    def metric_a(R_WB, R_WD):
        R_e = R_WD.T @ R_WB
        S = 0.5 * (R_e - R_e.T)
        return [S[2, 1], S[0, 2], S[1, 0]]

    d_py = roterr.load_diagram(exp2, set={"plant.type": "rigid_body_quadrotor_plant"},
                               metric=metric_a)
    d_a = roterr.load_diagram(exp2, set={"plant.type": "rigid_body_quadrotor_plant",
                                         "metric.type": "A"})
    t_metric_py = best(lambda: roterr.simulate(d_py), 3)
    t_metric_c = best(lambda: roterr.simulate(d_a), 3)
    rows.append(("the same run with metric A written in Python (`load_diagram(..., metric=f)`)",
                 f"{t_metric_py:.3f} s",
                 f"{t_metric_py / t_metric_c:.0f}x the built-in A's run"))
    rows += python_blocks(exp2, args.plugin)
    import platform
    machine = "unknown"
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            machine = line.split(":", 1)[1].strip()
            break
    table = (f"<!-- Generated by scripts/python_bench.py: roterr {roterr.__version__} "
             f"({roterr.git_revision}), {machine}, Python {platform.python_version()} -->\n"
             "| what | time (best of 5, or 3) | rate |\n|---|---:|---:|\n")
    for r in rows:
        table += "| " + " | ".join(r) + " |\n"
    print(table)
    if args.doc:
        doc = ROOT / "docs/python.md"
        text = doc.read_text()
        new = f"<!-- BEGIN python: bench -->\n{table}<!-- END python: bench -->\n"
        if "<!-- BEGIN python: bench -->" not in text:
            sys.exit("docs/python.md has no bench block")
        text = re.sub(r"<!-- BEGIN python: bench -->\n.*?<!-- END python: bench -->\n",
                      lambda _: new, text, flags=re.S)
        doc.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
