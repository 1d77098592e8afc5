"""The TAMP problem model: frozen, validated dataclasses (pure data, no planning).

A :class:`Problem` holds robots, static surfaces and obstacles, movable objects with their initial
placement, a discrete goal (a partial assignment of the SAS+ variables ``parent_X`` and
``robot_R`` of the thesis), the allowed actions with their restrictions, and settings.

Every dataclass validates itself in ``__post_init__`` and raises
:class:`ftamp.errors.ProblemFileError` naming the field (relative to the dataclass; the loader
prefixes the position in the file, e.g. ``objects[2].size``) and the offending value. The
cross-entity checks (unique names, references, initial overlaps) live in
:class:`Problem.__post_init__` and name full dotted paths (``objects[1].init_parent``).
:func:`problem_to_dict` (:meth:`Problem.to_dict`) turns a problem back into a plain dict of the
file schema; :mod:`ftamp.scene.writer` dumps that as YAML or JSON.

Conventions
-----------
* Lengths in metres, angles in radians; quaternions are ``(w, x, y, z)``; ``rpy`` is roll, pitch,
  yaw with ``R = Rz(yaw) · Ry(pitch) · Rx(roll)`` (the URDF convention).
* A surface or obstacle pose is the pose of its **box centre** in the world.
* An object's ``init_pose`` is the pose of the object's centre frame **relative to the top-face
  centre frame of its ``init_parent``**: that frame sits at the centre of the parent's top face,
  with the parent's axes. An object resting upright on its parent therefore has
  ``init_pose.xyz = (x, y, rest_height)`` (:attr:`ObjectSpec.rest_height`), which is what the file
  shorthand ``at: [x, y]`` (+ ``yaw``) produces.
* Object frames: a block is a box of ``size`` centred at its frame; a ball a sphere of ``radius``;
  a stick either a thin box of ``size`` (3 entries) or a capsule ``(length, radius)`` whose axis is
  the object's **local x** axis (so that it lies flat at rest); :meth:`ObjectSpec.shape_offset`
  gives the transform from the object frame to the (z-axis) :class:`~ftamp.geometry.shapes.Capsule`.
* Names: ``[A-Za-z][A-Za-z0-9_]*``, unique over all entities case-insensitively (PDDL planners
  lower-case names), not ending in ``_init`` (``X_init`` is the value of ``parent_X`` for "X at its
  initial placement") and not ``free`` / ``full`` (values of ``robot_R``).
"""

from __future__ import annotations

import difflib
import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Union

import numpy as np

from ftamp.errors import ProblemFileError, UnknownNameError

__all__ = [
    "ACTION_FIELDS", "ACTION_NAMES", "DEFAULT_ACTIONS", "DEFAULT_GRASPS", "GRASP_MODELS",
    "OBJECT_KINDS", "PANDA_HOME_Q", "ROBOT_KINDS", "TOUCH_TOLERANCE",
    "ActionSpec", "Entity", "Goal", "ObjectSpec", "ObstacleSpec", "Pose", "Problem", "RobotSpec",
    "PLACEMENTS", "Settings", "SurfaceSpec", "check_name", "normalize_object_size", "object_rest_height",
    "pose_to_data", "problem_to_dict", "spec_error", "suggest",
]

ROBOT_KINDS = ("panda", "mobile_panda", "urdf", "two_ended")
#: the end frames of the built-in two-ended robot (``kind: two_ended`` without ``urdf``)
CLIMBER_ENDS = ("foot_a", "foot_b")
#: its joint count
CLIMBER_DOF = 8
OBJECT_KINDS = ("block", "ball", "stick")
ACTION_NAMES = ("pick", "place", "handover", "push", "move", "climb")
DEFAULT_ACTIONS = ("pick", "place")
#: the PNTC operators a fixed ``plan`` may name (``ftamp.pntc.domain``)
PLAN_OPERATORS = ("pick", "place", "handover", "pick_stack", "place_stack", "push_start", "push_end",
                  "start_move", "end_move", "climb")
GRASP_MODELS = ("top", "two_finger", "touch")
#: grasp models of an object that ``settings.grasps`` does not list, by object kind
DEFAULT_GRASPS = {"block": ("top", "two_finger"), "stick": ("two_finger",), "ball": ("touch",)}
#: the Panda home configuration used when ``q_init`` is None
PANDA_HOME_Q = (0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.78)
#: initial objects may interpenetrate (each other, surfaces, obstacles) by at most this much [m]
TOUCH_TOLERANCE = 1e-3
#: restriction fields that each action accepts (besides ``robots``)
ACTION_FIELDS = {
    "pick": ("robots", "objects", "pairs", "top_only", "stacks"),
    "place": ("robots", "objects", "pairs", "targets", "capacity"),
    "handover": ("robots", "objects", "pairs"),
    "push": ("robots", "objects", "pairs", "tools"),
    "move": ("robots",),
    "climb": ("robots", "targets"),
}
GOAL_ROBOT_VALUES = ("free", "full")

_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_RESERVED = ("free", "full")
_NO = object()


# ----------------------------------------------------------------------------------------------
# errors and small validators
# ----------------------------------------------------------------------------------------------

def spec_error(message: str, field: str | None = None, value: Any = _NO) -> ProblemFileError:
    """A :class:`ProblemFileError` that also keeps ``reason`` (the bare message) and ``has_value``
    so that the loader can re-raise it with the file name and the full field path."""
    has = value is not _NO
    err = ProblemFileError(message, field=field, value=value if has else None, has_value=has)
    err.reason = message
    err.has_value = has
    return err


