"""The Python half of docs/ERRORS.md: every ``py-*`` row of its tables is a test.

Each row runs in a fresh working directory holding the document's fixtures: the documented call
is evaluated as written, and must raise exactly the documented exception type (never a
PanicException) with exactly the documented message, leaving every file of the directory as it
was; an accepted row ("—") must return a result for which the documented check holds. Every
documented id must have a case in ``CASES`` below and every case a documented row.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Callable, Dict, List, Optional

import numpy as np
import pytest

import rigidtree
from rigidtree import Model, Trajectory, hoap3, read_trajectory, write_trajectory

REPO = Path(__file__).resolve().parents[3]
DOC = REPO / "docs" / "ERRORS.md"


# ---------------------------------------------------------------------------------------------
# Reading the document
# ---------------------------------------------------------------------------------------------


def unwrap_code(cell: str) -> str:
    if cell.startswith("``") and cell.endswith("``") and len(cell) >= 4:
        return cell[2:-2].strip()
    if cell.startswith("`") and cell.endswith("`") and len(cell) >= 2:
        return cell[1:-1]
    return cell


def cells(line: str) -> List[str]:
    """The cells of a Markdown table row: split at ``|`` unless escaped as ``\\|``, code spans
    unwrapped."""
    inner = line.strip()
    inner = inner[1:] if inner.startswith("|") else inner
    inner = inner[:-1] if inner.endswith("|") else inner
    out, cell, i = [], [], 0
    while i < len(inner):
        c = inner[i]
        if c == "\\" and inner[i + 1 : i + 2] == "|":
            cell.append("|")
            i += 2
            continue
        if c == "|":
            out.append("".join(cell))
            cell = []
        else:
            cell.append(c)
        i += 1
    out.append("".join(cell))
    return [unwrap_code(c.strip()) for c in out]


def document_rows() -> List[Dict[str, str]]:
    rows = []
    for line in DOC.read_text(encoding="utf-8").splitlines():
        if line.startswith("| `py-"):
            c = cells(line)
            assert len(c) == 5, f"a py row has 5 cells: {line}"
            rows.append(dict(id=c[0], input=c[1], call=c[2], exception=c[3], message=c[4]))
    return rows


def document_fixtures() -> Dict[str, str]:
    """``#### `name` `` followed by a fenced block: the file's text."""
    lines = DOC.read_text(encoding="utf-8").splitlines()
    out: Dict[str, str] = {}
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#### `") and line.endswith("`"):
            name = line[len("#### `") : -1]
            start = next(k for k in range(i + 1, len(lines)) if lines[k].startswith("```"))
            end = next(k for k in range(start + 1, len(lines)) if lines[k].startswith("```"))
            out[name] = "".join(f"{l}\n" for l in lines[start + 1 : end])
            i = end
        i += 1
    return out


ROWS = document_rows()
FIXTURES = document_fixtures()


# ---------------------------------------------------------------------------------------------
# Editing in.csv (as the command-line test does)
# ---------------------------------------------------------------------------------------------


def read_csv() -> List[List[bytes]]:
    return [l.split(b",") for l in Path("in.csv").read_bytes().split(b"\n") if l]


def write_csv(lines: List[List[bytes]]) -> None:
    Path("in.csv").write_bytes(b"".join(b",".join(l) + b"\n" for l in lines))


def set_field(line: int, field: int, value: bytes) -> None:
    l = read_csv()
    l[line - 1][field - 1] = value
    write_csv(l)


def edit(fn: Callable[[List[List[bytes]]], None]) -> None:
    l = read_csv()
    fn(l)
    write_csv(l)


def insert_column(at: int, name: bytes, value: bytes) -> None:
    def go(l):
        for k, fields in enumerate(l):
            fields.insert(at - 1, name if k == 0 else value)

    edit(go)


def rename_column(old: bytes, new: bytes) -> None:
    def go(l):
        l[0][l[0].index(old)] = new

    edit(go)


