"""roterr from Python: rotational error metrics, diagrams, runs and sweeps.

The C++ core does the work (its simulations release the GIL, so Python
threads can run several at once); this package turns its results into
NumPy arrays. docs/python.md has the guide.

    >>> import roterr
    >>> roterr.metrics.names()
    ['A', 'B', 'C', 'D', 'E', 'F', 'G', 'ZYX']
    >>> d = roterr.load_diagram("diagrams/paper/exp2_yaw_step.json",
    ...                         set={"metric.type": "G", "plant.type": "rigid_body_quadrotor_plant"})
    >>> log = roterr.simulate(d)          # {"time": array, "state.px": array, ...}
"""

import csv as _csv
import io as _io
import json as _json
import math as _math
import os as _os
import tempfile as _tempfile

try:
    from . import _core
except ImportError as _e:  # the compiled part is missing: say how to build it
    raise ImportError(
        "roterr's compiled core (roterr/_core*.so) is not next to this __init__.py "
        f"({_os.path.dirname(__file__)}): import the built package, not the source folder. "
        "Build it with `cmake --preset release && cmake --build --preset release --target "
        "roterr_python` (scripts/test.sh builds it too), then "
        "PYTHONPATH=build/release/python /usr/bin/python3 (docs/python.md)") from _e
from . import metrics
from ._core import Diagram, InputError, SimulationError

__version__ = _core.__version__
git_revision = _core.git_revision

__all__ = ["Diagram", "DiagramBuilder", "InputError", "SimulationError", "load_diagram",
           "load_diagram_string", "metrics", "reproduce", "simulate", "sweep", "__version__"]


def _input_error(message, where=None):
    e = InputError(message)
    e.file, e.where, e.detail = None, where, message
    return e


def _non_finite_path(value, path):
    """The JSON path of the first NaN or infinity in `value`, or None."""
    if isinstance(value, float) and not _math.isfinite(value):
        return path or "/"
    if isinstance(value, dict):
        for k, v in value.items():
            found = _non_finite_path(v, f"{path}/{k}")
            if found:
                return found
    if isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            found = _non_finite_path(v, f"{path}/{i}")
            if found:
                return found
    return None


def _json_text(value, what):
    """`value` as JSON text; what JSON cannot hold (NaN, infinity, objects
    that are not numbers, strings, lists or dicts) is an InputError naming
    `what` and the value's JSON path."""
    try:
        return _json.dumps(value, allow_nan=False)
    except ValueError:
        where = _non_finite_path(value, "")
        raise _input_error(f"{what}: {where} is not finite; JSON (and so a diagram) has no "
                           "NaN or infinity", what) from None
    except TypeError as e:
        raise _input_error(f"{what}: {e}; give numbers, strings, lists or dicts", what) from None


def _number(name, value, integer=False, allow_none=False):
    """A numeric argument as float (or int), or a TypeError naming it."""
    if value is None and allow_none:
        return None
    import numbers as _numbers

    wanted = _numbers.Integral if integer else _numbers.Real
    if isinstance(value, bool) or not isinstance(value, wanted):
        kind = "an integer" if integer else "a number"
        raise TypeError(f"{name}: expected {kind}, got {type(value).__name__} {value!r}")
    return int(value) if integer else float(value)


def _sets(set):
    """{"block.key": value} as the --set assignments the loader reads."""
    if set is None:
        return []
    if not isinstance(set, dict):
        raise TypeError(f"set: expected a dict of 'block.key': value, got {type(set).__name__}")
    out = []
    for key, value in set.items():
        if not isinstance(key, str):
            raise TypeError(f"set: keys are 'block.key' strings, got {key!r}")
        out.append(f"{key}={_json_text(value, 'set ' + key)}")
    return out


def load_diagram(path, set=None, metric=None, metric_block="metric"):
    """Loads and builds a diagram file (docs/diagrams.md).

    set: {"block.key": value} changes applied before any check, as
    `roterr run --set block.key=value` (values as JSON: numbers, lists,
    strings). Raises roterr.InputError with the CLI's message; its .file,
    .where (the JSON path or --set) and .detail say what is wrong where.

    metric: a Python callable f(R_WB, R_WD) -> e_R_B (3x3 arrays in, three
    numbers out) that replaces the block `metric_block` (a metric block of
    the file): a metric of your own in the paper's loop, for prototyping.
    It is called on every evaluation with the GIL held, so runs are much
    slower than with a built-in metric (docs/python.md measures it).
    """
    if metric is not None:
        return _core.load_diagram_with_python_metric(_os.fspath(path), _sets(set), metric,
                                                     metric_block)
    return _core.load_diagram(_os.fspath(path), _sets(set))


def load_diagram_string(text, name="<string>", set=None):
    """load_diagram for diagram JSON in a string; `name` appears in errors."""
    if isinstance(text, dict):
        text = _json_text(text, name)
    return _core.load_diagram_string(text, name, _sets(set))


