"""``Model.contact_inverse_dynamics(..., distribution="qp")`` on the HOAP-3 walk in floating-base
coordinates (``rigidtree.hoap3.walk(floating_base=True)``): the sole wrenches balance the motion,
respect the contact constraints, and in single support give the paper's torques (the re-rooted
models ``hoap3-right`` / ``hoap3-left`` on the fixed-base walk)."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import rigidtree
from rigidtree import Model, hoap3

G = 9.81
HALF = (0.0455, 0.0355)


@functools.lru_cache(maxsize=None)
def walks():
    fixed = hoap3.walk()
    floating = hoap3.walk(floating_base=True)
    return fixed, floating


@functools.lru_cache(maxsize=None)
def distribution():
    _, fw = walks()
    m = Model.builtin("hoap3-floating")
    rows = slice(None, None, 5)  # the 200 Hz rows of data/walk_floating.csv
    contacts = [c.split("+") for c in fw.contacts[rows]]
    out = m.contact_inverse_dynamics(
        fw.q[rows], fw.qd[rows], fw.qdd[rows], contacts, distribution="qp"
    )
    return rows, out


def test_floating_walk_shapes_and_contacts():
    fixed, fw = walks()
    assert fw.q.shape == (len(fixed), 30) and fw.qd.shape == (len(fixed), 29)
    assert fw.configuration_names[:7] == [f"root_joint:{c}" for c in ("x", "y", "z", "qx", "qy", "qz", "qw")]
    assert set(fw.contacts) == {"R_FOOT", "L_FOOT", "R_FOOT+L_FOOT"}
    # The joints are the fixed-base walk's postures, the base the IK's pelvis.
    cols = [fixed.joint_names.index(n) for n in fw.joint_names]
    np.testing.assert_array_equal(fw.q[:, 7:], fixed.q[:, cols])
    np.testing.assert_allclose(fw.q[:, :3], fixed.diagnostics["pelvis"], rtol=0, atol=1e-15)
    assert fw.trajectory(stride=5).data.shape == (3161, 30 + 29 + 29)


def test_qp_balances_and_respects_the_contacts():
    _, fw = walks()
    rows, (tau, w, cop, relaxed) = distribution()
    m = Model.builtin("hoap3-floating")
    n = fw.q[rows].shape[0]
    assert tau.shape == (n, 29) and w.shape == (n, 2, 6) and cop.shape == (n, 2, 2)
    assert relaxed == [None] * n
    mass = 8.8026
    # The base is unactuated; the vertical force is m g (the CoM height is constant).
    assert np.abs(tau[:, :6]).max() < 1e-9 * mass * G
    fz = w[:, :, 5]
    np.testing.assert_allclose(fz.sum(axis=1), m.total_mass * G, rtol=1e-12)
    assert abs(m.total_mass - mass) < 1e-4
    assert fz.min() >= -1e-9
    on = np.array([[("R_FOOT" in c), ("L_FOOT" in c)] for c in fw.contacts[rows]])
    assert np.all(w[~on] == 0.0)
    mu = 0.7 / np.sqrt(2)
    assert np.all(np.abs(w[..., 3]) <= mu * fz + 1e-9)
    assert np.all(np.abs(w[..., 4]) <= mu * fz + 1e-9)
    loaded = fz > 1e-6
    assert np.all(np.abs(cop[loaded][:, 0]) <= HALF[0] + 1e-9)
    assert np.all(np.abs(cop[loaded][:, 1]) <= HALF[1] + 1e-9)
    assert np.all(np.isnan(cop[~on]))
    # In double support both soles carry load somewhere in the middle of the transfer.
    both = on.all(axis=1)
    assert both.sum() == 1094 and np.median(fz[both].min(axis=1)) > 5.0


def test_single_support_torques_are_the_re_rooted_models():
    fixed, fw = walks()
    rows, (tau, w, _, _) = distribution()
    right, left = Model.builtin("hoap3-right"), Model.builtin("hoap3-left")
    fl = Model.builtin("hoap3-floating")
    worst = 0.0
    contacts = fw.contacts[rows]
    for model, sole in ((right, "R_FOOT"), (left, "L_FOOT")):
        idx = np.array([i for i, c in enumerate(contacts) if c == sole])
        cols = [fixed.joint_names.index(n) for n in model.joint_names]
        sel = np.arange(len(fixed))[rows][idx]
        t_fixed = model.rnea(fixed.q[sel][:, cols], fixed.qd[sel][:, cols], fixed.qdd[sel][:, cols])
        back = [model.joint_names.index(n) for n in fl.joint_names]
        gap = np.abs(tau[idx, 6:] - t_fixed[:, back]).max() / np.abs(t_fixed).max()
        worst = max(worst, gap)
    # The floating walk's exact rates differ from the fixed-base walk's spline derivatives by
    # O(T²): the torques agree to 1e-4 of the peak (equal to 1e-14 on the same rates:
    # crates/hoap3/tests/floating_contacts.rs).
    assert worst < 1e-4, worst


def test_one_state_and_parameters():
    _, fw = walks()
    m = Model.builtin("hoap3-floating")
    k = int(np.nonzero(np.array(fw.contacts) == "R_FOOT+L_FOOT")[0][1500])
    tau, w, cop, relaxed = m.contact_inverse_dynamics(
        fw.q[k], fw.qd[k], fw.qdd[k], "R_FOOT+L_FOOT", distribution="qp"
    )
    assert tau.shape == (29,) and w.shape == (2, 6) and cop.shape == (2, 2) and relaxed is None
    # Equal sole weights for one state: both soles loaded, the total is m g.
    assert w[0, 5] > 1.0 and w[1, 5] > 1.0
    assert abs(w[0, 5] + w[1, 5] - m.total_mass * G) < 1e-9
    # A list of frame names is the same set.
    tau2, *_ = m.contact_inverse_dynamics(
        fw.q[k], fw.qd[k], fw.qdd[k], ["L_FOOT", "R_FOOT"], distribution="qp"
    )
    np.testing.assert_array_equal(tau, tau2)
    # A tiny friction coefficient: no admissible split, unless relaxed.
    with pytest.raises(rigidtree.DynamicsError, match="friction constraint cannot be met"):
        m.contact_inverse_dynamics(
            fw.q[k], fw.qd[k], fw.qdd[k], "R_FOOT+L_FOOT", distribution="qp", friction=0.0
        )
    *_, relaxed = m.contact_inverse_dynamics(
        fw.q[k],
        fw.qd[k],
        fw.qdd[k],
        "R_FOOT+L_FOOT",
        distribution="qp",
        friction=0.0,
        on_infeasible="relax",
    )
    assert relaxed == "friction"
    # Soles 0.4 mm wide: the lateral CoPs (0.27 and 0.33 mm off centre here) move inside.
    _, _, cop_small, relaxed = m.contact_inverse_dynamics(
        fw.q[k], fw.qd[k], fw.qdd[k], "R_FOOT+L_FOOT", distribution="qp", soles=(0.091, 0.0004)
    )
    assert relaxed is None
    assert np.abs(cop_small[:, 0]).max() <= 0.0455 + 1e-9
    assert np.abs(cop_small[:, 1]).max() <= 0.0002 + 1e-9
    assert np.abs(cop_small - cop).max() > 1e-4


def test_bad_arguments():
    m = Model.builtin("hoap3-floating")
    q = np.r_[0, 0, 0.3, np.sqrt(0.5), 0, 0, np.sqrt(0.5), np.zeros(23)]
    z = np.zeros(29)
    with pytest.raises(ValueError, match="unknown contact frame `HAND`"):
        m.contact_inverse_dynamics(q, z, z, ["R_FOOT", "HAND"], distribution="qp")
    with pytest.raises(ValueError, match='distribution: expected None, "min_norm" or "qp"'):
        m.contact_inverse_dynamics(q, z, z, "R_FOOT", distribution="lp")
    with pytest.raises(ValueError, match="friction: must be finite and >= 0"):
        m.contact_inverse_dynamics(q, z, z, "R_FOOT", distribution="qp", friction=-1.0)
    with pytest.raises(ValueError, match="soles: expected"):
        m.contact_inverse_dynamics(q, z, z, "R_FOOT", distribution="qp", soles=(0.1, 0.0))
    with pytest.raises(ValueError, match="6D sole contacts only"):
        m.contact_inverse_dynamics(q, z, z, "R_FOOT", kind="3d", distribution="qp")
    with pytest.raises(ValueError, match="fixed base"):
        Model.builtin("hoap3-right").contact_inverse_dynamics(
            np.zeros(23), np.zeros(23), np.zeros(23), "R_FOOT", distribution="qp"
        )
    with pytest.raises(ValueError, match="per-state entries"):
        m.contact_inverse_dynamics(
            np.stack([q, q]), np.stack([z, z]), np.stack([z, z]), [["R_FOOT"]], distribution="qp"
        )
