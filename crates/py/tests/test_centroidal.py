"""Centroidal dynamics against Pinocchio (``ccrba``, ``computeCentroidalMomentum``,
``computeCentroidalMomentumTimeVariation``) on fixed-base URDFs of the repository.

Conventions to map: Pinocchio orders the 6-vectors ``[linear; angular]`` (rigidtree
``[angular; linear]``), orders joints depth-first (mapped by name), and with a fixed base leaves
the root link's mass on the world, so its centre of mass ``c_pin = data.com[0]`` is that of the
moving bodies while rigidtree's ``c`` counts the root link. The linear momentum ``p`` is the same
(the root link does not move); about ``c`` the angular part is ``k = k_pin - (c - c_pin) x p``,
and its rate ``dk = dk_pin - (c - c_pin) x dp`` (``d(c - c_pin)/dt`` is parallel to ``p``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rigidtree

pin = pytest.importorskip("pinocchio")

REPO = Path(__file__).resolve().parents[3]
URDFS = [
    "models/hoap3.urdf",
    "models/sources/jrl-umi3218_hoap3_description_1d45fb2/hoap3.urdf",
    "crates/spatial/tests/urdf_corpus/solidworks_exporter.urdf",
    "fuzz/corpus/urdf_import/branching.urdf",
]
TOL = 1e-10


def close(a, b, tol=TOL):
    """max|a - b| <= tol * max(1, max|b|)."""
    a, b = np.asarray(a), np.asarray(b)
    scale = max(1.0, float(np.abs(b).max()))
    err = float(np.abs(a - b).max())
    assert err <= tol * scale, f"max error {err:.3e} > {tol:.0e} x {scale:.3e}"
    return err


class Pair:
    def __init__(self, path: str):
        full = REPO / path
        self.model = rigidtree.Model.from_urdf(full)
        self.pm = pin.buildModelFromUrdf(str(full))
        self.pm.gravity.linear = np.array(self.model.gravity)
        self.pd = self.pm.createData()
        names = list(self.pm.names)[1:]
        assert self.pm.nq == self.pm.nv == self.model.dof
        assert sorted(names) == sorted(self.model.joint_names)
        idx = {n: self.pm.joints[self.pm.getJointId(n)].idx_q for n in names}
        # perm[k] = Pinocchio index of rigidtree joint k.
        self.perm = np.array([idx[n] for n in self.model.joint_names])

    def to_pin(self, x):
        y = np.empty_like(x)
        y[self.perm] = x
        return y

    def about_c(self, q, six):
        """A Pinocchio [linear; angular] 6-vector (or 6 x n matrix) about c_pin, as rigidtree's
        [angular; linear] about rigidtree's centre of mass."""
        d = self.model.center_of_mass(q) - self.pd.com[0]
        lin, ang = six[:3], six[3:]
        moved = ang - np.cross(d, lin, axis=0)
        return np.concatenate([moved, lin])


@pytest.fixture(scope="module", params=URDFS)
def pair(request):
    return Pair(request.param)


def states(pair, n, seed):
    rng = np.random.default_rng(seed)
    shape = (n, pair.model.dof)
    return (rng.uniform(-1.5, 1.5, shape), rng.uniform(-2, 2, shape), rng.uniform(-2, 2, shape))


def test_momentum_matrix(pair):
    q, qd, _ = states(pair, 8, 1)
    batch = pair.model.centroidal_momentum_matrix(q)
    assert batch.shape == (8, 6, pair.model.dof)
    for k in range(len(q)):
        ag = pin.ccrba(pair.pm, pair.pd, pair.to_pin(q[k]), pair.to_pin(qd[k])).copy()
        want = pair.about_c(q[k], ag)[:, pair.perm]
        close(pair.model.centroidal_momentum_matrix(q[k]), want)
        close(batch[k], want)


def test_momentum(pair):
    q, qd, _ = states(pair, 8, 2)
    batch = pair.model.centroidal_momentum(q, qd)
    assert batch.shape == (8, 6)
    for k in range(len(q)):
        pin.computeCentroidalMomentum(pair.pm, pair.pd, pair.to_pin(q[k]), pair.to_pin(qd[k]))
        want = pair.about_c(q[k], pair.pd.hg.vector.copy())
        close(pair.model.centroidal_momentum(q[k], qd[k]), want)
        close(batch[k], want)


def test_momentum_rate(pair):
    q, qd, qdd = states(pair, 8, 3)
    batch = pair.model.centroidal_momentum_rate(q, qd, qdd)
    assert batch.shape == (8, 6)
    for k in range(len(q)):
        pin.computeCentroidalMomentumTimeVariation(
            pair.pm, pair.pd, pair.to_pin(q[k]), pair.to_pin(qd[k]), pair.to_pin(qdd[k])
        )
        want = pair.about_c(q[k], pair.pd.dhg.vector.copy())
        close(pair.model.centroidal_momentum_rate(q[k], qd[k], qdd[k]), want)
        close(batch[k], want)


def test_rate_is_gravity_plus_support_wrench(model):
    """Newton-Euler for the whole robot: dh_G = [0; m g] + the support wrench about c."""
    rng = np.random.default_rng(4)
    q, qd, qdd = (rng.uniform(-1, 1, (5, model.dof)) for _ in range(3))
    rate = model.centroidal_momentum_rate(q, qd, qdd)
    w = model.support_wrench(q, qd, qdd)
    c = model.center_of_mass(q)
    want = np.hstack([w[:, :3] - np.cross(c, w[:, 3:]), w[:, 3:] + model.total_mass * model.gravity])
    close(rate, want)


def test_bad_shapes_raise(model):
    z = np.zeros(model.dof)
    with pytest.raises(ValueError, match="qd"):
        model.centroidal_momentum(z, np.zeros(model.dof + 1))
    with pytest.raises(ValueError, match="q"):
        model.centroidal_momentum_matrix(np.zeros(3))
    with pytest.raises(ValueError):
        model.centroidal_momentum_rate(z, z, np.full(model.dof, np.nan))
