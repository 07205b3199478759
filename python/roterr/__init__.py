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

import builtins as _builtins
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
from ._core import BlockContext, Diagram, InputError, SimulationError
from .leaf_system import LeafSystem

__version__ = _core.__version__
git_revision = _core.git_revision

__all__ = ["BlockContext", "Diagram", "DiagramBuilder", "InputError", "LeafSystem",
           "SimulationError", "load_diagram", "load_diagram_string", "load_plugin",
           "linearize", "loaded_plugins", "lqr", "metrics", "register_block", "reproduce", "simulate", "summarize",
           "sweep", "__version__"]


def register_block(cls, name=None, doc=None):
    """Makes the roterr.LeafSystem subclass `cls` a block type called
    `name` (default: the class's name), usable wherever a built-in type is:
    diagram files ("type": name), set={"metric.type": name}, sweeps,
    reproduce(metrics=[...]). Registering a name again (a class edited in a
    notebook) replaces the class. Returns the name.

    The class is made without arguments, once now to read its declarations
    and once for every block built; its declared parameters are the type's.
    """
    if name is None:
        name = getattr(cls, "__name__", None)
    if not isinstance(name, str):
        raise InputError(f"register_block: name must be a string, got {name!r}")
    return _core.register_python_block(name, cls, "" if doc is None else str(doc))


def _register_blocks(blocks):
    """{"name": class} (or a list of classes) from a `blocks=` argument."""
    if blocks is None:
        return
    if isinstance(blocks, dict):
        for name, cls in blocks.items():
            register_block(cls, name)
    else:
        for cls in blocks:
            register_block(cls)


def load_plugin(path):
    """Loads a plugin (a shared library of block types, docs/plugins.md):
    its types become usable like built-in ones. Returns what run.json
    records of it: {"name", "version", "path", "content_hash", "types"}.
    Loading the same file again does nothing."""
    return _core.load_plugin(_os.fspath(path))


def loaded_plugins():
    """The plugins loaded so far, as load_plugin returns them."""
    return _core.loaded_plugins()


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


