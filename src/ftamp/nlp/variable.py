"""Variables of a factored NLP.

A :class:`Variable` only *describes* a vector variable (key, size, semantic type, the entity it
belongs to, its time index, bounds and how to initialise it). Values live in :class:`Values`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ftamp.errors import NLPStructureError

__all__ = ["Variable", "VarType"]


class VarType:
    """Semantic types of variables (strings, so that user code can add its own)."""

    ROBOT_CONF = "robot_conf"        #: joint vector of a robot at a keyframe
    OBJECT_POSE = "object_pose"      #: SE(3) pose (t, rotation vector) of an object w.r.t. its parent
    RELATIVE_POSE = "relative_pose"  #: SE(3) pose between two frames (e.g. a grasp)
    TRAJECTORY = "trajectory"        #: waypoints of one entity between two keyframes
    GENERIC = "generic"


def _as_bound(b: Any, dim: int, default: float, key: str, name: str) -> np.ndarray:
    if b is None:
        return np.full(dim, default)
    arr = np.array(b, dtype=float).reshape(-1)
    if arr.size == 1:
        arr = np.full(dim, float(arr[0]))
    if arr.size != dim:
        raise NLPStructureError(f"variable '{key}': {name} has size {arr.size}, expected {dim}")
    return arr


@dataclass(frozen=True, eq=False)
class Variable:
    """Description of one vector variable ``x_key ∈ R^dim``.

    ``rotvec_slices`` lists (start, stop) index ranges of the vector that hold rotation vectors;
    after each step the solver replaces one of angle > 1.5π by the same rotation at angle ≤ π
    (keeping the chart away from its singularity at 2π). The random initialisation is uniform in
    ``init_center ± init_scale`` clipped to the bounds (within the bounds where that is empty).
    """

    #: unique name of the variable in its NLP
    key: str
    #: size of the vector
    dim: int
    #: semantic type (:class:`VarType`; default generic)
    vtype: str = VarType.GENERIC
    #: the robot or object it belongs to (default none)
    entity: str = ""
    #: time index: its keyframe, or for a waypoint the keyframe its phase ends at (None: none)
    time: int | None = None
    #: lower bound, scalar or per entry (None: −∞)
    lower: np.ndarray | None = None
    #: upper bound, scalar or per entry (None: +∞)
    upper: np.ndarray | None = None
    #: centre of the random initialisation, scalar or per entry (None: 0)
    init_center: np.ndarray | None = None
    #: half-width of the random initialisation, scalar or per entry (None: 1)
    init_scale: np.ndarray | None = None
    #: (start, stop) ranges of 3 entries that hold rotation vectors (default none)
    rotvec_slices: tuple[tuple[int, int], ...] = ()
    #: free-form annotations, e.g. ``parent`` of a relative pose (default empty)
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.key, str) or not self.key:
            raise NLPStructureError(f"variable key must be a non-empty string, got {self.key!r}")
        if int(self.dim) != self.dim or self.dim <= 0:
            raise NLPStructureError(f"variable '{self.key}': dim must be a positive int, got {self.dim!r}")
        object.__setattr__(self, "dim", int(self.dim))
        lo = _as_bound(self.lower, self.dim, -np.inf, self.key, "lower")
        hi = _as_bound(self.upper, self.dim, np.inf, self.key, "upper")
        if np.any(np.isnan(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
            raise NLPStructureError(f"variable '{self.key}': invalid bounds lower={lo} upper={hi}")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        c = _as_bound(self.init_center, self.dim, 0.0, self.key, "init_center")
        s = _as_bound(self.init_scale, self.dim, 1.0, self.key, "init_scale")
        object.__setattr__(self, "init_center", c)
        object.__setattr__(self, "init_scale", s)
        for a, b in self.rotvec_slices:
            if not (0 <= a < b <= self.dim and b - a == 3):
                raise NLPStructureError(f"variable '{self.key}': bad rotation-vector slice {(a, b)}")

    @property
    def bounded(self) -> bool:
        return bool(np.any(np.isfinite(self.lower)) or np.any(np.isfinite(self.upper)))

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """A random initial value: uniform in center ± scale clipped to the bounds (uniform within
        the bounds where that interval is empty)."""
        lo = np.where(np.isfinite(self.lower), self.lower, self.init_center - self.init_scale)
        hi = np.where(np.isfinite(self.upper), self.upper, self.init_center + self.init_scale)
        lo2 = np.maximum(lo, self.init_center - self.init_scale)
        hi2 = np.minimum(hi, self.init_center + self.init_scale)
        ok = lo2 <= hi2
        lo = np.where(ok, lo2, lo)
        hi = np.where(ok, hi2, hi)
        return rng.uniform(lo, hi)

    def label(self) -> tuple:
        """Node label for subgraph matching: semantic type, entity and (when the variable is a
        relative pose) the frame it is relative to — *no* time index."""
        parent = self.meta.get("parent") if self.meta else None
        return (self.vtype, self.entity) if parent is None else (self.vtype, self.entity, parent)

    def __repr__(self) -> str:
        t = "" if self.time is None else f", t={self.time}"
        return f"Variable({self.key!r}, dim={self.dim}, {self.vtype}, entity={self.entity!r}{t})"
