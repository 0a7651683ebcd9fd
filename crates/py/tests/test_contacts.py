"""Frame quantities and contact dynamics against Pinocchio on models/hoap3.urdf fixed at WAIST.

Two 6D contacts at the soles (R_FOOT, L_FOOT: a closed loop through both legs) and 3D contacts at
the hands. Pinocchio orders spatial vectors ``[linear; angular]`` and its 6D contact forces
``[f; n]``; rigidtree ``[angular; linear]`` and ``[n; f]``: rows are swapped before comparing.
Joints are mapped by name (``perm`` of test_pinocchio.py).
"""

from __future__ import annotations

import numpy as np
import pytest

import rigidtree
from conftest import random_states

pin = pytest.importorskip("pinocchio")

RTOL = 1e-10
SWAP = np.r_[3:6, 0:3]
REFS = {"local": "LOCAL", "world": "WORLD", "local_world_aligned": "LOCAL_WORLD_ALIGNED"}


def close(a, b, rtol=RTOL):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(1.0, float(np.abs(b).max()))
    err = float(np.abs(a - b).max())
    assert err <= rtol * scale, f"max error {err:.3e} > {rtol:.0e} × {scale:.3e}"


@pytest.fixture(scope="module")
def pm(urdf_path):
    m = pin.buildModelFromUrdf(str(urdf_path))
    m.gravity.linear = np.array([0.0, 0.0, -9.81])
    return m


@pytest.fixture(scope="module")
def perm(model, pm):
    names = list(pm.names)[1:]
    idx = {name: pm.joints[pm.getJointId(name)].idx_q for name in names}
    return np.array([idx[name] for name in model.joint_names])


def to_pin(x, perm):
    y = np.empty_like(x)
    y[perm] = x
    return y


def constraints(pm, names, kind):
    ctype = pin.ContactType.CONTACT_6D if kind == "6d" else pin.ContactType.CONTACT_3D
    cms = []
    for n in names:
        f = pm.frames[pm.getFrameId(n)]
        cms.append(pin.RigidConstraintModel(ctype, pm, f.parentJoint, f.placement, pin.LOCAL))
    return cms, [cm.createData() for cm in cms]


def pin_forces(lam, kind, k):
    lam = np.asarray(lam).reshape(k, 6 if kind == "6d" else 3)
    return lam[:, SWAP] if kind == "6d" else lam


CASES = [(["R_FOOT", "L_FOOT"], "6d"), (["R_HAND", "L_HAND"], "3d"), (["L_FOOT"], "6d")]


@pytest.mark.parametrize("names,kind", CASES)
def test_contact_dynamics_matches_constraint_dynamics(model, pm, perm, names, kind):
    pd = pm.createData()
    cms, cds = constraints(pm, names, kind)
    pin.initConstraintDynamics(pm, pd, cms, cds)
    settings = pin.ProximalSettings(1e-12, 0.0, 1)
    q, qd, tau = random_states(model, 8, 7)
    qdd_b, f_b = model.contact_dynamics(q, qd, tau, contacts=names, kind=kind)
    assert qdd_b.shape == (8, model.dof) and f_b.shape == (8, len(names), 6 if kind == "6d" else 3)
    for k in range(len(q)):
        ddq = pin.constraintDynamics(pm, pd, to_pin(q[k], perm), to_pin(qd[k], perm), to_pin(tau[k], perm), cms, cds, settings)
        want_f = pin_forces(pd.lambda_c, kind, len(names))
        qdd, f = model.contact_dynamics(q[k], qd[k], tau[k], contacts=names, kind=kind)
        # HOAP-3's H has cond ≈ 1e8 (light hands, wrists): both solvers are backward stable
        # (KKT residuals ≈ 1e-14, checked below), so forward differences reach ~1e-8 · cond-free
        # scale where a light chain carries the contact; 1e-9 there, 1e-10 elsewhere.
        rtol = 1e-9 if kind == "3d" else RTOL
        close(qdd, ddq[perm], rtol)
        close(f, want_f, rtol)
        h = model.mass_matrix(q[k])
        jac = np.vstack([model.frame_jacobian(q[k], n)[3:] if kind == "3d" else model.frame_jacobian(q[k], n) for n in names])
        residual = h @ qdd + model.nonlinear_effects(q[k], qd[k]) - tau[k] - jac.T @ f.ravel()
        assert np.abs(residual).max() < 1e-12 * (1 + np.abs(tau[k]).max() + np.abs(f).max())
        # The batch is the loop of single calls, bit for bit.
        np.testing.assert_array_equal(qdd_b[k], qdd)
        np.testing.assert_array_equal(f_b[k], f)


