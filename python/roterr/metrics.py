"""The rotational error metrics of Table I over NumPy arrays.

    >>> import numpy as np, roterr
    >>> roterr.metrics.error("E", np.eye(3), np.eye(3))
    array([0., 0., 0.])
"""

from . import _core


def names():
    """The metrics' Table I letters: A to G and ZYX."""
    return _core.metric_names()


def long_name(name):
    """The descriptive name of a metric ("E" -> "decomposed_half_angle")."""
    return _core.metric_long_name(name)


def error(name, R_WB, R_WD, a_yaw=0.5, d_yaw="sin"):
    """The attitude error e_R_B of metric `name` (a letter, descriptive name
    or block type, as `roterr metrics eval` takes), in the body frame.

    R_WB, R_WD: rotation matrices, body (and desired) to world, of shape
    (3, 3) or (N, 3, 3); or unit quaternions (w, x, y, z) of shape (4,) or
    (N, 4). One of the two may be a single rotation used for every row.
    Returns shape (3,) for a single pair, else (N, 3), computed in C++
    without a Python loop. a_yaw: metric F's weight; d_yaw: metric D's yaw
    term ("sin" or "none"). Raises roterr.InputError for a bad shape or a
    matrix that is not a rotation, naming which row.
    """
    import numpy as _np  # here, so that `import roterr` works without NumPy

    return _core.metric_error(name, _np.asarray(R_WB, dtype=float),
                              _np.asarray(R_WD, dtype=float), float(a_yaw), d_yaw)
