#!/usr/bin/python3
"""The figures' conventions, checked on the figure objects the plot scripts
build from small made-up inputs (no roterr run needed):

- every metric has one colour, the same in plot_paper.py, plot_sweep.py,
  plot_metrics.py and the viewer (tools/view_writer.cc, and the colours
  tests/viewer/view_test.mjs expects), all from tools/metric_style.py;
- curves that coincide are told apart (dashes) and named in the legend,
  found from the data;
- sweep legends name the metric ("A"), not the column ("metric.type A");
- sweeps draw no figure against a quaternion component, no figure against
  an axis of one value and no tilt-yaw map of fewer than 2 x 2 cells.

Run with /usr/bin/python3 -m pytest (ctest: plot_figures).
"""

import csv
import math
import os
import re
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOOLS = os.path.join(ROOT, "tools")
sys.path.insert(0, TOOLS)

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.colors as mcolors  # noqa: E402

import metric_style  # noqa: E402


def hex_of(line):
    return mcolors.to_hex(line.get_color())


def legend_texts(ax):
    legend = ax.get_legend()
    return [t.get_text() for t in legend.get_texts()] if legend else []


def labelled_lines(ax):
    return {line.get_label(): line for line in ax.get_lines()
            if not line.get_label().startswith("_")}


# ---------------------------------------------------------------- viewer

def cc_table(text, name):
    body = re.search(name + r"\s*=\s*\{(.*?)\};", text, re.S).group(1)
    return body


def test_viewer_colours_are_the_figures_colours():
    with open(os.path.join(TOOLS, "view_writer.cc")) as f:
        cc = f.read()
    colors = dict(re.findall(r'\{"(\w+)",\s*"(#[0-9a-fA-F]{6})"\}', cc_table(cc, "kColors")))
    assert colors == metric_style.COLORS
    extra = re.findall(r'"(#[0-9a-fA-F]{6})"', cc_table(cc, "kExtraColors"))
    assert extra == metric_style.EXTRA_COLORS
    with open(os.path.join(ROOT, "tests", "viewer", "view_test.mjs")) as f:
        mjs = f.read()
    body = re.search(r"const COLORS = \{(.*?)\};", mjs, re.S).group(1)
    assert dict(re.findall(r'(\w+):\s*"(#[0-9a-fA-F]{6})"', body)) == metric_style.COLORS


# ---------------------------------------------------------------- plot_paper

NAMES = [(m, f"name{m}") for m in metric_style.METRICS]


def paper_runs(same):
    """Made-up runs of the three experiments: 200 samples each, every
    metric its own curve except that same[key] lists groups drawn alike
    (the first one's data copied)."""
    import numpy as np
    t = np.linspace(0, 2.5, 200)
    runs = {}
    for key in ("exp1_direction_change", "exp2_yaw_step", "exp3_diagonal"):
        runs[key] = {}
        for i, m in enumerate(metric_style.METRICS):
            k = 1 + 0.15 * i
            # Each metric's curves scaled by its own k: apart everywhere.
            runs[key][m] = {"time_s": t, "x_m": k * np.sin(t), "y_m": 3 * k * (1 - np.exp(-t)),
                            "z_m": -k * np.sin(t) / 2, "roll_deg": 80 * k * np.exp(-t),
                            "eR_x": k * np.exp(-t), "eR_y": 0 * t, "eR_z": 0 * t}
        for group in same.get(key, []):
            for m in group[1:]:
                # Equal to well below a pixel, not bit for bit.
                runs[key][m] = {c: v * (1 + 1e-7) for c, v in runs[key][group[0]].items()}
    return runs


@pytest.fixture
def paper(monkeypatch):
    import plot_paper
    saved = {}
    monkeypatch.setattr(plot_paper, "save", lambda fig, out_dir, name: saved.update({name: fig}))
    monkeypatch.setattr(plot_paper, "RECEIVED", {})
    return plot_paper, saved


def test_paper_colours(paper):
    plot_paper, saved = paper
    plot_paper.RECEIVED.update(paper_runs({}))
    plot_paper.fig2("", "", NAMES)
    plot_paper.fig_error("", "", NAMES, "exp2_yaw_step", "Exp. 2")
    for fig in saved.values():
        lines = labelled_lines(fig.axes[0])
        for m, name in NAMES:
            line = lines[plot_paper.label(m, name)]
            assert hex_of(line) == metric_style.COLORS[m]


