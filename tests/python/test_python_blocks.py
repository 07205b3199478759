"""Blocks written in Python (roterr.LeafSystem), plugins from Python, and
roterr.summarize: each checked against the C++ block, plugin or tool that
computes the same thing. Run by ctest (python_module)."""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import roterr

SOURCE = pathlib.Path(os.environ["ROTERR_SOURCE_DIR"])
EXE = os.environ["ROTERR_EXE"]
PLUGIN = os.environ["ROTERR_TEST_PLUGIN"]
EXP2 = SOURCE / "diagrams/paper/exp2_yaw_step.json"
RIGID = {"plant.type": "rigid_body_quadrotor_plant"}


class SoftYaw(roterr.LeafSystem):
    """The soft-yaw rotation vector of docs/own_metric.md, in NumPy."""

    def __init__(self):
        super().__init__()
        self.declare_parameter("yaw_weight", 0.2, doc="weight of the body-z part",
                               low=0.0, high=1.0)
        self.declare_rotation_input("R_WB")
        self.declare_rotation_input("R_WD")
        self.declare_vector_output("e_R_B", 3, self.calc_error, components=["x", "y", "z"])

    def calc_error(self, context):
        R_e = context.input("R_WD").T @ context.input("R_WB")
        angle = math.acos(max(-1.0, min(1.0, (np.trace(R_e) - 1.0) / 2.0)))
        v = np.array([R_e[2, 1] - R_e[1, 2], R_e[0, 2] - R_e[2, 0], R_e[1, 0] - R_e[0, 1]])
        e = v * (angle / (2.0 * math.sin(angle))) if angle > 1e-7 else 0.5 * v
        e[2] *= context.param("yaw_weight")
        return e


class Setpoint(roterr.LeafSystem):
    """setpoint_reference in Python: a constant position and yaw."""

    def __init__(self):
        super().__init__()
        self.declare_parameter("p_W", [0.0, 0.0, 0.0], units="m")
        self.declare_parameter("yaw_rad", 0.0, units="rad")
        self.declare_vector_output("p_des_W", 3, lambda c: c.param("p_W"), unit="m")
        zero = lambda c: np.zeros(3)
        self.declare_vector_output("v_des_W", 3, zero, unit="m/s")
        self.declare_vector_output("a_ref_W", 3, zero, unit="m/s^2")
        self.declare_vector_output("j_ref_W", 3, zero, unit="m/s^3")
        self.declare_vector_output("s_ref_W", 3, zero, unit="m/s^4")
        self.declare_vector_output("yaw_des", 3, lambda c: [c.param("yaw_rad"), 0.0, 0.0])


class PaperLaw(roterr.LeafSystem):
    """The paper's attitude law: tau = J alpha + w x J w, alpha = -K_R e_R
    - K_w (w - w_des) + alpha_des, the torque norm clipped."""

    def __init__(self):
        super().__init__()
        self.declare_parameter("kR_per_s2", [120.0, 120.0, 30.0])
        self.declare_parameter("kw_per_s", [16.0, 16.0, 10.0])
        self.declare_parameter("inertia_diag_kgm2", [0.005, 0.007, 0.006])
        self.declare_parameter("max_torque_norm_Nm", 50.0)
        self.declare_vector_input("e_R_B", 3)
        self.declare_vector_input("w_B", 3, unit="rad/s")
        self.declare_vector_input("w_des_B", 3, unit="rad/s")
        self.declare_vector_input("alpha_des_B", 3, unit="rad/s^2")
        self.declare_vector_output("torque_Nm_B", 3, self.calc, unit="N*m")

    def calc(self, c):
        J = np.diag(c.param("inertia_diag_kgm2"))
        w = c.input("w_B")
        alpha = (-c.param("kR_per_s2") * c.input("e_R_B")
                 - c.param("kw_per_s") * (w - c.input("w_des_B")) + c.input("alpha_des_B"))
        tau = J @ alpha + np.cross(w, J @ w)
        n = np.linalg.norm(tau)
        limit = c.param("max_torque_norm_Nm")
        return tau * (limit / n) if n > limit else tau


