"""Model construction, properties and transformations (reroot, lock, gravity, pickling)."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import rigidtree


def test_properties(model):
    assert model.dof == model.nbodies == 26
    assert len(model.joint_names) == 26 and len(set(model.joint_names)) == 26
    assert model.joint_names[0] == "WAIST_CHEST_joint"
    assert len(model.link_names) == 26
    assert model.root == "WAIST"
    assert model.frame_names[0] == "WAIST"
    assert model.frame_names[1:27] == model.link_names
    assert {"R_FOOT", "L_FOOT", "HEAD", "EYE", "R_HAND", "L_HAND"} <= set(model.frame_names[27:])
    assert model.total_mass == pytest.approx(8.8026, abs=1e-12)
    np.testing.assert_array_equal(model.gravity, [0.0, 0.0, -9.81])
    lim = model.joint_limits
    assert list(lim) == model.joint_names
    lo, hi = lim["R_LFE_R_KN_joint"]
    assert lo == pytest.approx(np.radians(5)) and hi == pytest.approx(np.radians(130))
    np.testing.assert_array_equal(model.position_limits[:, 0], [lim[j][0] for j in model.joint_names])
    assert model.position_limits.shape == (26, 2)
    np.testing.assert_array_equal(model.velocity_limits, np.full(26, 5.0))
    assert model.effort_limits[model.joint_index("WAIST_CHEST_joint")] == 4.5
    assert model.joint_index("R_LFE_R_KN_joint") == model.joint_names.index("R_LFE_R_KN_joint")
    assert "WAIST" in repr(model) and "26" in repr(model)


def test_from_urdf_accepts_str_and_path(urdf_path):
    a = rigidtree.Model.from_urdf(str(urdf_path))
    b = rigidtree.Model.from_urdf(urdf_path)
    q = np.linspace(-0.5, 0.5, 26)
    np.testing.assert_array_equal(a.rnea(q, q, q), b.rnea(q, q, q))


def test_forward_kinematics_at_zero(model):
    fk = model.forward_kinematics(np.zeros(model.dof))
    np.testing.assert_array_equal(fk["WAIST"], np.eye(4))
    np.testing.assert_allclose(fk["R_FOOT"][:3, 3], [-0.021, -0.305, 0.044], atol=1e-12)
    np.testing.assert_allclose(fk["L_FOOT"][:3, 3], [-0.021, -0.305, -0.044], atol=1e-12)
    np.testing.assert_allclose(fk["HEAD"][:3, 3], [-0.02, 0.298, 0.0], atol=1e-12)
    np.testing.assert_allclose(fk["R_FOOT"][:3, :3], [[1, 0, 0], [0, 0, 1], [0, -1, 0]], atol=1e-12)
    for pose in fk.values():
        np.testing.assert_array_equal(pose[3], [0, 0, 0, 1])
        np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
    np.testing.assert_array_equal(model.forward_kinematics(np.zeros(model.dof), frame="R_FOOT"), fk["R_FOOT"])


def test_center_of_mass(model):
    np.testing.assert_allclose(model.center_of_mass(np.zeros(model.dof)), [-0.021771, 0.012432, -0.000346], atol=1e-6)


def test_gravity_torques_relations(model, states):
    q, qd, _ = states
    z = np.zeros_like(q)
    np.testing.assert_allclose(model.gravity_torques(q), model.rnea(q, z, z), rtol=0, atol=1e-14)
    np.testing.assert_allclose(model.nonlinear_effects(q, qd), model.rnea(q, qd, z), rtol=0, atol=1e-14)
    h = model.mass_matrix(q)
    np.testing.assert_array_equal(h, np.transpose(h, (0, 2, 1)))
    assert np.all(np.linalg.eigvalsh(h) > 0)


def test_with_gravity(model, states):
    q = states[0][:10]
    z = np.zeros_like(q)
    m0 = model.with_gravity([0, 0, 0])
    np.testing.assert_array_equal(m0.gravity, [0, 0, 0])
    np.testing.assert_array_equal(m0.gravity_torques(q), np.zeros_like(q))
    m2 = model.with_gravity(np.array([0, 0, -2 * 9.81]))
    np.testing.assert_allclose(m2.gravity_torques(q), 2 * model.gravity_torques(q), rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(m0.rnea(q, z, z), np.zeros_like(q))


def test_from_urdf_gravity_and_root(urdf_path, model):
    m = rigidtree.Model.from_urdf(urdf_path, gravity=[0, -9.81, 0])
    np.testing.assert_array_equal(m.gravity, [0, -9.81, 0])
    r = rigidtree.Model.from_urdf(urdf_path, root="R_FOOT")
    assert r.root == "R_FOOT"
    q = np.linspace(-0.3, 0.3, 26)
    np.testing.assert_array_equal(r.rnea(q, q, q), model.reroot("R_FOOT").rnea(q, q, q))


def test_reroot_keeps_postures(model, states):
    r = model.reroot("R_FOOT")
    assert r.root == "R_FOOT"
    assert r.dof == model.dof
    assert sorted(r.joint_names) == sorted(model.joint_names)
    assert r.total_mass == pytest.approx(model.total_mass, rel=1e-14)
    # Same q (by joint name) = same posture: poses relative to R_FOOT agree.
    perm = [model.joint_names.index(j) for j in r.joint_names]
    for q in states[0][:5]:
        fk0 = model.forward_kinematics(q)
        fk1 = r.forward_kinematics(q[perm])
        inv_foot = np.linalg.inv(fk0["R_FOOT"])
        for name in ("WAIST", "HEAD", "L_FOOT", "R_HAND", "CHEST"):
            np.testing.assert_allclose(fk1[name], inv_foot @ fk0[name], atol=1e-12)
        com0 = inv_foot @ np.append(model.center_of_mass(q), 1.0)
        np.testing.assert_allclose(r.center_of_mass(q[perm]), com0[:3], atol=1e-12)
    # Gravity is the same physical vector, expressed in the new root frame at q = 0.
    fk = model.forward_kinematics(np.zeros(model.dof))
    np.testing.assert_allclose(r.gravity, fk["R_FOOT"][:3, :3].T @ model.gravity, atol=1e-12)
    # Rerooting back gives the original dynamics.
    back = r.reroot("WAIST")
    perm_back = [model.joint_names.index(j) for j in back.joint_names]
    q, qd, qdd = (a[0] for a in states)
    tau = model.rnea(q, qd, qdd)
    np.testing.assert_allclose(back.rnea(q[perm_back], qd[perm_back], qdd[perm_back]), tau[perm_back], rtol=1e-9, atol=1e-12)


def test_lock(model, states):
    knee = "R_LFE_R_KN_joint"
    value = 0.7
    m = model.lock({knee: value})
    assert m.dof == model.dof - 1
    assert knee not in m.joint_names
    assert m.total_mass == pytest.approx(model.total_mass, rel=1e-14)
    keep = [model.joint_names.index(j) for j in m.joint_names]
    k = model.joint_index(knee)
    q, qd, qdd = (a[:20].copy() for a in states)
    q[:, k] = value
    qd[:, k] = 0.0
    qdd[:, k] = 0.0
    np.testing.assert_allclose(m.rnea(q[:, keep], qd[:, keep], qdd[:, keep]), model.rnea(q, qd, qdd)[:, keep], rtol=1e-10, atol=1e-13)
    h_full = model.mass_matrix(q)
    np.testing.assert_allclose(m.mass_matrix(q[:, keep]), h_full[:, keep][:, :, keep], rtol=1e-10, atol=1e-15)
    # The locked link is still a frame, at the same place.
    fk0 = model.forward_kinematics(q[0])
    fk1 = m.forward_kinematics(q[0, keep])
    np.testing.assert_allclose(fk1["R_KN"], fk0["R_KN"], atol=1e-12)
    # lock accepts any mapping; from_urdf(lock=...) is the same.
    m2 = model.lock(dict([(knee, value)]))
    np.testing.assert_array_equal(m2.rnea(q[0, keep], qd[0, keep], qdd[0, keep]), m.rnea(q[0, keep], qd[0, keep], qdd[0, keep]))


def test_from_urdf_lock(urdf_path, model):
    m = rigidtree.Model.from_urdf(urdf_path, lock={"R_LFE_R_KN_joint": 0.7, "L_LFE_L_KN_joint": 0.7})
    assert m.dof == 24
    m2 = model.lock({"R_LFE_R_KN_joint": 0.7}).lock({"L_LFE_L_KN_joint": 0.7})
    q = np.linspace(-0.2, 0.2, 24)
    np.testing.assert_allclose(m.rnea(q, q, q), m2.rnea(q, q, q), rtol=1e-12, atol=1e-15)


def test_lock_everything(model):
    m = model.lock({j: 0.0 for j in model.joint_names})
    assert m.dof == 0
    assert m.rnea(np.zeros(0), np.zeros(0), np.zeros(0)).shape == (0,)
    assert m.rnea(np.zeros((4, 0)), np.zeros((4, 0)), np.zeros((4, 0))).shape == (4, 0)
    assert m.mass_matrix(np.zeros((4, 0))).shape == (4, 0, 0)
    np.testing.assert_allclose(m.center_of_mass(np.zeros(0)), model.center_of_mass(np.zeros(26)), atol=1e-15)


def test_pickle_and_copy(model, states):
    q, qd, qdd = (a[:10] for a in states)
    variants = [model, model.reroot("L_FOOT"), model.lock({"R_LFE_R_KN_joint": 0.2}).with_gravity([0, 1, 0])]
    for m in variants:
        m2 = pickle.loads(pickle.dumps(m))
        assert m2.joint_names == m.joint_names and m2.root == m.root
        n = m.dof
        np.testing.assert_array_equal(m2.rnea(q[:, :n], qd[:, :n], qdd[:, :n]), m.rnea(q[:, :n], qd[:, :n], qdd[:, :n]))
        np.testing.assert_array_equal(m2.gravity, m.gravity)
    assert copy.copy(model) is model
    assert copy.deepcopy(model) is model


def test_docstrings():
    assert rigidtree.Model.__doc__ and "batch" in rigidtree.Model.__doc__
    for name in ["from_urdf", "builtin", "reroot", "lock", "with_gravity", "inverse_dynamics", "rnea", "mass_matrix", "crba",
                 "nonlinear_effects", "gravity_torques", "forward_dynamics", "aba", "forward_kinematics", "center_of_mass",
                 "dof", "joint_names", "joint_limits", "total_mass", "root"]:
        assert getattr(rigidtree.Model, name).__doc__, name
    for f in [rigidtree.read_trajectory, rigidtree.write_trajectory, rigidtree.Trajectory, rigidtree.hoap3.model]:
        assert f.__doc__


def test_stub_covers_the_runtime_api():
    """Every public Model member exists in the native module's stub _rigidtree.pyi and vice
    versa, and every name of rigidtree.__all__ is defined in it or in __init__.py; py.typed is
    shipped. (scripts/test-all also runs mypy.stubtest, which checks the signatures.)"""
    import ast
    from pathlib import Path

    pkg = Path(rigidtree.__file__).parent
    assert (pkg / "py.typed").is_file()
    tree = ast.parse((pkg / "_rigidtree.pyi").read_text())
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    stub = {f.name for f in classes["Model"].body if isinstance(f, ast.FunctionDef) and not f.name.startswith("_")}
    runtime = {n for n in dir(rigidtree.Model) if not n.startswith("_")}
    assert stub == runtime
    init = ast.parse((pkg / "__init__.py").read_text())
    animate = ast.parse((pkg / "_animate.py").read_text())
    top = {
        n.name
        for t in (tree, init, animate)
        for n in t.body
        if isinstance(n, (ast.ClassDef, ast.FunctionDef))
    }
    assert top >= set(rigidtree.__all__) - {"hoap3", "__version__"}


def body_twists(m, q, link, eps=1e-6):
    """Columns j: the twist [w; v] of `link`'s frame (in that frame, v of its origin) per unit
    q_j, by central differences of forward kinematics."""
    cols = []
    for j in range(m.dof):
        dq = np.zeros(m.dof)
        dq[j] = eps
        tp = m.forward_kinematics(q + dq, frame=link)
        tm = m.forward_kinematics(q - dq, frame=link)
        t0 = m.forward_kinematics(q, frame=link)
        d = np.linalg.inv(t0) @ (tp - tm) / (2 * eps)
        w = np.array([d[2, 1], d[0, 2], d[1, 0]])
        cols.append(np.concatenate([w, d[:3, 3]]))
    return np.array(cols).T  # (6, dof)


@pytest.mark.parametrize("root", ["WAIST", "R_FOOT"])
def test_external_forces_are_in_link_frames(model, root):
    """tau(f_ext) - tau(0) = -J_link^T f for a force given in the link's own frame, also on the
    reversed joints of a re-rooted model (where the engine's body frame differs)."""
    m = model.reroot(root).with_gravity([0, 0, 0])
    rng = np.random.default_rng(4)
    q = rng.uniform(-0.4, 0.4, m.dof)
    z = np.zeros(m.dof)
    for link in ("R_LFE", "R_KN", "CHEST", "L_AFE"):
        b = m.link_names.index(link)
        f = np.zeros((m.nbodies, 6))
        f[b] = rng.uniform(-2, 2, 6)
        dtau = m.rnea(q, z, z, f_ext=f) - m.rnea(q, z, z)
        want = -body_twists(m, q, link).T @ f[b]
        np.testing.assert_allclose(dtau, want, rtol=0, atol=1e-7)


@pytest.mark.parametrize("name", ["hoap3", "hoap3-right", "hoap3-upper"])
def test_to_urdf_round_trip(tmp_path, name):
    m = rigidtree.Model.builtin(name)
    text = m.to_urdf("exported")
    assert text.lstrip().startswith("<?xml") and 'name="exported"' in text
    p = tmp_path / "exported.urdf"
    p.write_text(text)
    back = rigidtree.Model.from_urdf(p)
    assert sorted(back.joint_names) == sorted(m.joint_names)
    perm = [m.joint_names.index(j) for j in back.joint_names]
    q = np.random.default_rng(1).uniform(-0.5, 0.5, size=(5, m.dof))
    # Gravity may be carried by an added "world" root link: compare torques, which do not depend on it.
    np.testing.assert_allclose(back.rnea(q[:, perm], q[:, perm], q[:, perm]), m.rnea(q, q, q)[:, perm], rtol=1e-10, atol=1e-12)
