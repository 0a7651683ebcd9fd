"""Model.rnea_derivatives, aba_derivatives and linearize: against Pinocchio's
computeRNEADerivatives / computeABADerivatives on models/hoap3.urdf, the built-in models
(exported by ``to_urdf``) and other real URDFs of the repository; shapes, ``out=``, batch =
single calls; and the LQR example of crates/py/README.md (run as written: the closed loop is
stable and a perturbation decays).

Pinocchio orders joints depth-first and represents a continuous (unbounded) joint by
``(cos θ, sin θ)`` in q (nq = 2, nv = 1); its derivatives are in the tangent space (θ), as
rigidtree's. Pinocchio fills only the upper triangle of M and Minv.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import rigidtree
from conftest import REPO, random_states

pin = pytest.importorskip("pinocchio")
# TALOS's grippers have <mimic> joints (test_floating.Pair): loaded as independent joints.
pytestmark = pytest.mark.filterwarnings("ignore:.*<mimic> is not supported")

RTOL = 1e-10

#: Real URDFs of the repository besides models/hoap3.urdf: exporter outputs of the corpus
#: (the upstream HOAP-3 description has a massless wrist, a singular M, and Pinocchio's URDF
#: parser refuses xacro_output.urdf's limits without velocity).
OTHER_URDFS = [
    REPO / "crates/spatial/tests/urdf_corpus/onshape_to_robot.urdf",
    REPO / "crates/spatial/tests/urdf_corpus/solidworks_exporter.urdf",
    REPO / "crates/spatial/tests/urdf_corpus/urdfdom_materials.urdf",
]


def close(a, b, rtol=RTOL, what=""):
    """|a - b| <= rtol * max(1, max|b|) elementwise-max."""
    a, b = np.asarray(a), np.asarray(b)
    scale = max(1.0, float(np.abs(b).max()))
    err = float(np.abs(a - b).max())
    assert err <= rtol * scale, f"{what}: max error {err:.3e} > {rtol:.0e} × {scale:.3e}"


def sym_upper(m):
    m = np.array(m)
    return np.triu(m) + np.triu(m, 1).T


class Pin:
    """A Pinocchio model of the same URDF, with rigidtree's joint order mapped by name."""

    def __init__(self, model: rigidtree.Model, urdf: str):
        # Pinocchio's default gravity (0, 0, -9.81) in the root frame, as rigidtree's URDF
        # import and export (checked by the RNEA agreement in the test).
        pm = pin.buildModelFromXML(urdf)
        self.pm, self.pd = pm, pm.createData()
        names = list(pm.names)[1:]
        assert sorted(names) == sorted(model.joint_names)
        assert pm.nv == model.dof
        joints = [pm.joints[pm.getJointId(n)] for n in model.joint_names]
        self.iv = np.array([j.idx_v for j in joints])
        self.iq = np.array([j.idx_q for j in joints])
        self.nq = np.array([j.nq for j in joints])

    def q(self, q):
        out = np.zeros(self.pm.nq)
        for k, (i, nq) in enumerate(zip(self.iq, self.nq)):
            if nq == 2:
                out[i], out[i + 1] = np.cos(q[k]), np.sin(q[k])
            else:
                out[i] = q[k]
        return out

    def v(self, x):
        out = np.zeros(self.pm.nv)
        out[self.iv] = x
        return out

    def mat(self, m):
        return np.array(m)[np.ix_(self.iv, self.iv)]

    def rnea(self, q, qd, qdd):
        return np.array(pin.rnea(self.pm, self.pd, self.q(q), self.v(qd), self.v(qdd)))[self.iv]

    def rnea_derivatives(self, q, qd, qdd):
        r = pin.computeRNEADerivatives(self.pm, self.pd, self.q(q), self.v(qd), self.v(qdd))
        if r is None:
            r = (self.pd.dtau_dq, self.pd.dtau_dv, self.pd.M)
        return self.mat(r[0]), self.mat(r[1]), self.mat(sym_upper(r[2]))

    def aba_derivatives(self, q, qd, tau):
        r = pin.computeABADerivatives(self.pm, self.pd, self.q(q), self.v(qd), self.v(tau))
        if r is None:
            r = (self.pd.ddq_dq, self.pd.ddq_dv, self.pd.Minv)
        return self.mat(r[0]), self.mat(r[1]), self.mat(sym_upper(r[2]))


