"""Floating base against Pinocchio's ``JointModelFreeFlyer``, to 1e-10: RNEA, CRBA, ABA,
``integrate``/``difference``, frame poses, Jacobians, velocities and accelerations, and the
contact and impulse dynamics (``constraintDynamics``, ``impulseDynamics``) on the soles or feet.

Both sides load the same URDF with a free-flyer at its root link. Pinocchio orders the base
velocity ``[v; ω]`` (both in the base frame), rigidtree ``[ω; v]``: the first six entries of
every velocity, acceleration and generalized force are permuted, and the joints are mapped by
name (``idx_q``/``idx_v``). The URDFs: models/hoap3.urdf and, where the ``example-robot-data``
package is installed (scripts/test-all installs it), Solo-12, ANYmal B, TALOS (reduced) and the
Iris quadrotor (``iris_simple``: no moving joint, a single free body).
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import numpy as np
import pytest

import rigidtree

pin = pytest.importorskip("pinocchio")
# TALOS's grippers have <mimic> joints: both libraries load them as independent joints.
pytestmark = pytest.mark.filterwarnings("ignore:.*<mimic> is not supported")

RTOL = 1e-10
HOAP3 = Path(__file__).resolve().parents[3] / "models" / "hoap3.urdf"


def robots_dir() -> Path | None:
    try:
        files = importlib.metadata.files("example-robot-data") or []
    except importlib.metadata.PackageNotFoundError:
        return None
    for f in files:
        p = Path(str(f.locate()))
        if p.name == "solo12.urdf":
            return p.parents[2]
    return None


def urdfs() -> list[pytest.param]:
    out = [pytest.param(HOAP3, id="hoap3")]
    root = robots_dir()
    for rel, name in [
        ("solo_description/robots/solo12.urdf", "solo12"),
        ("anymal_b_simple_description/robots/anymal.urdf", "anymal"),
        ("talos_data/robots/talos_reduced.urdf", "talos"),
        ("iris_description/robots/iris_simple.urdf", "iris"),
    ]:
        marks = () if root is not None else (pytest.mark.skip(reason="example-robot-data is not installed"),)
        out.append(pytest.param(None if root is None else root / rel, id=name, marks=marks))
    return out


def close(a, b, rtol=RTOL):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(1.0, float(np.abs(b).max()))
    err = float(np.abs(a - b).max())
    assert err <= rtol * scale, f"max error {err:.3e} > {rtol:.0e} × {scale:.3e}"


class Pair:
    """A rigidtree model and the Pinocchio model of one URDF, with the coordinate maps."""

    def __init__(self, path: Path):
        self.path = path
        self.rt = rigidtree.Model.from_urdf(path, floating_base=True)
        self.pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        self.pm.gravity.linear = np.array([0.0, 0.0, -9.81])
        self.pd = self.pm.createData()
        rt, pm = self.rt, self.pm
        assert (rt.nq, rt.nv) == (pm.nq, pm.nv)
        names = list(pm.names)[2:]  # universe, root_joint
        assert sorted(names) == sorted(rt.joint_names)
        # pq[k]: Pinocchio's index of rigidtree's configuration coordinate k; pv likewise for v.
        self.pq = np.array(list(range(7)) + [pm.joints[pm.getJointId(n)].idx_q for n in rt.joint_names])
        self.pv = np.array([3, 4, 5, 0, 1, 2] + [pm.joints[pm.getJointId(n)].idx_v for n in rt.joint_names])

    def q_to_pin(self, q):
        y = np.empty_like(q)
        y[self.pq] = q
        return y

    def v_to_pin(self, v):
        y = np.empty_like(v)
        y[self.pv] = v
        return y

    def v_from_pin(self, y):
        return np.asarray(y)[self.pv]

    def states(self, n, seed):
        rng = np.random.default_rng(seed)
        qs = []
        for _ in range(n):
            q = pin.randomConfiguration(self.pm, -np.ones(self.pm.nq), np.ones(self.pm.nq))
            # Joints within their limits (Pinocchio's bounds), base in [-1, 1]³, random attitude.
            qs.append(q[self.pq])
        v = rng.uniform(-2.0, 2.0, size=(n, self.rt.nv))
        a = rng.uniform(-2.0, 2.0, size=(n, self.rt.nv))
        return np.array(qs), v, a


@pytest.fixture(scope="module", params=urdfs())
def pair(request):
    np.random.seed(1)  # pin.randomConfiguration draws from numpy's global generator
    return Pair(request.param)


def test_dimensions_and_mass(pair):
    rt, pm = pair.rt, pair.pm
    assert rt.is_floating
    assert rt.configuration_names[:7] == [f"root_joint:{c}" for c in ("x", "y", "z", "qx", "qy", "qz", "qw")]
    pd = pm.createData()
    pin.crba(pm, pd, pin.neutral(pm))
    assert rt.total_mass == pytest.approx(pd.M[0, 0], rel=1e-12)
    np.testing.assert_array_equal(rt.neutral(), pin.neutral(pm)[pair.pq])


def test_rnea_crba_aba(pair):
    rt, pm, pd = pair.rt, pair.pm, pair.pd
    q, v, a = pair.states(10, 3)
    tau_batch = rt.rnea(q, v, a)
    for k in range(len(q)):
        pq, pv, pa = pair.q_to_pin(q[k]), pair.v_to_pin(v[k]), pair.v_to_pin(a[k])
        tau = pair.v_from_pin(pin.rnea(pm, pd, pq, pv, pa))
        close(rt.rnea(q[k], v[k], a[k]), tau)
        close(tau_batch[k], tau)
        h = pin.crba(pm, pd, pq).copy()
        h = np.triu(h) + np.triu(h, 1).T
        close(rt.mass_matrix(q[k]), h[np.ix_(pair.pv, pair.pv)])
        ptau = pair.v_to_pin(tau)
        want = pair.v_from_pin(pin.aba(pm, pd, pq, pv, ptau))
        close(rt.aba(q[k], v[k], tau), want)
        close(rt.forward_dynamics(q[k], v[k], tau, method="crba"), want)
        close(want, a[k], rtol=1e-7)


def test_integrate_and_difference(pair):
    rt, pm = pair.rt, pair.pm
    q, v, _ = pair.states(10, 4)
    q1 = rt.integrate(q, v, 0.3)
    for k in range(len(q)):
        want = pin.integrate(pm, pair.q_to_pin(q[k]), 0.3 * pair.v_to_pin(v[k]))[pair.pq]
        if np.dot(want[3:7], q1[k][3:7]) < 0:
            want[3:7] *= -1
        close(q1[k], want, rtol=1e-12)
        d = rt.difference(q[k], q1[k])
        close(d, pair.v_from_pin(pin.difference(pm, pair.q_to_pin(q[k]), pair.q_to_pin(q1[k]))), rtol=1e-12)
        close(d, 0.3 * v[k], rtol=1e-12)


def test_frames_with_the_base(pair):
    """Forward kinematics: every link's world pose as Pinocchio's ``oMf``."""
    rt, pm, pd = pair.rt, pair.pm, pair.pd
    q, _, _ = pair.states(3, 5)
    for k in range(len(q)):
        pin.framesForwardKinematics(pm, pd, pair.q_to_pin(q[k]))
        poses = rt.forward_kinematics(q[k])
        for name in rt.link_names[:10]:
            close(poses[name], pd.oMf[pm.getFrameId(name)].homogeneous, rtol=1e-12)


def test_bad_quaternion_is_a_value_error(pair):
    rt = pair.rt
    q = rt.neutral()
    q[6] = 2.0
    with pytest.raises(ValueError, match="norm 2"):
        rt.rnea(q, np.zeros(rt.nv), np.zeros(rt.nv))
    with pytest.raises(ValueError, match=r"q\[1\]"):
        rt.mass_matrix(np.stack([rt.neutral(), q]))


# Contact frames per robot (by the Path's name): 6D soles of the humanoids, 3D feet of the
# quadrupeds; the free-flying quadrotor has none.
CONTACTS = {
    "hoap3.urdf": [(["R_FOOT", "L_FOOT"], "6d"), (["R_FOOT", "L_FOOT"], "3d")],
    "solo12.urdf": [(["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"], "3d")],
    "anymal.urdf": [(["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"], "3d")],
    "talos_reduced.urdf": [(["left_sole_link", "right_sole_link"], "6d")],
}
SWAP = np.r_[3:6, 0:3]  # Pinocchio's [linear; angular] rows to rigidtree's [angular; linear]
REFS = {"local": "LOCAL", "world": "WORLD", "local_world_aligned": "LOCAL_WORLD_ALIGNED"}


def contact_frames(pair):
    for names, _ in CONTACTS.get(pair.path.name, []):
        yield from names


def test_frame_jacobians_and_accelerations_with_the_base(pair):
    """Frame Jacobians, velocities and (spatial and classical) accelerations in the three
    reference frames, as Pinocchio's ``getFrame*`` after ``forwardKinematics``."""
    rt, pm, pd = pair.rt, pair.pm, pair.pd
    names = list(dict.fromkeys(contact_frames(pair))) or [(rt.link_names or [rt.root])[-1]]
    q, v, a = pair.states(3, 6)
    for k in range(len(q)):
        pq, pv, pa = pair.q_to_pin(q[k]), pair.v_to_pin(v[k]), pair.v_to_pin(a[k])
        pin.forwardKinematics(pm, pd, pq, pv, pa)
        pin.computeJointJacobians(pm, pd, pq)
        pin.updateFramePlacements(pm, pd)
        for name in names:
            fid = pm.getFrameId(name)
            for ref, pref in REFS.items():
                rf = getattr(pin, pref)
                jac = pin.getFrameJacobian(pm, pd, fid, rf)[SWAP][:, pair.pv]
                close(rt.frame_jacobian(q[k], name, reference=ref), jac)
                close(rt.frame_velocity(q[k], v[k], name, reference=ref), pin.getFrameVelocity(pm, pd, fid, rf).vector[SWAP])
                close(
                    rt.frame_acceleration(q[k], v[k], a[k], name, reference=ref),
                    pin.getFrameAcceleration(pm, pd, fid, rf).vector[SWAP],
                )
                close(
                    rt.frame_acceleration(q[k], v[k], a[k], name, reference=ref, classical=True),
                    pin.getFrameClassicalAcceleration(pm, pd, fid, rf).vector[SWAP],
                )


