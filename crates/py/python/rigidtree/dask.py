"""Trajectory dynamics on Dask DataFrames: many trajectory files, one cluster.

Optional: ``pip install "./crates/py[dask]"`` (Dask with its DataFrame support, ``distributed``,
pandas and pyarrow). Dask is imported when a function of this module is first called, so
``import rigidtree.dask`` works without it and the call raises an :class:`ImportError` that says
what to install.

A trajectory frame has the columns of the project's trajectory files (``time``, optionally
``root``, then ``q:<joint>``, ``qd:<joint>``, ``qdd:<joint>`` or ``tau:<joint>``, ...) plus an
optional trajectory id column (``trajectory`` by default)::

    import rigidtree
    import rigidtree.dask as rd
    from distributed import Client

    client = Client()                         # or Client("tcp://scheduler:8786")
    model = rigidtree.Model.builtin("hoap3-right")
    df = rd.read_trajectories("runs/*.csv")   # one partition per file, + column "trajectory"
    tau = rd.inverse_dynamics(df, model)      # time, trajectory, tau:<joint> ...
    rd.write_parquet(tau, "out/")             # one Parquet file per partition

Each partition is one call of the batched model method (``Model.inverse_dynamics`` or
``Model.forward_dynamics``: parallel inside the worker, GIL released) on the partition's columns
gathered in model joint order as ``(N, dof)`` float64 arrays. The model travels to the workers
once: it is wrapped in one ``dask.delayed`` graph key that every partition task depends on, so
the scheduler pickles it once (a model pickles as its URDF text or built-in name plus its
transformations) and each worker fetches and keeps one copy.

Inverse dynamics and ABA forward dynamics are bit-identical to calling the model method on the
whole concatenated frame, however the frame is partitioned (the SIMD lanes of the batch path
round exactly like single calls). Forward dynamics through the CRBA is bit-identical when every
partition starts at a multiple of 8 rows of that frame (the lane width); otherwise rows near
partition ends may differ in the last bits (normwise backward error within 1e-13).
``rigidtree._rigidtree._batch_backend("scalar")`` in every process makes any partitioning exact.
"""

from __future__ import annotations

import glob as _glob
import os as _os
import pickle as _pickle
from collections.abc import Iterable as _Iterable
from collections.abc import Sequence as _Sequence
from typing import Any as _Any
from typing import Optional as _Optional
from typing import Union as _Union

import numpy as _np

from . import Model, read_trajectory

__all__ = [
    "inverse_dynamics",
    "forward_dynamics",
    "read_trajectories",
    "write_parquet",
    "trajectory_frame",
]

_INSTALL_HINT = (
    'rigidtree.dask needs Dask: pip install "./crates/py[dask]" '
    '(or: pip install "dask[dataframe]" distributed pandas pyarrow)'
)

_Paths = _Union[str, "_os.PathLike[str]", _Iterable[_Union[str, "_os.PathLike[str]"]]]


def _dask():
    """Imports dask, dask.dataframe and pandas, or raises an ImportError naming the extra."""
    try:
        import dask
        import dask.dataframe as dd
        import pandas as pd
    except ImportError as e:  # pragma: no cover - exercised only without the extra
        raise ImportError(f"{_INSTALL_HINT}; import failed: {e}") from e
    return dask, dd, pd


# --------------------------------------------------------------------------------------------
# Reading and writing


def trajectory_frame(trajectory, trajectory_id: _Optional[str] = None, id_column: str = "trajectory"):
    """A :class:`rigidtree.Trajectory` as a pandas DataFrame with the file's column names.

    Columns: ``time`` and ``root`` (when present), the numeric columns in file order, then
    ``id_column`` holding ``trajectory_id`` (when ``trajectory_id`` is not None).
    """
    _, _, pd = _dask()
    cols = {}
    if trajectory.time is not None:
        cols["time"] = trajectory.time
    if trajectory.root is not None:
        cols["root"] = pd.Series(trajectory.root, dtype=object)
    for k, name in enumerate(trajectory.columns):
        cols[name] = trajectory.data[:, k]
    frame = pd.DataFrame(cols, index=pd.RangeIndex(len(trajectory)))
    if trajectory_id is not None:
        frame[id_column] = pd.Series([trajectory_id] * len(trajectory), dtype=object)
    return frame


