"""rigidtree: rigid-body tree dynamics (RNEA, CRBA, ABA) from a Rust engine.

The main class is :class:`Model`, an immutable kinematic tree fixed to the world at its root
link, loaded from a URDF file (``Model.from_urdf``) or text (``Model.from_urdf_string``), or
built in (``Model.builtin("hoap3-right")``).
The algorithms are its methods::

    import numpy as np
    import rigidtree

    model = rigidtree.Model.from_urdf("models/hoap3.urdf")
    q = np.zeros(model.dof)
    tau = model.rnea(q, q, q)                  # inverse dynamics, shape (dof,)
    H = model.mass_matrix(q)                   # (dof, dof)
    qdd = model.aba(q, q, tau)                 # forward dynamics
    Q = np.random.default_rng(0).uniform(-1, 1, (10_000, model.dof))
    TAU = model.rnea(Q, Q, Q)                  # a batch: (10000, dof), in parallel, GIL released

Every method takes one state, arrays of shape ``(dof,)``, or a batch of ``N`` states, shape
``(N, dof)``, and returns the matching shape. Conventions: SI units; joint order
``model.joint_names``; spatial vectors ``[angular; linear]``; gravity ``(0, 0, -9.81)`` m/s² in
the root frame unless set.

Errors: ``ValueError`` for a wrong shape, dtype, NaN or infinity (naming the argument);
:class:`ModelError` for a bad model description or an unknown name; :class:`DynamicsError` for a
singular joint-space inertia in forward dynamics or a result that is not finite (inputs so large
that the computation overflows); :class:`TrajectoryError` for a malformed trajectory CSV file.
All three are ``ValueError`` subclasses. A missing URDF or trajectory file raises
``FileNotFoundError``. Every class of bad input and its exact message:
``docs/ERRORS.md`` in the repository.

Trajectory files (the CSV format of the ``rigidtree`` command line) are read and written by
:func:`read_trajectory` and :func:`write_trajectory` as :class:`Trajectory` objects.

Kinematics and balance: ``forward_kinematics`` (4×4 poses of every link and frame),
``center_of_mass``, ``zmp`` (multibody zero-moment point) and ``support_wrench``.

The HOAP-3 models and the paper's generators (``walk``, ``dance``) are in the submodule
:mod:`rigidtree.hoap3`.
"""

from __future__ import annotations

import os as _os
from collections.abc import Iterable as _Iterable
from collections.abc import Mapping as _Mapping
from collections.abc import Sequence as _Sequence
from typing import TYPE_CHECKING as _TYPE_CHECKING
from typing import Optional as _Optional
from typing import Any as _Any
from typing import Union as _Union

import numpy as _np

from ._rigidtree import (
    DynamicsError,
    Model,
    ModelError,
    TrajectoryError,
    __version__,
    _read_trajectory,
    _write_trajectory,
)

if _TYPE_CHECKING:
    import numpy.typing as _npt

__all__ = [
    "Model",
    "ModelError",
    "DynamicsError",
    "TrajectoryError",
    "Trajectory",
    "read_trajectory",
    "write_trajectory",
    "hoap3",
    "animate",
    "Animation",
    "__version__",
]


