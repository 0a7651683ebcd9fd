"""Batches: identical to a loop of single calls, whatever the memory layout or dtype; threads."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import rigidtree
from rigidtree import _rigidtree


def single_loop(fn, *arrays):
    return np.stack([fn(*(a[k] for a in arrays)) for k in range(len(arrays[0]))])


METHODS = {
    "rnea": lambda m: (m.rnea, 3),
    "inverse_dynamics": lambda m: (m.inverse_dynamics, 3),
    "mass_matrix": lambda m: (m.mass_matrix, 1),
    "crba": lambda m: (m.crba, 1),
    "nonlinear_effects": lambda m: (m.nonlinear_effects, 2),
    "gravity_torques": lambda m: (m.gravity_torques, 1),
    "aba": lambda m: (m.aba, 3),
    "forward_dynamics_crba": lambda m: (lambda q, qd, tau: m.forward_dynamics(q, qd, tau, method="crba"), 3),
    "center_of_mass": lambda m: (m.center_of_mass, 1),
    "forward_kinematics_R_FOOT": lambda m: (lambda q: m.forward_kinematics(q, frame="R_FOOT"), 1),
}


@pytest.fixture
def scalar_backend():
    """Batches evaluated as a loop of scalar calls (bit-identical to single calls)."""
    _rigidtree._batch_backend("scalar")
    assert _rigidtree._batch_backend() == "scalar"
    yield
    _rigidtree._batch_backend("auto")


@pytest.mark.parametrize("name", sorted(METHODS))
def test_batch_equals_loop_exactly(model, states, name, scalar_backend):
    """With the scalar backend, a batch is bit-identical to a loop of single calls."""
    fn, nargs = METHODS[name](model)
    args = states[:nargs]
    batch = fn(*args)
    loop = single_loop(fn, *args)
    assert batch.shape == loop.shape
    assert batch.dtype == np.float64
    np.testing.assert_array_equal(batch, loop)


#: Forward dynamics amplifies rounding by cond(H) ~ 1e8 (the 1e-9 kg·m² wrist placeholders).
LANE_RTOL = {"aba": 1e-10, "forward_dynamics_crba": 1e-10}


@pytest.mark.parametrize("name", sorted(METHODS))
def test_batch_matches_loop_with_default_backend(model, states, name):
    """The default backend (SIMD lanes where the CPU has AVX2 + FMA) agrees with single calls to
    rounding, per sample relative to max(1, max|value|); results do not depend on threads."""
    fn, nargs = METHODS[name](model)
    args = states[:nargs]
    batch = fn(*args)
    loop = single_loop(fn, *args)
    assert batch.shape == loop.shape
    b, l = batch.reshape(len(batch), -1), loop.reshape(len(loop), -1)
    err = np.abs(b - l).max(axis=1) / np.maximum(1.0, np.abs(l).max(axis=1))
    assert err.max() <= LANE_RTOL.get(name, 1e-13), (name, _rigidtree._batch_backend(), err.max())
    np.testing.assert_array_equal(fn(*args), batch)  # deterministic


#: Computed by the lanes in the scalar algorithms' order of operations: bit for bit single calls.
BIT_IDENTICAL_WITH_LANES = ["rnea", "inverse_dynamics", "nonlinear_effects", "gravity_torques", "aba"]


@pytest.mark.parametrize("name", BIT_IDENTICAL_WITH_LANES)
@pytest.mark.parametrize("n", [300, 1000])
def test_default_backend_is_bit_identical_for_rnea_c_g_aba(model, name, n):
    """What the docs promise: with the default backend (lanes where the CPU has AVX2 + FMA),
    inverse dynamics, C, G and ABA batches equal a loop of single calls bit for bit (1000
    states: past the single-thread threshold, so the parallel blocks are covered too)."""
    from conftest import random_states

    fn, nargs = METHODS[name](model)
    args = random_states(model, n, seed=n)[:nargs]
    np.testing.assert_array_equal(fn(*args), single_loop(fn, *args))


def test_batch_backend_hook():
    assert _rigidtree._batch_backend() in {"scalar", "lanes4", "lanes8"}
    with pytest.raises(ValueError, match="backend"):
        _rigidtree._batch_backend("gpu")


def test_batch_shapes(model, states):
    q, qd, qdd = states
    n, dof = q.shape
    assert model.rnea(q, qd, qdd).shape == (n, dof)
    assert model.rnea(q[0], qd[0], qdd[0]).shape == (dof,)
    assert model.mass_matrix(q).shape == (n, dof, dof)
    assert model.mass_matrix(q[0]).shape == (dof, dof)
    assert model.center_of_mass(q).shape == (n, 3)
    assert model.center_of_mass(q[0]).shape == (3,)
    fk = model.forward_kinematics(q)
    assert list(fk) == model.frame_names
    assert all(v.shape == (n, 4, 4) for v in fk.values())
    assert all(v.shape == (4, 4) for v in model.forward_kinematics(q[0]).values())
    # A batch of one is still a batch.
    assert model.rnea(q[:1], qd[:1], qdd[:1]).shape == (1, dof)
    # An empty batch.
    e = np.zeros((0, dof))
    assert model.rnea(e, e, e).shape == (0, dof)
    assert model.mass_matrix(e).shape == (0, dof, dof)
    assert model.aba(e, e, e).shape == (0, dof)
    assert model.center_of_mass(e).shape == (0, 3)


def test_forward_kinematics_dict_batch_equals_loop(model, states):
    q = states[0][:70]
    fk = model.forward_kinematics(q)
    for k in (0, 33, 69):
        single = model.forward_kinematics(q[k])
        for name, pose in single.items():
            np.testing.assert_array_equal(fk[name][k], pose)


def test_external_forces_batch_equals_loop(model, states):
    q, qd, qdd = (a[:130] for a in states)
    f = np.random.default_rng(3).normal(size=(len(q), model.nbodies, 6))
    batch = model.rnea(q, qd, qdd, f_ext=f)
    loop = np.stack([model.rnea(q[k], qd[k], qdd[k], f_ext=f[k]) for k in range(len(q))])
    np.testing.assert_array_equal(batch, loop)
    fd = model.aba(q, qd, batch, f_ext=f)
    np.testing.assert_array_equal(fd, np.stack([model.aba(q[k], qd[k], batch[k], f_ext=f[k]) for k in range(len(q))]))
    # Zero forces are the same as none.
    np.testing.assert_allclose(model.rnea(q, qd, qdd, f_ext=np.zeros_like(f)), model.rnea(q, qd, qdd), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(model.rnea(q[7], qd[7], qdd[7], f_ext=np.zeros_like(f[7])), model.rnea(q[7], qd[7], qdd[7]))


def layouts(a: np.ndarray):
    """The same values as `a` (N, dof) in several memory layouts."""
    n, dof = a.shape
    wide = np.zeros((n, 2 * dof))
    wide[:, ::2] = a
    yield "every-other-column", wide[:, ::2]
    yield "fortran", np.asfortranarray(a)
    yield "transposed", a.T.copy().T
    rev = a[::-1].copy()
    yield "reversed", rev[::-1]
    tall = np.zeros((2 * n, dof))
    tall[::2] = a
    yield "every-other-row", tall[::2]
    yield "big-endian", a.astype(">f8")
    ro = a.copy()
    ro.setflags(write=False)
    yield "read-only", ro
    yield "list", a.tolist()


@pytest.mark.parametrize("layout", ["every-other-column", "fortran", "transposed", "reversed", "every-other-row", "big-endian", "read-only", "list"])
def test_non_contiguous_inputs(model, states, layout):
    q, qd, qdd = (a[:100] for a in states)
    want = model.rnea(q, qd, qdd)
    want_h = model.mass_matrix(q)
    lq = dict(layouts(q))[layout]
    lqd = dict(layouts(qd))[layout]
    lqdd = dict(layouts(qdd))[layout]
    np.testing.assert_array_equal(model.rnea(lq, lqd, lqdd), want)
    np.testing.assert_array_equal(model.mass_matrix(lq), want_h)
    # Single states taken from the strided arrays.
    if layout != "list":
        np.testing.assert_array_equal(model.rnea(lq[5], lqd[5], lqdd[5]), model.rnea(q[5], qd[5], qdd[5]))


def test_single_state_strided(model, states):
    q, qd, qdd = (a[0] for a in states)
    wide = np.zeros(3 * model.dof)
    wide[::3] = q
    np.testing.assert_array_equal(model.rnea(wide[::3], qd, qdd), model.rnea(q, qd, qdd))


def test_lossless_dtypes(model):
    dof = model.dof
    qi = np.arange(dof, dtype=np.int32) % 2
    qf = qi.astype(np.float64)
    for x in (qi, qi.astype(np.int64), qi.astype(np.uint8), qi.astype(np.float32), qi.astype(np.float16), qi.astype(bool)):
        np.testing.assert_array_equal(model.rnea(x, x, x), model.rnea(qf, qf, qf))
    f32 = np.linspace(-1, 1, dof, dtype=np.float32)
    np.testing.assert_array_equal(model.gravity_torques(f32), model.gravity_torques(f32.astype(np.float64)))


def test_threads(model, states):
    """Several Python threads calling at once (single states and batches) get correct results."""
    q, qd, qdd = states
    want_tau = model.rnea(q, qd, qdd)
    want_h = model.mass_matrix(q)
    want_qdd = model.aba(q, qd, want_tau)
    want_tau_1 = single_loop(model.rnea, q, qd, qdd)
    want_h_1 = single_loop(model.mass_matrix, q)
    errors = []
    barrier = threading.Barrier(6)

    def worker(i):
        try:
            barrier.wait()
            for rep in range(5):
                if i % 3 == 0:
                    np.testing.assert_array_equal(model.rnea(q, qd, qdd), want_tau)
                elif i % 3 == 1:
                    np.testing.assert_array_equal(model.mass_matrix(q), want_h)
                    np.testing.assert_array_equal(model.aba(q, qd, want_tau), want_qdd)
                else:
                    for k in range(i, len(q), 7):
                        np.testing.assert_array_equal(model.rnea(q[k], qd[k], qdd[k]), want_tau_1[k])
                        np.testing.assert_array_equal(model.mass_matrix(q[k]), want_h_1[k])
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors


def test_batch_releases_gil(model):
    """A long batch leaves the interpreter free: another thread makes progress meanwhile."""
    q = np.random.default_rng(0).uniform(-1, 1, size=(200_000, model.dof))  # 42 MB
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(1)
            done.wait(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    try:
        model.rnea(q, q, q)
    finally:
        done.set()
        t.join()
    assert len(ticks) > 3


def test_rerooted_model_batch_equals_loop(model, states, scalar_backend):
    r = model.reroot("R_FOOT")
    q, qd, qdd = (a[:90] for a in states)
    np.testing.assert_array_equal(r.rnea(q, qd, qdd), single_loop(r.rnea, q, qd, qdd))
    assert isinstance(r, rigidtree.Model)
