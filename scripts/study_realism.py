#!/usr/bin/python3
"""The realism study: do the paper's findings survive a real vehicle?

Runs every sweep in diagrams/sweeps/realism/ (the paper's three experiments
under six conditions: ideal, motors, saturation, wind, noisy, all; every
metric; 20 seeds where a condition is random) with the built tool
(build/release/tools/roterr unless --roterr is given) into --out (default
out/realism), then writes there:

  realism_measures.csv  per experiment, condition and metric: runs, and the
                        mean and standard deviation over the seeds of each
                        measure below;
  realism_findings.csv  per condition and finding: in how many seeds it holds;
  realism.md            both as tables;
  realism_<exp>.png/svg the measure per metric and condition (mean, with the
                        seeds' standard deviation as error bars).

Measures (from each run's sweep row): tilt_settling_time_s (the tilt
error stays within 5 deg to the end), max_horizontal_path_error_m
(top-view distance from the start-goal line; |x| in experiment 2) and
final_position_error_m.

The paper's findings, checked per seed:
  F1  experiment 1: A's attitude settles at least 1.1x later than each of
      B's, C's and E's
  F2  experiment 1: B and E fly the same run (settling times within 1 ms,
      path errors within 1 mm)
  F3  experiment 2: E and G keep |x| under half of the smallest of A, B, C, F
  F4  experiment 3: E and G stay nearer the diagonal than half of the
      smallest of A, B, C

--doc also replaces the `<!-- BEGIN realism: NAME -->` blocks of
docs/robustness.md and copies the figures to docs/figures/robustness/.
--check recomputes the findings and exits 1 when any count differs by more
than one seed from docs/robustness.md's (ctest's realism_findings test).

Usage: scripts/study_realism.py [--roterr PATH] [--out DIR] [--doc | --check]
"""
import argparse
import csv
import json
import math
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXPERIMENTS = ["exp1_direction_change", "exp2_yaw_step", "exp3_diagonal"]
CONDITIONS = ["ideal", "motors", "saturation", "wind", "noisy", "all"]
METRICS = ["A", "B", "C", "D", "E", "F", "G", "ZYX"]
MEASURES = [("tilt_settling_time_s", "attitude settling (tilt error < 5 deg to the end) [s]"),
            ("max_horizontal_path_error_m", "path error, top view [m]"),
            ("final_position_error_m", "final position error [m]")]
FINDINGS = [
    ("F1", "exp1: A's attitude settles >= 1.1x later than B's, C's and E's"),
    ("F2", "exp1: B and E give the same run (within 1 ms and 1 mm)"),
    ("F3", "exp2: E, G stray in x less than half as far as the best of A, B, C, F"),
    ("F4", "exp3: E, G stay < half as far from the diagonal as the best of A, B, C"),
]
BLOCK = re.compile(r"<!-- BEGIN realism: (\w+) -->\n.*?<!-- END realism: \1 -->\n", re.S)


def run_sweeps(roterr, out):
    for exp in EXPERIMENTS:
        for cond in CONDITIONS:
            subprocess.run([roterr, "-q", "sweep", f"diagrams/sweeps/realism/{exp}_{cond}.json",
                            "--out", str(out / f"{exp}_{cond}"), "--no-plot", "--worst", "0",
                            "--progress", "never"], check=True, cwd=ROOT)


def load(out):
    """rows[(exp, cond)][seed][metric] = row"""
    rows = {}
    for exp in EXPERIMENTS:
        for cond in CONDITIONS:
            with open(out / f"{exp}_{cond}" / "sweep.csv", newline="") as f:
                by_seed = {}
                for r in csv.DictReader(f):
                    by_seed.setdefault(r.get("seed", "0"), {})[r["metric.type"]] = r
            rows[(exp, cond)] = by_seed
    return rows


def num(r, key):
    s = r[key]
    return float(s) if s != "" else math.inf


def stats(values):
    finite = [v for v in values if math.isfinite(v)]
    if len(finite) < len(values):
        return math.nan, math.nan, len(values) - len(finite)
    mean = sum(finite) / len(finite)
    sd = math.sqrt(sum((v - mean) ** 2 for v in finite) / (len(finite) - 1)) if len(finite) > 1 else 0
    return mean, sd, 0


