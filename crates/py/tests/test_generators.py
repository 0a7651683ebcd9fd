"""rigidtree.hoap3.walk and rigidtree.hoap3.dance (the Rust generators of the hoap3 crate)."""

from __future__ import annotations

import numpy as np
import pytest

import rigidtree
from rigidtree import hoap3


@pytest.fixture(scope="module")
def walk():
    return hoap3.walk()


@pytest.fixture(scope="module")
def dance():
    return hoap3.dance()


def test_walk_shapes(walk):
    right = rigidtree.Model.builtin("hoap3-right")
    assert walk.joint_names == right.joint_names
    n = len(walk)
    assert n > 1000
    assert walk.q.shape == walk.qd.shape == walk.qdd.shape == (n, 23)
    assert walk.time.shape == (n,) and walk.time[0] == 0.0
    np.testing.assert_allclose(np.diff(walk.time), hoap3.walk_defaults()["dt"], rtol=1e-9)
    assert set(walk.root) == {"R_FOOT", "L_FOOT"} and walk.root[0] == "R_FOOT"
    for key in ("zmp", "zmp_reference", "cart_zmp", "com", "com_reference", "pelvis"):
        assert walk.diagnostics[key].shape == (n, 3), key
    assert walk.diagnostics["feet"].shape == (n, 2, 3)
    np.testing.assert_allclose(walk.qd[0], 0.0, atol=1e-9)  # starts at rest
    assert "samples" in repr(walk)


def test_walk_zmp_matches_model_zmp(walk):
    """The generator's multibody ZMP is the ZMP of Model.zmp on the support-sole model."""
    right = rigidtree.Model.builtin("hoap3-right")
    left = rigidtree.Model.builtin("hoap3-left")
    perm = [right.joint_names.index(j) for j in left.joint_names]
    root = np.array(walk.root)
    zmp = walk.diagnostics["zmp"]
    for sole, m, cols in (("R_FOOT", right, slice(None)), ("L_FOOT", left, perm)):
        k = np.flatnonzero(root == sole)[::50]
        q, qd, qdd = (a[k][:, cols] for a in (walk.q, walk.qd, walk.qdd))
        p = m.zmp(q, qd, qdd)  # in the sole frame
        # The diagnostics are in the world frame: compare the ZMP offset from the support sole.
        foot = walk.diagnostics["feet"][k, 0 if sole == "R_FOOT" else 1]
        np.testing.assert_allclose(p[:, :2] + foot[:, :2], zmp[k, :2], atol=1e-9)


def test_walk_parameters():
    short = hoap3.walk(steps=2, final_stand=1.0)
    assert short.q.shape[1] == 23
    assert len(short) < 8000
    first_right = hoap3.walk(steps=1, first_swing="right", final_stand=0.5)
    assert first_right.root[0] == "L_FOOT"
    with pytest.raises(ValueError, match="unknown parameter 'nope'|unknown parameter \"nope\""):
        hoap3.walk(nope=1)
    with pytest.raises(ValueError, match="first_swing"):
        hoap3.walk(first_swing="up")
    with pytest.raises(ValueError, match="walk: CoM height 0.5 m is not feasible"):
        hoap3.walk(com_height=0.5)
    with pytest.raises(ValueError, match="wrong type"):
        hoap3.walk(steps="many")


def test_walk_to_csv_round_trip(tmp_path, walk):
    tr = walk.trajectory(stride=5)
    assert tr.root is not None and len(tr) == (len(walk) + 4) // 5
    p = tmp_path / "walk.csv"
    rigidtree.write_trajectory(p, tr)
    back = rigidtree.read_trajectory(p)
    np.testing.assert_array_equal(back.values("q", walk.joint_names), walk.q[::5])
    assert back.root == walk.root[::5]
    with pytest.raises(ValueError):
        walk.trajectory(stride=0)


def test_dance(dance):
    upper = rigidtree.Model.builtin("hoap3-upper")
    assert dance.joint_names == upper.joint_names
    n = len(dance)
    assert dance.q.shape == (n, 8) and dance.root is None
    d = dance.diagnostics
    assert d["hand_targets"].shape == (n, 2, 3)
    assert d["tracking_error"].shape == (n, 2)
    assert d["max_tracking_error"] < 1e-3
    assert d["within_limits"] is True
    assert d["start_posture"].shape == (8,)
    # The hands follow the targets: forward kinematics of q against the targets.
    k = np.arange(0, n, 97)
    fk = upper.forward_kinematics(dance.q[k])
    np.testing.assert_allclose(fk["R_HAND"][:, :3, 3], d["hand_targets"][k, 0], atol=1e-3)
    np.testing.assert_allclose(fk["L_HAND"][:, :3, 3], d["hand_targets"][k, 1], atol=1e-3)
    tau = upper.rnea(dance.q, dance.qd, dance.qdd)
    assert tau.shape == (n, 8) and np.all(np.isfinite(tau))


def test_dance_parameters():
    defaults = hoap3.dance_defaults()
    assert set(defaults) == {"rate_hz", "gain_k", "limit_gain_kl", "damping", "rest_posture", "start_limit_gain_kl"}
    no_limits = hoap3.dance(limit_gain_kl=0.0)
    assert no_limits.q.shape[1] == 8
    with pytest.raises(ValueError, match="unknown parameter"):
        hoap3.dance(bpm=120)
    with pytest.raises(ValueError, match="dance: "):
        hoap3.dance(rate_hz=-1.0)