def pin_constraints(pm, names, kind):
    ctype = pin.ContactType.CONTACT_6D if kind == "6d" else pin.ContactType.CONTACT_3D
    cms = []
    for n in names:
        f = pm.frames[pm.getFrameId(n)]
        cms.append(pin.RigidConstraintModel(ctype, pm, f.parentJoint, f.placement, pin.LOCAL))
    return cms, [cm.createData() for cm in cms]


def pin_forces(lam, kind, count):
    lam = np.asarray(lam).reshape(count, 6 if kind == "6d" else 3)
    return lam[:, SWAP] if kind == "6d" else lam


def test_contact_and_impulse_dynamics_with_the_base(pair):
    """``contact_dynamics`` as ``constraintDynamics`` (proximal settings: one iteration, mu = 0,
    i.e. the exact KKT solution) and ``impulse_dynamics`` as ``impulseDynamics``, with the
    robots standing on their soles (6D) or feet (3D); zero base torque."""
    rt, pm = pair.rt, pair.pm
    cases = CONTACTS.get(pair.path.name, [])
    if not cases:
        pytest.skip("no contact frames for this robot")
    settings = pin.ProximalSettings(1e-12, 0.0, 1)
    q, v, _ = pair.states(4, 7)
    rng = np.random.default_rng(8)
    for names, kind in cases:
        pd = pm.createData()
        cms, cds = pin_constraints(pm, names, kind)
        pin.initConstraintDynamics(pm, pd, cms, cds)
        tau = rng.uniform(-3.0, 3.0, size=(len(q), rt.nv))
        tau[:, :6] = 0.0
        qdd_b, f_b = rt.contact_dynamics(q, v, tau, contacts=names, kind=kind)
        for k in range(len(q)):
            pq, pv = pair.q_to_pin(q[k]), pair.v_to_pin(v[k])
            ddq = pin.constraintDynamics(pm, pd, pq, pv, pair.v_to_pin(tau[k]), cms, cds, settings)
            qdd, f = rt.contact_dynamics(q[k], v[k], tau[k], contacts=names, kind=kind)
            close(qdd, pair.v_from_pin(ddq))
            close(f, pin_forces(pd.lambda_c, kind, len(names)))
            np.testing.assert_array_equal(qdd_b[k], qdd)
            np.testing.assert_array_equal(f_b[k], f)
            for e in (0.0, 0.5):
                pin.impulseDynamics(pm, pd, pq, pv, cms, cds, e, settings)
                v_plus, imp = rt.impulse_dynamics(q[k], v[k], contacts=names, restitution=e, kind=kind)
                close(v_plus, pair.v_from_pin(pd.dq_after))
                close(imp, pin_forces(pd.impulse_c, kind, len(names)))