def findings(rows):
    """counts[cond][F] = (seeds where it holds, seeds, mean ratio): the
    ratio is the finding's margin (F1: A's settling time over the slowest of
    B, C, E; F2: the larger difference of B and E in ms and mm; F3, F4: the
    worse of E, G over the best of the others)."""
    counts = {}
    settle = "tilt_settling_time_s"
    path = "max_horizontal_path_error_m"

    def count(seeds, ratio, holds):
        rs = [ratio(seed) for seed in seeds.values()]
        finite = [r for r in rs if math.isfinite(r)]
        mean = sum(finite) / len(finite) if finite else math.nan
        return sum(holds(r) for r in rs), len(rs), mean

    for cond in CONDITIONS:
        c = {}
        s1 = rows[("exp1_direction_change", cond)]
        c["F1"] = count(s1, lambda seed: num(seed["A"], settle) /
                        max(num(seed[x], settle) for x in "BCE"), lambda r: r >= 1.1)

        def differ(seed):
            # In units of the tolerance: 1 ms of settling time, 1 mm of path.
            d = [abs(num(seed["B"], settle) - num(seed["E"], settle)) / 1e-3,
                 abs(num(seed["B"], path) - num(seed["E"], path)) / 1e-3]
            return max(d) if all(math.isfinite(x) for x in d) else math.inf
        c["F2"] = count(s1, differ, lambda r: r <= 1)
        s2 = rows[("exp2_yaw_step", cond)]
        c["F3"] = count(s2, lambda seed: max(num(seed[x], path) for x in "EG") /
                        min(num(seed[x], path) for x in "ABCF"), lambda r: r < 0.5)
        s3 = rows[("exp3_diagonal", cond)]
        c["F4"] = count(s3, lambda seed: max(num(seed[x], path) for x in "EG") /
                        min(num(seed[x], path) for x in "ABC"), lambda r: r < 0.5)
        counts[cond] = c
    return counts


def fmt(mean, sd, failed):
    if failed:
        return f"{failed} not settled"
    return f"{mean:.3g} ± {sd:.2g}" if sd > 0 else f"{mean:.3g}"


def provenance(out):
    j = json.loads((out / "exp1_direction_change_ideal" / "sweep.json").read_text())
    return (f"<!-- Generated by scripts/study_realism.py: roterr {j['roterr_version']} "
            f"({j['git_revision']}), {j['machine']} -->\n")