def simulate(diagram, t_end=None):
    """Runs `diagram` from its start to t_end (default: its duration_s).

    Returns the "log" section's record as a dict of NumPy arrays: "time" and
    one array per logged column, named as in `roterr run`'s log.csv (for
    example "state.px", "e_R.z"). Each call has its own context, and the GIL
    is released while simulating, so threads can simulate the same diagram
    at once. Raises roterr.InputError for an input the run refuses and
    roterr.SimulationError when a value stops being finite.
    """
    return _core.simulate(diagram, _number("t_end", t_end, allow_none=True))


def _table(text):
    import numpy as _np  # here, so that `import roterr` works without NumPy

    rows = list(_csv.reader(_io.StringIO(text)))
    header, body = rows[0], rows[1:]
    out = {}
    for i, name in enumerate(header):
        cells = [r[i] for r in body]
        try:
            out[name] = _np.array([float(c) if c != "" else _np.nan for c in cells])
        except ValueError:
            out[name] = _np.array(cells, dtype=object)
    return out


def sweep(sweep, jobs=0, set=None, limit=0):
    """Runs a sweep (docs/sweeps.md) and returns its table, sweep.csv's
    columns, as a dict of NumPy arrays (text columns as object arrays).

    sweep: a sweep file's path, or the same as a dict (a relative "base" is
    then taken from the current folder). jobs: threads (0: every core).
    set: overrides of the base diagram, as for load_diagram. limit: only the
    first `limit` runs (0: all).
    """
    if isinstance(sweep, dict):
        doc = dict(sweep)
        base = doc.get("base")
        if isinstance(base, str) and not _os.path.isabs(base):
            doc["base"] = _os.path.abspath(base)
        with _tempfile.TemporaryDirectory() as tmp:
            path = _os.path.join(tmp, "sweep.json")
            with open(path, "w") as f:
                f.write(_json_text(doc, "sweep"))
            return _table(_core.sweep_csv(path, _sets(set), _number("jobs", jobs, integer=True),
                                          _number("limit", limit, integer=True)))
    return _table(_core.sweep_csv(_os.fspath(sweep), _sets(set),
                                  _number("jobs", jobs, integer=True),
                                  _number("limit", limit, integer=True)))


def reproduce(out=None, plant="rigid_body", jobs=0, controllers=()):
    """Runs the paper's 24 runs (3 experiments x 8 metrics) and returns the
    summary rows (the numbers of `roterr reproduce`'s summary.csv) as a list
    of dicts. plant: "rigid_body" (fast) or "simbody". controllers: also
    fly the experiments with these (px4, mellinger, brescianini, lee;
    docs/controllers.md), one row each per experiment, its "metric" empty.
    out: a folder to also write the rows to, as summary.csv."""
    if isinstance(controllers, str):
        controllers = controllers.split(",") if controllers else []
    rows = _core.reproduce(plant, _number("jobs", jobs, integer=True), list(controllers))
    if out is not None:
        _os.makedirs(out, exist_ok=True)
        with open(_os.path.join(out, "summary.csv"), "w", newline="") as f:
            w = _csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    return rows


class DiagramBuilder:
    """Builds a diagram from Python, block by block; build() checks it
    exactly as a diagram file is checked.

        b = roterr.DiagramBuilder()
        b.add("constant", "c", value=[1.0])
        b.add("integrator", "x")
        b.connect("c.y", "x.u")
        b.log("x.y")
        d = b.build(duration_s=2.0)
    """

    def __init__(self, description=""):
        self._doc = {"format": "roterr-diagram", "version": 1, "description": description,
                     "blocks": [], "connections": []}

    def add(self, type, name, **params):
        """Adds a block of a registered type (`roterr blocks`) with parameters."""
        self._doc["blocks"].append({"name": name, "type": type, "params": params})
        return self

    def connect(self, output, input):
        """Wires "block.output" to "block.input"."""
        self._doc["connections"].append([output, input])
        return self

    def vehicle(self, **params):
        """Sets fields of the diagram's vehicle section (mass_kg, ...)."""
        self._doc.setdefault("vehicle", {}).update(params)
        return self

    def log(self, *ports, period_s=None):
        """Logs outputs ("block.output") in the run's record."""
        log = self._doc.setdefault("log", {"signals": []})
        log["signals"].extend(ports)
        if period_s is not None:
            log["period_s"] = period_s
        return self

    def to_dict(self):
        return _json.loads(_json_text(self._doc, "DiagramBuilder"))

    def build(self, name="<DiagramBuilder>", **simulation):
        """The Diagram; simulation settings (duration_s, step_s, integrator,
        ...) as keywords."""
        doc = self.to_dict()
        if simulation:
            doc["simulation"] = simulation
        return load_diagram_string(_json_text(doc, name), name)
