"""Agreement with Pinocchio on models/hoap3.urdf (fixed at WAIST), joints mapped by name.

Pinocchio orders joints depth-first (``model.names[1:]``) and places each joint's coordinate at
``idx_q``; the same gravity (0, 0, -9.81) in the root frame is used on both sides. Pinocchio puts
the root link's mass on the fixed world, so total masses differ; only dynamics are compared.
"""

from __future__ import annotations

import numpy as np
import pytest

import rigidtree
from conftest import random_states

pin = pytest.importorskip("pinocchio")

RTOL = 1e-10


def close(a, b, rtol=RTOL):
    """|a - b| <= rtol * max(1, max|b|) elementwise-max."""
    a, b = np.asarray(a), np.asarray(b)
    scale = max(1.0, float(np.abs(b).max()))
    err = float(np.abs(a - b).max())
    assert err <= rtol * scale, f"max error {err:.3e} > {rtol:.0e} × {scale:.3e}"


@pytest.fixture(scope="module")
def pinocchio_model(urdf_path):
    pm = pin.buildModelFromUrdf(str(urdf_path))
    pm.gravity.linear = np.array([0.0, 0.0, -9.81])
    return pm


@pytest.fixture(scope="module")
def perm(model, pinocchio_model):
    """perm[k] = Pinocchio q index of rigidtree joint k."""
    pm = pinocchio_model
    assert pm.nq == pm.nv == model.dof
    names = list(pm.names)[1:]
    assert sorted(names) == sorted(model.joint_names)
    idx = {name: pm.joints[pm.getJointId(name)].idx_q for name in names}
    return np.array([idx[name] for name in model.joint_names])


def to_pin(x, perm):
    y = np.empty_like(x)
    y[perm] = x
    return y


def from_pin(y, perm):
    return y[perm]


def test_model_matches(model, pinocchio_model):
    assert model.dof == 26
    assert model.root == "WAIST"
    np.testing.assert_array_equal(model.gravity, pinocchio_model.gravity.linear)
    # Pinocchio keeps the root link's 0.417 kg on the world; rigidtree counts it.
    assert model.total_mass == pytest.approx(8.8026, abs=1e-9)


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_rnea(model, pinocchio_model, perm, seed):
    pm = pinocchio_model
    pd = pm.createData()
    q, qd, qdd = random_states(model, 20, seed)
    for k in range(len(q)):
        want = from_pin(pin.rnea(pm, pd, to_pin(q[k], perm), to_pin(qd[k], perm), to_pin(qdd[k], perm)), perm)
        close(model.rnea(q[k], qd[k], qdd[k]), want)
    batch = model.rnea(q, qd, qdd)
    for k in range(len(q)):
        want = from_pin(pin.rnea(pm, pd, to_pin(q[k], perm), to_pin(qd[k], perm), to_pin(qdd[k], perm)), perm)
        close(batch[k], want)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_gravity_and_nonlinear_effects(model, pinocchio_model, perm, seed):
    pm = pinocchio_model
    pd = pm.createData()
    q, qd, _ = random_states(model, 10, seed)
    for k in range(len(q)):
        pq, pqd = to_pin(q[k], perm), to_pin(qd[k], perm)
        close(model.gravity_torques(q[k]), from_pin(pin.computeGeneralizedGravity(pm, pd, pq), perm))
        close(model.nonlinear_effects(q[k], qd[k]), from_pin(pin.nonLinearEffects(pm, pd, pq, pqd), perm))


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_crba(model, pinocchio_model, perm, seed):
    pm = pinocchio_model
    pd = pm.createData()
    (q, _, _) = random_states(model, 20, seed)
    batch = model.crba(q)
    for k in range(len(q)):
        h = pin.crba(pm, pd, to_pin(q[k], perm)).copy()
        h = np.triu(h) + np.triu(h, 1).T  # Pinocchio fills the upper triangle
        want = h[np.ix_(perm, perm)]
        close(model.mass_matrix(q[k]), want)
        close(batch[k], want)


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("method", ["aba", "crba"])
def test_forward_dynamics(model, pinocchio_model, perm, seed, method):
    pm = pinocchio_model
    pd = pm.createData()
    q, qd, qdd = random_states(model, 20, seed)
    tau = model.rnea(q, qd, qdd)
    got_batch = model.forward_dynamics(q, qd, tau, method=method)
    for k in range(len(q)):
        want = from_pin(pin.aba(pm, pd, to_pin(q[k], perm), to_pin(qd[k], perm), to_pin(tau[k], perm)), perm)
        got = model.forward_dynamics(q[k], qd[k], tau[k], method=method)
        # cond(H) ~ 1e8 (the 1e-9 kg·m² wrist placeholders): compare against the accelerations
        # that generated tau, at the same relative tolerance.
        close(got, want)
        close(got_batch[k], want)
        close(got, qdd[k], rtol=1e-6)