def tables(rows, counts, out):
    blocks = {}
    t = provenance(out)
    t += "| finding | " + " | ".join(CONDITIONS) + " |\n|---|" + "---:|" * len(CONDITIONS) + "\n"
    for f, text in FINDINGS:
        cells = []
        for cond in CONDITIONS:
            k, n, ratio = counts[cond][f]
            verdict = " holds" if k == n else " breaks" if k == 0 else ""
            cells.append(f"{k}/{n}{verdict} ({ratio:.3g})")
        t += f"| {f}: {text} | " + " | ".join(cells) + " |\n"
    blocks["findings"] = t
    csv_rows = [["experiment", "condition", "metric", "runs"] +
                [f"{m}_{s}" for m, _ in MEASURES for s in ("mean", "sd", "not_settled")]]
    for exp in EXPERIMENTS:
        t = provenance(out)
        key, label = (MEASURES[0] if exp.startswith("exp1") else MEASURES[1])
        t += f"{label}, mean ± standard deviation over the seeds:\n\n"
        t += "| metric | " + " | ".join(CONDITIONS) + " |\n|---|" + "---:|" * len(CONDITIONS) + "\n"
        for m in METRICS:
            cells = []
            for cond in CONDITIONS:
                vals = [num(seed[m], key) for seed in rows[(exp, cond)].values()]
                cells.append(fmt(*stats(vals)))
            t += f"| {m} | " + " | ".join(cells) + " |\n"
        blocks[exp] = t
        for cond in CONDITIONS:
            for m in METRICS:
                seeds = rows[(exp, cond)]
                row = [exp, cond, m, str(len(seeds))]
                for key, _ in MEASURES:
                    mean, sd, failed = stats([num(seed[m], key) for seed in seeds.values()])
                    row += [f"{mean:.9g}", f"{sd:.9g}", str(failed)]
                csv_rows.append(row)
    with open(out / "realism_measures.csv", "w", newline="") as f:
        csv.writer(f).writerows(csv_rows)
    with open(out / "realism_findings.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["condition", "finding", "holds_in", "seeds", "mean_ratio"])
        for cond in CONDITIONS:
            for fid, _ in FINDINGS:
                k, n, ratio = counts[cond][fid]
                w.writerow([cond, fid, k, n, f"{ratio:.9g}"])
    return blocks


def figures(rows, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    for exp in EXPERIMENTS:
        key, label = (MEASURES[0] if exp.startswith("exp1") else MEASURES[1])
        fig, ax = plt.subplots(figsize=(11, 4.2))
        width = 0.8 / len(CONDITIONS)
        for j, cond in enumerate(CONDITIONS):
            means, sds = [], []
            for m in METRICS:
                mean, sd, failed = stats([num(seed[m], key) for seed in rows[(exp, cond)].values()])
                means.append(mean if not failed else 0)
                sds.append(sd if not failed else 0)
            xs = [i + (j - (len(CONDITIONS) - 1) / 2) * width for i in range(len(METRICS))]
            ax.bar(xs, means, width, yerr=sds, capsize=2, label=cond)
        ax.set_xticks(range(len(METRICS)))
        ax.set_xticklabels(METRICS)
        ax.set_xlabel("metric")
        ax.set_ylabel(label)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(ncol=len(CONDITIONS), fontsize="small", frameon=False)
        ax.set_title(f"{exp}: {label} per metric and condition (error bars: seeds' sd)")
        fig.tight_layout()
        for ext in ("png", "svg"):
            metadata = {"Date": None} if ext == "svg" else {"Software": None}
            fig.savefig(out / f"realism_{exp}.{ext}", dpi=100, metadata=metadata)
        plt.close(fig)


def doc_counts(text):
    counts = {}
    for block in BLOCK.finditer(text):
        if block.group(1) != "findings":
            continue
        for line in block.group(0).splitlines():
            if not line.startswith("| F"):
                continue
            cells = [c.strip() for c in line.strip("|").split("|")]
            fid = cells[0].split(":")[0]
            for cond, cell in zip(CONDITIONS, cells[1:]):
                counts[(cond, fid)] = int(cell.split("/")[0])
    return counts


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--roterr", default=str(ROOT / "build/release/tools/roterr"))
    ap.add_argument("--out", default=None)
    ap.add_argument("--doc", action="store_true")
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    tmp = None
    if args.out:
        out = pathlib.Path(args.out)
    elif args.check:
        tmp = tempfile.TemporaryDirectory()
        out = pathlib.Path(tmp.name)
    else:
        out = ROOT / "out/realism"
    out.mkdir(parents=True, exist_ok=True)
    run_sweeps(args.roterr, out)
    rows = load(out)
    counts = findings(rows)
    blocks = tables(rows, counts, out)
    md = "# Realism study\n\n" + "".join(f"## {n}\n\n{b}\n" for n, b in blocks.items())
    (out / "realism.md").write_text(md)
    if args.check:
        documented = doc_counts((ROOT / "docs/robustness.md").read_text())
        bad = []
        for cond in CONDITIONS:
            for fid, _ in FINDINGS:
                k = counts[cond][fid][0]
                d = documented.get((cond, fid))
                if d is None or abs(k - d) > 1:
                    bad.append(f"{fid} under {cond}: {k} seeds now, {d} in docs/robustness.md")
        if bad:
            print("realism findings moved:\n  " + "\n  ".join(bad), file=sys.stderr)
            return 1
        print(f"realism findings: every count within one seed of docs/robustness.md")
        return 0
    figures(rows, out)
    if args.doc:
        doc = ROOT / "docs/robustness.md"
        text = doc.read_text()
        for name, body in blocks.items():
            new = f"<!-- BEGIN realism: {name} -->\n{body}<!-- END realism: {name} -->\n"
            if f"<!-- BEGIN realism: {name} -->" not in text:
                sys.exit(f"study_realism: docs/robustness.md has no block '{name}'")
            text = re.sub(rf"<!-- BEGIN realism: {name} -->\n.*?<!-- END realism: {name} -->\n",
                          lambda _: new, text, flags=re.S)
        doc.write_text(text)
        figs = ROOT / "docs/figures/robustness"
        figs.mkdir(parents=True, exist_ok=True)
        for exp in EXPERIMENTS:
            shutil.copy(out / f"realism_{exp}.png", figs / f"realism_{exp}.png")
    print(f"wrote realism.md, realism_measures.csv, realism_findings.csv and figures in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
