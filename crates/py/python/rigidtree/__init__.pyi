"""Type stubs of the rigidtree package (the native classes live in rigidtree._rigidtree)."""

import os
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union, final, overload

import numpy as np
import numpy.typing as npt

from . import hoap3 as hoap3
from ._animate import Animation as Animation, animate as animate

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

__version__: str

_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike
_Path = Union[str, "os.PathLike[str]"]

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
    """An immutable rigid-body tree fixed to the world at its root link.

    Every dynamics method takes one state (arrays of shape ``(dof,)``) or a batch of ``N``
    states (``(N, dof)``) and returns the matching shape; batches run in parallel with the GIL
    released.
    """

    @staticmethod
    def from_urdf(
        path: _Path,
        root: Optional[str] = None,
        lock: Optional[Mapping[str, float]] = None,
        gravity: Optional[_ArrayLike] = None,
    ) -> "Model":
        """Loads a URDF file; optional lock (first), re-root, gravity (root frame, m/s²)."""
    @staticmethod
    def builtin(name: str) -> "Model":
        """``"hoap3"``, ``"hoap3-upper"``, ``"hoap3-right"`` or ``"hoap3-left"``."""
    @staticmethod
    def builtin_names() -> List[str]:
        """The names accepted by ``builtin``."""
    def reroot(self, link: str) -> "Model":
        """A new model fixed to the world at ``link`` (a link or frame name)."""
    def lock(self, positions: Mapping[str, float]) -> "Model":
        """A new model with the given joints welded at the given positions."""
    def with_gravity(self, gravity: _ArrayLike) -> "Model":
        """A new model with another gravity vector (m/s², root coordinates)."""
    def to_urdf(self, robot_name: str = "rigidtree") -> str:
        """The model as URDF text with the same dynamics."""
    @property
    def dof(self) -> int:
        """Number of degrees of freedom (= ``nbodies``)."""
    @property
    def nbodies(self) -> int:
        """Number of moving bodies (= ``dof``); the first axis of ``f_ext``."""
    @property
    def joint_names(self) -> List[str]:
        """Joint names in model order (the columns of q, qd, qdd, tau)."""
    @property
    def link_names(self) -> List[str]:
        """Moving link names in model order (the rows of f_ext)."""
    @property
    def frame_names(self) -> List[str]:
        """Names reported by ``forward_kinematics``: root, moving links, fixed frames."""
    @property
    def root(self) -> str:
        """The root link's name."""
    @property
    def total_mass(self) -> float:
        """Total mass in kg, root link included."""
    @property
    def gravity(self) -> _Array:
        """Gravity (3,) in m/s², root coordinates."""
    @property
    def joint_limits(self) -> Dict[str, Tuple[float, float]]:
        """``{joint: (lower, upper)}``; ``(-inf, inf)`` where not given."""
    @property
    def position_limits(self) -> _Array:
        """(dof, 2) lower and upper position limits; ``-inf``/``inf`` where not given."""
    @property
    def velocity_limits(self) -> _Array:
        """(dof,) speed limits; ``inf`` where not given."""
    @property
    def effort_limits(self) -> _Array:
        """(dof,) effort limits; ``inf`` where not given."""
    def joint_index(self, name: str) -> int:
        """Index of a joint in model order."""
    def inverse_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        f_ext: Optional[_ArrayLike] = None,
        *,
        out: Optional[_Array] = None,
    ) -> _Array:
        """RNEA: tau (dof,) or (N, dof); f_ext (nbodies, 6) or (N, nbodies, 6), link frames.

        ``out``: a float64, C-contiguous array of the result's shape to write into and return."""
    def rnea(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        f_ext: Optional[_ArrayLike] = None,
        *,
        out: Optional[_Array] = None,
    ) -> _Array:
        """Alias of ``inverse_dynamics``."""
    def mass_matrix(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """CRBA: H (dof, dof) or (N, dof, dof)."""
    def crba(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """Alias of ``mass_matrix``."""
    def nonlinear_effects(
        self, q: _ArrayLike, qd: _ArrayLike, *, out: Optional[_Array] = None
    ) -> _Array:
        """C(q, qd) = ID(q, qd, 0): (dof,) or (N, dof)."""
    def gravity_torques(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """G(q) = ID(q, 0, 0): (dof,) or (N, dof)."""
    def forward_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        tau: _ArrayLike,
        method: str = "aba",
        f_ext: Optional[_ArrayLike] = None,
        *,
        out: Optional[_Array] = None,
    ) -> _Array:
        """qdd (dof,) or (N, dof) by ``"aba"`` or ``"crba"``; raises DynamicsError if singular."""
    def aba(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        tau: _ArrayLike,
        f_ext: Optional[_ArrayLike] = None,
        *,
        out: Optional[_Array] = None,
    ) -> _Array:
        """Alias of ``forward_dynamics(..., method="aba")``."""
    @overload
    def forward_kinematics(self, q: _ArrayLike, frame: None = None) -> Dict[str, _Array]: ...
    @overload
    def forward_kinematics(self, q: _ArrayLike, frame: str) -> _Array: ...
    def center_of_mass(self, q: _ArrayLike) -> _Array:
        """Whole-body centre of mass (3,) or (N, 3), world coordinates."""
    def zmp(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        origin: Optional[_ArrayLike] = None,
        normal: Optional[_ArrayLike] = None,
    ) -> _Array:
        """Multibody ZMP (3,) or (N, 3) in root coordinates."""
    def support_wrench(self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike) -> _Array:
        """Support wrench on the root [moment; force] (6,) or (N, 6)."""
    def __copy__(self) -> "Model": ...
    def __deepcopy__(self, memo: object) -> "Model": ...

class Trajectory:
    """A whole trajectory CSV file in memory."""

    time: Optional[_Array]
    root: Optional[List[str]]
    columns: List[str]
    data: _Array
    def __init__(
        self,
        columns: Sequence[str],
        data: _ArrayLike,
        time: Optional[_ArrayLike] = None,
        root: Optional[Sequence[str]] = None,
    ) -> None: ...
    @classmethod
    def from_quantities(
        cls,
        joints: Union[Sequence[str], Model],
        time: Optional[_ArrayLike] = None,
        root: Optional[Sequence[str]] = None,
        **quantities: _ArrayLike,
    ) -> "Trajectory": ...
    def __len__(self) -> int: ...
    def column(self, name: str) -> _Array: ...
    def values(self, quantity: str, joints: Union[Iterable[str], Model]) -> _Array: ...
    def to_dict(self) -> Dict[str, object]: ...

def read_trajectory(path: _Path) -> Trajectory:
    """Reads a trajectory CSV file."""

def write_trajectory(path: _Path, trajectory: Union[Trajectory, Mapping[str, object]]) -> None:
    """Writes a trajectory CSV file atomically."""
