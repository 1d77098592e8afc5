"""Scene snapshots: the one structure the library hands to its renderers.

A :class:`SceneSnapshot` is a frozen picture of a scene at one instant: every robot with its
configuration and every free-standing body (table, blocks, obstacles) with its shape, world pose
and colour. Renderers (:func:`ftamp.viz.render.render_png`) only read snapshots; the planners
produce them from solved keyframes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ftamp.errors import InvalidValueError
from ftamp.geometry.se3 import as_se3
from ftamp.geometry.shapes import Box, Capsule, Cylinder, Shape, Sphere
from ftamp.robots.model import RobotModel

__all__ = ["BodyState", "DEFAULT_BODY_RGBA", "DEFAULT_ROBOT_RGBA", "RobotState", "SceneSnapshot"]

#: Colour of robot links when a :class:`RobotState` names none (a light Panda grey).
DEFAULT_ROBOT_RGBA: tuple[float, float, float, float] = (0.88, 0.88, 0.9, 1.0)
#: Colour of bodies when a :class:`BodyState` names none.
DEFAULT_BODY_RGBA: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)

_SHAPES = (Box, Sphere, Capsule, Cylinder)


def _rgba(value, field_name: str) -> tuple[float, float, float, float]:
    a = np.asarray(value, dtype=float).reshape(-1)
    if a.shape == (3,):
        a = np.append(a, 1.0)
    if a.shape != (4,) or not np.all(np.isfinite(a)) or np.any(a < 0.0) or np.any(a > 1.0):
        raise InvalidValueError("colour needs 3 or 4 entries in [0, 1]", field=field_name,
                                value=value)
    return tuple(float(v) for v in a)  # type: ignore[return-value]


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class RobotState:
    """A robot at configuration ``q`` (``robot.nq`` entries), drawn in colour ``rgba``.

    ``q`` is copied and made read-only. Equality is identity of the robot model plus equal ``q``
    and colour.
    """

    robot: RobotModel
    q: np.ndarray
    rgba: tuple[float, float, float, float] = DEFAULT_ROBOT_RGBA

    def __post_init__(self) -> None:
        if not isinstance(self.robot, RobotModel):
            raise InvalidValueError("robot must be a RobotModel", field="robot",
                                    value=type(self.robot).__name__)
        q = np.asarray(self.q, dtype=float).reshape(-1)
        if q.shape != (self.robot.nq,) or not np.all(np.isfinite(q)):
            raise InvalidValueError(
                f"configuration of robot '{self.robot.name}' needs {self.robot.nq} finite entries",
                field="q", value=np.asarray(self.q).shape)
        object.__setattr__(self, "q", _readonly(q))
        object.__setattr__(self, "rgba", _rgba(self.rgba, "rgba"))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, RobotState):
            return NotImplemented
        return (self.robot is other.robot and self.rgba == other.rgba
                and np.array_equal(self.q, other.q))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"RobotState(robot={self.robot.name!r}, q={np.round(self.q, 4).tolist()})"


@dataclass(frozen=True, eq=False)
class BodyState:
    """A rigid body: ``shape`` (centred at its frame) at world ``pose`` in colour ``rgba``.

    ``pose`` accepts anything :func:`ftamp.geometry.se3.as_se3` does (4×4, ``pin.SE3``,
    6-vector) and is stored as a read-only 4×4 matrix.
    """

    name: str
    shape: Shape
    pose: np.ndarray
    rgba: tuple[float, float, float, float] = DEFAULT_BODY_RGBA

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidValueError("body name must be a non-empty string", field="name",
                                    value=self.name)
        if not isinstance(self.shape, _SHAPES):
            raise InvalidValueError("unsupported shape", field=f"bodies.{self.name}.shape",
                                    value=type(self.shape).__name__)
        try:
            T = np.asarray(as_se3(self.pose).homogeneous, dtype=float)
        except Exception as exc:  # as_se3 raises on malformed input
            raise InvalidValueError(f"cannot read pose: {exc}", field=f"bodies.{self.name}.pose",
                                    value=np.asarray(self.pose).shape) from exc
        if not np.all(np.isfinite(T)):
            raise InvalidValueError("pose must be finite", field=f"bodies.{self.name}.pose",
                                    value=T.tolist())
        object.__setattr__(self, "pose", _readonly(T))
        object.__setattr__(self, "rgba", _rgba(self.rgba, f"bodies.{self.name}.rgba"))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, BodyState):
            return NotImplemented
        return (self.name == other.name and self.shape == other.shape and self.rgba == other.rgba
                and np.array_equal(self.pose, other.pose))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (f"BodyState(name={self.name!r}, shape={self.shape!r}, "
                f"position={np.round(self.pose[:3, 3], 4).tolist()})")


@dataclass(frozen=True)
class SceneSnapshot:
    """Robots and bodies of one scene at one instant, with a ``label`` (e.g. the action name)."""

    robots: tuple[RobotState, ...] = ()
    bodies: tuple[BodyState, ...] = ()
    label: str = ""

    def __post_init__(self) -> None:
        robots = tuple(self.robots) if isinstance(self.robots, Sequence) else (self.robots,)
        bodies = tuple(self.bodies) if isinstance(self.bodies, Sequence) else (self.bodies,)
        for k, r in enumerate(robots):
            if not isinstance(r, RobotState):
                raise InvalidValueError("robots must be RobotState objects", field=f"robots.{k}",
                                        value=type(r).__name__)
        seen: set[str] = set()
        for k, b in enumerate(bodies):
            if not isinstance(b, BodyState):
                raise InvalidValueError("bodies must be BodyState objects", field=f"bodies.{k}",
                                        value=type(b).__name__)
            if b.name in seen:
                raise InvalidValueError("duplicate body name", field="bodies", value=b.name)
            seen.add(b.name)
        object.__setattr__(self, "robots", robots)
        object.__setattr__(self, "bodies", bodies)
        object.__setattr__(self, "label", str(self.label))

    def __repr__(self) -> str:
        robots = [r.robot.name for r in self.robots]
        return (f"SceneSnapshot(label={self.label!r}, robots={robots}, "
                f"bodies={[b.name for b in self.bodies]})")
