"""The Python module against the C++ tool: metrics, diagrams, runs, sweeps,
errors as exceptions, threads, and no leaks. Run by ctest (python_module)
with PYTHONPATH at the build's python/ folder, ROTERR_EXE the tool and
ROTERR_SOURCE_DIR the source tree."""

import gc
import json
import os
import pathlib
import resource
import subprocess
import sys
import threading

import numpy as np
import pytest

import roterr

SOURCE = pathlib.Path(os.environ["ROTERR_SOURCE_DIR"])
EXE = os.environ["ROTERR_EXE"]
EXP2 = SOURCE / "diagrams/paper/exp2_yaw_step.json"
RIGID = {"plant.type": "rigid_body_quadrotor_plant"}


def random_rotations(n, seed):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    R = np.empty((n, 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return q, R


def test_version_is_the_tools():
    out = subprocess.run([EXE, "--version"], capture_output=True, text=True, check=True).stdout
    assert roterr.__version__ in out
    assert roterr.git_revision in out


def test_metric_names():
    assert roterr.metrics.names() == ["A", "B", "C", "D", "E", "F", "G", "ZYX"]
    assert roterr.metrics.long_name("E") == "decomposed_half_angle"


def test_metrics_match_the_cli_on_10000_pairs(tmp_path):
    _, R = random_rotations(10000, 1)
    _, D = random_rotations(10000, 2)
    pairs = np.hstack([R.reshape(-1, 9), D.reshape(-1, 9)])
    path = tmp_path / "pairs.csv"
    np.savetxt(path, pairs, delimiter=",", fmt="%.17g")
    out = subprocess.run([EXE, "metrics", "eval", "--input", str(path)], capture_output=True,
                         text=True, check=True).stdout.splitlines()
    header = out[0].split(",")
    cli = np.array([[float(v) for v in line.split(",")] for line in out[1:]])
    for name in roterr.metrics.names():
        cols = [header.index(f"{name}_{c}") for c in "xyz"]
        mine = roterr.metrics.error(name, R, D)
        assert mine.shape == (10000, 3)
        np.testing.assert_array_equal(mine, cli[:, cols], err_msg=name)


def test_metrics_take_quaternions_and_single_pairs():
    q, R = random_rotations(50, 3)
    a = roterr.metrics.error("G", q, np.eye(3))
    b = roterr.metrics.error("G", R, np.eye(3))
    np.testing.assert_allclose(a, b, atol=1e-14)
    one = roterr.metrics.error("G", R[7], np.eye(3))
    assert one.shape == (3,)
    np.testing.assert_array_equal(one, b[7])
    # A pure roll of 30 deg against the identity, metric A: sin(30 deg) about x.
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    roll = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    np.testing.assert_allclose(roterr.metrics.error("A", roll, np.eye(3)), [0.5, 0, 0],
                               atol=1e-15)


def test_metric_errors_name_the_shape_and_the_row():
    with pytest.raises(roterr.InputError, match=r"shape \(5, 3, 2\).*expected \(3, 3\) or \(N, 3, 3\)"):
        roterr.metrics.error("E", np.zeros((5, 3, 2)), np.eye(3))
    bad = np.tile(np.eye(3), (4, 1, 1))
    bad[2, 0, 0] = 2
    with pytest.raises(roterr.InputError, match=r"R_WB\[2\] is not a rotation matrix"):
        roterr.metrics.error("E", bad, np.eye(3))
    with pytest.raises(roterr.InputError, match="R_WB holds 4 rotations and R_WD 3"):
        roterr.metrics.error("E", np.tile(np.eye(3), (4, 1, 1)), np.tile(np.eye(3), (3, 1, 1)))
    with pytest.raises(roterr.InputError, match="unknown metric|valid"):
        roterr.metrics.error("Q", np.eye(3), np.eye(3))


def test_load_errors_carry_file_and_json_path(tmp_path):
    with pytest.raises(roterr.InputError) as e:
        roterr.load_diagram(EXP2, set={"metric.type": "Q"})
    assert e.value.file == str(EXP2)
    assert e.value.where.startswith("--set metric.type")
    bad = json.loads(EXP2.read_text())
    bad["blocks"][0]["params"]["yaw_rad"] = "up"
    with pytest.raises(roterr.InputError) as e:
        roterr.load_diagram_string(json.dumps(bad), "bad.json")
    assert e.value.file == "bad.json"
    assert e.value.where == "/blocks/0/params/yaw_rad"
    assert "bad.json: /blocks/0/params/yaw_rad" in str(e.value)


def test_simulate_gives_the_runs_log_as_arrays(tmp_path):
    d = roterr.load_diagram(EXP2, set=dict(RIGID, **{"metric.type": "G"}))
    log = roterr.simulate(d, t_end=1.0)
    assert list(log) == d.log_columns
    assert log["time"].shape == (1001,)
    # The same numbers as `roterr run`'s log.csv.
    subprocess.run([EXE, "-q", "run", str(EXP2), "--out", str(tmp_path / "run"), "--t-end", "1",
                    "--set", "plant.type=rigid_body_quadrotor_plant", "--set", "metric.type=G"],
                   check=True)
    csv = np.genfromtxt(tmp_path / "run/log.csv", delimiter=",", names=True)
    np.testing.assert_array_equal(log["state.px"], csv["statepx"])
    np.testing.assert_array_equal(log["time"], csv["time"])


def test_two_threads_simulate_at_once_and_agree():
    d = roterr.load_diagram(EXP2, set=RIGID)
    results = [None, None]

    def run(i):
        results[i] = roterr.simulate(d)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    np.testing.assert_array_equal(results[0]["state.px"], results[1]["state.px"])


def test_controllers_swap_in_and_their_blocks_build():
    # Lee's law is the paper's with metric A: the same run, bit for bit.
    lee = roterr.simulate(roterr.load_diagram(EXP2, set=dict(RIGID, **{"controller.type": "lee"})),
                          t_end=1.0)
    a = roterr.simulate(roterr.load_diagram(EXP2, set=dict(RIGID, **{"metric.type": "A"})),
                        t_end=1.0)
    np.testing.assert_array_equal(lee["state.px"], a["state.px"])
    px4 = roterr.simulate(roterr.load_diagram(EXP2, set=dict(RIGID, **{"controller.type": "px4"})),
                          t_end=1.0)
    assert np.all(np.isfinite(px4["state.px"])) and px4["state.px"][-1] != a["state.px"][-1]
    with pytest.raises(roterr.InputError) as e:
        roterr.load_diagram(EXP2, set={"controller.type": "px4",
                                       "attitude_controller.yaw_weight": 2})
    assert e.value.where == "--set attitude_controller.yaw_weight=2"
    assert "yaw_weight (2) must be in [0, 1]" in str(e.value)
    # The blocks themselves, from the builder: a rate loop on a constant.
    b = roterr.DiagramBuilder("rate loop")
    b.add("constant", "sp", value=[1.0, 0.0, 0.0]).add("constant", "w", value=[0.0, 0.0, 0.0])
    b.add("rate_controller", "rate").connect("sp.y", "rate.w_sp_B").connect("w.y", "rate.w_B")
    log = roterr.simulate(b.log("rate.torque_Nm_B").build(duration_s=0.01))
    # tau = J kp e = 0.005 * 16 * 1 about x, from the first sample on.
    assert log[list(log)[1]][-1] == pytest.approx(0.08, abs=1e-15)


def test_builder_builds_and_checks_like_a_file():
    b = roterr.DiagramBuilder("a ramp")
    b.add("constant", "c", value=[2.0]).add("integrator", "x").connect("c.y", "x.u").log("x.y")
    d = b.build(duration_s=1.5)
    log = roterr.simulate(d)
    assert list(log) == ["time", "y"]  # as `roterr run` names the column
    assert log["y"][-1] == pytest.approx(3.0, abs=1e-12)
    assert '"type": "integrator"' in d.to_json()
    assert "digraph" in d.dot()
    b.connect("c.y", "nowhere.u")
    with pytest.raises(roterr.InputError, match="nowhere"):
        b.build()


def test_sweep_returns_the_table():
    t = roterr.sweep(SOURCE / "diagrams/sweeps/so3_recovery.json", jobs=2, limit=16,
                     set={"simulation.duration_s": 1.0})
    assert len(t["run"]) == 16
    assert list(t["metric.type"][:3]) == ["A", "B", "C"]
    assert t["converged"].dtype == float
    doc = json.loads((SOURCE / "diagrams/sweeps/gains.json").read_text())
    doc["base"] = str(SOURCE / "diagrams/paper/exp3_diagonal.json")
    t2 = roterr.sweep(doc, limit=8)
    assert len(t2["run"]) == 8


def test_reproduce_gives_the_summary_rows(tmp_path):
    rows = roterr.reproduce(out=tmp_path, plant="rigid_body")
    assert len(rows) == 24
    assert (tmp_path / "summary.csv").read_text().count("\n") == 25
    exp2 = {r["metric"]: r for r in rows if r["experiment"] == 2}
    # The paper's finding: E keeps x near 0, several times better than C.
    assert exp2["E"]["max_abs_x_m"] < 0.5 * exp2["C"]["max_abs_x_m"]
    # With other controllers: a row each per experiment; Lee's are metric A's.
    rows = roterr.reproduce(controllers="px4,lee")
    assert len(rows) == 30
    lee = {r["experiment"]: r for r in rows if r["controller"] == "lee"}
    a = {r["experiment"]: r for r in rows if r["metric"] == "A"}
    for n in (1, 2, 3):
        assert lee[n]["max_line_deviation_m"] == a[n]["max_line_deviation_m"]
        assert lee[n]["metric"] == ""
    with pytest.raises(roterr.InputError, match="'pz4' is not a controller"):
        roterr.reproduce(controllers=["pz4"])
    with pytest.raises(roterr.InputError, match="'' is not a controller"):
        roterr.reproduce(controllers="px4,,")
    with pytest.raises(roterr.InputError, match="'px4' is listed twice"):
        roterr.reproduce(controllers="px4,px4")


def test_no_reference_leak_in_10000_calls():
    R = np.eye(3)

    def rss_kb():
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

    for _ in range(2000):
        roterr.metrics.error("E", R, R)
    gc.collect()
    before = rss_kb()
    for _ in range(10000):
        roterr.metrics.error("E", R, R)
        try:
            roterr.metrics.error("E", np.zeros((2, 2)), R)
        except roterr.InputError:
            pass
    gc.collect()
    assert rss_kb() - before < 2048  # kB: flat, not growing with the calls


def metric_a_in_python(R_WB, R_WD):
    """Metric A re-implemented: 1/2 vee(R_e - R_e^T), R_e = R_WD^T R_WB."""
    R_e = R_WD.T @ R_WB
    S = 0.5 * (R_e - R_e.T)
    return [S[2, 1], S[0, 2], S[1, 0]]


def test_a_python_metric_flies_like_the_builtin_it_reimplements():
    mine = roterr.load_diagram(EXP2, set=RIGID, metric=metric_a_in_python)
    builtin = roterr.load_diagram(EXP2, set=dict(RIGID, **{"metric.type": "A"}))
    a = roterr.simulate(mine, t_end=2.0)
    b = roterr.simulate(builtin, t_end=2.0)
    for c in ("state.px", "state.py", "state.qw", "e_R.z"):
        np.testing.assert_allclose(a[c], b[c], rtol=0, atol=1e-9, err_msg=c)


def test_a_python_metric_that_fails_is_named():
    def raises(R_WB, R_WD):
        raise ValueError("my metric broke")

    d = roterr.load_diagram(EXP2, set=RIGID, metric=raises)
    with pytest.raises(roterr.InputError, match="my metric broke"):
        roterr.simulate(d, t_end=0.1)
    d = roterr.load_diagram(EXP2, set=RIGID, metric=lambda a, b: [1.0, 2.0])
    with pytest.raises(roterr.InputError, match=r"must return 3 numbers, got an array of shape \(2,\)"):
        roterr.simulate(d, t_end=0.1)
    with pytest.raises(roterr.InputError, match="callable"):
        roterr.load_diagram(EXP2, set=RIGID, metric=3)


def test_empty_batches_give_empty_results():
    # Before: element 0 of the empty array was read (valgrind: invalid read).
    for R_WB, R_WD in [(np.zeros((0, 4)), np.zeros((0, 4))),
                       (np.zeros((0, 3, 3)), np.zeros((0, 3, 3))),
                       (np.eye(3), np.zeros((0, 3, 3))),
                       (np.zeros((0, 4)), [1.0, 0, 0, 0])]:
        e = roterr.metrics.error("G", R_WB, R_WD)
        assert e.shape == (0, 3)
    with pytest.raises(roterr.InputError, match="R_WB holds 0 rotations and R_WD 2"):
        roterr.metrics.error("G", np.zeros((0, 4)), np.tile([1.0, 0, 0, 0], (2, 1)))


def test_values_json_cannot_hold_are_named():
    with pytest.raises(roterr.InputError, match=r"set metric.kp: / is not finite"):
        roterr.load_diagram(EXP2, set={"metric.kp": float("nan")})
    doc = json.loads(EXP2.read_text())
    doc["blocks"][0]["params"]["yaw_rad"] = float("inf")
    with pytest.raises(roterr.InputError, match=r"/blocks/0/params/yaw_rad is not finite"):
        roterr.load_diagram_string(doc, "mine.json")
    with pytest.raises(TypeError, match=r"t_end: expected a number, got str '5'"):
        roterr.simulate(roterr.load_diagram(EXP2, set=RIGID), t_end="5")
    with pytest.raises(TypeError, match="jobs: expected an integer, got float"):
        roterr.sweep(SOURCE / "diagrams/sweeps/gains.json", jobs=1.5, limit=1)


def test_thread_counts_are_checked():
    with pytest.raises(roterr.InputError, match="jobs: must be from 0 .* to 1024, got 100000"):
        roterr.sweep(SOURCE / "diagrams/sweeps/gains.json", jobs=100000, limit=1)
    with pytest.raises(roterr.InputError, match="jobs: must be from 0"):
        roterr.reproduce(jobs=-1)
    with pytest.raises(roterr.InputError, match="limit: must be 0"):
        roterr.sweep(SOURCE / "diagrams/sweeps/gains.json", limit=-5)


def test_ctrl_c_in_a_python_metric_stays_keyboard_interrupt():
    def interrupted(R_WB, R_WD):
        raise KeyboardInterrupt

    d = roterr.load_diagram(EXP2, set=RIGID, metric=interrupted)
    with pytest.raises(KeyboardInterrupt):
        roterr.simulate(d, t_end=0.1)


def test_a_missing_compiled_core_says_how_to_build_it(tmp_path):
    # The package's Python files without _core*.so, as from the source folder.
    pkg = tmp_path / "roterr"
    pkg.mkdir()
    here = pathlib.Path(roterr.__file__).parent
    for f in ("__init__.py", "metrics.py", "leaf_system.py"):
        (pkg / f).write_text((here / f).read_text())
    r = subprocess.run([sys.executable, "-c", "import roterr"], cwd=tmp_path,
                       capture_output=True, text=True)
    assert r.returncode != 0
    assert "compiled core" in r.stderr and "--target roterr_python" in r.stderr
    assert "circular import" not in r.stderr.splitlines()[-1]


def test_rotor_speeds_into_a_thrust_input_are_refused_at_load():
    # A rotor-speed mixer (rad/s) into a thrust plant (N): four numbers
    # either way, but not the same quantity.
    d = json.loads((SOURCE / "diagrams/examples/hover_step.json").read_text())
    for b in d["blocks"]:
        if b["name"] == "mixer":
            b["params"]["motor_model"] = "rotor_speed"
    d["connections"][16] = ["mixer.rotor_speed_cmd_radps", "plant.rotor_thrust_cmd_N"]
    d["log"]["signals"] = [s for s in d["log"]["signals"]
                           if not (isinstance(s, dict) and s["from"].startswith("mixer."))]
    with pytest.raises(roterr.InputError) as e:
        roterr.load_diagram_string(json.dumps(d), "units.json")
    assert e.value.where == "/connections/16"
    assert ("cannot connect 'mixer.rotor_speed_cmd_radps' (vector(4), rad/s) to "
            "'plant.rotor_thrust_cmd_N' (vector(4), N): the units differ (rad/s vs N)"
            in str(e.value))