def test_paper_coincident_curves_are_marked(paper):
    plot_paper, saved = paper
    plot_paper.RECEIVED.update(paper_runs({"exp1_direction_change": [["B", "E"]],
                                           "exp3_diagonal": [["D", "E", "G"]]}))
    plot_paper.fig2("", "", NAMES)
    plot_paper.fig4("", "", NAMES)
    plot_paper.fig3("", "", NAMES)
    side = saved["fig2_direction_change"].axes[0]
    assert "B coincides with E" in legend_texts(side)
    lines = labelled_lines(side)
    b, e = lines[plot_paper.label("B", "nameB")], lines[plot_paper.label("E", "nameE")]
    assert b.get_linestyle() == "-"
    assert e.get_linestyle() != "-"  # dashed over B, so that both show
    assert hex_of(e) == metric_style.COLORS["E"]
    assert not any("coincide" in t and "A" in t for t in legend_texts(side))
    top = saved["fig4_diagonal"].axes[0]
    assert "D, E and G coincide" in legend_texts(top)
    lines = labelled_lines(top)
    dashes = [lines[plot_paper.label(m, "name" + m)]._unscaled_dash_pattern
              for m in ("E", "G")]
    assert dashes[0] != dashes[1]  # E and G take turns over D
    # No coincident curves: no note.
    assert not [t for t in legend_texts(saved["fig3_yaw_step"].axes[0]) if "coincide" in t]


# ---------------------------------------------------------------- plot_sweep

SWEEP_MEASURES = ["converged", "settling_time_s", "initial_attitude_error_deg",
                  "initial_tilt_error_deg", "initial_yaw_error_deg", "max_path_error_m"]


def write_sweep(path, attitudes, scales, tilt_of, yaw_of):
    """A sweep.csv: attitudes (quaternions) x scales x the 8 metrics."""
    header = ["run", "plant.initial_R_WB.qw", "plant.initial_R_WB.qx", "plant.initial_R_WB.qy",
              "plant.initial_R_WB.qz", "attitude_gains.scale", "metric.type"] + SWEEP_MEASURES
    rows, run = [header], 0
    for a, q in enumerate(attitudes):
        angle = math.degrees(2 * math.acos(min(1.0, abs(q[0]))))
        for s in scales:
            for i, m in enumerate(metric_style.METRICS):
                rows.append([run, *q, s, m, 1, 1.5 + 0.1 * i + 0.01 * a + s, angle,
                             tilt_of(a), yaw_of(a), 0.2 + 0.05 * i * s])
                run += 1
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(rows)


def quaternion(angle_deg):
    h = math.radians(angle_deg) / 2
    return [math.cos(h), math.sin(h), 0.0, 0.0]


@pytest.fixture
def sweep(monkeypatch, tmp_path):
    import plot_sweep
    saved = {}
    monkeypatch.setattr(plot_sweep, "save", lambda fig, out_dir, name: saved.update({name: fig}))

    def draw(*args):
        monkeypatch.setattr(sys, "argv", ["plot_sweep.py", *args])
        saved.clear()
        assert plot_sweep.main() == 0
        return saved
    return draw


def test_sweep_colours_and_legend_labels(sweep, tmp_path):
    path = str(tmp_path / "sweep.csv")
    write_sweep(path, [quaternion(a) for a in (15, 75, 135)], [0.5, 1, 2],
                lambda a: 10 + 40 * a, lambda a: 5 + 30 * a)
    saved = sweep(path, "--out", str(tmp_path), "--group", "metric.type")
    for name in ("sweep_settling_cdf", "sweep_by_attitude_gains_scale",
                 "sweep_settling_vs_angle"):
        ax = saved[name].axes[0]
        texts = legend_texts(ax)
        assert [t for t in texts if "coincide" not in t] == metric_style.METRICS, name
        assert not any("metric.type" in t for t in texts)
        lines = labelled_lines(ax)
        for m in metric_style.METRICS:
            assert hex_of(lines[m]) == metric_style.COLORS[m], (name, m)
    titles = [a.get_title() for a in saved["sweep_map"].axes if a.get_title()]
    assert titles[:8] == [f"metric {m}" for m in metric_style.METRICS]


