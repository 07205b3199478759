"""One colour and one line style per metric (and per controller), for every figure
roterr draws.

Imported by plot_paper.py, plot_sweep.py and plot_metrics.py (they find it
next to themselves, in tools/ or in the installed share/roterr/). The
viewer's colours (tools/view_writer.cc, kColors and kExtraColors) are the
same values; tests/tools/plot_figures_test.py compares the two tables.

Curves that coincide (within a small share of the axes' extent) are found
from the data by plot_lines(): the first one drawn keeps its style, the
others are drawn over it in short dashes that take turns, so that every
colour shows, and legend_with_notes() adds a line such as
"B coincides with E" (or "nearly coincides", when the curves are apart by
more than a pixel here and there) to the legend, whose entries keep each
metric's own style.
"""

import math

# Table I's letters in the order the figures draw and list them.
METRICS = ["A", "B", "C", "D", "E", "F", "G", "ZYX"]

# The controllers beside the paper's law (docs/controllers.md), in the
# order the figures list them.
CONTROLLERS = ["px4", "mellinger", "brescianini", "lee"]

COLORS = {"A": "#d62728", "B": "#1f77b4", "C": "#2ca02c", "D": "#8c564b",
          "E": "#ff7f0e", "F": "#9467bd", "G": "#17becf", "ZYX": "#7f7f7f",
          "px4": "#2f4f4f", "mellinger": "#b8860b", "brescianini": "#9acd32",
          "lee": "#ff1493"}
# For anything else (a metric of one's own, a group that is not a metric),
# in turn.
EXTRA_COLORS = ["#e377c2", "#bcbd22", "#393b79", "#637939",
                "#8c6d31", "#843c39", "#7b4173", "#3182bd"]
# Every metric is a solid line; dashes are kept for coincident curves
# (plot_lines), so that a dash always means "drawn over another curve".
LINESTYLES = {m: "-" for m in METRICS + CONTROLLERS}

# Coincident curves, found on a grid of GRID x GRID cells over the axes'
# data extent (about 2 pixels a cell on these figures): a curve lies under
# another when at least COVERED of the cells it passes through are within
# one cell of the other's. "Coincide" exactly when, in addition, the two
# have as many points and each is within EXACT_REL_TOL of the extent of
# its counterpart; "nearly coincide" otherwise.
GRID = 400
COVERED = 0.97
EXACT_REL_TOL = 1e-3
# Length of one dash of a coincident curve, in points.
DASH_PT = 4.0


def color(name, index=0):
    """The metric's colour, or the index-th extra colour for other names."""
    if name in COLORS:
        return COLORS[name]
    return EXTRA_COLORS[index % len(EXTRA_COLORS)]


def style(name, index=0):
    """Colour and line style of a metric (or the index-th other group)."""
    return dict(color=color(name, index), linestyle=LINESTYLES.get(name, "-"))


def colors_for(names):
    """A colour for each name: the metrics' own, the extra ones in turn."""
    out, extra = {}, 0
    for n in names:
        if n in COLORS:
            out[n] = COLORS[n]
        else:
            out[n] = EXTRA_COLORS[extra % len(EXTRA_COLORS)]
            extra += 1
    return out


def _extent(arrays):
    import numpy as np
    values = np.concatenate([np.asarray(a, dtype=float) for a in arrays])
    values = values[np.isfinite(values)]
    if not len(values):
        return 0.0, 1.0
    span = float(values.max() - values.min())
    return float(values.min()), span if span > 0 else 1.0


def _cells(u, v):
    """The grid cells (as u * GRID + v) a polyline in [0, 1]^2 passes
    through, sampled every half cell along it."""
    import numpy as np
    ok = np.isfinite(u) & np.isfinite(v)
    u, v = u[ok] * GRID, v[ok] * GRID
    if len(u) < 2:
        return None
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(u), np.diff(v)))])
    t = np.arange(0.0, s[-1] + 0.5, 0.5)
    iu = np.clip(np.interp(t, s, u), 0, GRID - 1).astype(int)
    iv = np.clip(np.interp(t, s, v), 0, GRID - 1).astype(int)
    return np.unique(iu * GRID + iv)


def _grown(cells):
    """The cells and their 8 neighbours."""
    import numpy as np
    iu, iv = cells // GRID, cells % GRID
    return np.unique(np.concatenate(
        [np.clip(iu + du, 0, GRID - 1) * GRID + np.clip(iv + dv, 0, GRID - 1)
         for du in (-1, 0, 1) for dv in (-1, 0, 1)]))