class PyIntegrator(roterr.LeafSystem):
    """x' = u, y = x: continuous state."""

    def __init__(self):
        super().__init__()
        self.declare_vector_input("u", 1)
        self.declare_continuous_state([1.0], self.derivatives)
        self.declare_vector_output("y", 1, lambda c: c.continuous_state, depends_on=[])

    def derivatives(self, c):
        return c.input("u")


class PyHold(roterr.LeafSystem):
    """A zero-order hold at 10 ms: discrete state."""

    def __init__(self):
        super().__init__()
        self.declare_vector_input("u", 1)
        self.declare_discrete_state([0.0], lambda c: c.input("u"), period_s=0.01)
        self.declare_vector_output("y", 1, lambda c: c.discrete_state, depends_on=[])


def close_logs(a, b, columns, atol):
    for c in columns:
        np.testing.assert_allclose(a[c], b[c], rtol=0, atol=atol, err_msg=c)


def test_a_python_metric_flies_the_paper_as_the_plugin_does():
    roterr.load_plugin(PLUGIN)
    rows = roterr.reproduce(metrics=["E", SoftYaw, "soft_yaw"], jobs=2)
    assert [r["metric"] for r in rows] == ["E", "SoftYaw", "soft_yaw"] * 3
    by = {(r["experiment"], r["metric"]): r for r in rows}
    for n in (1, 2, 3):
        py, cpp = by[(n, "SoftYaw")], by[(n, "soft_yaw")]
        for k in ("roll_settling_s", "max_abs_x_m", "max_line_deviation_m",
                  "final_position_error_m", "final_yaw_error_deg"):
            assert py[k] == pytest.approx(cpp[k], rel=1e-6, abs=1e-9), (n, k)
    assert by[(2, "SoftYaw")]["max_abs_x_m"] == pytest.approx(0.352, abs=5e-4)
    # In a diagram, whole trajectories: NumPy's and Eigen's rounding apart.
    a = roterr.simulate(roterr.load_diagram(EXP2, set=dict(RIGID, **{"metric.type": "SoftYaw"})))
    b = roterr.simulate(roterr.load_diagram(EXP2, set=dict(RIGID, **{"metric.type": "soft_yaw"})))
    close_logs(a, b, ("state.px", "state.py", "state.qz", "e_R.z"), 1e-9)


def test_python_reference_and_attitude_controller_replace_the_builtin_ones():
    builtin = roterr.simulate(roterr.load_diagram(EXP2, set=RIGID))
    # The reference: the same constants, so the same run bit for bit.
    ref = roterr.simulate(roterr.load_diagram(
        EXP2, set=dict(RIGID, **{"reference.type": "py_setpoint"}), blocks={"py_setpoint": Setpoint}))
    for c in builtin:
        np.testing.assert_array_equal(ref[c], builtin[c], err_msg=c)
    # The attitude law in NumPy: its rounding apart.
    law = roterr.simulate(roterr.load_diagram(
        EXP2, set=dict(RIGID, **{"attitude_controller.type": "PaperLaw"}), blocks=[PaperLaw]))
    close_logs(law, builtin, ("state.px", "state.py", "state.qw", "torque_Nm_B.z"), 1e-8)


def test_python_state_matches_the_builtin_integrator_and_hold():
    def run(integrator, hold):
        b = roterr.DiagramBuilder()
        b.add("constant", "u", value=[0.5])
        b.add(integrator, "x", **({} if integrator is PyIntegrator else {"initial_value": [1.0]}))
        b.add(hold, "h", **({} if hold is PyHold else {"period_s": 0.01}))
        b.connect("u.y", "x.u").connect("x.y", "h.u")
        b.log({"from": "x.y", "name": "x"}, {"from": "h.y", "name": "h"}, period_s=0.001)
        return roterr.simulate(b.build(duration_s=0.1, step_s=0.001))

    mine, theirs = run(PyIntegrator, PyHold), run("integrator", "zero_order_hold")
    np.testing.assert_array_equal(mine["x"], theirs["x"])
    np.testing.assert_array_equal(mine["h"], theirs["h"])
    assert mine["x"][-1] == pytest.approx(1.05)  # 1 + 0.5 t at t = 0.1