def load_diagram(path, set=None, metric=None, metric_block="metric", blocks=None):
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

    blocks: {"type name": roterr.LeafSystem subclass} registered first
    (register_block), so that the file or `set` can name them.
    """
    _register_blocks(blocks)
    sets = _sets(set)
    if metric is not None:
        register_block(_metric_class(metric), "python_metric")
        sets.append(f"{metric_block}.type=python_metric")
    return _core.load_diagram(_os.fspath(path), sets)


def _metric_class(f):
    """A metric block whose e_R_B is f(R_WB, R_WD) (load_diagram(metric=f))."""
    if not callable(f):
        raise InputError("metric: expected a callable f(R_WB, R_WD) -> e_R_B, got "
                         f"{type(f).__name__}")

    class PythonMetric(LeafSystem):
        """A metric written in Python (roterr.load_diagram(..., metric=f)): e_R_B = f(R_WB, R_WD)."""

        def __init__(self):
            super().__init__()
            self.declare_rotation_input("R_WB")
            self.declare_rotation_input("R_WD")
            self.declare_vector_output("e_R_B", 3, self.calc, components=["x", "y", "z"])

        def calc(self, context):
            return f(context.input("R_WB"), context.input("R_WD"))

    PythonMetric.__qualname__ = f"PythonMetric({getattr(f, '__qualname__', type(f).__name__)})"
    return PythonMetric


def load_diagram_string(text, name="<string>", set=None, blocks=None):
    """load_diagram for diagram JSON in a string; `name` appears in errors."""
    _register_blocks(blocks)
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


def linearize(diagram, about=None, at=None, holds="sampled", taylor=False, outputs=(), set=None):
    """The linear model of `diagram` (a Diagram or a diagram file's path)
    about an operating point, as `roterr linearize` computes it
    (docs/analysis.md).

    about="hover": the plant at rest at the reference's goal position and
    yaw; else the run's state at time `at` (default 0, the file's initial
    state). holds="sampled" gives the discrete loop at the hold period (A
    maps x[k] to x[k+1]; "z" its eigenvalues, "poles" s = ln(z) / T);
    holds="passthrough" the continuous loop with the holds as wires.
    taylor=True linearizes where the point is no equilibrium (f0 is then
    the state's rate there); otherwise such a point raises roterr.InputError
    naming the largest derivative. `outputs`: "block.port" names whose rows
    C has. `set` applies overrides when `diagram` is a path.

    Returns a dict of NumPy arrays: "A", "C", "f0", "y0", "poles" (complex
    s, slowest first), "z", "natural_frequency_radps", "damping_ratio", and
    "state_names", "output_names", "period_s" (0 for a continuous model),
    "time_s", "error_estimate". Attitudes are three rotation-vector states
    ("plant.q_WB.dtheta_x", ...) about the operating attitude.
    """
    if isinstance(diagram, (str, _os.PathLike)):
        diagram = load_diagram(_os.fspath(diagram), set=set)
    elif set:
        raise _input_error("linearize: set= applies to a path; load the diagram with it instead")
    if about is not None and not isinstance(about, str):
        raise _input_error("linearize: about must be 'hover' or None")
    if isinstance(outputs, str):
        outputs = [outputs]
    return _core.linearize(diagram, about or "", _number("at", at, allow_none=True), holds,
                           bool(taylor), list(outputs))


def lqr(A, B, Q, R, discrete=False):
    """The LQR gain K (u = -K x) and the Riccati solution S for
    dx/dt = A x + B u (or x[k+1] = A x[k] + B u[k] with discrete=True),
    minimizing the integral (sum) of x'Qx + u'Ru. Returns (K, S) as NumPy
    arrays; raises roterr.InputError for sizes that do not fit, an R that
    is not positive definite or a pair (A, B) that cannot be stabilized."""
    import numpy as _np
    def m(x):
        a = _np.atleast_2d(_np.asarray(x, dtype=float))
        return a
    return _core.lqr(m(A), m(B), m(Q), m(R), bool(discrete))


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


def sweep(sweep, jobs=0, set=None, limit=0, blocks=None):
    """Runs a sweep (docs/sweeps.md) and returns its table, sweep.csv's
    columns, as a dict of NumPy arrays (text columns as object arrays).

    sweep: a sweep file's path, or the same as a dict (a relative "base" is
    then taken from the current folder). jobs: threads (0: every core, or
    one when the sweep holds a Python block, whose calls take the GIL in
    turn: docs/python.md measures two threads slower than one).
    set: overrides of the base diagram, as for load_diagram. limit: only the
    first `limit` runs (0: all). blocks: {"type name": roterr.LeafSystem
    subclass}, registered first (register_block), so that the sweep's axes
    and set can name them; their calcs take the GIL, so threads run them one
    at a time (docs/python.md).
    """
    _register_blocks(blocks)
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


def reproduce(out=None, plant="rigid_body", jobs=0, controllers=(), metrics=None):
    """Runs the paper's 24 runs (3 experiments x 8 metrics) and returns the
    summary rows (the numbers of `roterr reproduce`'s summary.csv) as a list
    of dicts. plant: "rigid_body" (fast) or "simbody". controllers: also
    fly the experiments with these (px4, mellinger, brescianini, lee;
    docs/controllers.md, or a roterr.LeafSystem subclass or plugin type with
    the paper controller's ports), one row each per experiment, its
    "metric" empty. metrics: the metrics to fly, in order (default: Table I's eight): Table
    I's letters or names, block types (a plugin's), and roterr.LeafSystem
    subclasses (registered under their class name; their rows' "metric").
    out: a folder to also write the rows to, as summary.csv."""
    if isinstance(controllers, str):
        controllers = controllers.split(",") if controllers else []
    controllers = [register_block(c) if isinstance(c, type) and issubclass(c, LeafSystem)
                   else c for c in controllers]
    if isinstance(metrics, str):
        metrics = metrics.split(",")
    names = []
    for m in metrics or []:
        if isinstance(m, type) and issubclass(m, LeafSystem):
            m = register_block(m)
        if not isinstance(m, str):
            raise InputError(f"reproduce: metrics holds {m!r}; give letters, type names or "
                             "roterr.LeafSystem subclasses")
        names.append(m)
    rows = _core.reproduce(plant, _number("jobs", jobs, integer=True), list(controllers),
                           names)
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
        """Adds a block of a registered type (`roterr blocks`) with
        parameters; `type` may be a roterr.LeafSystem subclass, which is
        registered under its class name (register_block)."""
        if isinstance(type, _builtins.type) and issubclass(type, LeafSystem):
            type = register_block(type)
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


def _columns(log, names, what):
    import numpy as _np
    missing = [n for n in names if n not in log]
    if missing:
        raise InputError(f"summarize: the log has no {what} (no column {missing[0]!r}); give "
                         f"log[{what!r}] or log the block's output (docs/python.md)")
    return _np.column_stack([_np.asarray(log[n], dtype=float) for n in names])


def summarize(log, reference, yaw_rad=0.0, **settings):
    """The run measures of a logged run: those of `roterr run`'s summary
    and a sweep's row (docs/sweeps.md#measures), computed by the same C++
    code from the log's samples. Returns {measure: value}. Those tools also
    sample each band crossing exactly, so here the band times (settling,
    tilt settling, level, tube) are the first logged sample at or after it.

    log: simulate()'s record of a cascade diagram (the paper's files log
    what is needed: "state.px".. "state.qz", "R_WD.R00".., "thrust_N"), or
    a dict with "time" and "p_W" (N, 3), "R_WB" (N, 3, 3 or N, 4 as w, x,
    y, z), "R_WD" (N, 3, 3 or N, 4), and optionally "thrust_N" (N,) and
    "saturated" (N,). reference: the goal position (3,), or the reference
    position at each time (N, 3), whose last row is then the goal; yaw_rad:
    the goal's yaw. settings: position_tolerance_m, tilt_tolerance_deg,
    bound_m, startup_s, tube_m (defaults: roterr.measure_settings()).
    """
    import numpy as _np
    if not isinstance(log, dict) or "time" not in log:
        raise InputError("summarize: log must be a dict with a 'time' array (simulate()'s "
                         "record)")
    time = _np.asarray(log["time"], dtype=float)
    p_W = (_np.asarray(log["p_W"], dtype=float) if "p_W" in log
           else _columns(log, ["state.px", "state.py", "state.pz"], "p_W"))
    if "R_WB" in log:
        R_WB = _np.asarray(log["R_WB"], dtype=float)
    else:
        R_WB = _columns(log, ["state.qw", "state.qx", "state.qy", "state.qz"], "R_WB")
    if "R_WD" in log and _np.ndim(log["R_WD"]) >= 2:
        R_WD = _np.asarray(log["R_WD"], dtype=float)
    else:
        cols = [f"R_WD.R{r}{c}" for r in range(3) for c in range(3)]
        R_WD = _columns(log, cols, "R_WD").reshape(-1, 3, 3)
    thrust = log.get("thrust_N")
    saturated = log.get("saturated")
    return _core.summarize(time, p_W, R_WB, R_WD, _np.asarray(reference, dtype=float),
                           None if thrust is None else _np.asarray(thrust, dtype=float),
                           None if saturated is None else _np.asarray(saturated, dtype=float),
                           float(yaw_rad), dict(settings))


def measure_settings():
    """The measures' settings and their defaults (the sweeps' and roterr run's)."""
    return _core.measure_settings()