def _expand(paths: _Paths) -> list[str]:
    if isinstance(paths, (str, _os.PathLike)):
        p = _os.fspath(paths)
        if _os.path.isdir(p):
            found = sorted(
                _os.path.join(p, f)
                for f in _os.listdir(p)
                if f.endswith((".csv", ".parquet", ".pq"))
            )
        elif _glob.has_magic(p):
            found = sorted(_glob.glob(p))
        else:
            found = [p]
    else:
        found = [_os.fspath(p) for p in paths]
    if not found:
        raise FileNotFoundError(f"no trajectory files match {_os.fspath(paths)!r}"
                                if isinstance(paths, (str, _os.PathLike)) else "no trajectory files given")
    return found


def _file_format(path: str, fmt: _Optional[str]) -> str:
    if fmt is not None:
        if fmt not in ("csv", "parquet"):
            raise ValueError(f"format: expected 'csv', 'parquet' or None, got {fmt!r}")
        return fmt
    return "parquet" if path.endswith((".parquet", ".pq")) else "csv"


def _read_one(path: str, fmt: _Optional[str], id_column: _Optional[str], expected):
    """One trajectory file as a pandas frame (a task of ``read_trajectories``)."""
    _, _, pd = _dask()
    stem = _os.path.splitext(_os.path.basename(path))[0]
    if _file_format(path, fmt) == "parquet":
        frame = pd.read_parquet(path)
        frame = frame.reset_index(drop=True)
        if id_column is not None and id_column not in frame.columns:
            frame[id_column] = pd.Series([stem] * len(frame), dtype=object)
    else:
        frame = trajectory_frame(read_trajectory(path), stem if id_column else None,
                                 id_column or "trajectory")
    if expected is not None:
        missing = [c for c in expected if c not in frame.columns]
        extra = [c for c in frame.columns if c not in expected]
        if missing or extra:
            raise ValueError(
                f"{path}: columns differ from the first file's: "
                f"missing {missing}, unexpected {extra}"
            )
        frame = frame[list(expected)]
    return frame


def read_trajectories(
    paths: _Paths,
    id_column: _Optional[str] = "trajectory",
    format: _Optional[str] = None,
):
    """Reads many trajectory files into one Dask DataFrame, one partition per file.

    Args:
        paths: a glob (``"runs/*.csv"``), a directory (its ``.csv``/``.parquet`` files), one
            path, or a list of paths. Globs and directories are sorted by name.
        id_column: name of the trajectory id column added to every row, holding the file's stem
            (``runs/walk-07.csv`` → ``"walk-07"``); a Parquet file that already has the column
            keeps it. ``None`` adds no column.
        format: ``"csv"`` (the project's trajectory CSV format, read with
            :func:`rigidtree.read_trajectory`), ``"parquet"``, or ``None`` to choose by file
            extension (``.parquet``/``.pq`` → Parquet, anything else → CSV).

    Every file must have the same columns as the first one (which is read once on the client to
    learn them); a file that differs fails its partition with a ``ValueError``. The index of
    every partition starts at 0 (it is not a global index; sort by id and ``time``).
    """
    _, dd, _ = _dask()
    files = _expand(paths)
    meta = _read_one(files[0], format, id_column, None).iloc[:0]
    return dd.from_map(
        _read_one,
        files,
        fmt=format,
        id_column=id_column,
        expected=list(meta.columns),
        meta=meta,
        divisions=None,
        label="read-trajectories",
        enforce_metadata=False,
    )


def write_parquet(df, directory: _Union[str, "_os.PathLike[str]"], **kwargs: _Any) -> list[str]:
    """Writes a Dask DataFrame as Parquet, one file per partition, and returns the file paths.

    Files are ``<directory>/part-00000.parquet``, ``part-00001.parquet``, ... in partition
    order; the index is not written. Extra keyword arguments go to
    ``dask.dataframe.DataFrame.to_parquet`` (e.g. ``compression="zstd"``). The files read back
    with :func:`read_trajectories` (the id column, when present, is kept).
    """
    _dask()
    directory = _os.fspath(directory)
    kwargs.setdefault("write_index", False)
    kwargs.setdefault("name_function", lambda i: f"part-{i:05d}.parquet")
    df.to_parquet(directory, **kwargs)
    return [_os.path.join(directory, kwargs["name_function"](i)) for i in range(df.npartitions)]


# --------------------------------------------------------------------------------------------
# Dynamics


def _model_key(model):
    """The model as one delayed graph key (a Delayed or distributed Future is used as it is)."""
    dask, _, _ = _dask()
    if isinstance(model, Model):
        token = dask.base.tokenize(_pickle.dumps(model))
        return dask.delayed(model, name=f"rigidtree-model-{token}", pure=True)
    return model