def suggest(name: Any, candidates: Sequence[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest candidate, or ``''``."""
    if not isinstance(name, str):
        return ""
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.5)
    if not close:
        lower = {c.lower(): c for c in candidates}
        if name.lower() in lower:
            close = [lower[name.lower()]]
    return f" (did you mean '{close[0]}'?)" if close else ""


def check_name(name: Any, field: str = "name") -> str:
    """Validate an entity name (see the module docstring) and return it."""
    if not isinstance(name, str):
        hint = " (quote it in YAML: yes/no/on/off are booleans)" if isinstance(name, bool) else ""
        raise spec_error(f"a name must be a string{hint}", field, name)
    if not _NAME_RE.match(name):
        raise spec_error("a name must match [A-Za-z][A-Za-z0-9_]*", field, name)
    if name.endswith("_init"):
        raise spec_error("a name must not end in '_init' (reserved for initial placements)",
                         field, name)
    if name.lower() in _RESERVED:
        raise spec_error("'free' and 'full' are reserved robot-state values", field, name)
    return name


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def _num(v: Any, field: str, *, positive: bool = False, nonneg: bool = False) -> float:
    if not _is_number(v):
        raise spec_error("must be a number", field, v)
    try:
        x = float(v)
    except OverflowError:
        raise spec_error("must be a finite number", field, v) from None
    if not math.isfinite(x):
        raise spec_error("must be a finite number", field, v)
    if positive and x <= 0.0:
        raise spec_error("must be positive", field, v)
    if nonneg and x < 0.0:
        raise spec_error("must be >= 0", field, v)
    return x


def _vec(v: Any, n: int | tuple[int, ...] | None, field: str, *, positive: bool = False) -> tuple[float, ...]:
    if isinstance(v, np.ndarray):
        v = v.reshape(-1).tolist()
    if not isinstance(v, (list, tuple)):
        raise spec_error("must be a list of numbers", field, v)
    allowed = (n,) if isinstance(n, int) else n
    if allowed is not None and len(v) not in allowed:
        want = " or ".join(str(k) for k in allowed)
        raise spec_error(f"must have {want} entries", field, v)
    return tuple(_num(x, f"{field}[{i}]", positive=positive) for i, x in enumerate(v))


def _int(v: Any, field: str, *, minimum: int) -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
        raise spec_error("must be an integer", field, v)
    if int(v) < minimum:
        raise spec_error(f"must be >= {minimum}", field, v)
    return int(v)


def _opt_str(v: Any, field: str) -> str | None:
    if v is None:
        return None
    if not isinstance(v, str) or not v:
        raise spec_error("must be a non-empty string", field, v)
    return v


def _color(v: Any, field: str) -> tuple[float, ...] | None:
    if v is None:
        return None
    c = _vec(v, (3, 4), field)
    if any(x < 0.0 or x > 1.0 for x in c):
        raise spec_error("color entries must be in [0, 1]", field, v)
    return c


def _names(v: Any, field: str) -> tuple[str, ...] | None:
    if v is None:
        return None
    if isinstance(v, str) or not isinstance(v, (list, tuple)):
        raise spec_error("must be a list of names", field, v)
    out = []
    for i, x in enumerate(v):
        if not isinstance(x, str):
            raise spec_error("must be a name (string)", f"{field}[{i}]", x)
        if x in out:
            raise spec_error("listed twice", f"{field}[{i}]", x)
        out.append(x)
    return tuple(out)


def _pairs(v: Any, field: str) -> tuple:
    """A mapping (or a sequence of 2-tuples) as a tuple of pairs, keys strings, no duplicates."""
    if isinstance(v, Mapping):
        items = list(v.items())
    elif isinstance(v, (list, tuple)) and all(isinstance(p, (list, tuple)) and len(p) == 2 for p in v):
        items = [tuple(p) for p in v]
    else:
        raise spec_error("must be a mapping", field, v)
    seen = set()
    for k, _ in items:
        if not isinstance(k, str):
            raise spec_error("keys must be names (strings)", field, k)
        if k in seen:
            raise spec_error("key given twice", f"{field}.{k}", k)
        seen.add(k)
    return tuple(items)


# ----------------------------------------------------------------------------------------------
# Pose
# ----------------------------------------------------------------------------------------------

def _quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


@dataclass(frozen=True, repr=False)
class Pose:
    """A rigid transform: translation ``xyz`` and unit quaternion ``quat = (w, x, y, z)``.

    The quaternion is normalised (only when its norm is off by more than 1e-12, so that storing
    and re-reading a pose is exact) and made unique by ``w >= 0``.
    """

    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        xyz = _vec(self.xyz, 3, "xyz")
        q = _vec(self.quat, 4, "quat")
        n = math.sqrt(sum(c * c for c in q))
        if n < 1e-9:
            raise spec_error("a quaternion must be non-zero", "quat", self.quat)
        if abs(n - 1.0) > 1e-12:
            q = tuple(c / n for c in q)
        if q[0] < 0.0:
            q = tuple(-c for c in q)
        object.__setattr__(self, "xyz", xyz)
        object.__setattr__(self, "quat", q)

    # constructors -----------------------------------------------------------------------------
    @classmethod
    def from_yaw(cls, xyz=(0.0, 0.0, 0.0), yaw: float = 0.0) -> "Pose":
        """Translation plus a rotation of ``yaw`` radians about z."""
        y = _num(yaw, "yaw")
        return cls(xyz, (math.cos(0.5 * y), 0.0, 0.0, math.sin(0.5 * y)))

    @classmethod
    def from_rpy(cls, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> "Pose":
        """Translation plus ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
        r, p, y = _vec(rpy, 3, "rpy")
        qx = (math.cos(0.5 * r), math.sin(0.5 * r), 0.0, 0.0)
        qy = (math.cos(0.5 * p), 0.0, math.sin(0.5 * p), 0.0)
        qz = (math.cos(0.5 * y), 0.0, 0.0, math.sin(0.5 * y))
        return cls(xyz, _quat_mul(qz, _quat_mul(qy, qx)))

    @classmethod
    def from_matrix(cls, T) -> "Pose":
        """Pose of a 4×4 homogeneous matrix (its rotation block must be a rotation)."""
        T = np.asarray(T, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise spec_error("a homogeneous matrix must be a finite 4x4 array", "matrix", T.shape)
        R = T[:3, :3]
        if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
            raise spec_error("the rotation block is not a rotation", "matrix", R.tolist())
        from scipy.spatial.transform import Rotation

        x, y, z, w = Rotation.from_matrix(R).as_quat()
        return cls(tuple(T[:3, 3].tolist()), (float(w), float(x), float(y), float(z)))

    # accessors --------------------------------------------------------------------------------
    def rotation(self) -> np.ndarray:
        """3×3 rotation matrix."""
        w, x, y, z = self.quat
        return np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ])

    def matrix(self) -> np.ndarray:
        """4×4 homogeneous matrix."""
        T = np.eye(4)
        T[:3, :3] = self.rotation()
        T[:3, 3] = self.xyz
        return T

    def rpy(self) -> tuple[float, float, float]:
        """Roll, pitch, yaw with ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
        R = self.rotation()
        return (math.atan2(R[2, 1], R[2, 2]), math.asin(float(np.clip(-R[2, 0], -1.0, 1.0))),
                math.atan2(R[1, 0], R[0, 0]))

    def yaw_only(self) -> float | None:
        """The yaw ``θ`` if the rotation is exactly ``Pose.from_yaw(xyz, θ)`` (bit for bit), else
        None. Used by :func:`problem_to_dict` to write the short form without losing precision."""
        w, x, y, z = self.quat
        if x != 0.0 or y != 0.0:
            return None
        yaw = 2.0 * math.atan2(z, w)
        return yaw if Pose.from_yaw(self.xyz, yaw).quat == self.quat else None

    def __matmul__(self, other: "Pose") -> "Pose":
        """Composition ``self · other``."""
        if not isinstance(other, Pose):
            return NotImplemented
        t = np.asarray(self.xyz) + self.rotation() @ np.asarray(other.xyz)
        return Pose(tuple(t.tolist()), _quat_mul(self.quat, other.quat))

    def __repr__(self) -> str:
        xyz = ", ".join(f"{v:.6g}" for v in self.xyz)
        if self.quat == (1.0, 0.0, 0.0, 0.0):
            return f"Pose(xyz=({xyz}))"
        yaw = self.yaw_only()
        if yaw is not None:
            return f"Pose(xyz=({xyz}), yaw={yaw:.6g})"
        return f"Pose(xyz=({xyz}), quat=({', '.join(f'{v:.6g}' for v in self.quat)}))"


def _translate_z(h: float) -> np.ndarray:
    T = np.eye(4)
    T[2, 3] = h
    return T


def _pose(v: Any, field: str) -> Pose:
    if not isinstance(v, Pose):
        raise spec_error("must be a Pose", field, v)
    return v


# ----------------------------------------------------------------------------------------------
# entities
# ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class RobotSpec:
    """A robot: a fixed-base Panda, a Panda on a planar x-y-yaw base, or any URDF.

    ``base`` is the pose of the robot's base frame in the world (for ``mobile_panda`` its x, y
    and yaw are the initial base coordinates and its z the height of the base). ``q_init`` are
    the initial arm joints (7 for the Panda kinds; None = :data:`PANDA_HOME_Q`). ``urdf`` is the
    (absolute, existing) path of the URDF of a ``urdf`` robot; ``gripper_frame`` the name of the
    end-effector frame (None = the robot model's default). ``base_limits`` are
    ``((xmin, xmax), (ymin, ymax))`` of a mobile base (None = unbounded).

    ``two_ended``: a serial chain either end of which can stand while the other acts
    (:mod:`ftamp.robots.two_ended`); ``urdf`` None is the built-in 8-DOF climber. ``ends`` are
    the two end frames (root side first; default the climber's ``foot_a``, ``foot_b``),
    ``anchor_end`` the end that stands at the start (default the first), and ``base`` the
    world pose of that end's frame. The gripper is always the other end (no ``gripper_frame``).
    """

    name: str
    kind: str = "panda"
    base: Pose = field(default_factory=Pose)
    q_init: tuple[float, ...] | None = None
    urdf: str | None = None
    gripper_frame: str | None = None
    base_limits: tuple[tuple[float, float], tuple[float, float]] | None = None
    ends: tuple[str, str] | None = None
    anchor_end: str | None = None

    def __post_init__(self) -> None:
        check_name(self.name)
        if self.kind not in ROBOT_KINDS:
            raise spec_error(f"unknown robot kind; one of {list(ROBOT_KINDS)}{suggest(self.kind, ROBOT_KINDS)}",
                             "kind", self.kind)
        _pose(self.base, "base")
        if self.q_init is not None:
            n = 7 if self.kind in ("panda", "mobile_panda") else None
            if self.kind == "two_ended" and self.urdf is None:
                n = CLIMBER_DOF
            q = _vec(self.q_init, n, "q_init")
            if not q:
                raise spec_error("must not be empty", "q_init", self.q_init)
            object.__setattr__(self, "q_init", q)
        if self.kind == "two_ended":
            self._check_two_ended()
        elif self.ends is not None:
            raise spec_error("'ends' is only for robots of kind 'two_ended'", "ends", self.ends)
        elif self.anchor_end is not None:
            raise spec_error("'anchor_end' is only for robots of kind 'two_ended'", "anchor_end",
                             self.anchor_end)
        if self.kind == "urdf" or (self.kind == "two_ended" and self.urdf is not None):
            if self.urdf is None:
                raise spec_error("a robot of kind 'urdf' needs a 'urdf' path", "urdf")
            path = _opt_str(self.urdf, "urdf")
            path = os.path.normpath(os.path.abspath(os.path.expanduser(path)))
            if not os.path.isfile(path):
                raise spec_error("URDF file not found", "urdf", self.urdf)
            object.__setattr__(self, "urdf", path)
        elif self.urdf is not None:
            raise spec_error("'urdf' is only for robots of kind 'urdf' or 'two_ended'", "urdf", self.urdf)
        _opt_str(self.gripper_frame, "gripper_frame")
        if self.base_limits is not None:
            if self.kind != "mobile_panda":
                raise spec_error("'base_limits' is only for robots of kind 'mobile_panda'",
                                 "base_limits", self.base_limits)
            bl = self.base_limits
            if isinstance(bl, np.ndarray):
                bl = bl.tolist()
            if not isinstance(bl, (list, tuple)) or len(bl) != 2:
                raise spec_error("must be [[xmin, xmax], [ymin, ymax]]", "base_limits", self.base_limits)
            lim = tuple(_vec(b, 2, f"base_limits[{i}]") for i, b in enumerate(bl))
            for i, (lo, hi) in enumerate(lim):
                if not lo < hi:
                    raise spec_error("needs min < max", f"base_limits[{i}]", list(lim[i]))
                if not lo <= self.base.xyz[i] <= hi:
                    raise spec_error("the initial base position is outside base_limits",
                                     f"base_limits[{i}]", list(lim[i]))
            object.__setattr__(self, "base_limits", lim)

    def _check_two_ended(self) -> None:
        if self.gripper_frame is not None:
            raise spec_error("a two-ended robot's gripper is the end that does not stand; "
                             "it takes no 'gripper_frame'", "gripper_frame", self.gripper_frame)
        if self.ends is None:
            if self.urdf is not None:
                raise spec_error("a two-ended robot with its own URDF needs 'ends' (two frame names)",
                                 "ends")
            object.__setattr__(self, "ends", CLIMBER_ENDS)
        ends = self.ends
        if (not isinstance(ends, (list, tuple)) or len(ends) != 2
                or not all(isinstance(e, str) and _NAME_RE.match(e) for e in ends) or ends[0] == ends[1]):
            raise spec_error("must be two distinct frame names [root-side end, other end]", "ends", ends)
        object.__setattr__(self, "ends", tuple(ends))
        if self.anchor_end is None:
            object.__setattr__(self, "anchor_end", self.ends[0])
        elif self.anchor_end not in self.ends:
            raise spec_error(f"must be one of the robot's ends {list(self.ends)}"
                             f"{suggest(self.anchor_end, self.ends)}", "anchor_end", self.anchor_end)

    @property
    def is_two_ended(self) -> bool:
        return self.kind == "two_ended"

    @property
    def is_mobile(self) -> bool:
        return self.kind == "mobile_panda"

    @property
    def q_home(self) -> tuple[float, ...] | None:
        """``q_init``, or :data:`PANDA_HOME_Q` for a Panda kind without one (None for a URDF robot
        without ``q_init``: the robot model's neutral configuration applies)."""
        if self.q_init is not None:
            return self.q_init
        return PANDA_HOME_Q if self.kind in ("panda", "mobile_panda") else None


@dataclass(frozen=True)
class SurfaceSpec:
    """A static box (table, shelf, pad) of full side lengths ``size`` with its centre at ``pose``.
    Objects may be placed on its top face when ``placeable``."""

    name: str
    size: tuple[float, float, float]
    pose: Pose = field(default_factory=Pose)
    placeable: bool = True
    color: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        check_name(self.name)
        object.__setattr__(self, "size", _vec(self.size, 3, "size", positive=True))
        _pose(self.pose, "pose")
        if not isinstance(self.placeable, (bool, np.bool_)):
            raise spec_error("must be true or false", "placeable", self.placeable)
        object.__setattr__(self, "placeable", bool(self.placeable))
        object.__setattr__(self, "color", _color(self.color, "color"))

    def shape(self):
        """The :class:`ftamp.geometry.shapes.Box` (frame = ``pose``)."""
        from ftamp.geometry.shapes import Box

        return Box(self.size)

    def top_frame(self) -> np.ndarray:
        """World 4×4 of the top-face centre frame (the parent frame of objects resting on it)."""
        return self.pose.matrix() @ _translate_z(0.5 * self.size[2])


@dataclass(frozen=True)
class ObstacleSpec:
    """A static, non-placeable box of full side lengths ``size`` with its centre at ``pose``."""

    name: str
    size: tuple[float, float, float]
    pose: Pose = field(default_factory=Pose)
    color: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        check_name(self.name)
        object.__setattr__(self, "size", _vec(self.size, 3, "size", positive=True))
        _pose(self.pose, "pose")
        object.__setattr__(self, "color", _color(self.color, "color"))

    def shape(self):
        from ftamp.geometry.shapes import Box

        return Box(self.size)


def normalize_object_size(kind: Any, size: Any) -> tuple[float, ...]:
    """Validate ``size`` for an object ``kind``: block ``(sx, sy, sz)``, ball ``(radius,)`` (a bare
    number is accepted), stick ``(length, radius)`` (capsule) or ``(sx, sy, sz)`` (thin box)."""
    if kind not in OBJECT_KINDS:
        raise spec_error(f"unknown object kind; one of {list(OBJECT_KINDS)}{suggest(kind, OBJECT_KINDS)}",
                         "kind", kind)
    if kind == "ball" and _is_number(size):
        size = (size,)
    n = {"block": 3, "ball": 1, "stick": (2, 3)}[kind]
    return _vec(size, n, "size", positive=True)


def object_rest_height(kind: str, size: tuple[float, ...]) -> float:
    """Height of the object's centre above the face it rests on, upright (local z up): half the
    box height of a block or box stick, the radius of a ball or capsule stick."""
    if kind == "ball":
        return size[0]
    if kind == "stick" and len(size) == 2:
        return size[1]
    return 0.5 * size[2]


@dataclass(frozen=True)
class ObjectSpec:
    """A movable object and its initial placement.

    ``init_parent`` is a surface or a block it rests on; ``init_pose`` the pose of the object's
    frame relative to the parent's top-face centre frame (see the module docstring). Use
    :meth:`resting` for the ``at: [x, y]`` + ``yaw`` shorthand.
    """

    name: str
    kind: str
    size: tuple[float, ...]
    init_parent: str
    init_pose: Pose
    color: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        check_name(self.name)
        object.__setattr__(self, "size", normalize_object_size(self.kind, self.size))
        if not isinstance(self.init_parent, str):
            raise spec_error("must be the name of a surface or block", "init_parent", self.init_parent)
        _pose(self.init_pose, "init_pose")
        object.__setattr__(self, "color", _color(self.color, "color"))

    @classmethod
    def resting(cls, name: str, kind: str, size, init_parent: str, at=(0.0, 0.0), yaw: float = 0.0,
                color=None) -> "ObjectSpec":
        """An object resting upright on ``init_parent`` at ``at = (x, y)`` of its top face."""
        s = normalize_object_size(kind, size)
        a = _vec(at, 2, "at")
        return cls(name, kind, s, init_parent, Pose.from_yaw((a[0], a[1], object_rest_height(kind, s)), yaw),
                   color)

    @property
    def rest_height(self) -> float:
        """Height of the centre above the supporting face when resting upright."""
        return object_rest_height(self.kind, self.size)

    @property
    def is_capsule(self) -> bool:
        return self.kind == "stick" and len(self.size) == 2

    @property
    def half_extents(self) -> np.ndarray:
        """Half side lengths of the object's bounding box in its own frame."""
        if self.kind == "ball":
            return np.full(3, self.size[0])
        if self.is_capsule:
            L, r = self.size
            return np.array([0.5 * L + r, r, r])
        return 0.5 * np.asarray(self.size)

    def top_offset(self) -> float:
        """Height of the top face above the object's centre (the top-face frame of objects on it)."""
        return float(self.half_extents[2])

    def shape(self):
        """The :mod:`ftamp.geometry.shapes` shape, in the frame :meth:`shape_offset`."""
        from ftamp.geometry.shapes import Box, Capsule, Sphere

        if self.kind == "ball":
            return Sphere(self.size[0])
        if self.is_capsule:
            return Capsule(length=self.size[0], radius=self.size[1])
        return Box(self.size)

    def shape_offset(self) -> np.ndarray:
        """4×4 from the object frame to the shape frame: identity, except for a capsule stick
        (rotation of +90° about y, which takes the capsule's z axis to the object's x axis)."""
        T = np.eye(4)
        if self.is_capsule:
            T[:3, :3] = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
        return T


Entity = Union[RobotSpec, SurfaceSpec, ObstacleSpec, ObjectSpec]


# ----------------------------------------------------------------------------------------------
# goal, actions, settings
# ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Goal:
    """Partial assignment of the discrete variables: ``parents`` are ``(X, value of parent_X)``
    pairs, ``robots`` ``(R, 'free' | 'full')`` pairs (value of ``robot_R``). A mapping is accepted
    for either and stored as a tuple of pairs in the given order."""

    parents: tuple[tuple[str, str], ...] = ()
    robots: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        parents = _pairs(self.parents, "parents")
        for k, v in parents:
            if not isinstance(v, str):
                raise spec_error("must be the name of a surface, robot, object or X_init",
                                 f"parents.{k}", v)
        robots = _pairs(self.robots, "robots")
        for k, v in robots:
            if v not in GOAL_ROBOT_VALUES:
                raise spec_error(f"must be one of {list(GOAL_ROBOT_VALUES)}", f"robots.{k}", v)
        object.__setattr__(self, "parents", parents)
        object.__setattr__(self, "robots", robots)

    def parents_dict(self) -> dict[str, str]:
        return dict(self.parents)

    def robots_dict(self) -> dict[str, str]:
        return dict(self.robots)

    def is_empty(self) -> bool:
        return not self.parents and not self.robots


@dataclass(frozen=True)
class ActionSpec:
    """An allowed action with optional restrictions (None = no restriction).

    * ``robots``: robots that may execute it (pick, place, handover: both robots, push, move).
    * ``objects``: objects it may act on (picked, placed, handed over, pushed).
    * ``pairs``: ``(robot, objects)`` pairs: a robot listed here may act only on these objects
      (robots not listed are not restricted by ``pairs``).
    * ``top_only`` (pick): only an object with nothing on it may be picked (Tower of Hanoi);
      this is also what happens without ``stacks``.
    * ``stacks`` (pick): a block with others stacked on it may be picked; the stack moves with
      it (thesis ch. 4, Blocks: "robots can hold a stack of blocks"). Not with ``top_only``.
    * ``targets`` (place): the surfaces/blocks objects may be placed on.
    * ``capacity`` (place): ``(surface or block, n)``: at most ``n`` objects directly on it.
    * ``tools`` (push): the sticks that may be used to push.

    Which fields an action accepts: :data:`ACTION_FIELDS`.
    """

    name: str
    robots: tuple[str, ...] | None = None
    objects: tuple[str, ...] | None = None
    pairs: tuple[tuple[str, tuple[str, ...]], ...] | None = None
    top_only: bool = False
    stacks: bool = False
    targets: tuple[str, ...] | None = None
    capacity: tuple[tuple[str, int], ...] | None = None
    tools: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if self.name not in ACTION_NAMES:
            raise spec_error(f"unknown action; one of {list(ACTION_NAMES)}{suggest(self.name, ACTION_NAMES)}",
                             "name", self.name)
        allowed = ACTION_FIELDS[self.name]
        for f, default in (("objects", None), ("pairs", None), ("top_only", False), ("stacks", False),
                           ("targets", None), ("capacity", None), ("tools", None)):
            v = getattr(self, f)
            if f not in allowed and not (v is default or v == default):
                raise spec_error(f"'{self.name}' does not take '{f}' (it takes {list(allowed)})",
                                 f, v)
        object.__setattr__(self, "robots", _names(self.robots, "robots"))
        object.__setattr__(self, "objects", _names(self.objects, "objects"))
        object.__setattr__(self, "targets", _names(self.targets, "targets"))
        object.__setattr__(self, "tools", _names(self.tools, "tools"))
        if not isinstance(self.top_only, (bool, np.bool_)):
            raise spec_error("must be true or false", "top_only", self.top_only)
        object.__setattr__(self, "top_only", bool(self.top_only))
        if not isinstance(self.stacks, (bool, np.bool_)):
            raise spec_error("must be true or false", "stacks", self.stacks)
        object.__setattr__(self, "stacks", bool(self.stacks))
        if self.top_only and self.stacks:
            raise spec_error("a pick cannot be top_only and also take stacks", "stacks", True)
        if self.pairs is not None:
            pairs = tuple((r, _names(objs, f"pairs.{r}")) for r, objs in _pairs(self.pairs, "pairs"))
            object.__setattr__(self, "pairs", pairs)
        if self.capacity is not None:
            cap = tuple((k, _int(n, f"capacity.{k}", minimum=1)) for k, n in _pairs(self.capacity, "capacity"))
            object.__setattr__(self, "capacity", cap)

    def allows(self, robot: str | None = None, obj: str | None = None) -> bool:
        """Whether ``robot`` may execute this action on ``obj`` under ``robots``/``objects``/``pairs``."""
        if robot is not None and self.robots is not None and robot not in self.robots:
            return False
        if obj is not None and self.objects is not None and obj not in self.objects:
            return False
        if robot is not None and obj is not None and self.pairs is not None:
            d = dict(self.pairs)
            if robot in d and obj not in d[robot]:
                return False
        return True


#: the placement models of ``settings.placement`` (the first is the default of a new file)
PLACEMENTS = ("stable", "centre")


@dataclass(frozen=True)
class Settings:
    """Numerical settings: ``collision_margin`` [m] kept between bodies that must not touch,
    ``waypoints_per_phase`` of each trajectory segment, and ``grasps``: ``(object, models)``
    pairs of the allowed grasp models (subset of :data:`GRASP_MODELS`; objects not listed get
    :data:`DEFAULT_GRASPS` of their kind)."""

    collision_margin: float = 0.01
    waypoints_per_phase: int = 20
    grasps: tuple[tuple[str, tuple[str, ...]], ...] = ()
    #: ``stable``: the centre of mass of everything resting on a block lies over that block's
    #: top face shrunk by ``stability_margin``; ``centre``: only each object's own centre lies
    #: over its direct support (the thesis' model, which the built-in benchmarks declare)
    placement: str = "stable"
    stability_margin: float = 0.005     #: [m] >= 0, for ``placement: stable``
    #: the solver evaluations each conditional sampling operation of ``ftamp sample`` may use
    #: (None: the sampler's default, ``ftamp.sampling.SamplerConfig``)
    sampling_evaluations: int | None = None
    #: where a conditional sampling operation of ``ftamp sample`` starts a new variable:
    #: ``ambient`` (uniform within finite bounds) or ``center`` (its initial centre ± scale,
    #: e.g. near the robot's initial configuration); None: the sampler's default (ambient)
    sampling_init: str | None = None

    def __post_init__(self) -> None:
        if self.sampling_init is not None and self.sampling_init not in ("ambient", "center"):
            raise spec_error("must be 'ambient' or 'center'", "sampling_init", self.sampling_init)
        if self.sampling_evaluations is not None:
            object.__setattr__(self, "sampling_evaluations",
                               _int(self.sampling_evaluations, "sampling_evaluations", minimum=1))
        if not isinstance(self.placement, str) or self.placement not in PLACEMENTS:
            raise spec_error(f"unknown placement model{suggest(self.placement, PLACEMENTS)}; one of "
                             f"{list(PLACEMENTS)}", "placement", self.placement)
        object.__setattr__(self, "stability_margin",
                           _num(self.stability_margin, "stability_margin", nonneg=True))
        object.__setattr__(self, "collision_margin",
                           _num(self.collision_margin, "collision_margin", nonneg=True))
        object.__setattr__(self, "waypoints_per_phase",
                           _int(self.waypoints_per_phase, "waypoints_per_phase", minimum=1))
        grasps = []
        for obj, models in _pairs(self.grasps, "grasps"):
            m = _names(models, f"grasps.{obj}")
            if not m:
                raise spec_error("needs at least one grasp model", f"grasps.{obj}", models)
            for i, g in enumerate(m):
                if g not in GRASP_MODELS:
                    raise spec_error(f"unknown grasp model; one of {list(GRASP_MODELS)}{suggest(g, GRASP_MODELS)}",
                                     f"grasps.{obj}[{i}]", g)
            grasps.append((obj, m))
        object.__setattr__(self, "grasps", tuple(grasps))


# ----------------------------------------------------------------------------------------------
# Problem
# ----------------------------------------------------------------------------------------------

def _tuple_of(v: Any, cls: type, field: str) -> tuple:
    if isinstance(v, (str, bytes)) or not isinstance(v, (list, tuple)):
        raise spec_error(f"must be a list of {cls.__name__}", field, v)
    for i, x in enumerate(v):
        if not isinstance(x, cls):
            raise spec_error(f"must be a {cls.__name__}", f"{field}[{i}]", x)
    return tuple(v)


@dataclass(frozen=True, repr=False)
class Problem:
    """A complete TAMP problem (see the module docstring for the conventions).

    ``source`` (the file it was read from) is not compared by ``==``. ``actions`` defaults to
    pick and place without restrictions.
    """

    name: str
    robots: tuple[RobotSpec, ...]
    objects: tuple[ObjectSpec, ...]
    goal: Goal
    surfaces: tuple[SurfaceSpec, ...] = ()
    obstacles: tuple[ObstacleSpec, ...] = ()
    actions: tuple[ActionSpec, ...] = tuple(ActionSpec(a) for a in DEFAULT_ACTIONS)
    settings: Settings = field(default_factory=Settings)
    description: str = ""
    #: a fixed task plan (PNTC operator names) for the tools that sample one plan (``ftamp
    #: sample``); the planners ignore it. Empty: none
    plan: tuple[str, ...] = ()
    source: str | None = field(default=None, compare=False)
    _init_world: dict = field(default=None, init=False, compare=False, repr=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        check_name(self.name, "name")
        if not isinstance(self.description, str):
            raise spec_error("must be a string", "description", self.description)
        for f, cls in (("robots", RobotSpec), ("surfaces", SurfaceSpec), ("obstacles", ObstacleSpec),
                       ("objects", ObjectSpec), ("actions", ActionSpec)):
            object.__setattr__(self, f, _tuple_of(getattr(self, f), cls, f))
        if not self.robots:
            raise spec_error("a problem needs at least one robot", "robots", [])
        if not isinstance(self.goal, Goal):
            raise spec_error("must be a Goal", "goal", self.goal)
        if not isinstance(self.settings, Settings):
            raise spec_error("must be a Settings", "settings", self.settings)
        self._check_names()
        self._check_init_parents()
        self._check_goal()
        self._check_actions()
        self._check_plan()
        for i, (obj, _) in enumerate(self.settings.grasps):
            if obj not in self._by_name or self.kind_of(obj) != "object":
                raise spec_error(f"unknown object{suggest(obj, self.object_names)}",
                                 f"settings.grasps.{obj}", obj)
        object.__setattr__(self, "_init_world", self._compute_initial_poses())
        self._check_overlaps()

    # --- checks -------------------------------------------------------------------------------
    def _entities(self):
        for f in ("robots", "surfaces", "obstacles", "objects"):
            for i, e in enumerate(getattr(self, f)):
                yield f, i, e

    def _check_names(self) -> None:
        seen: dict[str, tuple[str, str]] = {}
        by_name: dict[str, tuple[str, Entity]] = {}
        for f, i, e in self._entities():
            low = e.name.lower()
            if low in seen:
                where, other = seen[low]
                how = "" if other == e.name else f" '{other}' (names are case-insensitive)"
                raise spec_error(f"duplicate name, already used by {where}{how}", f"{f}[{i}].name", e.name)
            seen[low] = (f"{f}[{i}]", e.name)
            by_name[e.name] = (f, e)
        object.__setattr__(self, "_by_name", {n: v[1] for n, v in by_name.items()})
        object.__setattr__(self, "_kind", {n: v[0][:-1] for n, v in by_name.items()})

    def _check_init_parents(self) -> None:
        for i, o in enumerate(self.objects):
            f = f"objects[{i}].init_parent"
            p = o.init_parent
            if p == o.name:
                raise spec_error("an object cannot rest on itself", f, p)
            if p not in self._by_name:
                raise spec_error(f"unknown entity{suggest(p, self.surface_names + self.object_names)}", f, p)
            k = self.kind_of(p)
            if k == "object" and self._by_name[p].kind != "block":
                raise spec_error("objects can only rest on surfaces and blocks", f, p)
            if k not in ("surface", "object"):
                raise spec_error(f"objects can only rest on surfaces and blocks, not on a {k}", f, p)
        for i, o in enumerate(self.objects):
            chain, cur = [o.name], o.init_parent
            while self.kind_of(cur) == "object":
                if cur in chain:
                    raise spec_error("initial support cycle: " + " -> ".join(chain + [cur]),
                                     f"objects[{i}].init_parent", o.init_parent)
                chain.append(cur)
                cur = self._by_name[cur].init_parent

    def _check_goal(self) -> None:
        g = self.goal
        if g.is_empty():
            raise spec_error("the goal is empty", "goal", {})
        for obj, val in g.parents:
            f = f"goal.parents.{obj}"
            if self.kind_of(obj) != "object":
                what = f"'{obj}' is a {self.kind_of(obj)}, not a movable object" if obj in self._by_name \
                    else f"unknown object{suggest(obj, self.object_names)}"
                raise spec_error(f"goal over {what}", f, obj)
            if val == obj:
                raise spec_error(f"the goal puts '{obj}' on itself", f, val)
            if val not in self.parent_values(obj):
                if val.endswith("_init"):
                    msg = f"only '{obj}_init' is an initial placement of '{obj}'"
                elif val not in self._by_name:
                    msg = f"unknown entity{suggest(val, self.parent_values(obj))}"
                else:
                    k = self.kind_of(val)
                    e = self._by_name[val]
                    if k == "surface":
                        msg = f"surface '{val}' is not placeable"
                    elif k == "object":
                        msg = f"'{obj}' ({self._by_name[obj].kind}) cannot be a child of a {e.kind}"
                    else:
                        msg = f"an object cannot be on a {k}"
                raise spec_error(msg, f, val)
        for r, _ in g.robots:
            if self.kind_of(r) != "robot":
                raise spec_error(f"unknown robot{suggest(r, self.robot_names)}", f"goal.robots.{r}", r)

    def _check_plan(self) -> None:
        """The fixed plan's form: PNTC operators whose arguments name entities (or ``X_init``).
        Whether it applies from the initial state and reaches the goal is checked where it is
        used (:func:`ftamp.solvers.given_plan.check_plan`)."""
        if isinstance(self.plan, str) or not isinstance(self.plan, (list, tuple)):
            raise spec_error("must be a list of actions", "plan", self.plan)
        steps = []
        known = set(self._by_name) | {f"{o}_init" for o in self.object_names}
        for r in self.robots:
            if r.is_two_ended:       # climb R E P S: an end frame, R_init (where R stood first)
                known |= set(r.ends) | {f"{r.name}_init"}
        for i, a in enumerate(self.plan):
            if not isinstance(a, str) or not a.split():
                raise spec_error("an action must be a non-empty string such as 'pick B Q B_init'",
                                 f"plan[{i}]", a)
            op, *args = a.split()
            if op not in PLAN_OPERATORS:
                raise spec_error(f"unknown operator '{op}'{suggest(op, PLAN_OPERATORS)}; one of "
                                 f"{list(PLAN_OPERATORS)}", f"plan[{i}]", a)
            for x in args:
                if x not in known:
                    raise spec_error(f"'{x}' names no entity of this problem"
                                     f"{suggest(x, sorted(known))}", f"plan[{i}]", a)
            steps.append(" ".join([op, *args]))
        object.__setattr__(self, "plan", tuple(steps))

    def _check_actions(self) -> None:
        seen = set()
        for i, a in enumerate(self.actions):
            p = f"actions.{a.name}"
            if a.name in seen:
                raise spec_error("action listed twice", f"actions[{i}]", a.name)
            seen.add(a.name)

            def need(names, fld, kinds, label):
                for j, n in enumerate(names or ()):
                    ok = n in self._by_name and kinds(n)
                    if not ok:
                        cands = [m for m in self._by_name if kinds(m)]
                        raise spec_error(f"not a {label}{suggest(n, cands)}", f"{p}.{fld}[{j}]", n)

            is_robot = lambda n: self.kind_of(n) == "robot"  # noqa: E731
            is_obj = lambda n: self.kind_of(n) == "object"  # noqa: E731
            if a.name == "move":
                need(a.robots, "robots", lambda n: is_robot(n) and self._by_name[n].is_mobile,
                     "mobile robot")
            elif a.name == "climb":
                need(a.robots, "robots", lambda n: is_robot(n) and self._by_name[n].is_two_ended,
                     "two-ended robot")
            else:
                need(a.robots, "robots", is_robot, "robot")
            need(a.objects, "objects", is_obj, "movable object")
            for r, objs in a.pairs or ():
                if not is_robot(r):
                    raise spec_error(f"not a robot{suggest(r, self.robot_names)}", f"{p}.pairs.{r}", r)
                need(objs, f"pairs.{r}", is_obj, "movable object")
            place_ok = lambda n: ((self.kind_of(n) == "surface" and self._by_name[n].placeable)  # noqa: E731
                                  or (is_obj(n) and self._by_name[n].kind == "block"))
            need(a.targets, "targets", place_ok, "placeable surface or block")
            for n, _ in a.capacity or ():
                if not place_ok(n):
                    raise spec_error("not a placeable surface or block", f"{p}.capacity.{n}", n)
            need(a.tools, "tools", lambda n: is_obj(n) and self._by_name[n].kind == "stick", "stick")

    def _compute_initial_poses(self) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}

        def world(name: str) -> np.ndarray:
            if name in out:
                return out[name]
            o = self._by_name[name]
            p = self._by_name[o.init_parent]
            if isinstance(p, SurfaceSpec):
                top = p.top_frame()
            else:
                top = world(p.name) @ _translate_z(p.top_offset())
            out[name] = top @ o.init_pose.matrix()
            return out[name]

        for o in self.objects:
            world(o.name)
        return out

    def _check_overlaps(self) -> None:
        import coal

        from ftamp.geometry.shapes import Box

        # initial xy of each object must lie over its parent's top face
        for i, o in enumerate(self.objects):
            p = self._by_name[o.init_parent]
            half = 0.5 * np.asarray(p.size[:2]) if isinstance(p, SurfaceSpec) else p.half_extents[:2]
            x, y = o.init_pose.xyz[:2]
            if abs(x) > half[0] + 1e-9 or abs(y) > half[1] + 1e-9:
                raise spec_error(f"the initial position ({x:g}, {y:g}) is off the top face of "
                                 f"'{p.name}' (half sizes {half[0]:g} x {half[1]:g})",
                                 f"objects[{i}].init_pose", o.init_pose)

        def tf(T: np.ndarray):
            return coal.Transform3s(T[:3, :3].copy(), T[:3, 3].copy())

        req = coal.CollisionRequest()
        req.security_margin = -TOUCH_TOLERANCE - 1e-9
        bodies = []
        for i, o in enumerate(self.objects):
            bodies.append(("object", i, o.name, o.shape().to_coal(), tf(self._init_world[o.name] @ o.shape_offset())))
        statics = []
        for f, cls in (("surfaces", SurfaceSpec), ("obstacles", ObstacleSpec)):
            for e in getattr(self, f):
                statics.append((f[:-1], e.name, Box(e.size).to_coal(), tf(e.pose.matrix())))
        # bounding spheres prove most pairs apart (a file of many objects would otherwise cost
        # a coal call per pair): only the others within reach of each body are tested
        n_obj = len(bodies)
        centre = np.array([self._init_world[o.name][:3, 3] for o in self.objects]).reshape(-1, 3)
        radius = np.array([o.shape().bounding_radius for o in self.objects])
        s_centre = np.array([e.pose.xyz for _, e in self._statics()]).reshape(-1, 3)
        s_radius = np.array([0.5 * float(np.linalg.norm(e.size)) for _, e in self._statics()])
        reach = TOUCH_TOLERANCE + 1e-6
        for a in range(n_obj):
            _, i, name, ga, ta = bodies[a]
            near_o = np.nonzero(np.linalg.norm(centre[:a] - centre[a], axis=1)
                                <= radius[:a] + radius[a] + reach)[0] if a else ()
            near_s = np.nonzero(np.linalg.norm(s_centre - centre[a], axis=1)
                                <= s_radius + radius[a] + reach)[0] if len(statics) else ()
            others = [(("object", bodies[b][2]), bodies[b][3], bodies[b][4]) for b in near_o]
            others += [((statics[j][0], statics[j][1]), statics[j][2], statics[j][3])
                       for j in near_s]
            for (k, n), gb, tb in others:
                res = coal.CollisionResult()
                if coal.collide(ga, ta, gb, tb, req, res):
                    raise spec_error(f"the initial placement of '{name}' intersects {k} '{n}' "
                                     f"(by more than {TOUCH_TOLERANCE * 1000:g} mm)",
                                     f"objects[{i}].init_pose", self.objects[i].init_pose)

    def _statics(self):
        """(kind, spec) of the surfaces then the obstacles, in file order."""
        return [("surface", e) for e in self.surfaces] + [("obstacle", e) for e in self.obstacles]

    # --- helpers ------------------------------------------------------------------------------
    @property
    def robot_names(self) -> list[str]:
        return [r.name for r in self.robots]

    @property
    def surface_names(self) -> list[str]:
        return [s.name for s in self.surfaces]

    @property
    def obstacle_names(self) -> list[str]:
        return [o.name for o in self.obstacles]

    @property
    def object_names(self) -> list[str]:
        return [o.name for o in self.objects]

    def names(self, kind: str | None = None) -> list[str]:
        """Names of one kind: 'robot', 'surface', 'obstacle', 'object', an object kind ('block',
        'ball', 'stick') or 'placeable' (placeable surfaces); all names (file order) for None."""
        if kind is None:
            return [e.name for _, _, e in self._entities()]
        table = {"robot": self.robot_names, "surface": self.surface_names,
                 "obstacle": self.obstacle_names, "object": self.object_names,
                 "placeable": [s.name for s in self.surfaces if s.placeable]}
        if kind in table:
            return table[kind]
        if kind in OBJECT_KINDS:
            return [o.name for o in self.objects if o.kind == kind]
        raise UnknownNameError(f"unknown entity kind{suggest(kind, list(table) + list(OBJECT_KINDS))}",
                               field="kind", value=kind)

    def entity(self, name: str) -> Entity:
        """The robot, surface, obstacle or object called ``name`` (UnknownNameError if none)."""
        try:
            return self._by_name[name]
        except (KeyError, TypeError):
            raise UnknownNameError(f"no entity of that name in problem '{self.name}'"
                                   f"{suggest(name, list(self._by_name))}",
                                   source=self.source, field="name", value=name) from None

    def kind_of(self, name: str) -> str | None:
        """'robot', 'surface', 'obstacle', 'object', or None for an unknown name."""
        return self._kind.get(name) if isinstance(name, str) else None

    def action(self, name: str) -> ActionSpec | None:
        """The allowed action ``name`` or None when it is not allowed."""
        for a in self.actions:
            if a.name == name:
                return a
        return None

    @property
    def action_names(self) -> list[str]:
        return [a.name for a in self.actions]

    def grasp_models(self, obj: str) -> tuple[str, ...]:
        """Allowed grasp models of object ``obj`` (``settings.grasps`` or the kind's default)."""
        o = self.entity(obj)
        if not isinstance(o, ObjectSpec):
            raise UnknownNameError("not a movable object", source=self.source, field="object", value=obj)
        return dict(self.settings.grasps).get(obj, DEFAULT_GRASPS[o.kind])

    @staticmethod
    def init_value(obj: str) -> str:
        """The value of ``parent_obj`` for "at its initial placement": ``'<obj>_init'``."""
        return f"{obj}_init"

    def parent_values(self, obj: str) -> list[str]:
        """The domain of ``parent_obj`` (thesis ch. 4): ``obj_init``, the placeable surfaces, the
        robots, the other blocks, and, for a ball, the sticks (a ball pushed by a stick)."""
        o = self.entity(obj)
        vals = [self.init_value(obj)] + self.names("placeable") + self.robot_names
        vals += [b.name for b in self.objects if b.kind == "block" and b.name != obj]
        if o.kind == "ball":
            vals += self.names("stick")
        return vals

    def initial_world_pose(self, name: str) -> np.ndarray:
        """World 4×4 of an entity's frame in the initial state (objects from their supports,
        surfaces/obstacles their box centre, robots their base)."""
        e = self.entity(name)
        if isinstance(e, ObjectSpec):
            return self._init_world[name].copy()
        if isinstance(e, RobotSpec):
            return e.base.matrix()
        return e.pose.matrix()

    def initial_world_poses(self) -> dict[str, np.ndarray]:
        """World 4×4 of every movable object's frame in the initial state."""
        return {k: v.copy() for k, v in self._init_world.items()}

    def to_dict(self, base_dir: str | None = None) -> dict:
        """The problem as a plain dict in the file schema (``problem_from_dict`` reads it back);
        URDF paths are written relative to ``base_dir`` when given."""
        return problem_to_dict(self, base_dir=base_dir)

    def __repr__(self) -> str:
        return (f"Problem(name={self.name!r}, robots={self.robot_names}, surfaces={self.surface_names}, "
                f"obstacles={self.obstacle_names}, objects={self.object_names}, "
                f"goal={dict(self.goal.parents) | dict(self.goal.robots)}, actions={self.action_names}"
                + (f", source={self.source!r}" if self.source else "") + ")")


# ----------------------------------------------------------------------------------------------
# the problem as a plain dict of the file schema (the writer dumps it as YAML / JSON)
# ----------------------------------------------------------------------------------------------

def _yaw_entry(pose: Pose) -> dict[str, float] | None:
    """``{'yaw_deg': d}`` or ``{'yaw': θ}`` reproducing ``pose.quat`` exactly, {} for identity,
    None when the rotation is not a pure yaw."""
    if pose.quat == (1.0, 0.0, 0.0, 0.0):
        return {}
    yaw = pose.yaw_only()
    if yaw is None:
        return None
    deg = math.degrees(yaw)
    for k in range(0, 10):
        d = round(deg, k)
        if Pose.from_yaw(pose.xyz, math.radians(d)).quat == pose.quat:
            return {"yaw_deg": float(d)}
    return {"yaw": yaw}


def pose_to_data(pose: Pose) -> dict[str, Any]:
    """A ``<pose>`` mapping of the file schema."""
    out: dict[str, Any] = {"xyz": list(pose.xyz)}
    rot = _yaw_entry(pose)
    out.update(rot if rot is not None else {"quat": list(pose.quat)})
    return out


def _init_pose_to_data(obj: ObjectSpec) -> dict[str, Any]:
    p = obj.init_pose
    rot = _yaw_entry(p)
    if rot is not None and p.xyz[2] == obj.rest_height:
        return {"at": [p.xyz[0], p.xyz[1]], **rot}
    return pose_to_data(p)


def _action_to_data(a: ActionSpec) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in ("robots", "objects", "targets", "tools"):
        v = getattr(a, f)
        if v is not None:
            out[f] = list(v)
    if a.pairs is not None:
        out["pairs"] = {r: list(objs) for r, objs in a.pairs}
    if a.capacity is not None:
        out["capacity"] = {k: n for k, n in a.capacity}
    if a.top_only:
        out["top_only"] = True
    if a.stacks:
        out["stacks"] = True
    return out


def problem_to_dict(problem: Problem, base_dir: str | None = None) -> dict[str, Any]:
    """The problem as a plain dict of the file schema; URDF paths relative to ``base_dir`` when
    given (absolute otherwise)."""
    d: dict[str, Any] = {"format": "ftamp-problem/1", "name": problem.name}
    if problem.description:
        d["description"] = problem.description
    robots = []
    for r in problem.robots:
        rd: dict[str, Any] = {"name": r.name, "kind": r.kind, "base": pose_to_data(r.base)}
        if r.q_init is not None:
            rd["q_init"] = list(r.q_init)
        if r.urdf is not None:
            rd["urdf"] = os.path.relpath(r.urdf, base_dir) if base_dir else r.urdf
        if r.gripper_frame is not None:
            rd["gripper_frame"] = r.gripper_frame
        if r.base_limits is not None:
            rd["base_limits"] = [list(b) for b in r.base_limits]
        if r.is_two_ended:
            rd["ends"] = list(r.ends)
            rd["anchor_end"] = r.anchor_end
        robots.append(rd)
    d["robots"] = robots
    if problem.surfaces:
        d["surfaces"] = []
        for s in problem.surfaces:
            sd = {"name": s.name, "size": list(s.size), "pose": pose_to_data(s.pose),
                  "placeable": s.placeable}
            if s.color is not None:
                sd["color"] = list(s.color)
            d["surfaces"].append(sd)
    if problem.obstacles:
        d["obstacles"] = []
        for o in problem.obstacles:
            od = {"name": o.name, "size": list(o.size), "pose": pose_to_data(o.pose)}
            if o.color is not None:
                od["color"] = list(o.color)
            d["obstacles"].append(od)
    objects = []
    for o in problem.objects:
        od = {"name": o.name, "kind": o.kind,
              "size": o.size[0] if o.kind == "ball" else list(o.size),
              "init_parent": o.init_parent, "init_pose": _init_pose_to_data(o)}
        if o.color is not None:
            od["color"] = list(o.color)
        objects.append(od)
    d["objects"] = objects
    goal: dict[str, Any] = {}
    if problem.goal.parents:
        goal["parents"] = dict(problem.goal.parents)
    if problem.goal.robots:
        goal["robots"] = dict(problem.goal.robots)
    d["goal"] = goal
    d["actions"] = {a.name: _action_to_data(a) for a in problem.actions}
    if problem.plan:
        d["plan"] = list(problem.plan)
    st = problem.settings
    d["settings"] = {"collision_margin": st.collision_margin,
                     "waypoints_per_phase": st.waypoints_per_phase,
                     "placement": st.placement, "stability_margin": st.stability_margin}
    if st.grasps:
        d["settings"]["grasps"] = {k: list(v) for k, v in st.grasps}
    if st.sampling_evaluations is not None:
        d["settings"]["sampling_evaluations"] = st.sampling_evaluations
    if st.sampling_init is not None:
        d["settings"]["sampling_init"] = st.sampling_init
    return d
