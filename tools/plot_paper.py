#!/usr/bin/python3
"""Figures of `roterr reproduce`: Fig. 2-4 of the paper and |e_R| over time.

Reads DIR/runs/<experiment>_<letter>.csv (written by roterr), or with
--stdin the same columns as roterr reproduce sends them (it starts this
script before simulating, so that importing matplotlib overlaps the runs),
and writes DIR/figures/*.png and *.svg. Exit code 3 when matplotlib is
missing, 4 when the --stdin data ends early (roterr stopped).
"""
import argparse
import csv
import multiprocessing
import os
import signal
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    # Titles at the top of their axes: the figures have no tick labels
    # above the axes, so matplotlib's automatic title placement (which
    # measures the axes' labels to lift a title clear of them) puts them
    # there too; the PNGs are the same pixels without it, drawn about 5 %
    # faster.
    matplotlib.rcParams["axes.titley"] = 1.0
except ImportError:
    sys.stderr.write("plot_paper.py: matplotlib is missing "
                     "(Debian package python3-matplotlib)\n")
    sys.exit(3)

EXPERIMENTS = [
    ("exp1_direction_change", "Exp. 1: direction change"),
    ("exp2_yaw_step", "Exp. 2: position step with a 90 deg yaw step"),
    ("exp3_diagonal", "Exp. 3: diagonal step to (3, 3, 0)"),
]
# The metrics each of the paper's figures shows; the others are drawn thin.
PAPER_METRICS = {
    "exp1_direction_change": {"A", "B", "C", "E"},
    "exp2_yaw_step": {"A", "B", "C", "E", "F", "G", "ZYX"},
    "exp3_diagonal": {"A", "B", "C", "E", "F", "G", "ZYX"},
}

import numpy as np  # noqa: E402  (a dependency of matplotlib)

# Colours and line styles of the metrics, and the marking of curves that
# coincide (B and E in Fig. 2, for one): shared with the other figures.
import metric_style  # noqa: E402

# The columns the figures use, in the order roterr sends them (--stdin).
COLUMNS = ["time_s", "x_m", "y_m", "z_m", "roll_deg", "eR_x", "eR_y", "eR_z"]
# Runs received on stdin: {experiment key: {letter: {column: array}}}.
RECEIVED = {}
ARGS_STDIN = [False]  # whether the data came from roterr on stdin


def read_run(path, every=5):
    """The run's columns, every `every`-th sample (5 ms at the 1 ms log)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1::every]
    index = {name: i for i, name in enumerate(header)}
    return {name: np.array([float(r[index[name]]) for r in data]) for name in COLUMNS}


def read_stdin():
    """The runs roterr reproduce sends; False if the data ends early."""
    stream = sys.stdin.buffer
    while True:
        line = stream.readline()
        if not line:
            return False
        if line == b"END\n":
            return True
        key, letter, n = line.decode().split()
        size = int(n) * len(COLUMNS) * 8
        raw = stream.read(size)
        if len(raw) != size:
            return False
        table = np.frombuffer(raw, dtype="<f8").reshape(int(n), len(COLUMNS))
        RECEIVED.setdefault(key, {})[letter] = {
            name: table[:, k] for k, name in enumerate(COLUMNS)}


def style(letter, key, index=0):
    """The metric's colour and line style; thinner and lighter when the
    paper's figure does not show it."""
    # A metric of one's own (a plugin's) is what the user came to see.
    in_paper = letter in PAPER_METRICS[key] or letter not in metric_style.METRICS
    return dict(metric_style.style(letter, index),
                linewidth=1.8 if in_paper else 1.0,
                alpha=1.0 if in_paper else 0.7)