class Trajectory:
    """A whole trajectory in memory: the content of one trajectory CSV file.

    Attributes:
        time: the ``time`` column, a float64 array of shape ``(N,)``, or ``None`` if the file
            has no ``time`` column.
        root: the ``root`` column (the link or frame each row's tree is fixed at), a list of
            ``N`` str (``""`` for an empty field), or ``None`` if the file has none.
        columns: the numeric column names (every column but ``time`` and ``root``) in file
            order, e.g. ``"q:R_KN_joint"``; per-joint columns are ``"<quantity>:<joint>"`` with
            quantity ``q``, ``qd``, ``qdd`` or ``tau``.
        data: the numeric values, a float64 array of shape ``(N, len(columns))``.
    """

    __slots__ = ("time", "root", "columns", "data")

    def __init__(
        self,
        columns: _Sequence[str],
        data: _npt.ArrayLike,
        time: _Optional[_npt.ArrayLike] = None,
        root: _Optional[_Sequence[str]] = None,
    ) -> None:
        self.columns: list[str] = [str(c) for c in columns]
        arr = _np.asarray(data, dtype=_np.float64)
        if arr.ndim == 1 and arr.size == 0:
            arr = arr.reshape(0, len(self.columns))
        if arr.ndim != 2 or arr.shape[1] != len(self.columns):
            raise ValueError(
                f"data: expected shape (N, {len(self.columns)}) (one column per name in "
                f"columns), got {arr.shape}"
            )
        self.data: _np.ndarray = arr
        self.time: _Optional[_np.ndarray] = (
            None if time is None else _np.asarray(time, dtype=_np.float64)
        )
        if self.time is not None and self.time.shape != (arr.shape[0],):
            raise ValueError(
                f"time: expected shape ({arr.shape[0]},) (one per row of data), "
                f"got {self.time.shape}"
            )
        self.root: _Optional[list[str]] = None if root is None else [str(r) for r in root]
        if self.root is not None and len(self.root) != arr.shape[0]:
            raise ValueError(
                f"root: expected {arr.shape[0]} names (one per row of data), got {len(self.root)}"
            )

    @classmethod
    def from_quantities(
        cls,
        joints: _Union[_Sequence[str], Model],
        time: _Optional[_npt.ArrayLike] = None,
        root: _Optional[_Sequence[str]] = None,
        **quantities: _npt.ArrayLike,
    ) -> "Trajectory":
        """Builds a trajectory from per-joint arrays.

        Args:
            joints: the joint names (or a :class:`Model`, for its ``joint_names``).
            time: optional ``(N,)`` times.
            root: optional ``N`` root names.
            **quantities: arrays of shape ``(N, len(joints))`` by quantity name, e.g.
                ``q=Q, qd=QD, qdd=QDD``; they become columns ``"q:<joint>"`` and so on, in the
                order given.

        Example:
            ``Trajectory.from_quantities(model, time=t, q=Q, qd=QD, qdd=QDD)``
        """
        names = list(joints.joint_names if isinstance(joints, Model) else joints)
        columns: list[str] = []
        blocks = []
        rows = None
        for quantity, values in quantities.items():
            arr = _np.asarray(values, dtype=_np.float64)
            if arr.ndim != 2 or arr.shape[1] != len(names):
                raise ValueError(
                    f"{quantity}: expected shape (N, {len(names)}), got {arr.shape}"
                )
            if rows is not None and arr.shape[0] != rows:
                raise ValueError(f"{quantity}: expected {rows} rows, got {arr.shape[0]}")
            rows = arr.shape[0]
            columns.extend(f"{quantity}:{j}" for j in names)
            blocks.append(arr)
        if rows is None:
            rows = 0 if time is None else len(_np.asarray(time))
        data = _np.hstack(blocks) if blocks else _np.zeros((rows, 0))
        return cls(columns, data, time=time, root=root)

    def __len__(self) -> int:
        """The number of rows ``N``."""
        return int(self.data.shape[0])

    def __repr__(self) -> str:
        return (
            f"Trajectory(rows={len(self)}, columns={len(self.columns)}, "
            f"time={'yes' if self.time is not None else 'no'}, "
            f"root={'yes' if self.root is not None else 'no'})"
        )

    def column(self, name: str) -> _np.ndarray:
        """The numeric column ``name``, shape ``(N,)`` (a copy).

        Raises:
            KeyError: no such column.
        """
        try:
            k = self.columns.index(name)
        except ValueError:
            raise KeyError(f"no column named {name!r}") from None
        return self.data[:, k].copy()

    def values(self, quantity: str, joints: _Union[_Iterable[str], Model]) -> _np.ndarray:
        """The columns ``"<quantity>:<joint>"`` for every joint, shape ``(N, len(joints))``.

        Args:
            quantity: ``"q"``, ``"qd"``, ``"qdd"``, ``"tau"``, ...
            joints: joint names in the order wanted, or a :class:`Model` (its
                ``joint_names``), so that ``traj.values("q", model)`` is ready for
                ``model.rnea``.

        Raises:
            KeyError: some columns are missing (all of them are named).
        """
        names = list(joints.joint_names if isinstance(joints, Model) else joints)
        index = {c: k for k, c in enumerate(self.columns)}
        wanted = [f"{quantity}:{j}" for j in names]
        missing = [c for c in wanted if c not in index]
        if missing:
            raise KeyError("missing columns " + ", ".join(repr(c) for c in missing))
        return _np.ascontiguousarray(self.data[:, [index[c] for c in wanted]])

    def to_dict(self) -> dict[str, object]:
        """``{"time": ..., "root": ..., "columns": ..., "data": ...}``."""
        return {"time": self.time, "root": self.root, "columns": self.columns, "data": self.data}


def read_trajectory(path: _Union[str, "_os.PathLike[str]"]) -> Trajectory:
    """Reads a trajectory CSV file (the ``rigidtree`` command line's format) into memory.

    The file needs a header row; ``time`` and ``root`` columns are optional; every other column
    must hold finite numbers in every row.

    Raises:
        TrajectoryError: the file breaks the format (the message names file, line and column).
        FileNotFoundError, OSError: the file cannot be read.
    """
    time, root, columns, data = _read_trajectory(_os.fspath(path))
    return Trajectory(columns, data, time=time, root=root)


def write_trajectory(
    path: _Union[str, "_os.PathLike[str]"],
    trajectory: _Union[Trajectory, _Mapping[str, object]],
) -> None:
    """Writes a trajectory CSV file atomically (a failed write leaves no file).

    Columns are ``time`` (if present), ``root`` (if present), then ``trajectory.columns``;
    numbers are written in the shortest form that reads back to the same float64, so
    ``read_trajectory(write_trajectory(...))`` is lossless.

    Args:
        path: the output file (``"-"`` is standard output).
        trajectory: a :class:`Trajectory`, or a mapping with keys ``columns``, ``data`` and
            optionally ``time`` and ``root``.

    Raises:
        ValueError: shapes do not fit (``data`` is not ``(N, len(columns))``, ...).
        TrajectoryError: a value is NaN or infinite.
        OSError: the file cannot be written.
    """
    if not isinstance(trajectory, Trajectory):
        if not isinstance(trajectory, _Mapping):
            raise TypeError("trajectory: expected a Trajectory or a mapping")
        fields: _Mapping[str, _Any] = trajectory
        trajectory = Trajectory(
            fields["columns"],
            fields["data"],
            time=fields.get("time"),
            root=fields.get("root"),
        )
    _write_trajectory(
        _os.fspath(path), trajectory.time, trajectory.root, trajectory.columns, trajectory.data
    )


from . import hoap3  # noqa: E402  (the submodule needs Model defined above)
from ._animate import Animation, animate  # noqa: E402


def __dir__() -> list[str]:
    """``dir(rigidtree)``: the public API only (``__all__``), not the helpers it imports."""
    return sorted(__all__)
