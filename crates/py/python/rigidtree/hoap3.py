"""The Fujitsu HOAP-3 humanoid: built-in models and the paper's two trajectory generators.

Models (all fixed to the world at their root link; see ``Model.builtin``):

* ``"hoap3"``: the whole robot, fixed at the waist, upright (26 DoF);
* ``"hoap3-upper"``: the two 4-DoF arms, fixed at the chest (8 DoF);
* ``"hoap3-right"``, ``"hoap3-left"``: the whole body in single support, fixed at the right or
  left sole, wrists and head roll locked (23 DoF).

Generators (the Rust ``hoap3`` crate, run with the GIL released):

* :func:`walk`: Kajita's ZMP preview-control walk for the 23-DoF model;
* :func:`dance`: the upper-body dance through the paper's arm IK, for ``"hoap3-upper"``.

Both return a :class:`Motion`, whose ``q``, ``qd``, ``qdd`` feed ``Model`` methods directly.
"""

from __future__ import annotations

from typing import Any as _Any
from typing import Optional as _Optional

import numpy as _np

from . import _rigidtree
from ._rigidtree import Model
from . import Trajectory  # bound in __init__ before this submodule is imported

__all__ = ["MODELS", "model", "Motion", "walk", "dance", "walk_defaults", "dance_defaults"]

#: The names accepted by :func:`model` and ``Model.builtin``.
MODELS: tuple[str, ...] = ("hoap3", "hoap3-upper", "hoap3-right", "hoap3-left", "hoap3-floating")


def model(name: str = "hoap3") -> Model:
    """The built-in HOAP-3 model ``name`` (one of :data:`MODELS`); same as ``Model.builtin``.

    Raises:
        ModelError: unknown name.
    """
    return Model.builtin(name)


class Motion:
    """A generated joint trajectory and the generator's diagnostics.

    Attributes:
        joint_names: the joints of the columns of ``q``, ``qd``, ``qdd`` (the joint order of the
            model the generator targets: ``"hoap3-right"`` for the walk, ``"hoap3-upper"`` for
            the dance).
        time: sample times (s), shape ``(N,)``, starting at 0.
        q, qd, qdd: joint positions, velocities, accelerations, shape ``(N, len(joint_names))``
            (rad, rad/s, rad/s²).
        root: per sample, the link or frame the tree is fixed at (the walk's support sole,
            ``"R_FOOT"`` or ``"L_FOOT"``), or ``None``.
        contacts: for ``walk(floating_base=True)``, per sample the soles on the ground
            (``"R_FOOT"``, ``"L_FOOT"`` or ``"R_FOOT+L_FOOT"``); else ``None``. Then ``q`` has
            the ``nq = 30`` coordinates of ``"hoap3-floating"`` (``configuration_names``) and
            ``qd``, ``qdd`` its ``nv = 29`` (``velocity_names``).
        diagnostics: generator-specific arrays and numbers (see :func:`walk`, :func:`dance`).
    """

    __slots__ = (
        "joint_names",
        "time",
        "q",
        "qd",
        "qdd",
        "root",
        "contacts",
        "configuration_names",
        "velocity_names",
        "diagnostics",
    )

    def __init__(self, raw: dict[str, _Any]) -> None:
        raw = dict(raw)
        self.joint_names: list[str] = list(raw.pop("joint_names"))
        self.time: _np.ndarray = raw.pop("time")
        self.q: _np.ndarray = raw.pop("q")
        self.qd: _np.ndarray = raw.pop("qd")
        self.qdd: _np.ndarray = raw.pop("qdd")
        self.root: _Optional[list[str]] = raw.pop("root")
        self.contacts: _Optional[list[str]] = raw.pop("contacts", None)
        self.configuration_names: list[str] = list(raw.pop("configuration_names", self.joint_names))
        self.velocity_names: list[str] = list(raw.pop("velocity_names", self.joint_names))
        self.diagnostics: dict[str, _Any] = raw

    def __len__(self) -> int:
        """The number of samples ``N``."""
        return int(self.time.shape[0])

    def __repr__(self) -> str:
        duration = float(self.time[-1]) if len(self) else 0.0
        return f"Motion(samples={len(self)}, joints={len(self.joint_names)}, duration={duration:g} s)"

    def trajectory(self, stride: int = 1) -> Trajectory:
        """As a :class:`Trajectory` (columns ``q:<joint>``, ``qd:<joint>``, ``qdd:<joint>``, with
        ``time`` and, for the walk, ``root``), keeping every ``stride``-th sample; ready for
        ``write_trajectory``."""
        if stride < 1:
            raise ValueError(f"stride: must be at least 1, got {stride}")
        s = slice(None, None, stride)
        if self.contacts is not None:
            # Floating base: q and its rates have different coordinate names.
            columns = (
                [f"q:{n}" for n in self.configuration_names]
                + [f"qd:{n}" for n in self.velocity_names]
                + [f"qdd:{n}" for n in self.velocity_names]
            )
            data = _np.hstack([self.q[s], self.qd[s], self.qdd[s]])
            return Trajectory(columns, data, time=self.time[s])
        return Trajectory.from_quantities(
            self.joint_names,
            time=self.time[s],
            root=None if self.root is None else self.root[s],
            q=self.q[s],
            qd=self.qd[s],
            qdd=self.qdd[s],
        )