def cases():
    out = [("models/hoap3.urdf", str(REPO / "models/hoap3.urdf"))]
    for name in rigidtree.Model.builtin_names():
        # hoap3-floating: test_floating_base_against_pinocchio (a free-flyer on both sides).
        if not rigidtree.Model.builtin(name).is_floating:
            out.append((f"builtin {name}", name))
    for path in OTHER_URDFS:
        out.append((str(path.relative_to(REPO)), str(path)))
    return out


def load(spec):
    if spec in rigidtree.Model.builtin_names():
        model = rigidtree.Model.builtin(spec)
        return model, model.to_urdf()
    model = rigidtree.Model.from_urdf(spec)
    return model, Path(spec).read_text()


def states(model, count, seed):
    rng = np.random.default_rng(seed)
    q, qd, qdd = random_states(model, count, seed)
    return q, qd, qdd, rng


@pytest.mark.parametrize("name,spec", cases(), ids=[c[0] for c in cases()])
def test_against_pinocchio(name, spec):
    model, urdf = load(spec)
    if model.dof == 0:
        pytest.skip("no joints")
    p = Pin(model, urdf)
    q, qd, qdd, _ = states(model, 4, 11)
    tau = model.rnea(q, qd, qdd)
    batch_r = model.rnea_derivatives(q, qd, qdd)
    batch_a = model.aba_derivatives(q, qd, tau)
    for k in range(len(q)):
        close(tau[k], p.rnea(q[k], qd[k], qdd[k]), what=f"{name} rnea")
        got = model.rnea_derivatives(q[k], qd[k], qdd[k])
        want = p.rnea_derivatives(q[k], qd[k], qdd[k])
        for what, a, b, c in zip(("dtau_dq", "dtau_dqd", "M"), got, want, batch_r):
            close(a, b, what=f"{name} {what}")
            np.testing.assert_array_equal(c[k], a)
        got = model.aba_derivatives(q[k], qd[k], tau[k])
        want = p.aba_derivatives(q[k], qd[k], tau[k])
        # The forward-dynamics derivatives scale with M⁻¹ (cond(M) ~ 1e8 on HOAP-3 with its
        # 1e-9 kg·m² placeholders): compare relative to the size of each result.
        for what, a, b, c in zip(("dqdd_dq", "dqdd_dqd", "Minv"), got, want, batch_a):
            close(a, b, what=f"{name} {what}")
            np.testing.assert_array_equal(c[k], a)


def test_the_other_urdfs_are_real_and_loaded():
    loaded = 0
    for path in OTHER_URDFS:
        model, urdf = load(str(path))
        if model.dof > 0:
            Pin(model, urdf)
            loaded += 1
    assert loaded >= 3


def test_shapes_and_out(model):
    n = model.dof
    q, qd, qdd, _ = states(model, 5, 3)
    a, b, m = model.rnea_derivatives(q[0], qd[0], qdd[0])
    assert a.shape == b.shape == m.shape == (n, n)
    a, b, m = model.rnea_derivatives(q, qd, qdd)
    assert a.shape == b.shape == m.shape == (5, n, n)
    close(m, model.mass_matrix(q), rtol=1e-11, what="M = mass_matrix")
    out = np.empty((5, 3, n, n))
    r = model.aba_derivatives(q, qd, qdd, out=out)
    assert all(np.shares_memory(x, out) for x in r)
    np.testing.assert_array_equal(out[:, 2], r[2])
    one = np.empty((3, n, n))
    r1 = model.aba_derivatives(q[1], qd[1], qdd[1], out=one)
    np.testing.assert_array_equal(one[0], out[1, 0])
    assert np.shares_memory(r1[0], one)
    with pytest.raises(ValueError, match=r"out: expected shape \(3, 26, 26\)"):
        model.rnea_derivatives(q[0], qd[0], qdd[0], out=np.empty((n, n)))
    with pytest.raises(ValueError, match="qd: expected shape"):
        model.rnea_derivatives(q, qd[:2], qdd)
    with pytest.raises(ValueError, match="NaN"):
        model.aba_derivatives(q[0] * np.nan, qd[0], qdd[0])