def test_centroidal_dynamics_with_the_base(pair):
    """``centroidal_momentum_matrix``, ``centroidal_momentum`` and ``centroidal_momentum_rate`` as
    Pinocchio's ``ccrba``, ``computeCentroidalMomentum`` and
    ``computeCentroidalMomentumTimeVariation`` on the free-flyer (every link's mass is in the
    tree on both sides, so the centres of mass agree); and the identity a free robot obeys:
    with no base actuation and no contact, ḣ_G is gravity alone."""
    rt, pm, pd = pair.rt, pair.pm, pair.pd
    q, v, a = pair.states(4, 9)
    for k in range(len(q)):
        pq, pv, pa = pair.q_to_pin(q[k]), pair.v_to_pin(v[k]), pair.v_to_pin(a[k])
        ag = pin.ccrba(pm, pd, pq, pv).copy()
        close(rt.centroidal_momentum_matrix(q[k]), ag[SWAP][:, pair.pv])
        pin.computeCentroidalMomentum(pm, pd, pq, pv)
        close(rt.centroidal_momentum(q[k], v[k]), pd.hg.vector[SWAP])
        pin.computeCentroidalMomentumTimeVariation(pm, pd, pq, pv, pa)
        close(rt.centroidal_momentum_rate(q[k], v[k], a[k]), pd.dhg.vector[SWAP])
        tau = np.zeros(rt.nv)
        tau[6:] = np.random.default_rng(k).uniform(-2.0, 2.0, rt.nv - 6)
        free = rt.aba(q[k], v[k], tau)
        weight = np.r_[0.0, 0.0, 0.0, rt.total_mass * np.asarray(rt.gravity)]
        close(rt.centroidal_momentum_rate(q[k], v[k], free), weight)
