#!/usr/bin/python3
"""Draws the figures of a sweep written by `roterr sweep`.

Reads sweep.csv and writes into --out, as PNG and SVG:
  sweep_settling_vs_angle: settling time against the initial attitude error
      angle per group (median of the converged runs in 10 deg bins, with the
      10-90 % band), and the failure rate per bin below; only when the runs
      fill at least 2 bins. This is how an attitude (quaternion) axis is
      shown: by the rotation angle, not by its components;
  sweep_map: per group, 10 deg cells of the initial (tilt error, yaw
      error) coloured by their median settling time, cells with failures
      outlined in red with the percentage failed; only when the runs fill
      at least 2 tilt and 2 yaw cells;
  sweep_settling_cdf: per group, the share of all runs settled by time t;
  sweep_by_<axis>: for each numeric axis of 2 to 200 values (not the
      components .qw .qx .qy .qz of an attitude), the path error and the
      settling time against it, per group (the median where several runs
      share a value).
Groups are the values of the --group column(s) (a prefix: metric.type);
metrics keep their colours of tools/metric_style.py, and curves that
coincide are dashed and named in the legend.
Exits 3 when matplotlib cannot be imported, 2 for a bad or missing CSV.
"""

import argparse
import csv
import math
import os
import sys

import metric_style

EXIT_NO_MATPLOTLIB = 3
# The columns of an attitude axis: its quaternion's components, which mean
# nothing one at a time (the rotation angle is sweep_settling_vs_angle's x).
QUATERNION_PARTS = (".qw", ".qx", ".qy", ".qz")


def fail(message):
    print(f"plot_sweep.py: {message}", file=sys.stderr)
    sys.exit(2)


def read_rows(path, group):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail(f"cannot read {path}: {e.strerror}")
    if len(rows) < 2:
        fail(f"{path} has no runs")
    header = rows[0]
    need = ["converged", "settling_time_s", "initial_attitude_error_deg",
            "initial_tilt_error_deg", "initial_yaw_error_deg", "max_path_error_m"]
    for n in need:
        if n not in header:
            fail(f"{path} has no column {n}")
    col = {n: header.index(n) for n in need}
    gcols = [i for i, n in enumerate(header)
             if group != "group" and (n == group or n.startswith(group + "."))]
    runs = []
    for r in rows[1:]:
        if len(r) != len(header):
            fail(f"{path}: a row has {len(r)} cells, the header {len(header)}")
        def num(name):
            s = r[col[name]]
            return float(s) if s else math.nan
        runs.append(dict(
            group=" ".join(r[i] for i in gcols) if gcols else "all",
            converged=r[col["converged"]] == "1",
            settling=num("settling_time_s"),
            angle=num("initial_attitude_error_deg"),
            tilt=num("initial_tilt_error_deg"),
            yaw=num("initial_yaw_error_deg"),
            path=num("max_path_error_m")))
    # Numeric axis columns with 2 to 200 distinct values, but not the
    # components of an attitude.
    names = header[1:header.index("converged")]
    attitudes = {n[:-3] for n in names if n.endswith(QUATERNION_PARTS) and
                 all(n[:-3] + q in names for q in QUATERNION_PARTS)}
    axis_columns = {}
    for i in range(1, header.index("converged")):
        if i in gcols or (header[i].endswith(QUATERNION_PARTS) and
                          header[i][:-3] in attitudes):
            continue
        try:
            values = [float(r[i]) for r in rows[1:]]
        except ValueError:
            continue
        if 2 <= len(set(values)) <= 200:
            axis_columns[header[i]] = values
    return runs, axis_columns


def quantile(sorted_values, q):
    if not sorted_values:
        return math.nan
    k = max(1, math.ceil(q * len(sorted_values)))
    return sorted_values[min(k, len(sorted_values)) - 1]


def save(fig, out_dir, name):
    for ext in ("png", "svg"):
        metadata = {"Date": None} if ext == "svg" else {"Software": None}
        fig.savefig(os.path.join(out_dir, f"{name}.{ext}"), dpi=100,
                    metadata=metadata)


