"""Bad inputs give ValueError (or its subclasses) naming the argument; never a Rust panic."""

from __future__ import annotations

import numpy as np
import pytest

import rigidtree


def is_panic(e: BaseException) -> bool:
    return type(e).__name__ == "PanicException"


def call_raises(fn, *args, match=None, exc=ValueError, **kwargs):
    """fn(*args) must raise `exc` (not a PanicException, which is a BaseException)."""
    try:
        fn(*args, **kwargs)
    except BaseException as e:  # noqa: BLE001
        assert not is_panic(e), f"Rust panic reached Python: {e}"
        assert isinstance(e, exc), f"expected {exc.__name__}, got {type(e).__name__}: {e}"
        if match is not None:
            assert match in str(e), f"{match!r} not in {str(e)!r}"
        return e
    raise AssertionError(f"{fn} did not raise for {args} {kwargs}")


# name -> (method, argument names)
SIGNATURES = {
    "inverse_dynamics": ("q", "qd", "qdd"),
    "rnea": ("q", "qd", "qdd"),
    "mass_matrix": ("q",),
    "crba": ("q",),
    "nonlinear_effects": ("q", "qd"),
    "gravity_torques": ("q",),
    "forward_dynamics": ("q", "qd", "tau"),
    "aba": ("q", "qd", "tau"),
    "forward_kinematics": ("q",),
    "center_of_mass": ("q",),
    "zmp": ("q", "qd", "qdd"),
    "support_wrench": ("q", "qd", "qdd"),
}


def bad_values(dof):
    """(description, value, expected message fragment)."""
    nan = np.zeros(dof)
    nan[5] = np.nan
    inf_batch = np.zeros((4, dof))
    inf_batch[3, 5] = np.inf
    return [
        ("short", np.zeros(dof - 1), f"expected shape ({dof},) or (N, {dof}), got ({dof - 1},)"),
        ("long", np.zeros(dof + 1), f"got ({dof + 1},)"),
        ("wrong-width-batch", np.zeros((3, dof - 4)), f"got (3, {dof - 4})"),
        ("3d", np.zeros((2, 3, dof)), f"got (2, 3, {dof})"),
        ("scalar", 0.0, "got ()"),
        ("empty", np.zeros(0), "got (0,)"),
        ("complex", np.zeros(dof, dtype=complex), "complex128"),
        ("object", np.array([object()] * dof), "object"),
        ("strings", ["a"] * dof, "dtype"),
        ("none-list", [None] * dof, "object"),
        ("ragged", [[0.0] * dof, [0.0]], "cannot be converted"),
        ("nan", nan, "contains NaN or infinity at [5]"),
        ("inf-batch", inf_batch, "contains NaN or infinity at [3, 5]"),
        ("longdouble", np.zeros(dof, dtype=np.longdouble), "dtype"),
        ("datetime", np.zeros(dof, dtype="datetime64[s]"), "dtype"),
    ]


@pytest.mark.parametrize("method", sorted(SIGNATURES))
def test_bad_input_matrix(model, method):
    dof = model.dof
    names = SIGNATURES[method]
    fn = getattr(model, method)
    good = [np.zeros(dof) for _ in names]
    for i, arg in enumerate(names):
        for desc, value, fragment in bad_values(dof):
            if desc == "longdouble" and np.dtype(np.longdouble).itemsize <= 8:
                continue  # long double is float64 on this platform: lossless
            args = [np.zeros((4, dof)) for _ in names] if desc == "inf-batch" else list(good)
            args[i] = value
            e = call_raises(fn, *args)
            msg = str(e)
            assert msg.startswith(f"{arg}: "), f"{method}/{arg}/{desc}: {msg!r}"
            assert fragment in msg, f"{method}/{arg}/{desc}: {fragment!r} not in {msg!r}"