def walk_defaults() -> dict[str, _Any]:
    """The default :func:`walk` parameters (the paper's gait on HOAP-3)."""
    return dict(_rigidtree._walk_defaults())


def walk(**params: _Any) -> Motion:
    """Generates the paper's walk: footsteps → ZMP reference → preview-control CoM → whole-body
    IK → q, q̇, q̈ of the 23 joints of ``Model.builtin("hoap3-right")`` (its joint order), with
    the support sole as ``root`` per sample. For the dynamics of a sample whose root is
    ``"L_FOOT"``, use ``Model.builtin("hoap3-left")`` with the columns mapped by joint name (the
    two models have the same joints in different orders).

    Keyword arguments override :func:`walk_defaults` (SI units): ``steps``, ``step_length``,
    ``step_width``, ``com_height``, ``preview_time``, ``preview_r``, ``dt``, ``single_support``,
    ``double_support``, ``initial_stand``, ``final_stand``, ``swing_height``, ``first_swing``
    (``"left"`` or ``"right"``), ``arm_posture`` (4 angles, right arm), ``min_knee``.

    ``floating_base=True`` gives the same gait for ``Model.builtin("hoap3-floating")``: ``q``
    ``(N, 30)`` holds the WAIST pose in the world and the 23 joints, ``qd``, ``qdd`` ``(N, 29)``
    the base's ``[ω; v]`` (WAIST frame) and the joint rates, all exact from the generator's own
    kinematics (the soles on the ground do not move), and ``contacts`` the soles on the ground
    per sample (as ``rigidtree generate walk --floating-base``, ``data/walk_floating.csv``).

    Diagnostics (world frame: x forward, y left, z up, ground z = 0), each ``(N, 3)`` unless
    said: ``zmp`` (multibody ZMP from the trajectory's q, q̇, q̈), ``zmp_reference``,
    ``cart_zmp``, ``com``, ``com_reference``, ``pelvis``, ``feet`` ``(N, 2, 3)`` (right, left).

    Raises:
        ValueError: an unknown or out-of-range parameter, or a gait that cannot be generated
            (e.g. an infeasible CoM height), with the generator's reason.
    """
    return Motion(_rigidtree._walk(params))


def dance_defaults() -> dict[str, _Any]:
    """The default :func:`dance` parameters."""
    return dict(_rigidtree._dance_defaults())


def dance(**params: _Any) -> Motion:
    """Generates the upper-body dance: 12 hand-target primitives through the paper's
    null-space arm IK, q, q̇, q̈ of the 8 joints of ``Model.builtin("hoap3-upper")`` (right arm,
    then left arm).

    Keyword arguments override :func:`dance_defaults`: ``rate_hz``, ``gain_k``,
    ``limit_gain_kl`` (0 switches the joint-limit term off), ``damping``, ``rest_posture``
    (8 angles), ``start_limit_gain_kl``.

    Diagnostics: ``hand_targets`` ``(N, 2, 3)`` (right, left; chest frame, m),
    ``tracking_error`` ``(N, 2)`` (m), ``max_tracking_error``, ``min_singular_value`` (m),
    ``start_posture`` ``(8,)``, ``min_limit_margin``, ``within_limits``.

    Raises:
        ValueError: an unknown or out-of-range parameter, or an IK failure, with the reason.
    """
    return Motion(_rigidtree._dance(params))


def __dir__() -> list[str]:
    """``dir(rigidtree.hoap3)``: the public API only (``__all__``)."""
    return sorted(__all__)