def field(line: int, value: bytes):
    return lambda: set_field(line, 3, value)


# ---------------------------------------------------------------------------------------------
# The cases: what each row needs beyond the fixtures (names it defines, files it changes)
# ---------------------------------------------------------------------------------------------

Setup = Optional[Callable[[], Optional[Dict[str, object]]]]


def with_value(shape, index, value):
    def go():
        bad = np.zeros(shape)
        bad[index] = value
        return {"bad": bad, "big": bad}

    return go


def one_of(name, value):
    return lambda: {name: value}


def float16_overflow():
    with np.errstate(over="ignore"):
        return np.full(8, 70000.0).astype(np.float16)


def header_only(lines):
    del lines[1:]


def singular():
    return {"s": Model.from_urdf("massless-tip.urdf")}


CASES: Dict[str, Setup] = {
    # Models and URDF files (the fixtures).
    "py-urdf-missing-file": None,
    "py-urdf-directory": None,
    "py-urdf-text-as-path": None,
    "py-urdf-string-file-name": None,
    "py-urdf-string-malformed": None,
    "py-urdf-string-type": None,
    "py-urdf-empty-file": None,
    "py-urdf-not-xml": None,
    "py-urdf-unclosed-element": None,
    "py-urdf-mismatched-tag": None,
    "py-urdf-unquoted-attribute": None,
    "py-urdf-nested": None,
    "py-urdf-missing-element": None,
    "py-urdf-not-a-number": None,
    "py-urdf-short-vector": None,
    "py-urdf-unknown-joint-type": None,
    "py-urdf-floating": None,
    "py-urdf-planar": None,
    "py-urdf-spherical": None,
    "py-urdf-no-link": None,
    "py-urdf-several-roots": None,
    "py-urdf-cycle": None,
    "py-urdf-closed-loop": None,
    "py-urdf-duplicate-link": None,
    "py-urdf-duplicate-joint": None,
    "py-urdf-unknown-link": None,
    "py-urdf-zero-axis": None,
    "py-urdf-nan-axis": None,
    "py-urdf-inf-origin": None,
    "py-urdf-negative-mass": None,
    "py-urdf-nan-mass": None,
    "py-urdf-inf-inertia": None,
    "py-urdf-indefinite-inertia": None,
    "py-urdf-triangle-inequality": None,
    "py-urdf-limits-reversed": None,
    "py-urdf-nan-limit": None,
    "py-no-moving-joint": None,
    "py-urdf-path-type": None,
    "py-unknown-builtin": None,
    # Model transformations.
    "py-unknown-root": None,
    "py-unknown-root-close": None,
    "py-root-is-a-joint": None,
    "py-unknown-root-urdf": None,
    "py-lock-unknown-joint": None,
    "py-lock-close-joint": None,
    "py-lock-is-a-link": None,
    "py-lock-nan": None,
    "py-lock-inf": None,
    "py-lock-not-a-number": None,
    "py-lock-not-a-dict": None,
    "py-lock-key-not-a-name": None,
    "py-gravity-shape": None,
    "py-gravity-nan": None,
    "py-gravity-dtype": None,
    # States.
    "py-nan-q": with_value(8, 5, np.nan),
    "py-inf-qd": with_value(8, 2, np.inf),
    "py-minus-inf-tau": with_value(8, 7, -np.inf),
    "py-nan-batch": with_value((4, 8), (3, 5), np.nan),
    "py-float16-overflow": lambda: {"bad": float16_overflow()},
    "py-short": None,
    "py-long": None,
    "py-wrong-width-batch": None,
    "py-derivatives-out-shape": None,
    "py-linearize-dt": None,
    "py-linearize-batch": None,
    "py-quaternion-norm": None,
    "py-floating-velocity-shape": None,
    "py-floating-twice": None,
    "py-contact-unknown-frame": None,
    "py-contact-bad-kind": None,
    "py-contact-empty-list": None,
    "py-contact-negative-damping": None,
    "py-contact-singular-set": None,
    "py-contact-derivatives-singular-set": None,
    "py-impulse-bad-restitution": None,
    "py-contact-inconsistent-motion": None,
    "py-contact-unbalanced-base": None,
    "py-qp-bad-distribution": None,
    "py-qp-fixed-base": None,
    "py-qp-unknown-sole": None,
    "py-qp-negative-friction": None,
    "py-qp-infeasible": None,
    "py-3d": None,
    "py-scalar": None,
    "py-empty": None,
    "py-mismatched-shapes": None,
    "py-mismatched-batches": None,
    "py-complex": None,
    "py-object": None,
    "py-strings": None,
    "py-none": None,
    "py-ragged": None,
    "py-datetime": None,
    "py-structured": None,
    "py-missing-argument": None,
    "py-non-contiguous": None,
    "py-fortran-order": None,
    "py-integers": None,
    "py-empty-batch": None,
    "py-f-ext-shape": None,
    "py-f-ext-batch": None,
    "py-f-ext-nan": with_value((8, 6), (2, 4), np.nan),
    # Dynamics.
    "py-huge-result": with_value(8, 0, 1e200),
    "py-huge-result-batch": with_value((4, 8), (2, 0), 1e200),
    "py-huge-result-aba": one_of("big", np.full(8, 1e308)),
    "py-huge-result-nle": with_value(8, 0, 1e200),
    "py-huge-result-f-ext": one_of("big", np.full((8, 6), 1e308)),
    "py-huge-result-support-wrench": with_value(8, 0, 1e200),
    "py-huge-result-zmp": with_value(8, 0, 1e200),
    "py-huge-angle": None,
    "py-singular-aba": singular,
    "py-singular-crba": singular,
    "py-singular-batch": singular,
    "py-bad-method": None,
    "py-method-type": None,
    "py-unknown-frame": None,
    "py-unknown-joint": None,
    "py-zmp-no-support": None,
    "py-zmp-zero-normal": None,
    "py-zmp-origin-shape": None,
    "py-zmp-zero-gravity": None,
    # Trajectory files.
    "py-read-missing-file": None,
    "py-read-directory": None,
    "py-read-empty-file": lambda: Path("in.csv").write_bytes(b""),
    "py-read-blank-lines-only": lambda: Path("in.csv").write_bytes(b"\n\n\n"),
    "py-read-header-only": lambda: edit(header_only),
    "py-read-too-many-fields": lambda: edit(lambda l: l[2].append(b"0.1")),
    "py-read-too-few-fields": lambda: edit(lambda l: l[2].pop()),
    "py-read-empty-field": field(3, b""),
    "py-read-non-numeric": field(3, b"abc"),
    "py-read-nan": field(3, b"NaN"),
    "py-read-inf": field(3, b"inf"),
    "py-read-minus-inf": field(3, b"-inf"),
    "py-read-huge-value": field(3, b"1e400"),
    "py-read-nan-time": lambda: set_field(3, 1, b"nan"),
    "py-read-not-utf8": field(3, b"\xff"),
    "py-read-unterminated-quote": field(3, b'"0.1'),
    "py-read-duplicate-column": lambda: rename_column(b"time", b"q:CHEST_R_SFE_joint"),
    "py-read-duplicate-time": lambda: insert_column(2, b"time", b"0"),
    "py-trajectory-missing-columns": None,
    "py-trajectory-unknown-column": None,
    "py-write-nan": None,
    "py-write-inf-time": None,
    "py-write-duplicate-column": None,
    "py-write-reserved-column": None,
    "py-write-shape": None,
    "py-write-time-shape": None,
    "py-write-missing-directory": None,
    "py-write-read-only": lambda: (Path("ro.csv").write_bytes(b"old\n"), Path("ro.csv").chmod(0o444)),
    "py-write-directory": None,
    "py-write-not-a-trajectory": None,
    # Generators.
    "py-walk-com-height": None,
    "py-walk-dt": None,
    "py-walk-unknown-parameter": None,
    "py-dance-nan-gain": None,
    "py-dance-rate": None,
}