def test_linearize_is_the_semi_implicit_euler_step(model):
    """A, B against central differences of the step x⁺ = f(x, u) itself."""
    n, dt = model.dof, 0.01
    q, qd, qdd, _ = states(model, 1, 5)
    q, qd = q[0], qd[0]
    tau = model.rnea(q, qd, qdd[0])

    def step(x, u):
        v = x[n:] + dt * model.forward_dynamics(x[:n], x[n:], u)
        return np.r_[x[:n] + dt * v, v]

    A, B = model.linearize(q, qd, tau, dt)
    assert A.shape == (2 * n, 2 * n) and B.shape == (2 * n, n)
    x = np.r_[q, qd]
    h = 1e-6
    num_a = np.column_stack([(step(x + h * e, tau) - step(x - h * e, tau)) / (2 * h) for e in np.eye(2 * n)])
    close(A, num_a, rtol=1e-6, what="A")
    # B = dt·[dt; 1] ⊗ M⁻¹ exactly.
    minv = model.aba_derivatives(q, qd, tau)[2]
    close(B, np.vstack([dt * dt * minv, dt * minv]), rtol=1e-14, what="B")
    with pytest.raises(ValueError, match="dt"):
        model.linearize(q, qd, tau, 0.0)
    with pytest.raises(ValueError, match="one state"):
        model.linearize(np.zeros((2, n)), np.zeros((2, n)), np.zeros((2, n)), dt)


