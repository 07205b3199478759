#!/usr/bin/python3
"""Draws the response curves written by `roterr metrics curve`.

Reads metrics_roll.csv, metrics_yaw.csv and metrics_combined.csv from --dir
and writes metrics_curves.png and metrics_curves.svg there: one column per
case, rows |e_R|, tilt part |e_R,xy| and yaw part |e_R,z|, one line per
metric. Exits 3 when matplotlib cannot be imported (the tool turns that into
a message naming the Debian package), 2 for a bad or missing CSV file.
"""

import argparse
import csv
import os
import sys

import metric_style

EXIT_NO_MATPLOTLIB = 3

CASES = [
    ("metrics_roll.csv", "pure roll error", "roll error about body x [deg]"),
    ("metrics_yaw.csv", "pure yaw error", "yaw error about body z [deg]"),
    ("metrics_combined.csv", "tilt error with a 90 deg yaw error",
     "tilt error about body x [deg]"),
]
ROWS = [
    ("norm", "|e_R|"),
    ("tilt", "tilt part |e_R,xy|"),
    ("yaw", "yaw part |e_R,z|"),
]
# Colours and line styles: tools/metric_style.py, as in every figure.
# Drawn in this order, wide to narrow, so that curves that coincide over
# part of the range (A and D below 90 deg) stay visible; curves that
# coincide over the whole range (B and E; C, G and ZYX) are also dashed in
# turns and named in their panel (metric_style.plot_lines).
WIDTHS = {"A": 4.0, "B": 3.4, "C": 3.4, "D": 2.2, "E": 1.8, "F": 1.8, "G": 1.4,
          "ZYX": 1.6}


def fail(message):
    print(f"plot_metrics.py: {message}", file=sys.stderr)
    sys.exit(2)


def read_csv(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail(f"cannot read {path}: {e.strerror}")
    if len(rows) < 2:
        fail(f"{path} has no data rows")
    header = rows[0]
    try:
        columns = {name: [float(r[i]) for r in rows[1:]]
                   for i, name in enumerate(header)}
    except (ValueError, IndexError):
        fail(f"{path} is not a table of numbers")
    return columns


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--dir", required=True,
                        help="folder with the CSV files, and for the figure")
    parser.add_argument("--names", default="",
                        help="letter:name pairs, comma-separated, for labels")
    parser.add_argument("--a-yaw", default="0.5", help="a_yaw of metric F")
    parser.add_argument("--d-yaw", default="sin", help="yaw term of metric D")
    args = parser.parse_args()

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"plot_metrics.py: cannot import matplotlib ({e}); install the "
              "Debian package python3-matplotlib", file=sys.stderr)
        return EXIT_NO_MATPLOTLIB

    names = dict(p.split(":", 1) for p in args.names.split(",") if ":" in p)
    data = [read_csv(os.path.join(args.dir, f)) for f, _, _ in CASES]
    letters = [c[:-len("_norm")] for c in data[0] if c.endswith("_norm")]

    # Same bytes for the same data: no date in the SVG, fixed element ids.
    plt.rcParams["svg.hashsalt"] = "roterr"
    fig, axes = plt.subplots(len(ROWS), len(CASES), figsize=(15, 11),
                             sharex=True, sharey="row", squeeze=False)
    # One y range per row, from all its panels (a row of zeros must not
    # squash the others).
    row_top = [max(max(max(t[f"{L}_{part}"]) for L in letters) for t in data)
               for part, _ in ROWS]
    for col, ((_, title, xlabel), table) in enumerate(zip(CASES, data)):
        for row, (part, ylabel) in enumerate(ROWS):
            ax = axes[row][col]
            curves = []
            for i, letter in enumerate(letters):
                label = letter
                if letter in names:
                    label += " " + names[letter]
                if letter == "F":
                    label += f" (a_yaw={args.a_yaw})"
                if letter == "D":
                    label += f" (yaw: {args.d_yaw})"
                curves.append((letter, table["angle_deg"], table[f"{letter}_{part}"],
                               dict(metric_style.style(letter, i), label=label,
                                    linewidth=WIDTHS.get(letter, 1.4))))
            notes = metric_style.plot_lines(ax, curves)
            if notes:
                ax.text(0.02, 0.98, "\n".join(notes), transform=ax.transAxes,
                        ha="left", va="top", fontsize="small", fontstyle="italic",
                        bbox=dict(facecolor="white", edgecolor="none", alpha=0.8))
            ax.set_xlim(0, 180)
            ax.set_xticks(range(0, 181, 30))
            ax.set_ylim(0, 1.05 * max(row_top[row], 1e-3))
            ax.grid(True, alpha=0.3)
            if row == 0:
                ax.set_title(title)
            if row == len(ROWS) - 1:
                ax.set_xlabel(xlabel)
            if col == 0:
                ax.set_ylabel(ylabel)
    # The legend shows each metric's own style (a panel may have dashed it
    # over a coincident curve).
    from matplotlib.lines import Line2D
    _, labels = axes[0][0].get_legend_handles_labels()
    handles = [Line2D([], [], **metric_style.style(letter, i),
                      linewidth=WIDTHS.get(letter, 1.4))
               for i, letter in enumerate(letters)]
    fig.legend(handles, labels, loc="lower center", ncol=4, frameon=False,
               fontsize="medium")
    fig.suptitle("Rotation error metrics of Table I: response to roll, yaw "
                 "and combined errors (R_des = I, e_R in the body frame)")
    fig.tight_layout(rect=(0, 0.07, 1, 0.97))
    for ext in ("png", "svg"):
        out = os.path.join(args.dir, f"metrics_curves.{ext}")
        metadata = {"Date": None} if ext == "svg" else {"Software": None}
        fig.savefig(out, dpi=110, metadata=metadata)
    return 0


if __name__ == "__main__":
    sys.exit(main())
