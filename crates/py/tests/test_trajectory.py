"""The trajectory CSV format through rigidtree.read_trajectory / write_trajectory."""

from __future__ import annotations

import numpy as np
import pytest

import rigidtree
from rigidtree import Trajectory


def test_round_trip_is_lossless(tmp_path, model, states):
    q, qd, qdd = (a[:50] for a in states)
    t = np.arange(50) * 0.005
    tr = Trajectory.from_quantities(model, time=t, q=q, qd=qd, qdd=qdd)
    assert len(tr) == 50 and len(tr.columns) == 3 * model.dof
    assert tr.columns[0] == f"q:{model.joint_names[0]}"
    p = tmp_path / "walk.csv"
    rigidtree.write_trajectory(p, tr)
    back = rigidtree.read_trajectory(p)
    assert back.columns == tr.columns
    np.testing.assert_array_equal(back.time, t)
    assert back.root is None
    np.testing.assert_array_equal(back.data, tr.data)
    np.testing.assert_array_equal(back.values("q", model), q)
    np.testing.assert_array_equal(back.values("qdd", model.joint_names), qdd)
    np.testing.assert_array_equal(back.column(f"qd:{model.joint_names[3]}"), qd[:, 3])
    # Feeding a file to the dynamics.
    tau = model.rnea(back.values("q", model), back.values("qd", model), back.values("qdd", model))
    np.testing.assert_array_equal(tau, model.rnea(q, qd, qdd))


def test_root_column_and_dict(tmp_path):
    p = tmp_path / "r.csv"
    rigidtree.write_trajectory(p, {"columns": ["a", "b"], "data": [[1, 2], [3, 0.1]], "root": ["R_FOOT", ""]})
    text = p.read_text().splitlines()
    assert text[0] == "root,a,b"
    back = rigidtree.read_trajectory(str(p))
    assert back.root == ["R_FOOT", ""]
    assert back.time is None
    np.testing.assert_array_equal(back.data, [[1, 2], [3, 0.1]])
    d = back.to_dict()
    assert set(d) == {"time", "root", "columns", "data"}


def test_read_written_by_hand(tmp_path):
    p = tmp_path / "h.csv"
    p.write_text("time,q:j1,q:j2\n0,1,2\n0.5, -0.5 ,1e-3\n")
    tr = rigidtree.read_trajectory(p)
    assert tr.columns == ["q:j1", "q:j2"]
    np.testing.assert_array_equal(tr.time, [0, 0.5])
    np.testing.assert_array_equal(tr.data, [[1, 2], [-0.5, 1e-3]])
    with pytest.raises(KeyError, match="q:j3"):
        tr.values("q", ["j1", "j3"])
    with pytest.raises(KeyError):
        tr.column("nope")


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("", "empty file"),
        ("q:a,q:b\n1,2\n3\n", ":3: expected 2 fields, found 1"),
        ("q:a\nabc\n", 'not a number: "abc"'),
        ("q:a\nnan\n", "not finite"),
        ("q:a,q:a\n1,2\n", "duplicate column"),
    ],
)
def test_bad_files_give_trajectory_error(tmp_path, text, fragment):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(rigidtree.TrajectoryError) as e:
        rigidtree.read_trajectory(p)
    assert fragment in str(e.value)
    assert "bad.csv" in str(e.value)
    assert isinstance(e.value, ValueError)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.csv"):
        rigidtree.read_trajectory(tmp_path / "nope.csv")


def test_write_errors(tmp_path):
    p = tmp_path / "out.csv"
    with pytest.raises(ValueError, match=r"data: expected shape \(N, 2\)"):
        rigidtree.write_trajectory(p, {"columns": ["a", "b"], "data": np.zeros((3, 3))})
    with pytest.raises(ValueError, match=r"time: expected shape \(3,\)"):
        rigidtree.write_trajectory(p, {"columns": ["a"], "data": np.zeros((3, 1)), "time": [0, 1]})
    with pytest.raises(rigidtree.TrajectoryError, match="non-finite"):
        rigidtree.write_trajectory(p, {"columns": ["a"], "data": [[1.0], [np.inf]]})
    assert not p.exists()  # atomic: a failed write leaves nothing
    with pytest.raises(OSError):
        rigidtree.write_trajectory(tmp_path / "no" / "dir.csv", {"columns": ["a"], "data": [[1.0]]})
    with pytest.raises(TypeError):
        rigidtree.write_trajectory(p, 42)
