"""Types of rigidtree's native module (built from crates/py/src by maturin).

The public names are re-exported by ``rigidtree``; the underscore functions are the native
halves of ``rigidtree.read_trajectory``, ``rigidtree.write_trajectory`` and the generators of
``rigidtree.hoap3``. ``python -m mypy.stubtest rigidtree`` checks this file against the built
module.
"""

import os
from collections.abc import Mapping, Sequence
from typing import Any, Literal, Optional, Union, final, overload

import numpy as np
import numpy.typing as npt

__all__ = [
    "Model",
    "ModelError",
    "DynamicsError",
    "TrajectoryError",
    "_model_from_recipe",
    "_read_trajectory",
    "_write_trajectory",
    "_walk",
    "_walk_defaults",
    "_dance",
    "_dance_defaults",
    "_batch_backend",
    "_animate_html",
    "__version__",
]

__version__: str

_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike
_Path = Union[str, os.PathLike[str]]
_Backend = Literal["auto", "scalar", "lanes4", "lanes8"]
_Reference = Literal["local", "world", "local_world_aligned"]
_ContactKind = Literal["6d", "3d"]

class ModelError(ValueError):
    """A model description or transformation is invalid (bad URDF, unknown name)."""

class DynamicsError(ValueError):
    """Singular joint-space inertia in forward dynamics, a result that is not finite (the
    inputs are too large), or no ZMP."""

    joint: Optional[str]
    sample: Optional[int]

class TrajectoryError(ValueError):
    """A trajectory CSV file breaks the format."""

