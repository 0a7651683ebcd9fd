"""``out=``: results written into the caller's array, bit for bit those of the allocating call."""

from __future__ import annotations

import numpy as np
import pytest

import rigidtree

#: name → (call with out, number of state arguments, result width: "v" = dof, "m" = dof × dof)
CALLS = {
    "rnea": (lambda m, a, out: m.rnea(*a, out=out), 3, "v"),
    "inverse_dynamics": (lambda m, a, out: m.inverse_dynamics(*a, out=out), 3, "v"),
    "inverse_dynamics_f_ext": (
        lambda m, a, out: m.inverse_dynamics(*a, f_ext=forces(m, a[0]), out=out),
        3,
        "v",
    ),
    "mass_matrix": (lambda m, a, out: m.mass_matrix(*a, out=out), 1, "m"),
    "crba": (lambda m, a, out: m.crba(*a, out=out), 1, "m"),
    "nonlinear_effects": (lambda m, a, out: m.nonlinear_effects(*a, out=out), 2, "v"),
    "gravity_torques": (lambda m, a, out: m.gravity_torques(*a, out=out), 1, "v"),
    "aba": (lambda m, a, out: m.aba(*a, out=out), 3, "v"),
    "forward_dynamics_crba": (
        lambda m, a, out: m.forward_dynamics(*a, method="crba", out=out),
        3,
        "v",
    ),
    "forward_dynamics_f_ext": (
        lambda m, a, out: m.forward_dynamics(*a, f_ext=forces(m, a[0]), out=out),
        3,
        "v",
    ),
}


def forces(model, q):
    """Seeded external forces matching q's batch shape."""
    rng = np.random.default_rng(7)
    return rng.uniform(-1.0, 1.0, size=q.shape[:-1] + (model.dof, 6))


def result_shape(model, q, width):
    inner = (model.dof,) if width == "v" else (model.dof, model.dof)
    return q.shape[:-1] + inner


@pytest.mark.parametrize("batch", [True, False], ids=["batch", "single"])
@pytest.mark.parametrize("name", sorted(CALLS))
def test_out_is_filled_and_returned(model, states, name, batch):
    """The call writes into ``out`` and returns that very object; the values are exactly those of
    the call without ``out``, whatever ``out`` held before (NaN here)."""
    call, nargs, width = CALLS[name]
    args = [s if batch else s[3] for s in states[:nargs]]
    expected = call(model, args, None)
    out = np.full(result_shape(model, args[0], width), np.nan)
    got = call(model, args, out)
    assert got is out
    np.testing.assert_array_equal(out, expected)
    # Reused: a second call over the first one's values gives the same again.
    assert call(model, args, out) is out
    np.testing.assert_array_equal(out, expected)


def test_out_none_allocates(model, states):
    q = states[0]
    np.testing.assert_array_equal(model.mass_matrix(q, out=None), model.mass_matrix(q))


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda shape: [[0.0] * shape[-1]] * shape[0], r"^out: expected a numpy array, got list$"),
        (lambda shape: np.zeros(shape, dtype=np.float32), r"^out: expected dtype float64, got float32$"),
        (lambda shape: np.zeros(shape, dtype=np.int64), r"^out: expected dtype float64, got int64$"),
        (lambda shape: np.zeros((shape[0] + 1,) + shape[1:]), r"^out: expected shape \(\d+, 26\), got \(\d+, 26\)$"),
        (lambda shape: np.zeros(shape[1:]), r"^out: expected shape \(\d+, 26\), got \(26,\)$"),
        (lambda shape: np.zeros(shape, order="F"), r"^out: expected a C-contiguous, aligned array"),
        (lambda shape: np.zeros((shape[0], 2 * shape[1]))[:, ::2], r"^out: expected a C-contiguous, aligned array"),
    ],
    ids=["list", "float32", "int64", "rows", "single-for-batch", "fortran", "strided"],
)
def test_bad_out_is_refused(model, states, make, message):
    """A wrong ``out`` is a one-line TypeError/ValueError naming ``out``; the array is untouched."""
    q, qd, qdd = states[:3]
    out = make((len(q), model.dof))
    before = np.array(out, copy=True) if isinstance(out, np.ndarray) else None
    with pytest.raises((TypeError, ValueError), match=message):
        model.rnea(q, qd, qdd, out=out)
    if before is not None:
        np.testing.assert_array_equal(out, before)


def test_type_error_for_non_array(model, states):
    q, qd, qdd = states[:3]
    with pytest.raises(TypeError, match="^out: expected a numpy array, got tuple$"):
        model.rnea(q[0], qd[0], qdd[0], out=(0.0,) * model.dof)


def test_read_only_out_is_refused(model, states):
    q, qd, qdd = states[:3]
    out = np.zeros((len(q), model.dof))
    out.flags.writeable = False
    with pytest.raises(ValueError, match="^out: the array is read-only$"):
        model.rnea(q, qd, qdd, out=out)
    assert not out.any()


def test_out_sharing_memory_with_an_input_is_refused(model, states):
    """Writing while reading the same memory would be undefined: refused, nothing written."""
    q, qd, qdd = (np.array(s, copy=True) for s in states[:3])
    before = q.copy()
    with pytest.raises(ValueError, match="^out: the array shares memory with an input, or another call is writing it$"):
        model.rnea(q, qd, qdd, out=q)
    np.testing.assert_array_equal(q, before)
    # Partial overlap: out starts one state after q in the same buffer.
    n, dof = q.shape
    buf = np.zeros((n + 1) * dof)
    q_view, out = buf[: n * dof].reshape(n, dof), buf[dof:].reshape(n, dof)
    q_view[:] = q
    with pytest.raises(ValueError, match="^out: the array shares memory with an input, or another call is writing it$"):
        model.gravity_torques(q_view, out=out)
    np.testing.assert_array_equal(q_view, q)


def test_out_keyword_only(model, states):
    q = states[0]
    with pytest.raises(TypeError):
        model.mass_matrix(q, np.zeros((len(q), model.dof, model.dof)))


@pytest.mark.parametrize("method", ["aba", "crba"])
def test_singular_batch_with_out_raises(tmp_path, method):
    """A failing sample raises as without ``out`` (the content of ``out`` is then unspecified)."""
    from test_errors import massless_tip_urdf

    m = rigidtree.Model.from_urdf(massless_tip_urdf(tmp_path))
    z = np.zeros((100, m.dof))
    with pytest.raises(rigidtree.DynamicsError, match="^sample 0: ") as e:
        m.forward_dynamics(z, z, z, method=method, out=np.zeros_like(z))
    assert e.value.joint == "wrist"
