"""rigidtree.animate: the HTML page of `rigidtree animate` through the same Rust code."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import rigidtree
from conftest import REPO


def page_data(html: str) -> dict:
    m = re.search(r'<script id="rt-data" type="application/json">(.*?)</script>', html, re.S)
    assert m, "no data element"
    return json.loads(m.group(1))


@pytest.fixture(scope="module")
def dance():
    return rigidtree.read_trajectory(REPO / "data" / "dance.csv")


@pytest.fixture(scope="module")
def upper():
    return rigidtree.Model.builtin("hoap3-upper")


def test_writes_the_same_page_as_the_command_line_would(tmp_path, dance, upper):
    out = tmp_path / "dance.html"
    a = rigidtree.animate(upper, dance, out, fps=10, title="dance")
    assert out.is_file() and out.read_text(encoding="utf-8") == a.html
    assert a.path == str(out) and a.rows == len(dance) and a.torques == "rnea" and not a.zmp
    d = page_data(a.html)
    assert d["rows"] == len(dance) and d["frames"] == a.frames
    assert d["title"] == "dance" and len(d["joints"]) == upper.dof
    duration = dance.time[-1] - dance.time[0]
    assert int(duration * 10) + 1 <= a.frames <= int(duration * 10) + 2
    assert "http://" not in a.html and "https://" not in a.html
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dance.html"]


def test_no_path_shows_inline(tmp_path, dance, upper):
    q = dance.values("q", upper)
    a = rigidtree.animate(upper, q[:200])
    assert a.path is None and a.torques == "none" and a.frames == 200
    html = a._repr_html_()
    assert html.startswith("<iframe srcdoc=") and "&lt;canvas" in html
    # Given torques as an array.
    tau = upper.rnea(q[:200], dance.values("qd", upper)[:200], dance.values("qdd", upper)[:200])
    assert rigidtree.animate(upper, q[:200], tau=tau).torques == "given"


def test_bad_input_raises_and_writes_nothing(tmp_path, dance, upper):
    cols = [c.replace("q:CHEST_R_SFE_joint", "q:X") for c in dance.columns]
    bad = rigidtree.Trajectory(cols, dance.data[:3], time=dance.time[:3])
    out = tmp_path / "out.html"
    with pytest.raises(rigidtree.TrajectoryError, match=r'^trajectory: missing columns "q:CHEST_R_SFE_joint"$'):
        rigidtree.animate(upper, bad, out)
    q = np.zeros((3, upper.dof))
    q[1, 2] = np.nan
    with pytest.raises(rigidtree.TrajectoryError, match=r'row 1: column "q:R_SAA_R_SHR_joint": not finite'):
        rigidtree.animate(upper, q, out)
    with pytest.raises(ValueError, match="fps"):
        rigidtree.animate(upper, dance, out, fps=0)
    with pytest.raises(TypeError):
        rigidtree.animate(upper, "dance.csv", out)
    assert list(tmp_path.iterdir()) == []


def test_a_urdf_model_is_drawn_with_its_visual_shapes(tmp_path):
    tests = REPO / "crates" / "animate" / "tests"
    model = rigidtree.Model.from_urdf(tests / "shapes.urdf")
    traj = rigidtree.read_trajectory(tests / "shapes.csv")
    a = rigidtree.animate(model, traj)
    # base: a cylinder; arm: a box, a cylinder and the welded hand's sphere; tool: a mesh (none).
    assert a.shapes == 4
    links = {link["name"]: link for link in page_data(a.html)["links"]}
    assert [s["kind"] for s in links["base"]["shapes"]] == ["cylinder"]
    assert [s["kind"] for s in links["arm"]["shapes"]] == ["box", "cylinder", "sphere"]
    assert links["arm"]["shapes"][2]["center"] == [0.4, 0, 0]
    assert links["arm"]["shapes"][2]["rgba"] == [0.1, 0.2, 0.9, 1]
    assert "shapes" not in links["tool"]
    # A built-in model has none.
    assert rigidtree.animate(rigidtree.Model.builtin("hoap3-upper"), np.zeros((2, 8))).shapes == 0