@final
class Model:
    """An immutable rigid-body tree: fixed to the world at its root link, or with a floating base
    (a free-flyer joint: ``nq = nv + 1``)."""

    @staticmethod
    def from_urdf(
        path: _Path,
        root: Optional[str] = None,
        lock: Optional[Mapping[str, float]] = None,
        gravity: Optional[_ArrayLike] = None,
        floating_base: bool = False,
    ) -> Model: ...
    @staticmethod
    def from_urdf_string(
        xml: str,
        root: Optional[str] = None,
        lock: Optional[Mapping[str, float]] = None,
        gravity: Optional[_ArrayLike] = None,
        floating_base: bool = False,
    ) -> Model: ...
    @staticmethod
    def builtin(name: str) -> Model: ...
    @staticmethod
    def builtin_names() -> list[str]: ...
    def reroot(self, link: str) -> Model: ...
    def lock(self, positions: Mapping[str, float]) -> Model: ...
    def with_gravity(self, gravity: _ArrayLike) -> Model: ...
    def to_urdf(self, robot_name: str = "rigidtree") -> str: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def is_floating(self) -> bool: ...
    @property
    def configuration_names(self) -> list[str]: ...
    @property
    def velocity_names(self) -> list[str]: ...
    @property
    def effort_names(self) -> list[str]: ...
    def with_floating_base(self) -> Model: ...
    def neutral(self) -> _Array: ...
    def integrate(self, q: _ArrayLike, v: _ArrayLike, dt: float = 1.0) -> _Array: ...
    def difference(self, q0: _ArrayLike, q1: _ArrayLike) -> _Array: ...
    def normalize(self, q: _ArrayLike) -> _Array: ...
    @property
    def dof(self) -> int: ...
    @property
    def nbodies(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def link_names(self) -> list[str]: ...
    @property
    def frame_names(self) -> list[str]: ...
    @property
    def root(self) -> str: ...
    @property
    def total_mass(self) -> float: ...
    @property
    def gravity(self) -> _Array: ...
    @property
    def joint_limits(self) -> dict[str, tuple[float, float]]: ...
    @property
    def position_limits(self) -> _Array: ...
    @property
    def velocity_limits(self) -> _Array: ...
    @property
    def effort_limits(self) -> _Array: ...
    def joint_index(self, name: str) -> int: ...
    def inverse_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        f_ext: Optional[_ArrayLike] = None,
        *,
        out: Optional[_Array] = None,
    ) -> _Array: ...
    def rnea(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        f_ext: Optional[_ArrayLike] = None,
        *,
        out: Optional[_Array] = None,
    ) -> _Array: ...
    def mass_matrix(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array: ...
    def crba(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array: ...
    def nonlinear_effects(
        self, q: _ArrayLike, qd: _ArrayLike, *, out: Optional[_Array] = None
    ) -> _Array: ...
    def gravity_torques(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array: ...
    def forward_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        tau: _ArrayLike,
        method: Literal["aba", "crba"] = "aba",
        f_ext: Optional[_ArrayLike] = None,
        *,
        out: Optional[_Array] = None,
    ) -> _Array: ...
    def aba(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        tau: _ArrayLike,
        f_ext: Optional[_ArrayLike] = None,
        *,
        out: Optional[_Array] = None,
    ) -> _Array: ...
    # Derivatives of the dynamics (crates/py/src/derivatives.rs).
    def rnea_derivatives(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        *,
        out: Optional[_Array] = None,
    ) -> tuple[_Array, _Array, _Array]: ...
    def aba_derivatives(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        tau: _ArrayLike,
        *,
        out: Optional[_Array] = None,
    ) -> tuple[_Array, _Array, _Array]: ...
    def linearize(
        self, q: _ArrayLike, qd: _ArrayLike, tau: _ArrayLike, dt: float
    ) -> tuple[_Array, _Array]: ...
    @overload
    def forward_kinematics(self, q: _ArrayLike, frame: None = None) -> dict[str, _Array]: ...
    @overload
    def forward_kinematics(self, q: _ArrayLike, frame: str) -> _Array: ...
    def center_of_mass(self, q: _ArrayLike) -> _Array: ...
    def zmp(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        origin: Optional[_ArrayLike] = None,
        normal: Optional[_ArrayLike] = None,
    ) -> _Array: ...
    def support_wrench(self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike) -> _Array: ...
    # Frames and contacts (crates/py/src/contacts.rs).
    def frame_jacobian(
        self, q: _ArrayLike, frame: str, reference: Optional[_Reference] = "local"
    ) -> _Array: ...
    def frame_velocity(
        self, q: _ArrayLike, qd: _ArrayLike, frame: str, reference: Optional[_Reference] = "local"
    ) -> _Array: ...
    def frame_acceleration(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        frame: str,
        reference: Optional[_Reference] = "local",
        classical: bool = False,
    ) -> _Array: ...
    def contact_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        tau: _ArrayLike,
        contacts: str | Sequence[str],
        kind: Optional[_ContactKind | Sequence[_ContactKind]] = "6d",
        damping: float = 0.0,
    ) -> tuple[_Array, _Array]: ...
    def contact_dynamics_derivatives(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        tau: _ArrayLike,
        contacts: str | Sequence[str],
        kind: Optional[_ContactKind | Sequence[_ContactKind]] = "6d",
        damping: float = 0.0,
    ) -> tuple[_Array, _Array, _Array, _Array, _Array, _Array]: ...
    def impulse_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        contacts: str | Sequence[str],
        restitution: float = 0.0,
        kind: Optional[_ContactKind | Sequence[_ContactKind]] = "6d",
        damping: float = 0.0,
    ) -> tuple[_Array, _Array]: ...
    @overload
    def contact_inverse_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        contacts: str | Sequence[str],
        kind: Optional[_ContactKind | Sequence[_ContactKind]] = "6d",
        distribution: Optional[Literal["min_norm"]] = None,
    ) -> tuple[_Array, _Array]: ...
    @overload
    def contact_inverse_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        contacts: str | Sequence[str] | Sequence[str | Sequence[str]],
        kind: Optional[Literal["6d"]] = "6d",
        *,
        distribution: Literal["qp"],
        friction: float = 0.7,
        soles: Optional[tuple[float, float] | Sequence[float]] = None,
        on_infeasible: Optional[Literal["error", "relax"]] = "error",
    ) -> tuple[_Array, _Array, _Array, Optional[str] | list[Optional[str]]]: ...
    @overload
    def contact_inverse_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        contacts: str | Sequence[str] | Sequence[str | Sequence[str]],
        kind: Optional[Literal["6d"]],
        distribution: Literal["qp"],
        friction: float = 0.7,
        soles: Optional[tuple[float, float] | Sequence[float]] = None,
        on_infeasible: Optional[Literal["error", "relax"]] = "error",
    ) -> tuple[_Array, _Array, _Array, Optional[str] | list[Optional[str]]]: ...
    # centroidal dynamics (crates/py/src/centroidal.rs)
    def centroidal_momentum(self, q: _ArrayLike, qd: _ArrayLike) -> _Array: ...
    def centroidal_momentum_rate(self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike) -> _Array: ...
    def centroidal_momentum_matrix(self, q: _ArrayLike) -> _Array: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __copy__(self) -> Model: ...
    def __deepcopy__(self, memo: object) -> Model: ...
    def __reduce__(self) -> tuple[Any, tuple[str, str, list[tuple[str, Any]]]]: ...

def _model_from_recipe(kind: str, payload: str, steps: list[tuple[str, Any]]) -> Model: ...
def _read_trajectory(
    path: _Path,
) -> tuple[Optional[_Array], Optional[list[str]], list[str], _Array]: ...
def _write_trajectory(
    path: _Path,
    time: Optional[_ArrayLike],
    root: Optional[list[str]],
    columns: list[str],
    data: _ArrayLike,
) -> None: ...
def _walk(params: dict[str, Any]) -> dict[str, Any]: ...
def _walk_defaults() -> dict[str, Any]: ...
def _dance(params: dict[str, Any]) -> dict[str, Any]: ...
def _dance_defaults() -> dict[str, Any]: ...
def _batch_backend(name: Optional[_Backend] = None) -> _Backend: ...
def _animate_html(
    model: Model,
    name: str,
    time: Optional[npt.ArrayLike],
    root: Optional[list[str]],
    columns: list[str],
    data: npt.ArrayLike,
    tau_columns: Optional[list[str]],
    tau_data: Optional[npt.ArrayLike],
    fps: float,
    title: Optional[str],
    model_name: str,
) -> tuple[str, int, int, str, bool, int, list[str]]: ...
