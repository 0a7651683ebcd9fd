"""``rigidtree.animate``: the self-contained HTML page of ``rigidtree animate``, from Python.

The page is built by the same Rust code as the command line (the ``rigidtree-animate`` crate):
the engine computes every link's world pose, the centre of mass, the ZMP and the torques when
the page is written, and the page holds its own WebGL player (no network needed to open it).
A model loaded from URDF is drawn with its ``<visual>`` boxes, cylinders and spheres.
"""
from __future__ import annotations

import os
import tempfile
import warnings
from typing import Mapping, Optional, Union

import numpy as np

from ._rigidtree import Model, _animate_html


class Animation:
    """A written page. In Jupyter it shows itself inline (``_repr_html_``).

    Attributes:
        html: the page (str).
        path: the file it was written to, or ``None``.
        frames, rows: frames in the page and rows of the trajectory.
        torques: ``"none"``, ``"given"`` (``tau:`` columns) or ``"rnea"`` (computed).
        zmp: whether the page shows the ZMP and the support polygon.
        shapes: the URDF visual primitives (boxes, cylinders, spheres) drawn.
    """

    __slots__ = ("html", "path", "frames", "rows", "torques", "zmp", "shapes")

    def __init__(self, html, path, frames, rows, torques, zmp, shapes=0):
        self.html, self.path = html, path
        self.frames, self.rows, self.torques, self.zmp = frames, rows, torques, zmp
        self.shapes = shapes

    def __repr__(self) -> str:
        where = f"path={self.path!r}, " if self.path else ""
        return (
            f"Animation({where}frames={self.frames}, rows={self.rows}, "
            f"torques={self.torques!r}, zmp={self.zmp}, shapes={self.shapes}, "
            f"bytes={len(self.html)})"
        )

    def _repr_html_(self) -> str:
        # The page in an isolated frame (its script and style stay inside it).
        from html import escape

        return (
            f'<iframe srcdoc="{escape(self.html, quote=True)}" '
            'style="width:100%;height:520px;border:1px solid #ccd" '
            'sandbox="allow-scripts"></iframe>'
        )


def _columns(obj, what: str):
    """(time, root, columns, data) of a Trajectory or a mapping of arrays."""
    from . import Trajectory

    if isinstance(obj, Trajectory):
        return obj.time, obj.root, obj.columns, obj.data
    if isinstance(obj, Mapping):
        if "columns" in obj and "data" in obj:
            t = Trajectory(obj["columns"], obj["data"], time=obj.get("time"), root=obj.get("root"))
            return t.time, t.root, t.columns, t.data
        raise ValueError(
            f"{what}: a mapping needs keys 'columns' and 'data' (and optionally 'time', 'root'); "
            "for arrays per quantity use Trajectory.from_quantities(model, q=Q, ...)"
        )
    raise TypeError(f"{what}: expected a Trajectory or a mapping, got {type(obj).__name__}")


def animate(
    model: Model,
    trajectory,
    path: Union[None, str, "os.PathLike[str]"] = None,
    *,
    tau=None,
    fps: float = 30.0,
    title: Optional[str] = None,
) -> Animation:
    """Writes (or returns) the HTML page that plays ``trajectory`` of ``model`` in 3D.

    Args:
        model: the :class:`Model`.
        trajectory: a :class:`Trajectory` (``q:<joint>`` columns, optionally ``qd:``/``qdd:``
            for the ZMP and the torques by RNEA, ``tau:``, ``time`` and ``root``), a mapping with
            ``columns`` and ``data``, or an ``(N, dof)`` array of joint positions.
        path: the output file; ``None`` writes nothing (in Jupyter the returned object shows
            the page inline).
        tau: optional torques: a :class:`Trajectory` with ``tau:<joint>`` columns of the same
            rows, or an ``(N, dof)`` array.
        fps: frames per second of the poses kept in the page.
        title: the page title.

    Returns:
        An :class:`Animation` (``.html``, ``.path``, ``.frames``, ...).

    Raises:
        rigidtree.TrajectoryError: columns missing for the model, a bad ``root``, times out of
            order; ValueError: bad shapes or ``fps``; OSError: the file cannot be written (no
            file is left behind).
    """
    from . import Trajectory

    if isinstance(trajectory, (np.ndarray, list, tuple)):
        trajectory = Trajectory.from_quantities(model, q=trajectory)
    time, root, columns, data = _columns(trajectory, "trajectory")
    tau_columns = tau_data = None
    if tau is not None:
        if isinstance(tau, (np.ndarray, list, tuple)):
            tau = Trajectory.from_quantities(model, tau=tau)
        _, _, tau_columns, tau_data = _columns(tau, "tau")
    if not (isinstance(fps, (int, float)) and np.isfinite(fps) and fps > 0):
        raise ValueError(f"fps: {fps!r} is not a positive number of frames per second")
    name = "trajectory"
    html, frames, rows, torques, zmp, shapes, left_out = _animate_html(
        model,
        name,
        time,
        root,
        list(columns),
        np.ascontiguousarray(data, dtype=np.float64),
        None if tau_columns is None else list(tau_columns),
        None if tau_data is None else np.ascontiguousarray(tau_data, dtype=np.float64),
        float(fps),
        title,
        "model",
    )
    for line in left_out:
        warnings.warn(f"URDF visual: {line}", stacklevel=2)
    out = None
    if path is not None:
        out = os.fspath(path)
        _write_atomic(out, html)
    return Animation(html, out, frames, rows, torques, zmp, shapes)


def _write_atomic(path: str, text: str) -> None:
    """Writes through a temporary file beside ``path``, renamed over it when complete."""
    directory = os.path.dirname(os.path.abspath(path))
    fd, temp = tempfile.mkstemp(prefix=".rigidtree-", suffix=".html.tmp", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(temp, path)
    except BaseException:
        try:
            os.unlink(temp)
        except OSError:
            pass
        raise