def _exact(a, b, ox, sx, oy, sy):
    import numpy as np
    (_, xa, ya), (_, xb, yb) = a, b
    if len(xa) != len(xb):
        return False
    for p, q, span in ((xa, xb, sx), (ya, yb, sy)):
        p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
        if not np.array_equal(np.isnan(p), np.isnan(q)):
            return False
        ok = ~np.isnan(p)
        if np.any(np.abs(p[ok] - q[ok]) > EXACT_REL_TOL * span):
            return False
    return True


def coincident_groups(curves):
    """Groups of two or more curves that coincide, each a (names, exact)
    pair with the names in the given order; exact is False for curves that
    only nearly coincide. curves: list of (name, xs, ys)."""
    import numpy as np
    if len(curves) < 2:
        return []
    ox, sx = _extent([c[1] for c in curves])
    oy, sy = _extent([c[2] for c in curves])
    cells = [_cells((np.asarray(c[1], dtype=float) - ox) / sx,
                    (np.asarray(c[2], dtype=float) - oy) / sy) for c in curves]
    grown = [None if c is None else _grown(c) for c in cells]
    parent = list(range(len(curves)))
    exact = {}

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(len(curves)):
        for j in range(i + 1, len(curves)):
            if cells[i] is None or cells[j] is None:
                continue
            under = max(np.isin(cells[i], grown[j]).mean(),
                        np.isin(cells[j], grown[i]).mean())
            if under < COVERED:
                continue
            ri, rj = root(i), root(j)
            same = _exact(curves[i], curves[j], ox, sx, oy, sy)
            if ri != rj:
                parent[rj] = ri
                exact[ri] = exact.get(ri, True) and exact.get(rj, True) and same
            else:
                exact[ri] = exact.get(ri, True) and same
    groups = {}
    for i in range(len(curves)):
        groups.setdefault(root(i), []).append(curves[i][0])
    return [(g, exact.get(r, True)) for r, g in groups.items() if len(g) > 1]


def interleaved_dash(slot, count, dash=DASH_PT):
    """Line style of the slot-th (1 .. count-1) of count coincident curves:
    dashes of `dash` points, each curve in its own slot of the period, so
    that with the first curve drawn solid below all colours alternate."""
    period = count * dash
    return (period - slot * dash, (dash, period - dash))


def note(group, exact=True):
    """The legend's words for one group of coincident curves."""
    nearly = "" if exact else "nearly "
    if len(group) == 2:
        return f"{group[0]} {nearly}coincides with {group[1]}"
    return ", ".join(group[:-1]) + f" and {group[-1]} {nearly}coincide"


def plot_lines(ax, curves):
    """Draws curves = [(name, xs, ys, plot kwargs)] on ax in order; returns
    the notes on the coincident ones (see note()). The first curve of a
    coincident group keeps its style, the others get interleaved dashes
    (as wide as the group's widest line, opaque). Names must differ."""
    groups = coincident_groups([(c[0], c[1], c[2]) for c in curves])
    kwargs_of = {c[0]: c[3] for c in curves}
    slot, width = {}, {}
    for g, _ in groups:
        # The dashes as wide as the widest of the group, and opaque, so
        # that a thin curve's colour shows over a wide one.
        widest = max(kwargs_of[name].get("linewidth", 1.5) for name in g)
        for k, name in enumerate(g):
            slot[name] = (k, len(g))
            width[name] = widest
    lines = []
    for name, xs, ys, kwargs in curves:
        kw = dict(kwargs)
        k, n = slot.get(name, (0, 1))
        if k > 0:
            kw["linestyle"] = interleaved_dash(k, n)
            kw["dash_capstyle"] = "butt"
            kw["linewidth"] = width[name]
            kw["alpha"] = 1.0
        drawn = ax.plot(xs, ys, **kw)
        if k > 0:
            for line in drawn:  # the legend shows the metric's own style
                line.metric_style_own = kwargs
        lines.extend(drawn)
    return [note(g, exact) for g, exact in groups]


def legend_with_notes(ax, notes, **kwargs):
    """The axes' legend with one handle-less line per note after its
    entries; a legend of the notes alone on axes without labelled curves;
    nothing when there is neither."""
    import matplotlib.lines as mlines
    handles, labels = ax.get_legend_handles_labels()
    handles = [mlines.Line2D([], [], **{k: v for k, v in h.metric_style_own.items()
                                        if k != "label"})
               if hasattr(h, "metric_style_own") else h for h in handles]
    for n in notes:
        handles.append(mlines.Line2D([], [], linestyle="none"))
        labels.append(n)
    if not handles:
        return None
    legend = ax.legend(handles, labels, **kwargs)
    if notes:
        for text in legend.get_texts()[len(labels) - len(notes):]:
            text.set_fontstyle("italic")
    return legend