def test_parameters_are_the_blocks_own():
    roterr.register_block(SoftYaw)
    full = roterr.simulate(roterr.load_diagram(
        EXP2, set=dict(RIGID, **{"metric.type": "SoftYaw", "metric.yaw_weight": 1.0})))
    c = roterr.simulate(roterr.load_diagram(EXP2, set=dict(RIGID, **{"metric.type": "C"})))
    close_logs(full, c, ("state.px", "state.qz"), 1e-9)  # yaw_weight 1 is metric C
    with pytest.raises(roterr.InputError, match=r"yaw_weight \(1.5\) must be in \[0, 1\]"):
        roterr.load_diagram(EXP2, set=dict(RIGID, **{"metric.type": "SoftYaw",
                                                     "metric.yaw_weight": 1.5}))
    with pytest.raises(roterr.InputError, match="a_yaw"):
        roterr.load_diagram(EXP2, set=dict(RIGID, **{"metric.type": "SoftYaw",
                                                     "metric.a_yaw": 0.5}))


def test_a_sweep_flies_python_blocks_on_threads():
    spec = {"format": "roterr-sweep", "version": 1, "base": str(EXP2),
            "set": {"plant.type": "rigid_body_quadrotor_plant", "simulation.duration_s": 2,
                    "metric.type": "py_soft_yaw"},
            "axes": [{"path": "metric.type", "values": ["py_soft_yaw", "soft_yaw"]},
                     {"path": "metric.yaw_weight", "values": [0.2, 1.0]}]}
    roterr.load_plugin(PLUGIN)
    one = roterr.sweep(spec, jobs=1, blocks={"py_soft_yaw": SoftYaw})
    two = roterr.sweep(spec, jobs=2)
    for k in one:
        if one[k].dtype == object:
            assert list(one[k]) == list(two[k]), k
        else:
            np.testing.assert_array_equal(one[k], two[k], err_msg=k)
    assert list(one["metric.type"]) == ["py_soft_yaw", "py_soft_yaw", "soft_yaw", "soft_yaw"]
    np.testing.assert_allclose(one["max_path_error_m"][:2], one["max_path_error_m"][2:],
                               rtol=1e-6)


def failing(mode):
    class Failing(roterr.LeafSystem):
        def __init__(self):
            super().__init__()
            self.declare_rotation_input("R_WB")
            self.declare_rotation_input("R_WD")
            self.declare_vector_output("e_R_B", 3, self.calc)

        def calc(self, c):
            if c.time < 0.2:
                return np.zeros(3)
            if mode == "raise":
                raise ZeroDivisionError("my metric broke")
            return {"shape": np.zeros(2), "nan": [0.0, float("nan"), 0.0],
                    "text": "abc"}[mode]
    return Failing


@pytest.mark.parametrize("mode, message", [
    ("raise", r"block 'metric' \(Python failing.<locals>.Failing\): output 'e_R_B' raised "
              r"ZeroDivisionError: my metric broke"),
    ("shape", r"output 'e_R_B' must return 3 numbers, got an array of shape \(2,\)"),
    ("nan", r"block 'metric' \(Python .*Failing\): output 'e_R_B' returned nan at index 1 "
            r"\(t = 0.2 s\); a block's outputs must be finite"),
    ("text", r"output 'e_R_B' must return 3 numbers, got str"),
])
def test_a_failing_python_calc_is_an_input_error_naming_the_block(mode, message):
    d = roterr.load_diagram(EXP2, set=dict(RIGID, **{"metric.type": "failing"}),
                            blocks={"failing": failing(mode)})
    with pytest.raises(roterr.InputError, match=message) as e:
        roterr.simulate(d, t_end=0.5)
    assert "torque_hold" not in str(e.value)
    spec = {"format": "roterr-sweep", "version": 1, "base": str(EXP2),
            "set": {"plant.type": "rigid_body_quadrotor_plant", "simulation.duration_s": 0.5,
                    "metric.type": "failing"},
            "axes": [{"path": "metric.type", "values": ["failing"]}]}
    with pytest.raises(roterr.InputError, match=message):
        roterr.sweep(spec, jobs=2)


