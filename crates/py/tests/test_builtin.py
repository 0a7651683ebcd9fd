"""Built-in HOAP-3 models and the ZMP."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import rigidtree
from rigidtree import hoap3

EXPECTED = {
    "hoap3": (26, "WAIST"),
    "hoap3-upper": (8, "CHEST"),
    "hoap3-right": (23, "R_FOOT"),
    "hoap3-left": (23, "L_FOOT"),
    "hoap3-floating": (29, "WAIST"),
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_builtin_models(name, model):
    m = rigidtree.Model.builtin(name)
    dof, root = EXPECTED[name]
    assert m.dof == dof and m.root == root
    assert set(m.joint_names) <= set(model.joint_names)
    assert m.total_mass == pytest.approx(8.8026, abs=1e-12)
    assert np.linalg.norm(m.gravity) == pytest.approx(9.81, abs=1e-12)
    assert hoap3.model(name).joint_names == m.joint_names
    m2 = pickle.loads(pickle.dumps(m))
    v = np.linspace(-0.3, 0.3, dof)
    q = m.neutral()
    q[m.nq - len(m.joint_names) :] = v[dof - len(m.joint_names) :]
    np.testing.assert_array_equal(m2.rnea(q, v, v), m.rnea(q, v, v))


def test_builtin_names():
    assert sorted(rigidtree.Model.builtin_names()) == sorted(EXPECTED)
    assert sorted(hoap3.MODELS) == sorted(EXPECTED)


def test_support_models_are_upright():
    for name, sole in (("hoap3-right", "R_FOOT"), ("hoap3-left", "L_FOOT")):
        m = rigidtree.Model.builtin(name)
        np.testing.assert_allclose(m.gravity, [0, 0, -9.81], atol=1e-12)
        com = m.center_of_mass(np.zeros(m.dof))
        assert com[2] == pytest.approx(0.3174, abs=1e-4)  # CoM 0.317 m above the sole


def test_static_zmp_is_com_projection():
    m = rigidtree.Model.builtin("hoap3-right")
    q = np.random.default_rng(5).uniform(-0.3, 0.3, size=(200, m.dof))
    z = np.zeros_like(q)
    p = m.zmp(q, z, z)
    assert p.shape == (200, 3)
    np.testing.assert_allclose(p[:, :2], m.center_of_mass(q)[:, :2], atol=1e-12)
    np.testing.assert_array_equal(p[:, 2], 0.0)
    np.testing.assert_array_equal(p[7], m.zmp(q[7], z[7], z[7]))
    w = m.support_wrench(q, z, z)
    assert w.shape == (200, 6)
    np.testing.assert_allclose(w[:, 3:], np.tile([0, 0, m.total_mass * 9.81], (200, 1)), atol=1e-10)


def test_dynamic_zmp_from_support_wrench():
    m = rigidtree.Model.builtin("hoap3-left")
    rng = np.random.default_rng(9)
    q, qd, qdd = (rng.uniform(-0.5, 0.5, size=(50, m.dof)) for _ in range(3))
    p = m.zmp(q, qd, qdd)
    w = m.support_wrench(q, qd, qdd)
    n, f = w[:, :3], w[:, 3:]
    # p = n_up × N / (n_up · F) on the plane z = 0 through the origin.
    want = np.cross([0, 0, 1], n) / f[:, 2:3]
    np.testing.assert_allclose(p, want, rtol=1e-12, atol=1e-15)
    # Another plane: the one 1 cm above, tilted normal given explicitly.
    p2 = m.zmp(q, qd, qdd, origin=[0, 0, 0.01], normal=[0, 0, 2.0])
    np.testing.assert_allclose(p2[:, 2], 0.01, atol=1e-15)
    np.testing.assert_array_equal(p2, np.stack([m.zmp(q[k], qd[k], qdd[k], origin=[0, 0, 0.01], normal=[0, 0, 2.0]) for k in range(50)]))


def test_zmp_errors():
    m = rigidtree.Model.builtin("hoap3-right")
    z = np.zeros(m.dof)
    with pytest.raises(rigidtree.DynamicsError, match="no ZMP") as e:
        m.zmp(z, z, z, normal=[0, 0, -1])
    assert e.value.joint is None and e.value.sample is None
    Z = np.zeros((100, m.dof))
    with pytest.raises(rigidtree.DynamicsError, match="^sample 0: no ZMP") as e:
        m.zmp(Z, Z, Z, normal=[0, 0, -1])
    assert e.value.sample == 0
    with pytest.raises(ValueError, match=r"normal: expected shape \(3,\), got \(2,\)"):
        m.zmp(z, z, z, normal=[0, 1])
    with pytest.raises(ValueError, match="normal: must not be the zero vector"):
        m.zmp(z, z, z, normal=[0, 0, 0])
    with pytest.raises(ValueError, match="origin: contains NaN"):
        m.zmp(z, z, z, origin=[0, np.nan, 0])
    with pytest.raises(ValueError, match="normal: required"):
        m.with_gravity([0, 0, 0]).zmp(z, z, z)
    with pytest.raises(ValueError, match=r"qdd: expected shape \(23,\)"):
        m.zmp(z, z, np.zeros((2, 23)))
