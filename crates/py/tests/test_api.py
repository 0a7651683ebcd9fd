"""The package's surface: URDF text, file errors, name hints, equality, dir(), warnings, stubs."""

from __future__ import annotations

import inspect
import pickle
import warnings
from pathlib import Path

import numpy as np
import pytest

import rigidtree
import rigidtree.dask
import rigidtree.hoap3
from rigidtree import Model, ModelError

MIMIC_URDF = """<robot name="r">
  <link name="base"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="f1"><inertial><mass value="0.1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="f2"><inertial><mass value="0.1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="g1" type="revolute"><parent link="base"/><child link="f1"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="g2" type="revolute"><parent link="base"/><child link="f2"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="g1" multiplier="-1"/></joint>
</robot>
"""


# ---------------------------------------------------------------------------------------------
# URDF text


def test_from_urdf_string_is_from_urdf(urdf_path, states):
    text = urdf_path.read_text(encoding="utf-8")
    a = Model.from_urdf(urdf_path)
    b = Model.from_urdf_string(text)
    assert a == b
    q, qd, qdd = states
    np.testing.assert_array_equal(a.rnea(q, qd, qdd), b.rnea(q, qd, qdd))
    # The same options, in the same order (lock, root, gravity).
    opts = dict(root="R_FOOT", lock={"R_EB_R_WR_joint": 0.1}, gravity=[0.0, 0.0, -1.62])
    a = Model.from_urdf(urdf_path, **opts)
    b = Model.from_urdf_string(text, **opts)
    assert a == b and b.root == "R_FOOT" and b.dof == 25
    np.testing.assert_array_equal(b.gravity, [0.0, 0.0, -1.62])
    # Pickled as its text and transformations.
    assert pickle.loads(pickle.dumps(b)) == b


def test_from_urdf_given_urdf_text_does_not_echo_it(urdf_path):
    text = urdf_path.read_text(encoding="utf-8")
    assert len(text) > 10_000
    with pytest.raises(ModelError) as e:
        Model.from_urdf(text)
    assert str(e.value) == (
        "path: looks like URDF text, not a file name: use Model.from_urdf_string(xml)"
    )
    with pytest.raises(ModelError, match="from_urdf_string"):
        Model.from_urdf("\n  " + text)


def test_from_urdf_string_given_a_file_name(urdf_path):
    with pytest.raises(ModelError) as e:
        Model.from_urdf_string(str(urdf_path))
    assert str(e.value) == "xml: looks like a file name, not URDF text: use Model.from_urdf(path)"
    with pytest.raises(TypeError, match="xml: expected a str, got PosixPath"):
        Model.from_urdf_string(urdf_path)


def test_from_urdf_string_errors_name_the_line_without_a_file():
    bad = '<robot name="r">\n  <link name="a">\n</robot>\n'
    with pytest.raises(ModelError) as e:
        Model.from_urdf_string(bad)
    message = str(e.value)
    assert message == (
        'malformed URDF: line 3, column 1: </robot> does not close <link name="a"> (line 2, column 3)'
    )


def test_missing_urdf_is_file_not_found(tmp_path):
    missing = tmp_path / "absent.urdf"
    with pytest.raises(FileNotFoundError) as e:
        Model.from_urdf(missing)
    assert str(e.value) == f"{missing}: cannot read: No such file or directory (os error 2)"
    with pytest.raises(OSError, match="cannot read: Is a directory"):
        Model.from_urdf(tmp_path)


# ---------------------------------------------------------------------------------------------
# Names of the wrong kind, and close names


def test_reroot_at_a_joint_name_says_it_is_a_joint():
    m = Model.builtin("hoap3")
    with pytest.raises(ModelError) as e:
        m.reroot("R_LFE_R_KN_joint")
    assert str(e.value) == (
        'reroot("R_LFE_R_KN_joint"): no link or frame named "R_LFE_R_KN_joint": that is a joint; '
        'reroot takes a link or frame name, e.g. the link it moves, "R_KN"'
    )
    # and that link is accepted
    assert m.reroot("R_KN").root == "R_KN"


def test_reroot_lists_close_names():
    m = Model.builtin("hoap3")
    with pytest.raises(ModelError) as e:
        m.reroot("R_FOTO")
    assert str(e.value) == 'reroot("R_FOTO"): no link or frame named "R_FOTO" (close: "R_FOOT")'
    # Nothing close on a big model: no list at all.
    with pytest.raises(ModelError) as e:
        m.reroot("NOWHERE_NEAR")
    assert str(e.value) == 'reroot("NOWHERE_NEAR"): no link or frame named "NOWHERE_NEAR"'