def readme_lqr_example() -> str:
    text = (REPO / "crates/py/README.md").read_text()
    section = text.split("## Derivatives and LQR", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_readme_lqr_example_stabilises_the_upper_body():
    pytest.importorskip("scipy")
    env: dict = {}
    exec(compile(readme_lqr_example(), "README.md (Derivatives and LQR)", "exec"), env)
    assert env["rho"] < 1.0, env["rho"]
    # The perturbation of 0.05 rad has decayed by more than 100× after 10 s.
    assert env["error"] < 5e-4, env["error"]
    assert np.abs(env["qd"]).max() < 1e-2


# ---------------------------------------------------------------------------------------------
# Floating base: the free-flyer of test_floating.Pair (models/hoap3.urdf and example-robot-data's
# Solo-12, ANYmal B, TALOS, Iris). Pinocchio's free-flyer velocity is [v; ω], rigidtree's
# [ω; v]: rows and columns of every derivative are permuted by Pair.pv. Both take the derivative
# with respect to q in the tangent space, q ⊕ δ = q · exp(δ) (the base moved in its own frame).
from test_floating import Pair, urdfs  # noqa: E402


@pytest.fixture(scope="module", params=urdfs())
def floating(request):
    np.random.seed(2)  # pin.randomConfiguration draws from numpy's global generator
    return Pair(request.param)


def test_floating_base_against_pinocchio(floating):
    p = floating
    rt, pm, pd = p.rt, p.pm, p.pd
    q, v, a = p.states(4, 12)
    tau = rt.rnea(q, v, a)
    batch_r = rt.rnea_derivatives(q, v, a)
    batch_a = rt.aba_derivatives(q, v, tau)
    perm = np.ix_(p.pv, p.pv)
    for k in range(len(q)):
        pq, pv, pa = p.q_to_pin(q[k]), p.v_to_pin(v[k]), p.v_to_pin(a[k])
        pin.computeRNEADerivatives(pm, pd, pq, pv, pa)
        want = (pd.dtau_dq.copy()[perm], pd.dtau_dv.copy()[perm], sym_upper(pd.M)[perm])
        got = rt.rnea_derivatives(q[k], v[k], a[k])
        assert got[0].shape == (rt.nv, rt.nv)
        for what, x, y, c in zip(("dtau_dq", "dtau_dqd", "M"), got, want, batch_r):
            close(x, y, what=f"floating {what}")
            np.testing.assert_array_equal(c[k], x)
        pin.computeABADerivatives(pm, pd, pq, pv, p.v_to_pin(tau[k]))
        want = (pd.ddq_dq.copy()[perm], pd.ddq_dv.copy()[perm], sym_upper(pd.Minv)[perm])
        got = rt.aba_derivatives(q[k], v[k], tau[k])
        for what, x, y, c in zip(("dqdd_dq", "dqdd_dqd", "Minv"), got, want, batch_a):
            close(x, y, what=f"floating {what}")
            np.testing.assert_array_equal(c[k], x)


def test_floating_base_derivatives_match_differences_through_integrate():
    rt = rigidtree.Model.builtin("hoap3-floating")
    pair_states = np.random.default_rng(4)
    q = rt.integrate(rt.neutral(), pair_states.uniform(-0.5, 0.5, rt.nv))
    v, a = pair_states.uniform(-1, 1, rt.nv), pair_states.uniform(-1, 1, rt.nv)
    dq, dqd, _ = rt.rnea_derivatives(q, v, a)
    h = 1e-5
    eye = np.eye(rt.nv)
    num_q = np.column_stack([
        (rt.rnea(rt.integrate(q, h * e), v, a) - rt.rnea(rt.integrate(q, -h * e), v, a)) / (2 * h)
        for e in eye])
    num_v = np.column_stack([(rt.rnea(q, v + h * e, a) - rt.rnea(q, v - h * e, a)) / (2 * h) for e in eye])
    close(dq, num_q, rtol=1e-7, what="dtau_dq")
    close(dqd, num_v, rtol=1e-7, what="dtau_dqd")


def test_floating_linearize_is_the_step_on_the_tangent_space():
    """A, B against central differences of x⁺ = f(x, u) with x = (δq, qd), q = q0 ⊕ δq."""
    rt = rigidtree.Model.builtin("hoap3-floating")
    n, dt = rt.nv, 0.01
    rng = np.random.default_rng(6)
    q0 = rt.integrate(rt.neutral(), rng.uniform(-0.5, 0.5, n))
    v0, a0 = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    # A fast base, so that the SE(3) Jacobians of the step differ from the identity.
    v0[:6] *= 5
    tau0 = rt.rnea(q0, v0, a0)
    v_next = v0 + dt * rt.aba(q0, v0, tau0)
    q_next = rt.integrate(q0, v_next, dt)

    def step(x, u):
        q = rt.integrate(q0, x[:n])
        v = x[n:] + dt * rt.aba(q, x[n:], u)
        return np.r_[rt.difference(q_next, rt.integrate(q, v, dt)), v]

    A, B = rt.linearize(q0, v0, tau0, dt)
    assert A.shape == (2 * n, 2 * n) and B.shape == (2 * n, n)
    x = np.r_[np.zeros(n), v0]
    h = 1e-6
    num_a = np.column_stack([(step(x + h * e, tau0) - step(x - h * e, tau0)) / (2 * h) for e in np.eye(2 * n)])
    num_b = np.column_stack([(step(x, tau0 + h * e) - step(x, tau0 - h * e)) / (2 * h) for e in np.eye(n)])
    close(A, num_a, rtol=1e-6, what="A")
    close(B, num_b, rtol=1e-6, what="B")
    # The base block differs from the fixed-base form (identity Jacobians) by much more.
    fq, fv, minv = rt.aba_derivatives(q0, v0, tau0)
    naive = np.eye(n) + dt * dt * fq
    assert np.abs(A[:6, :6] - naive[:6, :6]).max() > 1e-3


@pytest.mark.parametrize("spec", ["hoap3-right", "hoap3-floating"])
def test_dtau_dfext_is_minus_the_local_jacobian_transpose(spec):
    """τ is affine in f_ext: ∂τ/∂f_ext,k = −J_kᵀ with J_k = frame_jacobian(q, link k, "local")
    (the rnea_derivatives docstring says so); checked column by column with unit forces."""
    rt = rigidtree.Model.builtin(spec)
    rng = np.random.default_rng(8)
    q = rt.integrate(rt.neutral(), rng.uniform(-0.5, 0.5, rt.nv))
    v, a = rng.uniform(-1, 1, rt.nv), rng.uniform(-1, 1, rt.nv)
    # f_ext: one force per moving body, the floating base (the root link) first.
    links = ([rt.root] if rt.is_floating else []) + rt.link_names
    zero = np.zeros((len(links), 6))
    base = rt.rnea(q, v, a, zero)
    for k in [0, len(links) // 2, len(links) - 1]:
        jac = rt.frame_jacobian(q, links[k], reference="local")
        for c in range(6):
            f = zero.copy()
            f[k, c] = 1.0
            close(rt.rnea(q, v, a, f) - base, -jac[c], rtol=1e-12, what=f"{links[k]} column {c}")


# ---------------------------------------------------------------------------------------------
# Contact dynamics derivatives: Model.contact_dynamics_derivatives against Pinocchio's
# computeConstraintDynamicsDerivatives after constraintDynamics (exact KKT: one proximal
# iteration, mu = 0), on the free-flyers of test_floating (HOAP-3 on both soles, 6D and 3D;
# Solo-12 and ANYmal B on four 3D feet), and against finite differences of contact_dynamics.
from test_floating import CONTACTS, pin_constraints  # noqa: E402


def force_rows(kind, count):
    """rigidtree's force row r is Pinocchio's row perm[r] (6D: [n; f] against [f; n])."""
    if kind == "3d":
        return np.arange(3 * count)
    return np.concatenate([6 * i + np.r_[3:6, 0:3] for i in range(count)])


def test_contact_dynamics_derivatives_against_pinocchio(floating):
    p = floating
    rt, pm = p.rt, p.pm
    cases = CONTACTS.get(p.path.name, [])
    if not cases:
        pytest.skip("no contact frames for this robot")
    settings = pin.ProximalSettings(1e-12, 0.0, 1)
    q, v, _ = p.states(3, 13)
    rng = np.random.default_rng(14)
    perm = np.ix_(p.pv, p.pv)
    for names, kind in cases:
        pd = pm.createData()
        cms, cds = pin_constraints(pm, names, kind)
        pin.initConstraintDynamics(pm, pd, cms, cds)
        tau = rng.uniform(-3.0, 3.0, size=(len(q), rt.nv))
        tau[:, :6] = 0.0
        batch = rt.contact_dynamics_derivatives(q, v, tau, names, kind=kind)
        rows = force_rows(kind, len(names))
        for k in range(len(q)):
            pq, pv = p.q_to_pin(q[k]), p.v_to_pin(v[k])
            pin.constraintDynamics(pm, pd, pq, pv, p.v_to_pin(tau[k]), cms, cds, settings)
            r = pin.computeConstraintDynamicsDerivatives(pm, pd, cms, cds, settings)
            want = tuple(np.array(x)[perm] for x in r[:3]) + tuple(
                np.array(x)[np.ix_(rows, p.pv)] for x in r[3:]
            )
            got = rt.contact_dynamics_derivatives(q[k], v[k], tau[k], names, kind=kind)
            assert got[0].shape == (rt.nv, rt.nv) and got[3].shape == (len(rows), rt.nv)
            for what, x, y, c in zip(
                ("dqdd_dq", "dqdd_dqd", "dqdd_dtau", "dforces_dq", "dforces_dqd", "dforces_dtau"),
                got,
                want,
                batch,
            ):
                close(x, y, what=f"{p.path.name} {kind} {what}")
                np.testing.assert_array_equal(c[k], x)


@pytest.mark.parametrize("kind,damping", [("6d", 0.0), ("3d", 0.0), ("6d", 1e-3), (["6d", "3d"], 0.0)])
def test_contact_dynamics_derivatives_match_differences(kind, damping):
    """Central differences of contact_dynamics (q through integrate) on HOAP-3 floating on both
    soles (6D, 3D, damped, one of each). The step 1e-5 without extrapolation leaves ~1e-7 of
    truncation and HOAP-3's conditioning (cond(M) ~1e8) amplifies rounding: 1e-6."""
    rt = rigidtree.Model.builtin("hoap3-floating")
    names = ["R_FOOT", "L_FOOT"]
    rng = np.random.default_rng(15)
    q = rt.integrate(rt.neutral(), rng.uniform(-0.3, 0.3, rt.nv))
    v, tau = rng.uniform(-1, 1, rt.nv), rng.uniform(-2, 2, rt.nv)
    tau[:6] = 0.0

    def f(q, v, t):
        a, lam = rt.contact_dynamics(q, v, t, names, kind=kind, damping=damping)
        return np.r_[a, np.ravel(lam)]

    got = rt.contact_dynamics_derivatives(q, v, tau, names, kind=kind, damping=damping)
    h = 1e-5
    eye = np.eye(rt.nv)
    num = [
        np.column_stack([(f(rt.integrate(q, h * e), v, tau) - f(rt.integrate(q, -h * e), v, tau)) / (2 * h) for e in eye]),
        np.column_stack([(f(q, v + h * e, tau) - f(q, v - h * e, tau)) / (2 * h) for e in eye]),
        np.column_stack([(f(q, v, tau + h * e) - f(q, v, tau - h * e)) / (2 * h) for e in eye]),
    ]
    for what, x, lam, n in zip(("q", "qd", "tau"), got[:3], got[3:], num):
        close(np.vstack([x, lam]), n, rtol=1e-6, what=f"d/d{what}")