def plot(ax, key, metrics, runs, x, y, labelled=False):
    """One line per metric of runs[letter][x] against [y]; returns the
    notes on the curves that coincide (metric_style.plot_lines)."""
    curves = []
    # Metrics of one's own take the extra colours in turn.
    extra = [letter for letter, _ in metrics if letter not in metric_style.COLORS]
    for letter, name in metrics:
        r = runs[letter]
        kw = style(letter, key, extra.index(letter) if letter in extra else 0)
        if labelled:
            kw["label"] = label(letter, name)
        curves.append((letter, x(r) if callable(x) else r[x],
                       y(r) if callable(y) else r[y], kw))
    return metric_style.plot_lines(ax, curves)


def legend(ax, notes, **kwargs):
    """The axes' legend, with the coincidence notes (alone when the axes
    has no labelled curves)."""
    metric_style.legend_with_notes(ax, notes, fontsize=8, **kwargs)


# The process that started this script (in workers too: set at import in
# the main process, before the pool forks).
PARENT = os.getppid()


def parent_gone():
    try:
        os.kill(PARENT, 0)
        return False
    except ProcessLookupError:
        return True
    except PermissionError:
        return False


def save(fig, out_dir, name):
    if ARGS_STDIN[0] and parent_gone():
        plt.close(fig)  # roterr is gone (interrupted): leave its folder alone
        return
    # zlib level 1 for the PNGs: the same pixels (PNG is lossless), some
    # 15 % larger, written faster than at the default level 6.
    fig.savefig(os.path.join(out_dir, name + ".png"), dpi=130,
                pil_kwargs={"compress_level": 1})
    fig.savefig(os.path.join(out_dir, name + ".svg"), dpi=130)
    plt.close(fig)


def label(letter, name):
    return f"{letter} ({name})"


def read_experiment(run_dir, key, metrics):
    if key in RECEIVED:
        return {letter: RECEIVED[key][letter] for letter, _ in metrics}
    return {letter: read_run(os.path.join(run_dir, "runs", f"{key}_{letter}.csv"))
            for letter, _ in metrics}


def fig2(run_dir, out_dir, metrics):
    """Side view (y-z) and roll over time."""
    key = "exp1_direction_change"
    runs = read_experiment(run_dir, key, metrics)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.5, 8))
    fig.subplots_adjust(left=0.1, right=0.97, bottom=0.07, top=0.92, hspace=0.3)
    notes1 = plot(ax1, key, metrics, runs, "y_m", "z_m", labelled=True)
    notes2 = plot(ax2, key, metrics, runs, "time_s", "roll_deg")
    ax1.plot([0], [0], "ko", ms=4)
    ax1.plot([3], [0], "k*", ms=10, label="goal")
    ax1.set_xlabel("y (m)")
    ax1.set_ylabel("z (m)")
    ax1.set_title("Fig. 2: direction change, side view\n"
                  "(start at the origin with v0 = -5 m/s along y and 80 deg roll)")
    ax1.grid(alpha=0.3)
    legend(ax1, notes1, ncol=2)
    legend(ax2, notes2)
    ax2.axhspan(-5, 5, color="0.9", zorder=0)
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("roll (deg)")
    ax2.set_title("roll over time (grey band: |roll| < 5 deg)")
    ax2.grid(alpha=0.3)
    save(fig, out_dir, "fig2_direction_change")


def fig3(run_dir, out_dir, metrics):
    """Side view (y-z), top view (x-y) and x over time."""
    key = "exp2_yaw_step"
    runs = read_experiment(run_dir, key, metrics)
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 10))
    fig.subplots_adjust(left=0.1, right=0.97, bottom=0.05, top=0.96, hspace=0.35)
    notes = [plot(axes[0], key, metrics, runs, "y_m", "z_m", labelled=True),
             plot(axes[1], key, metrics, runs, "y_m", "x_m"),
             plot(axes[2], key, metrics, runs, "time_s", "x_m")]
    axes[0].set_xlabel("y (m)")
    axes[0].set_ylabel("z (m)")
    axes[0].set_title("Fig. 3: 3 m step in y with a 90 deg yaw step, side view")
    legend(axes[0], notes[0], ncol=2)
    legend(axes[1], notes[1])
    legend(axes[2], notes[2])
    axes[1].set_xlabel("y (m)")
    axes[1].set_ylabel("x (m)")
    axes[1].set_title("top view: x should stay at 0")
    axes[2].set_xlabel("time (s)")
    axes[2].set_ylabel("x (m)")
    axes[2].set_title("x over time")
    for ax in axes:
        ax.grid(alpha=0.3)
    save(fig, out_dir, "fig3_yaw_step")


