"""Shared fixtures: the HOAP-3 URDF of the repository and seeded random states."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rigidtree

#: The repository root (crates/py/tests/conftest.py → three levels up).
REPO = Path(__file__).resolve().parents[3]
HOAP3_URDF = REPO / "models" / "hoap3.urdf"


@pytest.fixture(scope="session")
def urdf_path() -> Path:
    assert HOAP3_URDF.is_file(), f"missing {HOAP3_URDF}"
    return HOAP3_URDF


@pytest.fixture(scope="session")
def model(urdf_path: Path) -> rigidtree.Model:
    """models/hoap3.urdf fixed at its root WAIST (26 DoF)."""
    return rigidtree.Model.from_urdf(urdf_path)


def random_states(model: rigidtree.Model, n: int, seed: int):
    """`n` states: q uniform within the position limits, qd and qdd uniform in [-2, 2]."""
    rng = np.random.default_rng(seed)
    lim = model.position_limits
    lo = np.where(np.isfinite(lim[:, 0]), lim[:, 0], -np.pi)
    hi = np.where(np.isfinite(lim[:, 1]), lim[:, 1], np.pi)
    q = rng.uniform(lo, hi, size=(n, model.dof))
    qd = rng.uniform(-2.0, 2.0, size=(n, model.dof))
    qdd = rng.uniform(-2.0, 2.0, size=(n, model.dof))
    return q, qd, qdd


@pytest.fixture(scope="session")
def states(model: rigidtree.Model):
    """300 seeded random states (q, qd, qdd), each of shape (300, dof)."""
    return random_states(model, 300, seed=20240601)