def test_the_callable_metric_route_fails_the_same_way():
    def raises(R_WB, R_WD):
        raise ValueError("my metric broke")

    d = roterr.load_diagram(EXP2, set=RIGID, metric=raises)
    with pytest.raises(roterr.InputError, match="output 'e_R_B' raised ValueError: my metric"):
        roterr.simulate(d, t_end=0.1)
    d = roterr.load_diagram(EXP2, set=RIGID, metric=lambda a, b: [0.0, float("nan"), 0.0])
    with pytest.raises(roterr.InputError, match="block 'metric'.*returned nan at index 1"):
        roterr.simulate(d, t_end=0.1)


def test_bad_python_blocks_are_named_at_registration():
    class NoSuper(roterr.LeafSystem):
        def __init__(self):
            pass

    class NeedsArgs(roterr.LeafSystem):
        def __init__(self, k):
            super().__init__()

    class Twice(roterr.LeafSystem):
        def __init__(self):
            super().__init__()
            self.declare_vector_input("u", 1)
            self.declare_vector_input("u", 1)

    class BadDeps(roterr.LeafSystem):
        def __init__(self):
            super().__init__()
            self.declare_vector_output("y", 1, lambda c: [0.0], depends_on=["nope"])

    cases = [(NoSuper, "no_super", r"NoSuper.__init__ must call super\(\).__init__\(\)"),
             (NeedsArgs, "needs_args", r"NeedsArgs\(\) raised TypeError.*made without arguments"),
             (Twice, "twice", r"block type 'twice' \(Python .*Twice\): .*'u'"),
             (BadDeps, "bad_deps", r"depends_on: no input 'nope'"),
             (int, "an_int", r"expected a subclass of roterr.LeafSystem, got int"),
             (SoftYaw, "gain", r"block type 'gain' \(Python SoftYaw\) is already a built-in type"),
             (SoftYaw, "2x", r"a type name is letters, digits and '_'")]
    for cls, name, message in cases:
        with pytest.raises(roterr.InputError, match=message):
            roterr.register_block(cls, name)
    with pytest.raises(roterr.InputError, match=r"declare_vector_input: the size is a whole"):
        class BadSize(roterr.LeafSystem):
            def __init__(self):
                super().__init__()
                self.declare_vector_input("u", 0)
        BadSize()


def test_a_context_is_valid_during_its_call_only():
    kept = []

    class Keeps(roterr.LeafSystem):
        def __init__(self):
            super().__init__()
            self.declare_vector_output("y", 1, self.calc)

        def calc(self, c):
            kept.append(c)
            return [c.time]

    b = roterr.DiagramBuilder()
    b.add(Keeps, "k")
    b.log({"from": "k.y", "name": "k"})
    log = roterr.simulate(b.build(duration_s=0.01, step_s=0.001))
    np.testing.assert_allclose(log["k"], log["time"])
    with pytest.raises(RuntimeError, match="read it during the call"):
        kept[0].time