# ---------------------------------------------------------------------------------------------
# Running
# ---------------------------------------------------------------------------------------------


def nested_urdf() -> str:
    return '<robot name="r">' + '<link name="a">' * 300 + "</link>" * 300 + "</robot>\n"


def prepare(directory: Path) -> None:
    (directory / "adir").mkdir()
    for name, text in FIXTURES.items():
        (directory / name).write_text(text, encoding="utf-8")
    (directory / "nested.urdf").write_text(nested_urdf(), encoding="utf-8")


def snapshot(directory: Path) -> Dict[str, Optional[bytes]]:
    out: Dict[str, Optional[bytes]] = {}
    for root, dirs, files in os.walk(directory):
        for d in dirs:
            out[os.path.relpath(os.path.join(root, d), directory)] = None
        for f in files:
            p = os.path.join(root, f)
            out[os.path.relpath(p, directory)] = Path(p).read_bytes()
    return out


def namespace() -> Dict[str, object]:
    return {
        "np": np,
        "rigidtree": rigidtree,
        "Model": Model,
        "Trajectory": Trajectory,
        "read_trajectory": read_trajectory,
        "write_trajectory": write_trajectory,
        "hoap3": hoap3,
        "m": Model.builtin("hoap3-upper"),
        "z": np.zeros(8),
        "Z": np.zeros((4, 8)),
    }


