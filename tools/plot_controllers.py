#!/usr/bin/python3
"""Figures of `roterr reproduce --controllers`: the paper's three experiments
flown by each controller beside the paper's law with metrics A and E (the
two the controllers are closest to, docs/controllers.md).

Reads DIR/runs/<experiment>_<label>.csv and writes DIR/figures/
controllers_<experiment>.png and .svg. Exit code 3 when matplotlib is
missing.
"""
import argparse
import csv
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.stderr.write("plot_controllers.py: matplotlib is missing "
                     "(Debian package python3-matplotlib)\n")
    sys.exit(3)

import numpy as np  # noqa: E402  (a dependency of matplotlib)

import metric_style  # noqa: E402  (one colour per metric and controller)

COLUMNS = ["time_s", "x_m", "y_m", "z_m", "roll_deg", "yaw_deg"]
# The paper's law is drawn with these metrics, for reference.
REFERENCE_METRICS = ["A", "E"]


def read_run(path, every=5):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1::every]
    index = {name: i for i, name in enumerate(header)}
    return {name: np.array([float(r[index[name]]) for r in data]) for name in COLUMNS}


def label(name):
    return f"paper, metric {name}" if name in metric_style.METRICS else name


def plot(ax, runs, x, y, labelled):
    curves = []
    for name, r in runs.items():
        kw = dict(metric_style.style(name),
                  linewidth=1.0 if name in REFERENCE_METRICS else 1.6)
        if labelled:
            kw["label"] = label(name)
        curves.append((name, r[x], r[y], kw))
    return metric_style.plot_lines(ax, curves)


def save(fig, out_dir, name):
    fig.savefig(os.path.join(out_dir, name + ".png"), dpi=130, pil_kwargs={"compress_level": 1})
    fig.savefig(os.path.join(out_dir, name + ".svg"), dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--controllers", required=True, help="comma-separated, as given to roterr")
    args = ap.parse_args()
    names = REFERENCE_METRICS + [c for c in args.controllers.split(",") if c != "paper"]
    out_dir = os.path.join(args.dir, "figures")
    os.makedirs(out_dir, exist_ok=True)
    views = {
        "exp1_direction_change": ("Exp. 1: direction change",
                                  [("y_m", "z_m", "side view", "y (m)", "z (m)"),
                                   ("time_s", "roll_deg", "roll over time", "time (s)",
                                    "roll (deg)")]),
        "exp2_yaw_step": ("Exp. 2: 3 m step in y with a 90 deg yaw step",
                          [("y_m", "x_m", "top view: x should stay at 0", "y (m)", "x (m)"),
                           ("time_s", "yaw_deg", "yaw over time", "time (s)", "yaw (deg)")]),
        "exp3_diagonal": ("Exp. 3: diagonal step to (3, 3, 0)",
                          [("x_m", "y_m", "top view", "x (m)", "y (m)"),
                           ("time_s", "z_m", "height over time", "time (s)", "z (m)")]),
    }
    for key, (title, panels) in views.items():
        runs = {n: read_run(os.path.join(args.dir, "runs", f"{key}_{n}.csv")) for n in names}
        fig, axes = plt.subplots(len(panels), 1, figsize=(7.5, 4 * len(panels)))
        fig.subplots_adjust(left=0.11, right=0.97, bottom=0.07, top=0.93, hspace=0.32)
        for i, (ax, (x, y, sub, xl, yl)) in enumerate(zip(axes, panels)):
            notes = plot(ax, runs, x, y, labelled=i == 0)
            if key == "exp3_diagonal" and i == 0:
                ax.plot([0, 3], [0, 3], color="k", lw=0.8, ls="--", label="straight line")
            ax.set_xlabel(xl)
            ax.set_ylabel(yl)
            ax.set_title((title + "\n" if i == 0 else "") + sub)
            ax.grid(alpha=0.3)
            metric_style.legend_with_notes(ax, notes, fontsize=8, ncol=2 if i == 0 else 1)
        save(fig, out_dir, "controllers_" + key)
    return 0


if __name__ == "__main__":
    sys.exit(main())