def test_aba_with_random_torques(model, pinocchio_model, perm):
    pm = pinocchio_model
    pd = pm.createData()
    rng = np.random.default_rng(7)
    q, qd, _ = random_states(model, 20, 7)
    tau = rng.uniform(-0.5, 0.5, size=q.shape)
    got = model.aba(q, qd, tau)
    for k in range(len(q)):
        want = from_pin(pin.aba(pm, pd, to_pin(q[k], perm), to_pin(qd[k], perm), to_pin(tau[k], perm)), perm)
        close(got[k], want)


@pytest.mark.parametrize("seed", [1, 2])
def test_rnea_with_external_forces(model, pinocchio_model, perm, seed):
    """f_ext per body in its own link frame == Pinocchio's fext in the joint frames (URDF)."""
    pm = pinocchio_model
    pd = pm.createData()
    rng = np.random.default_rng(seed)
    q, qd, qdd = random_states(model, 5, seed)
    f = rng.uniform(-3, 3, size=(len(q), model.nbodies, 6))
    got = model.rnea(q, qd, qdd, f_ext=f)
    for k in range(len(q)):
        fext = pin.StdVec_Force()
        fext.append(pin.Force.Zero())
        for name in list(pm.names)[1:]:
            b = model.joint_names.index(name)  # body index = joint index
            # Pinocchio's Force is [linear; angular]; rigidtree's rows are [angular; linear].
            fext.append(pin.Force(f[k, b, 3:], f[k, b, :3]))
        want = from_pin(pin.rnea(pm, pd, to_pin(q[k], perm), to_pin(qd[k], perm), to_pin(qdd[k], perm), fext), perm)
        close(got[k], want)
        close(model.rnea(q[k], qd[k], qdd[k], f_ext=f[k]), want)
    # Forward dynamics with the same forces inverts it (to cond(H) ~ 1e8 times rounding).
    close(model.aba(q, qd, got, f_ext=f), qdd, rtol=1e-6)
    close(model.forward_dynamics(q, qd, got, method="crba", f_ext=f), qdd, rtol=1e-6)


def test_forward_kinematics_frames(model, pinocchio_model, perm):
    pm = pinocchio_model
    pd = pm.createData()
    q, _, _ = random_states(model, 5, 11)
    fk_batch = model.forward_kinematics(q)
    names = [f.name for f in pm.frames if f.name in fk_batch]
    assert {"R_FOOT", "L_FOOT", "HEAD", "R_HAND", "L_HAND"} <= set(names)
    for k in range(len(q)):
        pin.framesForwardKinematics(pm, pd, to_pin(q[k], perm))
        fk = model.forward_kinematics(q[k])
        for name in names:
            m = pd.oMf[pm.getFrameId(name)].homogeneous
            close(fk[name], m)
            close(fk_batch[name][k], m)


@pytest.mark.parametrize("name", ["hoap3", "hoap3-upper", "hoap3-right", "hoap3-left"])
def test_builtin_models_agree_through_urdf_export(name):
    """The built-in (re-rooted, locked) models, exported with Model.to_urdf and loaded by
    Pinocchio with its default gravity (0, 0, -9.81): RNEA, CRBA and ABA agree."""
    m = rigidtree.Model.builtin(name)
    pm = pin.buildModelFromXML(m.to_urdf(name))
    np.testing.assert_array_equal(pm.gravity.linear, [0.0, 0.0, -9.81])
    pd = pm.createData()
    names = list(pm.names)[1:]
    assert sorted(names) == sorted(m.joint_names)
    idx = {n: pm.joints[pm.getJointId(n)].idx_q for n in names}
    perm = np.array([idx[j] for j in m.joint_names])
    rng = np.random.default_rng(sum(map(ord, name)))
    lim = m.position_limits
    q = rng.uniform(lim[:, 0], lim[:, 1], size=(10, m.dof))
    qd, qdd = rng.uniform(-2, 2, size=(2, 10, m.dof))
    tau = m.rnea(q, qd, qdd)
    h = m.crba(q)
    qdd_back = m.aba(q, qd, tau)
    for k in range(len(q)):
        pq, pqd, pqdd = to_pin(q[k], perm), to_pin(qd[k], perm), to_pin(qdd[k], perm)
        close(tau[k], from_pin(pin.rnea(pm, pd, pq, pqd, pqdd), perm))
        hp = pin.crba(pm, pd, pq).copy()
        hp = np.triu(hp) + np.triu(hp, 1).T
        close(h[k], hp[np.ix_(perm, perm)])
        close(qdd_back[k], from_pin(pin.aba(pm, pd, pq, pqd, to_pin(tau[k], perm)), perm))