def is_panic(e: BaseException) -> bool:
    return type(e).__name__ == "PanicException"


def test_every_documented_id_has_a_case_and_every_case_a_row():
    ids = [r["id"] for r in ROWS]
    assert len(ids) > 50, f"only {len(ids)} py rows found in {DOC}"
    duplicates = sorted({i for i in ids if ids.count(i) > 1})
    assert not duplicates, f"documented twice: {duplicates}"
    assert not sorted(set(ids) - set(CASES)), (
        f"documented in docs/ERRORS.md but without a case: {sorted(set(ids) - set(CASES))}"
    )
    assert not sorted(set(CASES) - set(ids)), (
        f"cases without a row in docs/ERRORS.md: {sorted(set(CASES) - set(ids))}"
    )
    assert "in.csv" in FIXTURES and "massless-tip.urdf" in FIXTURES


@pytest.mark.parametrize("row", ROWS, ids=[r["id"] for r in ROWS])
def test_documented_row(row, tmp_path, monkeypatch):
    if row["id"] not in CASES:
        pytest.fail(f"{row['id']}: no case in CASES (see the id test)")
    prepare(tmp_path)
    monkeypatch.chdir(tmp_path)
    ns = namespace()
    setup = CASES[row["id"]]
    if setup is not None:
        names = setup()
        if isinstance(names, dict):
            ns.update(names)
    before = snapshot(tmp_path)
    accepted = row["exception"] == "—"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = eval(row["call"], ns)  # noqa: S307 (the document's own call)
        except BaseException as e:  # noqa: BLE001 (a PanicException is a BaseException)
            assert not is_panic(e), f"a Rust panic reached Python: {e}"
            assert not accepted, f"documented as accepted, raised {type(e).__name__}: {e}"
            expected = eval(row["exception"], ns)  # noqa: S307
            assert type(e) is expected, (
                f"raised {type(e).__module__}.{type(e).__name__}, documented {row['exception']}: {e}"
            )
            message = e.args[0] if isinstance(e, KeyError) else str(e)
            assert message == row["message"], (
                f"message differs\n  documented: {row['message']!r}\n  actual:     {message!r}"
            )
            assert snapshot(tmp_path) == before, "files changed by a call that raised"
            return
    assert accepted, f"documented {row['exception']}, but the call returned {result!r}"
    ns["result"] = result
    ns["warned"] = [str(w.message) for w in caught]
    assert eval(row["message"], ns), f"check {row['message']!r} fails for {result!r}"  # noqa: S307