@pytest.mark.parametrize("method", sorted(m for m, a in SIGNATURES.items() if len(a) > 1))
def test_mismatched_shapes(model, method):
    dof = model.dof
    names = SIGNATURES[method]
    fn = getattr(model, method)
    # Batch first, single second: the second argument must match the first.
    args = [np.zeros((5, dof))] + [np.zeros(dof)] * (len(names) - 1)
    e = call_raises(fn, *args)
    assert str(e) == f"{names[1]}: expected shape (5, {dof}) (the shape of q), got ({dof},)"
    args = [np.zeros((5, dof))] + [np.zeros((4, dof))] * (len(names) - 1)
    call_raises(fn, *args, match=f"{names[1]}: expected shape (5, {dof})")
    args = [np.zeros(dof)] + [np.zeros((1, dof))] * (len(names) - 1)
    call_raises(fn, *args, match=f"{names[1]}: expected shape ({dof},)")


def test_error_message_example(model):
    dof = model.dof
    e = call_raises(model.rnea, np.zeros(dof), np.zeros(dof - 1), np.zeros(dof))
    assert str(e) == f"qd: expected shape ({dof},) or (N, {dof}), got ({dof - 1},)"
    q = np.zeros((6, dof))
    q[3, 5] = np.nan
    e = call_raises(model.mass_matrix, q)
    assert str(e) == "q: contains NaN or infinity at [3, 5]"


@pytest.mark.parametrize("method", ["rnea", "inverse_dynamics", "aba", "forward_dynamics"])
def test_bad_external_forces(model, method):
    dof = model.dof
    fn = getattr(model, method)
    z = np.zeros(dof)
    Z = np.zeros((3, dof))
    call_raises(fn, z, z, z, f_ext=np.zeros((dof, 5)), match=f"f_ext: expected shape ({dof}, 6) or (N, {dof}, 6), got ({dof}, 5)")
    call_raises(fn, z, z, z, f_ext=np.zeros(dof * 6), match="f_ext: expected shape")
    call_raises(fn, z, z, z, f_ext=np.zeros((2, dof, 6)), match=f"f_ext: expected shape ({dof}, 6) (to match q), got (2, {dof}, 6)")
    call_raises(fn, Z, Z, Z, f_ext=np.zeros((dof, 6)), match=f"f_ext: expected shape (3, {dof}, 6) (to match q)")
    call_raises(fn, Z, Z, Z, f_ext=np.zeros((4, dof, 6)), match=f"(3, {dof}, 6)")
    f = np.zeros((dof, 6))
    f[2, 4] = np.nan
    call_raises(fn, z, z, z, f_ext=f, match="f_ext: contains NaN or infinity at [2, 4]")
    call_raises(fn, z, z, z, f_ext=np.zeros((dof, 6), dtype=complex), match="f_ext: expected an array of real numbers")
    # None is the same as no forces.
    np.testing.assert_array_equal(fn(z, z, z, f_ext=None), fn(z, z, z))


def test_bad_method_and_frame(model):
    z = np.zeros(model.dof)
    call_raises(model.forward_dynamics, z, z, z, method="lu", match='method: expected "aba" or "crba", got "lu"')
    call_raises(model.forward_kinematics, z, frame="NOPE", match='frame: no link or frame named "NOPE"')
    call_raises(model.joint_index, "NOPE", match="NOPE")


def test_type_errors_are_not_panics(model):
    z = np.zeros(model.dof)
    for args in [(), (z,), (z, z)]:
        call_raises(model.rnea, *args, exc=TypeError)
    call_raises(model.forward_dynamics, z, z, z, method=3, exc=TypeError)
    call_raises(model.forward_kinematics, z, frame=3, exc=TypeError)