def test_lock_a_link_name_says_it_is_a_link():
    m = Model.builtin("hoap3")
    with pytest.raises(ModelError) as e:
        m.lock({"R_KN": 0.3})
    assert str(e.value) == (
        'lock: no joint named "R_KN": that is a link; lock takes joint names, e.g. the joint that '
        'moves it, "R_LFE_R_KN_joint"'
    )
    with pytest.raises(ModelError, match="no joint moves"):
        m.lock({"WAIST": 0.0})
    with pytest.raises(ModelError) as e:
        m.lock({"R_LFE_R_KN_jiont": 0.3})
    assert str(e.value) == (
        'lock: no joint named "R_LFE_R_KN_jiont" (close: "R_LFE_R_KN_joint", "L_LFE_L_KN_joint")'
    )


def test_root_option_while_loading_gets_the_same_hint(urdf_path):
    with pytest.raises(ModelError, match='that is a joint; reroot takes a link or frame name, e.g. the link it moves, "R_KN"'):
        Model.from_urdf(urdf_path, root="R_LFE_R_KN_joint")


# ---------------------------------------------------------------------------------------------
# Equality


def test_unpickled_model_equals_the_original(urdf_path):
    m = (
        Model.from_urdf(urdf_path)
        .lock({"R_EB_R_WR_joint": 0.2})
        .reroot("L_FOOT")
        .with_gravity([0.1, 0.0, -9.0])
    )
    back = pickle.loads(pickle.dumps(m))
    assert back is not m
    assert back == m and not (back != m)
    assert hash(back) == hash(m)
    assert {m: "x"}[back] == "x"
    assert Model.builtin("hoap3-upper") == pickle.loads(pickle.dumps(Model.builtin("hoap3-upper")))


def test_models_of_different_content_differ(urdf_path):
    m = Model.from_urdf(urdf_path)
    assert m == Model.from_urdf(urdf_path)  # loaded twice: equal content
    assert m != m.with_gravity([0.0, 0.0, -9.80])
    assert m != m.reroot("R_FOOT")
    assert m != m.lock({"R_EB_R_WR_joint": 0.0})
    assert m != m.lock({"R_EB_R_WR_joint": 0.1})
    assert m != Model.builtin("hoap3-upper")
    assert m != "hoap3" and m != None  # noqa: E711 (the comparison itself is under test)
    # The same content reached two ways is equal.
    assert m.reroot("R_FOOT").reroot("WAIST") == m.reroot("R_FOOT").reroot("WAIST")


# ---------------------------------------------------------------------------------------------
# dir(), warnings


@pytest.mark.parametrize("module", [rigidtree, rigidtree.hoap3, rigidtree.dask])
def test_dir_shows_only_the_api(module):
    names = dir(module)
    assert names == sorted(module.__all__)
    for helper in ("np", "os", "Dict", "List", "Optional", "Union", "Any", "pickle", "annotations"):
        assert helper not in names
        assert not hasattr(module, helper) or helper == "annotations", helper
    for name in module.__all__:
        assert hasattr(module, name), name


def test_import_warning_points_at_the_callers_line(tmp_path):
    path = tmp_path / "mimic.urdf"
    path.write_text(MIMIC_URDF, encoding="utf-8")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        line = inspect.currentframe().f_lineno + 1
        m = Model.from_urdf(path)
        m2 = Model.from_urdf_string(MIMIC_URDF)
    assert m.dof == 2 and m2 == m
    assert [w.category for w in caught] == [UserWarning, UserWarning]
    assert [(w.filename, w.lineno) for w in caught] == [(__file__, line), (__file__, line + 1)]
    assert str(caught[0].message) == (
        f'{path}: line 6, column 3: joint "g2": <mimic> is not supported yet; loaded as an independent joint'
    )
    assert str(caught[1].message) == 'line 6, column 3: joint "g2": <mimic> is not supported yet; loaded as an independent joint'


# ---------------------------------------------------------------------------------------------
# Stubs


def test_native_module_has_a_stub_and_the_package_no_second_copy():
    package = Path(rigidtree.__file__).parent
    assert (package / "_rigidtree.pyi").is_file()
    assert (package / "py.typed").is_file()
    assert not (package / "__init__.pyi").exists()
    source = (package / "hoap3.py").read_text(encoding="utf-8")
    assert "type: ignore" not in source
