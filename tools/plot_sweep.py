#!/usr/bin/python3
"""Draws the figures of a sweep written by `roterr sweep`.

Reads sweep.csv and writes into --out, as PNG and SVG:
  sweep_settling_vs_angle: settling time against the initial attitude error
      angle per group (median of the converged runs in 10 deg bins, with the
      10-90 % band), and the failure rate per bin below;
  sweep_map: per group, every run at its initial (tilt error, yaw error),
      coloured by settling time, failures as red crosses;
  sweep_settling_cdf: per group, the share of all runs settled by time t.
Groups are the values of the --group column(s) (a prefix: metric.type).
Exits 3 when matplotlib cannot be imported, 2 for a bad or missing CSV.
"""

import argparse
import csv
import math
import os
import sys

EXIT_NO_MATPLOTLIB = 3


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
            "initial_tilt_error_deg", "initial_yaw_error_deg"]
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
            yaw=num("initial_yaw_error_deg")))
    return runs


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


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv")
    parser.add_argument("--out", required=True)
    parser.add_argument("--group", default="metric.type")
    args = parser.parse_args()
    runs = read_rows(args.csv, args.group)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"plot_sweep.py: cannot import matplotlib ({e}); install the "
              "Debian package python3-matplotlib", file=sys.stderr)
        return EXIT_NO_MATPLOTLIB

    groups = []
    for r in runs:
        if r["group"] not in groups:
            groups.append(r["group"])
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    color = {g: colors[i % len(colors)] for i, g in enumerate(groups)}
    label = args.group if args.group != "group" else ""

    # Settling time against the initial error angle.
    bin_deg = 10.0
    nbins = int(math.ceil(180.0 / bin_deg))
    fig, (ax, axf) = plt.subplots(2, 1, figsize=(9, 7), sharex=True,
                                  gridspec_kw=dict(height_ratios=(3, 1.3)))
    for g in groups:
        xs, med, lo, hi, fx, fr = [], [], [], [], [], []
        for b in range(nbins):
            a0, a1 = b * bin_deg, (b + 1) * bin_deg
            inbin = [r for r in runs if r["group"] == g and
                     a0 <= r["angle"] < a1 + (1e-9 if b == nbins - 1 else 0)]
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
        ax.plot(xs, med, color=color[g], label=f"{label} {g}".strip(), linewidth=1.6)
        ax.fill_between(xs, lo, hi, color=color[g], alpha=0.15, linewidth=0)
        axf.plot(fx, fr, color=color[g], linewidth=1.4, marker="o", markersize=3)
    ax.set_ylabel("settling time [s]\n(median, 10-90 % band)")
    ax.grid(True, alpha=0.3)
    ax.legend(ncol=4, fontsize="small", frameon=False)
    axf.set_ylabel("failed [%]")
    axf.set_xlabel("initial attitude error angle [deg] (10 deg bins)")
    axf.set_xlim(0, 180)
    axf.grid(True, alpha=0.3)
    fig.suptitle("Settling time against the initial rotation error")
    fig.tight_layout()
    save(fig, args.out, "sweep_settling_vs_angle")
    plt.close(fig)

    # Failure / settling map over (tilt, yaw).
    n = len(groups)
    cols = min(4, n)
    rows_n = int(math.ceil(n / cols))
    settled = [r["settling"] for r in runs if r["converged"]]
    vmax = max(settled) if settled else 1.0
    fig, axes = plt.subplots(rows_n, cols, figsize=(3.6 * cols, 3.3 * rows_n + 0.6),
                             squeeze=False, sharex=True, sharey=True)
    mappable = None
    for k, g in enumerate(groups):
        a = axes[k // cols][k % cols]
        ok = [r for r in runs if r["group"] == g and r["converged"]]
        bad = [r for r in runs if r["group"] == g and not r["converged"]]
        mappable = a.scatter([r["tilt"] for r in ok], [r["yaw"] for r in ok],
                             c=[r["settling"] for r in ok], s=3, cmap="viridis",
                             vmin=0, vmax=vmax, linewidths=0)
        if bad:
            a.scatter([r["tilt"] for r in bad], [r["yaw"] for r in bad], s=12,
                      marker="x", color="red", linewidths=0.8,
                      label=f"failed ({len(bad)})")
            a.legend(fontsize="x-small", loc="upper left", frameon=False)
        a.set_title(f"{label} {g}".strip(), fontsize="medium")
        a.set_xlim(0, 180)
        a.set_ylim(0, 180)
    for k in range(n, rows_n * cols):
        axes[k // cols][k % cols].axis("off")
    for a in axes[-1]:
        a.set_xlabel("initial tilt error [deg]")
    for row in axes:
        row[0].set_ylabel("initial yaw error [deg]")
    fig.tight_layout(rect=(0, 0, 0.92, 0.95))
    if mappable is not None:
        cax = fig.add_axes((0.935, 0.15, 0.015, 0.7))
        fig.colorbar(mappable, cax=cax, label="settling time [s]")
    fig.suptitle("Settling time and failures over the initial tilt and yaw errors")
    save(fig, args.out, "sweep_map")
    plt.close(fig)

    # CDF of the settling time.
    fig, ax = plt.subplots(figsize=(8, 4.8))
    for g in groups:
        members = [r for r in runs if r["group"] == g]
        s = sorted(r["settling"] for r in members if r["converged"])
        if not members:
            continue
        y = [100.0 * (i + 1) / len(members) for i in range(len(s))]
        ax.step([0.0] + s, [0.0] + y, where="post", color=color[g],
                label=f"{label} {g}".strip(), linewidth=1.5)
    ax.set_xlabel("settling time [s]")
    ax.set_ylabel("runs settled [%] (of all runs)")
    ax.set_ylim(0, 101)
    ax.grid(True, alpha=0.3)
    ax.legend(ncol=4, fontsize="small", frameon=False, loc="lower right")
    ax.set_title("Share of runs settled by time t")
    fig.tight_layout()
    save(fig, args.out, "sweep_settling_cdf")
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
