"""Blocks written in Python: subclass roterr.LeafSystem, declare its ports,
parameters and state in __init__, and give each output a calc method.

    class SoftYaw(roterr.LeafSystem):
        def __init__(self):
            super().__init__()
            self.declare_parameter("yaw_weight", 0.2, low=0.0, high=1.0)
            self.declare_rotation_input("R_WB")
            self.declare_rotation_input("R_WD")
            self.declare_vector_output("e_R_B", 3, self.calc_error)

        def calc_error(self, context):
            R_e = context.input("R_WD").T @ context.input("R_WB")
            ...
            return e              # three numbers

    roterr.register_block(SoftYaw, "soft_yaw_py")   # then a type like any other

The block runs inside the C++ framework: each calc is called with a
context (time, inputs, parameters, state: NumPy arrays in) and returns a
NumPy array (or anything array-like) of the declared size. Every call takes
the GIL (docs/python.md measures the cost). Parameters are read from the
context, so a sweep or a --set changes them like a built-in block's.
"""

import numbers as _numbers

from ._core import InputError

__all__ = ["LeafSystem"]


def _name(value, what):
    if not isinstance(value, str) or not value:
        raise InputError(f"{what}: a name is a non-empty string, got {value!r}")
    return value


def _size(value, what):
    if isinstance(value, bool) or not isinstance(value, _numbers.Integral) or value < 1:
        raise InputError(f"{what}: the size is a whole number >= 1, got {value!r}")
    return int(value)


def _callable(value, what):
    if not callable(value):
        raise InputError(f"{what}: expected a callable (a method of the block), got "
                         f"{type(value).__name__}")
    return value


def _names(value, what):
    if value is None:
        return []
    if isinstance(value, str) or not all(isinstance(v, str) for v in value):
        raise InputError(f"{what}: expected a list of names, got {value!r}")
    return list(value)


def _floats(value, what):
    try:
        out = [float(v) for v in value]
    except TypeError:
        out = [float(value)]
    except ValueError:
        raise InputError(f"{what}: expected numbers, got {value!r}") from None
    return out


class LeafSystem:
    """Base class of a block written in Python (module docstring)."""

    def __init__(self):
        self._roterr_declarations = {"inputs": [], "outputs": [], "params": [],
                                     "continuous": None, "discrete": None}

    def _decl(self):
        d = getattr(self, "_roterr_declarations", None)
        if d is None:
            raise InputError(f"{type(self).__name__}.__init__ must call super().__init__() "
                             "before declaring ports")
        return d

    def _where(self, method):
        return f"{type(self).__name__}.{method}"

    def declare_vector_input(self, name, size, components=None, unit=""):
        """An input of `size` numbers; context.input(name) gives an array
        of shape (size,). `unit` ("rad/s", "N*m", ...) is compared when
        the input is connected to an output that has one."""
        w = self._where("declare_vector_input")
        self._decl()["inputs"].append(("vector", _name(name, w), _size(size, w),
                                       _names(components, w), str(unit)))
        return name

    def declare_rotation_input(self, name):
        """A rotation input; context.input(name) gives a 3x3 array."""
        w = self._where("declare_rotation_input")
        self._decl()["inputs"].append(("rotation", _name(name, w), 9, [], ""))
        return name

    def declare_vector_output(self, name, size, calc, depends_on=None, components=None,
                              unit=""):
        """An output of `size` numbers computed by calc(context). depends_on:
        the inputs calc reads (default: all), so that a loop through the
        others is no algebraic loop."""
        w = self._where("declare_vector_output")
        self._decl()["outputs"].append(
            ("vector", _name(name, w), _size(size, w), _callable(calc, w),
             None if depends_on is None else _names(depends_on, w), _names(components, w),
             str(unit)))
        return name

    def declare_rotation_output(self, name, calc, depends_on=None):
        """A rotation output: calc(context) returns a 3x3 rotation matrix."""
        w = self._where("declare_rotation_output")
        self._decl()["outputs"].append(
            ("rotation", _name(name, w), 9, _callable(calc, w),
             None if depends_on is None else _names(depends_on, w), [], ""))
        return name

    def declare_parameter(self, name, default, doc="", units="", low=None, high=None):
        """A parameter: a number (float, int or bool) or a list of floats,
        read with context.param(name). A diagram file's "params", a --set
        or a sweep axis sets it. low/high: the range a real must keep."""
        w = self._where("declare_parameter")
        _name(name, w)
        if isinstance(default, bool):
            kind, value = "bool", bool(default)
        elif isinstance(default, _numbers.Integral):
            kind, value = "int", int(default)
        elif isinstance(default, _numbers.Real):
            kind, value = "real", float(default)
        else:
            kind, value = "vector", _floats(default, w + " " + name)
        bounds = [None if b is None else float(b) for b in (low, high)]
        self._decl()["params"].append((name, kind, value, str(doc), str(units), bounds[0],
                                       bounds[1]))
        return name

    def declare_continuous_state(self, initial, derivatives, names=None):
        """Continuous state x with x(0) = initial; derivatives(context)
        returns dx/dt (as many numbers). context.continuous_state reads x."""
        w = self._where("declare_continuous_state")
        d = self._decl()
        if d["continuous"] is not None:
            raise InputError(f"{w}: the continuous state is declared once")
        d["continuous"] = (_floats(initial, w), _callable(derivatives, w), _names(names, w))

    def declare_discrete_state(self, initial, update, period_s, offset_s=0.0, names=None):
        """Discrete state updated at t = offset_s + k period_s by
        update(context), which returns the next state. Read with
        context.discrete_state."""
        w = self._where("declare_discrete_state")
        d = self._decl()
        if d["discrete"] is not None:
            raise InputError(f"{w}: the discrete state is declared once")
        d["discrete"] = (_floats(initial, w), _callable(update, w), float(period_s),
                         float(offset_s), _names(names, w))