def fig4(run_dir, out_dir, metrics):
    """Top view of the diagonal step."""
    key = "exp3_diagonal"
    runs = read_experiment(run_dir, key, metrics)
    fig, ax = plt.subplots(figsize=(7, 7))
    fig.subplots_adjust(left=0.1, right=0.97, bottom=0.08, top=0.94)
    ax.plot([0, 3], [0, 3], color="k", lw=0.8, ls="--", label="straight line")
    notes = plot(ax, key, metrics, runs, "x_m", "y_m", labelled=True)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Fig. 4: diagonal step to (3, 3, 0), top view")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    legend(ax, notes)
    save(fig, out_dir, "fig4_diagonal")


def fig_error(run_dir, out_dir, metrics, key, title):
    """|e_R| over time for one experiment."""
    runs = read_experiment(run_dir, key, metrics)
    fig, ax = plt.subplots(figsize=(7.5, 4))
    fig.subplots_adjust(left=0.1, right=0.97, bottom=0.13, top=0.9)
    notes = plot(ax, key, metrics, runs, "time_s",
                 lambda r: np.sqrt(r["eR_x"] ** 2 + r["eR_y"] ** 2 + r["eR_z"] ** 2),
                 labelled=True)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("|e_R| (metric's own units)")
    ax.set_title(f"{title}: attitude error magnitude")
    ax.set_xlim(0, 2.5)
    ax.grid(alpha=0.3)
    legend(ax, notes, ncol=2)
    save(fig, out_dir, f"eR_{key}")


def draw(job):
    """One figure; run in a worker process."""
    function, args = job
    function(*args)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--names", required=True,
                    help="comma-separated LETTER:name pairs, in plot order")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="figures drawn at once (default: the core count)")
    ap.add_argument("--stdin", action="store_true",
                    help="read the runs from standard input (roterr reproduce)")
    args = ap.parse_args()
    if args.stdin:
        ARGS_STDIN[0] = True
        # roterr handles Ctrl-C; its end closes our input.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if not read_stdin():
            return 4
    metrics = [tuple(p.split(":", 1)) for p in args.names.split(",")]
    out_dir = os.path.join(args.dir, "figures")
    os.makedirs(out_dir, exist_ok=True)

    # Fixed margins instead of a layout engine (which measured every text
    # element again and took a third of the time). Fonts are loaded once
    # here, before the workers fork, rather than once in each worker.
    warm = plt.figure(figsize=(1, 1))
    warm.text(0.5, 0.5, "warm-up $x$")
    warm.canvas.draw()
    plt.close(warm)
    # Each figure renders on its own: drawing is most of the time, and the
    # figures are independent.
    common = (args.dir, out_dir, metrics)
    jobs = [(fig2, common), (fig3, common), (fig4, common)]
    jobs += [(fig_error, common + (key, title)) for key, title in EXPERIMENTS]
    if args.jobs > 1:
        with multiprocessing.get_context("fork").Pool(min(args.jobs, len(jobs))) as pool:
            pool.map(draw, jobs, chunksize=1)
    else:
        for job in jobs:
            draw(job)
    return 0


if __name__ == "__main__":
    code = main()
    # Every figure is written and closed by now: skip the interpreter's
    # teardown of matplotlib and numpy, a tenth of a second or more here.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(int(code or 0))