@pytest.mark.parametrize("names,kind", CASES)
@pytest.mark.parametrize("e", [0.0, 0.5])
def test_impulse_dynamics_matches_pinocchio(model, pm, perm, names, kind, e):
    pd = pm.createData()
    cms, cds = constraints(pm, names, kind)
    pin.initConstraintDynamics(pm, pd, cms, cds)
    settings = pin.ProximalSettings(1e-12, 0.0, 1)
    q, qd, _ = random_states(model, 5, 8)
    for k in range(len(q)):
        pin.impulseDynamics(pm, pd, to_pin(q[k], perm), to_pin(qd[k], perm), cms, cds, e, settings)
        v, imp = model.impulse_dynamics(q[k], qd[k], contacts=names, restitution=e, kind=kind)
        close(v, pd.dq_after[perm], rtol=1e-9)
        close(imp, pin_forces(pd.impulse_c, kind, len(names)))
        # Kinetic energy never grows.
        h = model.mass_matrix(q[k])
        assert v @ h @ v <= qd[k] @ h @ qd[k] * (1 + 1e-12)


@pytest.mark.parametrize("ref", list(REFS))
def test_frame_quantities_match_pinocchio(model, pm, perm, ref):
    pd = pm.createData()
    rf = getattr(pin, REFS[ref])
    q, qd, qdd = random_states(model, 4, 9)
    for k in range(len(q)):
        pq, pv, pa = to_pin(q[k], perm), to_pin(qd[k], perm), to_pin(qdd[k], perm)
        pin.forwardKinematics(pm, pd, pq, pv, pa)
        pin.computeJointJacobians(pm, pd, pq)
        pin.updateFramePlacements(pm, pd)
        for name in ["R_FOOT", "L_HAND", "HEAD"]:
            fid = pm.getFrameId(name)
            jac = pin.getFrameJacobian(pm, pd, fid, rf)[SWAP][:, perm]
            close(model.frame_jacobian(q[k], name, reference=ref), jac)
            v = pin.getFrameVelocity(pm, pd, fid, rf).vector[SWAP]
            close(model.frame_velocity(q[k], qd[k], name, reference=ref), v)
            a = pin.getFrameAcceleration(pm, pd, fid, rf).vector[SWAP]
            close(model.frame_acceleration(q[k], qd[k], qdd[k], name, reference=ref), a)
            ac = pin.getFrameClassicalAcceleration(pm, pd, fid, rf).vector[SWAP]
            close(model.frame_acceleration(q[k], qd[k], qdd[k], name, reference=ref, classical=True), ac)
    # Batches have the leading axis.
    assert model.frame_jacobian(q, "R_FOOT", reference=ref).shape == (4, 6, model.dof)
    assert model.frame_velocity(q, qd, "R_FOOT", reference=ref).shape == (4, 6)


def test_contact_inverse_dynamics_on_a_fixed_base(model):
    q, qd, tau = random_states(model, 3, 10)
    names = ["R_FOOT", "L_FOOT"]
    qdd, f = model.contact_dynamics(q, qd, tau, contacts=names)
    tau_id, f_id = model.contact_inverse_dynamics(q, qd, qdd, contacts=names)
    # Every joint is actuated: the minimum-norm forces are zero, tau is the RNEA's.
    assert f_id.shape == (3, 2, 6) and not f_id.any()
    close(tau_id, model.rnea(q, qd, qdd))
    with pytest.raises(rigidtree.DynamicsError, match=r'sample 0: contact "R_FOOT": the motion violates the contact'):
        model.contact_inverse_dynamics(q, qd, qdd + 0.1, contacts=names)


def test_contact_errors(model):
    q = np.zeros(model.dof)
    with pytest.raises(ValueError, match=r'contacts: no link or frame named "NOPE"'):
        model.contact_dynamics(q, q, q, contacts=["NOPE"])
    with pytest.raises(ValueError, match=r'kind: expected "6d" or "3d", got "2d"'):
        model.contact_dynamics(q, q, q, contacts=["R_FOOT"], kind="2d")
    with pytest.raises(rigidtree.DynamicsError, match=r'contact "R_FOOT": singular contact set \["R_FOOT", "R_FOOT"\]'):
        model.contact_dynamics(q, q, q, contacts=["R_FOOT", "R_FOOT"])
    qdd, f = model.contact_dynamics(q, q, q, contacts=["R_FOOT", "R_FOOT"], damping=1e-9)
    assert f.shape == (2, 6) and np.isfinite(f).all()
    with pytest.raises(ValueError, match=r"restitution: must be in \[0, 1\], got 2"):
        model.impulse_dynamics(q, q, contacts=["R_FOOT"], restitution=2.0)
    with pytest.raises(ValueError, match=r'reference: expected "local", "world" or "local_world_aligned", got "base"'):
        model.frame_jacobian(q, "R_FOOT", reference="base")
    with pytest.raises(ValueError, match=r"qd: expected shape"):
        model.contact_dynamics(q, q[:3], q, contacts=["R_FOOT"])