def massless_tip_urdf(tmp_path):
    text = """<robot name="tip">
  <link name="base"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="arm"><inertial><mass value="1"/><origin xyz="0.5 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tip"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="wrist" type="revolute"><parent link="arm"/><child link="tip"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""
    p = tmp_path / "tip.urdf"
    p.write_text(text)
    return p


@pytest.mark.parametrize("method", ["aba", "crba"])
def test_singular_inertia_gives_dynamics_error(tmp_path, method):
    m = rigidtree.Model.from_urdf(massless_tip_urdf(tmp_path))
    assert m.joint_names == ["shoulder", "wrist"]
    z = np.zeros(2)
    e = call_raises(m.forward_dynamics, z, z, z, method=method, exc=rigidtree.DynamicsError)
    assert isinstance(e, ValueError)
    assert '"wrist"' in str(e) and "singular" in str(e)
    assert e.joint == "wrist" and e.sample is None
    e = call_raises(m.forward_dynamics, np.zeros((100, 2)), np.zeros((100, 2)), np.zeros((100, 2)), method=method, exc=rigidtree.DynamicsError)
    assert e.joint == "wrist" and e.sample == 0 and str(e).startswith("sample 0: ")
    e = call_raises(m.forward_dynamics, z, z, z, method=method, f_ext=np.zeros((2, 6)), exc=rigidtree.DynamicsError)
    assert e.joint == "wrist"
    e = call_raises(m.forward_dynamics, np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)), method=method, f_ext=np.zeros((3, 2, 6)), exc=rigidtree.DynamicsError)
    assert e.sample == 0
    # Inverse dynamics and the mass matrix are fine.
    assert m.rnea(z, z, z).shape == (2,)
    assert m.mass_matrix(z)[1, 1] == 0.0


BAD_URDFS = {
    "malformed": ("<robot name='x'><link name='a'>", "malformed URDF"),
    "floating": (
        """<robot name="x"><link name="a"><inertial><mass value="1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link><link name="b"/>
        <joint name="j" type="floating"><parent link="a"/><child link="b"/></joint></robot>""",
        'joint "j"',
    ),
    "negative-mass": (
        """<robot name="x"><link name="a"/><link name="b"><inertial><mass value="-1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>""",
        'link "b"',
    ),
    "two-roots": ("""<robot name="x"><link name="a"/><link name="b"/></robot>""", "several root links"),
    "zero-axis": (
        """<robot name="x"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>""",
        'joint "j"',
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_URDFS))
def test_bad_urdf_gives_model_error(tmp_path, case):
    text, fragment = BAD_URDFS[case]
    p = tmp_path / f"{case}.urdf"
    p.write_text(text)
    e = call_raises(rigidtree.Model.from_urdf, p, exc=rigidtree.ModelError)
    assert isinstance(e, ValueError)
    assert fragment in str(e), str(e)
    assert str(p) in str(e)


def test_missing_urdf_gives_file_not_found_error(tmp_path):
    e = call_raises(rigidtree.Model.from_urdf, tmp_path / "nope.urdf", exc=FileNotFoundError)
    assert "nope.urdf" in str(e)


def test_bad_transformations(model, urdf_path):
    call_raises(model.reroot, "NO_SUCH_LINK", exc=rigidtree.ModelError, match="NO_SUCH_LINK")
    call_raises(model.lock, {"NO_SUCH_JOINT": 0.0}, exc=rigidtree.ModelError, match="NO_SUCH_JOINT")
    call_raises(model.lock, {"R_LFE_R_KN_joint": float("nan")}, match="NaN")
    call_raises(model.lock, {"R_LFE_R_KN_joint": "x"}, match="must be a number")
    call_raises(model.lock, [1, 2], match="expected a dict")
    call_raises(model.with_gravity, [0, 0], match="gravity: expected shape (3,), got (2,)")
    call_raises(model.with_gravity, [0, 0, np.nan], match="gravity: contains NaN")
    call_raises(rigidtree.Model.from_urdf, urdf_path, root="NOPE", exc=rigidtree.ModelError)
    call_raises(rigidtree.Model.from_urdf, urdf_path, gravity=[1.0], match="gravity")
    call_raises(rigidtree.Model.builtin, "no-such-robot", exc=rigidtree.ModelError, match="no-such-robot")


def test_error_classes():
    assert issubclass(rigidtree.ModelError, ValueError)
    assert issubclass(rigidtree.DynamicsError, ValueError)
    assert issubclass(rigidtree.TrajectoryError, ValueError)
    assert rigidtree.ModelError.__module__ == "rigidtree"