def _passthrough(df, id_column: _Optional[str], passthrough: _Optional[_Sequence[str]]) -> list[str]:
    if passthrough is not None:
        missing = [c for c in passthrough if c not in df.columns]
        if missing:
            raise KeyError("passthrough: missing columns " + ", ".join(map(repr, missing)))
        return list(passthrough)
    return [c for c in ("time", "root", id_column) if c is not None and c in df.columns]


def _check_columns(df, quantities: _Sequence[str], joints: _Sequence[str]) -> None:
    have = set(df.columns)
    missing = [f"{q}:{j}" for q in quantities for j in joints if f"{q}:{j}" not in have]
    if missing:
        raise KeyError("missing columns " + ", ".join(map(repr, missing)))


def _gather(frame, quantity: str, joints: _Sequence[str]) -> _np.ndarray:
    cols = [f"{quantity}:{j}" for j in joints]
    return _np.ascontiguousarray(frame[cols].to_numpy(dtype=_np.float64))


def _apply(frame, model, method: str, inputs: _Sequence[str], output: str,
           joints: _Sequence[str], passthrough: _Sequence[str], kwargs: dict):
    """One partition: one batched model call (a task of inverse/forward_dynamics)."""
    _, _, pd = _dask()
    args = [_gather(frame, q, joints) for q in inputs]
    if len(frame):
        values = getattr(model, method)(*args, **kwargs)
    else:
        values = _np.zeros((0, len(joints)))
    out = pd.DataFrame({c: frame[c] for c in passthrough}, index=frame.index)
    result = pd.DataFrame(values, columns=[f"{output}:{j}" for j in joints], index=frame.index)
    return pd.concat([out, result], axis=1)


def _run(df, model, method, inputs, output, id_column, passthrough, kwargs):
    _, _, pd = _dask()
    if not isinstance(model, Model):
        raise TypeError(f"model: expected a rigidtree.Model, got {type(model).__name__}")
    joints = list(model.joint_names)
    _check_columns(df, inputs, joints)
    keep = _passthrough(df, id_column, passthrough)
    meta = pd.concat(
        [
            df._meta[keep],
            pd.DataFrame(
                {f"{output}:{j}": pd.Series([], dtype=_np.float64) for j in joints},
                index=df._meta.index,
            ),
        ],
        axis=1,
    )
    return df.map_partitions(
        _apply,
        _model_key(model),
        method,
        list(inputs),
        output,
        joints,
        keep,
        dict(kwargs),
        meta=meta,
        align_dataframes=False,
    )


def inverse_dynamics(
    df,
    model: Model,
    id_column: _Optional[str] = "trajectory",
    passthrough: _Optional[_Sequence[str]] = None,
):
    """RNEA on every row of a Dask DataFrame: columns ``q:``, ``qd:``, ``qdd:<joint>`` → ``tau:``.

    Args:
        df: a Dask DataFrame with the columns ``q:<joint>``, ``qd:<joint>`` and ``qdd:<joint>``
            for every joint of ``model`` (any order, other columns allowed).
        model: the :class:`rigidtree.Model`; shipped to the workers once (one graph key).
        id_column: the trajectory id column, passed through when present.
        passthrough: the columns copied to the result; by default ``time``, ``root`` and
            ``id_column``, those of them that ``df`` has.

    Returns:
        A lazy Dask DataFrame with the same partitions and index: the passthrough columns, then
        ``tau:<joint>`` in model joint order (float64).

    Raises:
        KeyError: (immediately) columns are missing; all of them are named.
    """
    return _run(df, model, "inverse_dynamics", ("q", "qd", "qdd"), "tau", id_column,
                passthrough, {})


def forward_dynamics(
    df,
    model: Model,
    method: str = "aba",
    id_column: _Optional[str] = "trajectory",
    passthrough: _Optional[_Sequence[str]] = None,
):
    """Forward dynamics on every row: columns ``q:``, ``qd:``, ``tau:<joint>`` → ``qdd:<joint>``.

    ``method`` is ``"aba"`` or ``"crba"`` (as in :meth:`rigidtree.Model.forward_dynamics`); the
    other arguments and the result are as in :func:`inverse_dynamics`. A singular joint-space
    inertia raises :class:`rigidtree.DynamicsError` when the result is computed.
    """
    if method not in ("aba", "crba"):
        raise ValueError(f"method: expected 'aba' or 'crba', got {method!r}")
    return _run(df, model, "forward_dynamics", ("q", "qd", "tau"), "qdd", id_column,
                passthrough, {"method": method})


def __dir__() -> list[str]:
    """``dir(rigidtree.dask)``: the public API only (``__all__``)."""
    return sorted(__all__)
