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
        # The floating-base built-ins: the derivatives are fixed-base for now (a ValueError,
        # tested in test_errors_matrix.py).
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
