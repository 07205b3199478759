"""roterr.linearize and roterr.lqr (docs/analysis.md)."""
import os
import pathlib

import numpy as np
import pytest

import roterr

SOURCE = pathlib.Path(os.environ["ROTERR_SOURCE_DIR"])
EXP1 = str(SOURCE / "diagrams/paper/exp1_direction_change.json")


def test_hover_model_has_twelve_states_and_the_hand_derived_poles():
    m = roterr.linearize(EXP1, about="hover", holds="passthrough",
                         set={"metric.type": "metric_A"})
    assert m["A"].shape == (12, 12)
    assert m["period_s"] == 0
    assert "plant.q_WB.dtheta_x" in m["state_names"]
    expected = np.concatenate([np.roots([1, 4, 6]), np.roots([1, 10, 30]),
                               np.roots([1, 16, 120, 480, 840]),
                               np.roots([1, 16, 120, 480, 840])])
    got = list(m["poles"])
    for r in expected:
        i = int(np.argmin([abs(g - r) for g in got]))
        assert abs(got[i] - r) < 1e-6 * abs(r)
        got.pop(i)
    assert np.all(m["damping_ratio"] > 0)


def test_sampled_loop_and_a_loaded_diagram():
    d = roterr.load_diagram(EXP1)
    m = roterr.linearize(d, about="hover")
    assert m["period_s"] == pytest.approx(1e-3)
    assert m["A"].shape == (16, 16)
    live = m["z"][np.abs(m["z"]) > 1e-8]
    assert len(live) == 12
    assert np.all(np.abs(live) < 1)  # stable


def test_not_an_equilibrium_is_named_and_taylor_gives_f0():
    with pytest.raises(roterr.InputError, match=r"not an equilibrium.*plant\.w_W\.x"):
        roterr.linearize(EXP1, holds="passthrough")
    m = roterr.linearize(EXP1, holds="passthrough", taylor=True)
    assert np.max(np.abs(m["f0"])) > 1  # tumbling at 80 deg roll


def test_bad_arguments_are_refused():
    with pytest.raises(roterr.InputError, match="holds"):
        roterr.linearize(EXP1, about="hover", holds="wires")
    with pytest.raises(roterr.InputError, match="hover"):
        roterr.linearize(EXP1, about="level")
    with pytest.raises(roterr.InputError, match="not both"):
        roterr.linearize(EXP1, about="hover", at=1.0)
    with pytest.raises(roterr.InputError, match="finite"):
        roterr.linearize(EXP1, at=float("nan"))
    with pytest.raises(roterr.InputError, match="beyond the run's duration"):
        roterr.linearize(EXP1, at=1e9)
    with pytest.raises(roterr.InputError, match="block.port"):
        roterr.linearize(EXP1, about="hover", outputs=["nodot"])


def test_outputs_rows():
    m = roterr.linearize(EXP1, about="hover", holds="passthrough", outputs=["plant.position_W"])
    assert m["C"].shape == (3, 12)
    assert m["output_names"][0] == "plant.position_W.x"
    i = m["state_names"].index("plant.p_W.x")
    assert m["C"][0, i] == pytest.approx(1.0, abs=1e-9)


def test_lqr_double_integrator():
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    K, S = roterr.lqr(A, B, np.diag([25.0, 0.0]), [[0.5]])
    assert K[0, 0] == pytest.approx(np.sqrt(50), rel=1e-9)
    assert K[0, 1] == pytest.approx(np.sqrt(2 * np.sqrt(50)), rel=1e-9)
    with pytest.raises(roterr.InputError, match="positive definite"):
        roterr.lqr(A, B, np.eye(2), [[-1.0]])
    Kd, _ = roterr.lqr([[2.0]], [[1.0]], [[1.0]], [[1.0]], discrete=True)
    s = 2 + np.sqrt(5)
    assert Kd[0, 0] == pytest.approx(2 * s / (1 + s), rel=1e-9)


def test_the_docs_python_blocks_run(monkeypatch):
    import re
    monkeypatch.chdir(SOURCE)
    doc = (SOURCE / "docs/analysis.md").read_text()
    blocks = re.findall(r"^```python\n(.*?)^```", doc, re.S | re.M)
    assert len(blocks) >= 2
    for b in blocks:
        exec(compile(b, "docs/analysis.md", "exec"), {})