def test_summarize_gives_roterr_runs_measures(tmp_path):
    out = tmp_path / "run"
    subprocess.run([EXE, "run", str(EXP2), "--set", "plant.type=rigid_body_quadrotor_plant",
                    "--out", str(out)], check=True, capture_output=True)
    theirs = json.loads((out / "run.json").read_text())["measures"]
    log = roterr.simulate(roterr.load_diagram(EXP2, set=RIGID))
    mine = roterr.summarize(log, reference=[0.0, 3.0, 0.0], yaw_rad=0.0)
    assert set(mine) == set(theirs)
    # roterr run samples each band crossing too (witness functions): its
    # band times are the crossings, the log's the first sample after them.
    band = {"settling_time_s", "tilt_settling_time_s", "level_time_s", "tube_time_s"}
    weighted = {"rms_position_error_m", "mean_attitude_error_deg", "mean_thrust_N"}
    for k, v in theirs.items():
        if v is None:
            assert math.isnan(mine[k]), k
        elif isinstance(v, (bool, str)):
            assert mine[k] == v, k
        elif k in band:
            assert v <= mine[k] < v + 1e-3, k  # within the 1 ms log period
            assert abs(mine[k] / 1e-3 - round(mine[k] / 1e-3)) < 1e-6, k  # a sample time
        elif k in weighted:
            assert mine[k] == pytest.approx(v, rel=1e-5), k
        elif k == "samples":
            assert mine[k] < v, k  # run.json's has the crossings' samples too
        else:
            assert mine[k] == pytest.approx(v, rel=1e-12, abs=1e-15), k
    assert mine["converged"] and mine["settling_time_s"] == pytest.approx(1.757)
    # A moving reference (one row per sample) whose last row is the goal.
    ref = np.tile([0.0, 3.0, 0.0], (len(log["time"]), 1))
    assert roterr.summarize(log, reference=ref) == pytest.approx(mine, nan_ok=True)
    assert roterr.measure_settings()["position_tolerance_m"] == 0.1
    with pytest.raises(roterr.InputError, match="no column 'state.px'"):
        roterr.summarize({"time": log["time"]}, reference=[0, 3, 0])
    with pytest.raises(roterr.InputError, match="unknown setting 'tolerance'"):
        roterr.summarize(log, reference=[0, 3, 0], tolerance=1)
    with pytest.raises(roterr.InputError, match=r"reference must be a position \(3,\)"):
        roterr.summarize(log, reference=[0, 3])


def test_plugins_load_from_python():
    p = roterr.load_plugin(PLUGIN)
    assert p["name"] == "soft_yaw" and p["types"] == ["soft_yaw"]
    assert p["content_hash"].startswith("fnv1a64:")
    assert roterr.loaded_plugins()[0]["path"] == os.path.realpath(PLUGIN)
    with pytest.raises(roterr.InputError, match="plugin '/no/such.so': no such file"):
        roterr.load_plugin("/no/such.so")


def test_a_sweep_with_python_blocks_runs_on_one_thread_unless_told():
    import threading
    seen = set()

    class Counting(SoftYaw):
        def calc_error(self, context):
            seen.add(threading.get_ident())
            return super().calc_error(context)

    spec = {"format": "roterr-sweep", "version": 1, "base": str(EXP2),
            "set": {"plant.type": "rigid_body_quadrotor_plant", "simulation.duration_s": 0.5,
                    "metric.type": "counting"},
            "axes": [{"path": "metric.yaw_weight", "values": [0.05 * k for k in range(1, 17)]}]}
    roterr.sweep(spec, blocks={"counting": Counting})  # jobs=0: one thread
    assert len(seen) == 1
    seen.clear()
    roterr.sweep(spec, jobs=2)
    assert len(seen) == 2


def test_a_python_controller_flies_through_reproduce_as_the_paper_law():
    rows = roterr.reproduce(metrics=["E"], controllers=["paper", PaperLaw])
    paper = {r["experiment"]: r for r in rows if r["controller"] == "paper"}
    mine = {r["experiment"]: r for r in rows if r["controller"] == "PaperLaw"}
    assert sorted(mine) == [1, 2, 3]
    for n in (1, 2, 3):
        for k in ("roll_settling_s", "max_abs_x_m", "max_line_deviation_m",
                  "final_position_error_m"):
            assert mine[n][k] == pytest.approx(paper[n][k], rel=1e-6, abs=1e-9), (n, k)
    with pytest.raises(roterr.InputError, match="needs an input e_R_B and an output torque_Nm_B"):
        roterr.reproduce(metrics=["E"], controllers=[SoftYaw])