def median(values):
    s = sorted(v for v in values if math.isfinite(v))
    if not s:
        return math.nan
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv")
    parser.add_argument("--out", required=True)
    parser.add_argument("--group", default="metric.type")
    args = parser.parse_args()
    runs, axis_columns = read_rows(args.csv, args.group)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy
    except ImportError as e:
        print(f"plot_sweep.py: cannot import matplotlib ({e}); install the "
              "Debian package python3-matplotlib", file=sys.stderr)
        return EXIT_NO_MATPLOTLIB

    groups = []
    for r in runs:
        if r["group"] not in groups:
            groups.append(r["group"])
    by_metric = args.group == "metric.type"
    if by_metric:
        color = metric_style.colors_for(groups)
    else:
        color = {g: metric_style.EXTRA_COLORS[i % len(metric_style.EXTRA_COLORS)]
                 for i, g in enumerate(groups)}
    # Legend entries are the groups' values ("A"), under a title naming
    # what they are ("metric"); panel titles say both ("metric A").
    legend_title = None if args.group == "group" else ("metric" if by_metric else args.group)

    def panel_title(g):
        return f"{legend_title} {g}" if by_metric else (
            f"{legend_title} = {g}" if legend_title else g)

    def line_style(g):
        st = metric_style.style(g) if by_metric else dict(color=color[g], linestyle="-")
        st["color"] = color[g]
        return st

    def legend(ax, notes, **kwargs):
        metric_style.legend_with_notes(ax, notes, title=legend_title,
                                       title_fontsize="small", fontsize="small",
                                       frameon=False, **kwargs)

    # Settling time against the initial error angle (how an attitude axis
    # is shown), when the runs' angles fill 2 bins or more.
    bin_deg = 10.0
    nbins = int(math.ceil(180.0 / bin_deg))

    def angle_bin(a):
        return min(nbins - 1, int(a // bin_deg))
    angle_bins = {angle_bin(r["angle"]) for r in runs if math.isfinite(r["angle"])}
    if len(angle_bins) >= 2:
        fig, (ax, axf) = plt.subplots(2, 1, figsize=(9, 7), sharex=True,
                                      gridspec_kw=dict(height_ratios=(3, 1.3)))
        medians, failures = [], []
        for g in groups:
            xs, med, lo, hi, fx, fr = [], [], [], [], [], []
            for b in range(nbins):
                a0, a1 = b * bin_deg, (b + 1) * bin_deg
                inbin = [r for r in runs if r["group"] == g and math.isfinite(r["angle"])
                         and angle_bin(r["angle"]) == b]
                if not inbin:
                    continue
                s = sorted(r["settling"] for r in inbin if r["converged"])
                fx.append(0.5 * (a0 + a1))
                fr.append(100.0 * sum(not r["converged"] for r in inbin) / len(inbin))
                if s:
                    xs.append(0.5 * (a0 + a1))
                    med.append(quantile(s, 0.5))
                    lo.append(quantile(s, 0.1))
                    hi.append(quantile(s, 0.9))
            st = line_style(g)
            medians.append((g, xs, med, dict(st, label=g, linewidth=1.6)))
            failures.append((g, fx, fr, dict(st, linewidth=1.4, marker="o", markersize=3)))
            ax.fill_between(xs, lo, hi, color=color[g], alpha=0.15, linewidth=0)
        notes = metric_style.plot_lines(ax, medians)
        notes_f = metric_style.plot_lines(axf, failures)
        ax.set_ylabel("settling time [s]\n(median, 10-90 % band)")
        ax.grid(True, alpha=0.3)
        legend(ax, notes, ncol=4)
        if notes_f:
            metric_style.legend_with_notes(axf, ["failure rate: " + n for n in notes_f],
                                           fontsize="x-small", frameon=False)
        axf.set_ylabel("failed [%]")
        axf.set_xlabel("initial attitude error angle [deg] (10 deg bins)")
        axf.set_xlim(0, 180)
        axf.grid(True, alpha=0.3)
        fig.suptitle("Settling time against the initial rotation error")
        fig.tight_layout()
        save(fig, args.out, "sweep_settling_vs_angle")
        plt.close(fig)

    # Failure / settling map over (tilt, yaw): 10 deg cells, coloured by
    # the median settling time of the cell's converged runs; cells with
    # failures carry their failure percentage in red. Only when the runs
    # fill 2 x 2 cells or more (one row or column of cells is a poorer
    # version of the figure above).
    cell = 10.0
    ncell = int(180 / cell)

    def cell_of(v):
        return max(0, min(ncell - 1, int(v / cell)))
    placed = [r for r in runs if math.isfinite(r["tilt"]) and math.isfinite(r["yaw"])]
    tilt_cells = {cell_of(r["tilt"]) for r in placed}
    yaw_cells = {cell_of(r["yaw"]) for r in placed}
    if len(tilt_cells) >= 2 and len(yaw_cells) >= 2:
        n = len(groups)
        cols = min(4, n)
        rows_n = int(math.ceil(n / cols))
        settled = [r["settling"] for r in runs if r["converged"]]
        vmax = max(settled) if settled else 1.0
        fig, axes = plt.subplots(rows_n, cols, figsize=(3.6 * cols, 3.3 * rows_n + 0.6),
                                 squeeze=False, sharex=True, sharey=True)
        mappable = None
        cmap = plt.get_cmap("viridis").copy()
        cmap.set_bad("white")
        for k, g in enumerate(groups):
            a = axes[k // cols][k % cols]
            settle = [[[] for _ in range(ncell)] for _ in range(ncell)]
            count = [[0] * ncell for _ in range(ncell)]
            failed = [[0] * ncell for _ in range(ncell)]
            for r in placed:
                if r["group"] != g:
                    continue
                i = cell_of(r["yaw"])
                j = cell_of(r["tilt"])
                count[i][j] += 1
                if r["converged"]:
                    settle[i][j].append(r["settling"])
                else:
                    failed[i][j] += 1
            grid = [[quantile(sorted(settle[i][j]), 0.5) if settle[i][j] else math.nan
                     for j in range(ncell)] for i in range(ncell)]
            edges = [cell * e for e in range(ncell + 1)]
            mappable = a.pcolormesh(edges, edges,
                                    numpy.ma.masked_invalid(numpy.array(grid)),
                                    cmap=cmap, vmin=0, vmax=vmax, shading="flat")
            total_failed = 0
            for i in range(ncell):
                for j in range(ncell):
                    if failed[i][j]:
                        total_failed += failed[i][j]
                        a.add_patch(plt.Rectangle((edges[j], edges[i]), cell, cell,
                                                  fill=False, edgecolor="red", linewidth=1.2))
                        a.text(edges[j] + cell / 2, edges[i] + cell / 2,
                               f"{100 * failed[i][j] / count[i][j]:.0f}", color="red",
                               fontsize=5.5, ha="center", va="center")
            title = panel_title(g)
            if total_failed:
                title += f" ({total_failed} failed)"
            a.set_title(title, fontsize="medium", color=color[g] if by_metric else "black")
            a.set_xlim(0, 180)
            a.set_ylim(0, 180)
        for k in range(n, rows_n * cols):
            axes[k // cols][k % cols].axis("off")
        for a in axes[-1]:
            a.set_xlabel("initial tilt error [deg]")
        for row in axes:
            row[0].set_ylabel("initial yaw error [deg]")
        fig.suptitle("Median settling time over the initial tilt and yaw errors "
                     "(red: cells with failures, % failed)")
        fig.tight_layout(rect=(0, 0, 0.92, 0.95))
        if mappable is not None:
            cax = fig.add_axes((0.935, 0.15, 0.015, 0.7))
            fig.colorbar(mappable, cax=cax, label="settling time [s]")
        save(fig, args.out, "sweep_map")
        plt.close(fig)

    # Each numeric axis with a few values (a yaw step, a gain scale):
    # the path error and the settling time against it, per group; the
    # median of the runs that share a value when other axes vary too.
    for name, values in axis_columns.items():
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
        paths, settlings, shared = [], [], False
        for g in groups:
            at = {}
            for v, r in zip(values, runs):
                if r["group"] == g:
                    at.setdefault(v, []).append(r)
            xs = sorted(at)
            shared = shared or any(len(at[v]) > 1 for v in xs)
            path = [median([r["path"] for r in at[v]]) for v in xs]
            # Not converged: no settling time (a gap in the line).
            settling = [median([r["settling"] for r in at[v] if r["converged"]]) for v in xs]
            st = dict(line_style(g), marker="o", markersize=3, linewidth=1.3)
            paths.append((g, xs, path, dict(st, label=g)))
            settlings.append((g, xs, settling, st))
        notes1 = metric_style.plot_lines(ax1, paths)
        notes2 = metric_style.plot_lines(ax2, settlings)
        ax1.set_xlabel(name)
        ax1.set_ylabel("largest distance from the start-goal line [m]")
        ax2.set_xlabel(name)
        ax2.set_ylabel("settling time [s] (gaps: not converged)")
        for a in (ax1, ax2):
            a.grid(True, alpha=0.3)
        legend(ax1, notes1, ncol=2)
        if notes2:
            metric_style.legend_with_notes(ax2, notes2, fontsize="small", frameon=False)
        title = f"Path error and settling time against {name}"
        if shared:
            title += " (median of the runs at each value)"
        fig.suptitle(title)
        fig.tight_layout()
        save(fig, args.out, "sweep_by_" + "".join(c if c.isalnum() else "_" for c in name))
        plt.close(fig)

    # CDF of the settling time.
    fig, ax = plt.subplots(figsize=(8, 4.8))
    steps = []
    for g in groups:
        members = [r for r in runs if r["group"] == g]
        s = sorted(r["settling"] for r in members if r["converged"])
        if not members:
            continue
        y = [100.0 * (i + 1) / len(members) for i in range(len(s))]
        steps.append((g, [0.0] + s, [0.0] + y,
                      dict(line_style(g), drawstyle="steps-post", label=g, linewidth=1.5)))
    notes = metric_style.plot_lines(ax, steps)
    ax.set_xlabel("settling time [s]")
    ax.set_ylabel("runs settled [%] (of all runs)")
    ax.set_ylim(0, 101)
    ax.grid(True, alpha=0.3)
    legend(ax, notes, ncol=2, loc="upper left")
    ax.set_title("Share of runs settled by time t")
    fig.tight_layout()
    save(fig, args.out, "sweep_settling_cdf")
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