def test_sweep_draws_only_meaningful_figures(sweep, tmp_path):
    path = str(tmp_path / "sweep.csv")
    # One tilt cell (every run starts 20 deg tilted): no map.
    write_sweep(path, [quaternion(a) for a in (15, 75, 135)], [0.5, 1, 2],
                lambda a: 20.0, lambda a: 5 + 30 * a)
    saved = sweep(path, "--out", str(tmp_path), "--group", "metric.type")
    assert set(saved) == {"sweep_settling_vs_angle", "sweep_settling_cdf",
                          "sweep_by_attitude_gains_scale"}
    # One attitude and one scale: one angle bin, one value of each axis.
    write_sweep(path, [quaternion(40)], [1], lambda a: 20.0, lambda a: 0.0)
    saved = sweep(path, "--out", str(tmp_path), "--group", "metric.type")
    assert set(saved) == {"sweep_settling_cdf"}


def test_sweep_groups_that_are_not_metrics(sweep, tmp_path):
    path = str(tmp_path / "sweep.csv")
    write_sweep(path, [quaternion(a) for a in (15, 75, 135)], [0.5, 1, 2],
                lambda a: 10 + 40 * a, lambda a: 5 + 30 * a)
    saved = sweep(path, "--out", str(tmp_path), "--group", "attitude_gains")
    ax = saved["sweep_settling_cdf"].axes[0]
    assert ax.get_legend().get_title().get_text() == "attitude_gains"
    assert [t for t in legend_texts(ax) if "coincide" not in t] == ["0.5", "1", "2"]
    colours = [hex_of(line) for line in labelled_lines(ax).values()]
    assert colours == metric_style.EXTRA_COLORS[:3]


# ---------------------------------------------------------------- plot_metrics

def test_metric_curves_use_the_metric_colours(monkeypatch, tmp_path):
    import plot_metrics
    angles = [2.0 * k for k in range(91)]
    for f, _, _ in plot_metrics.CASES:
        header = ["angle_deg"] + [f"{m}_{p}" for m in metric_style.METRICS
                                  for p in ("norm", "tilt", "yaw")]
        with open(tmp_path / f, "w", newline="") as out:
            w = csv.writer(out)
            w.writerow(header)
            for a in angles:
                w.writerow([a] + [math.radians(a) * (1 + 0.1 * i) for i in range(len(header) - 1)])
    figures = []
    import matplotlib.figure
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig",
                        lambda self, *a, **k: figures.append(self))
    monkeypatch.setattr(sys, "argv", ["plot_metrics.py", "--dir", str(tmp_path)])
    assert plot_metrics.main() == 0
    lines = labelled_lines(figures[0].axes[0])
    for m in metric_style.METRICS:
        line = next(v for k, v in lines.items() if k.split()[0] == m)
        assert hex_of(line) == metric_style.COLORS[m]


# ---------------------------------------------------------------- metric_style

def test_coincidence_tolerance():
    xs = [0.1 * k for k in range(31)]
    ys = [x * x for x in xs]
    a = ("a", xs, ys)
    same = ("b", xs, [y + 0.5e-3 * 9 for y in ys])  # half a thousandth of the extent
    # Apart by 1 % of the extent near the end only: mostly under a.
    nearly = ("c", xs, [y + (0.01 * 9 if x > 2.85 else 0) for x, y in zip(xs, ys)])
    apart = ("d", xs, [y + 0.05 * 9 for y in ys])
    assert metric_style.coincident_groups([a, same, apart]) == [(["a", "b"], True)]
    assert metric_style.coincident_groups([a, nearly]) == [(["a", "c"], False)]
    assert metric_style.coincident_groups([a, apart]) == []
    assert metric_style.note(["B", "E"]) == "B coincides with E"
    assert metric_style.note(["C", "F", "G"]) == "C, F and G coincide"
    assert metric_style.note(["D", "E", "G"], False) == "D, E and G nearly coincide"
