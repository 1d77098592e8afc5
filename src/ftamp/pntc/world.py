"""The geometric world of a PNTC problem: robots, surfaces, obstacles and movable objects.

This is the runtime form of a problem file's scene (``ftamp.scene``): robots are loaded
:class:`~ftamp.robots.RobotModel` instances, every shape is a :mod:`ftamp.geometry.shapes`
primitive and every pose a 4×4 world matrix.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ftamp.errors import InputError, UnknownNameError
from ftamp.geometry.shapes import Box, Capsule, Sphere

__all__ = ["RobotEntity", "Surface", "Obstacle", "MovableObject", "World"]


@dataclass(frozen=True, eq=False)
class RobotEntity:
    name: str
    model: object            #: RobotModel
    q_init: np.ndarray
    mobile: bool = False     #: the first three joints are a planar base (x, y, θ)
    #: collision body names that touch the object it holds (excluded against it); the palm
    #: (panda_hand) stays checked, so a grasp cannot sink the hand into the object
    hand_bodies: tuple[str, ...] = ("panda_leftfinger", "panda_rightfinger")
    #: collision body names that never collide with the surface the robot is mounted on
    mount_bodies: tuple[str, ...] = ("panda_link0", "panda_link1")
    #: a two-ended robot (:class:`~ftamp.robots.two_ended.TwoEndedRobot`): ``model`` is then the
    #: chain rooted at ``anchor_end`` standing at ``anchor_pose`` (its start), and after a climb
    #: the chains root ``two_ended.models[end]`` at the end's new support
    two_ended: object | None = None
    anchor_end: str | None = None
    #: world 4×4 of the initial anchor (the standing end's frame at the start)
    anchor_pose: np.ndarray | None = None

    @property
    def ends(self) -> tuple[str, ...]:
        """The two end frames of a two-ended robot (empty for the others)."""
        return () if self.two_ended is None else tuple(self.two_ended.ends)

    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def gripper_frame(self) -> str:
        return self.model.gripper_frame


@dataclass(frozen=True, eq=False)
class Surface:
    """A box whose top face objects can be placed on (``placeable``), e.g. a table."""

    name: str
    shape: Box
    pose: np.ndarray
    placeable: bool = True
    rgba: tuple = (0.8, 0.8, 0.8, 1.0)


@dataclass(frozen=True, eq=False)
class Obstacle:
    name: str
    shape: object
    pose: np.ndarray
    rgba: tuple = (0.5, 0.5, 0.5, 1.0)


@dataclass(frozen=True, eq=False)
class MovableObject:
    """A block, ball or stick. ``init_pose`` is the world pose at step 0; ``init_support`` the
    surface or object it rests on initially (excluded from collisions with it)."""

    name: str
    kind: str
    shape: object
    init_pose: np.ndarray
    init_support: str | None = None
    grasps: tuple[str, ...] = ("top",)
    rgba: tuple = (0.9, 0.3, 0.2, 1.0)
    #: 4×4 from the object frame to its shape's frame (a capsule stick lies along x)
    shape_offset: np.ndarray | None = None
    #: its mass [kg]; None: proportional to its volume (uniform density, the same for all)
    mass: float | None = None

    @property
    def volume(self) -> float:
        s = self.shape
        if isinstance(s, Box):
            return float(np.prod(s.size))
        if isinstance(s, Sphere):
            return 4.0 / 3.0 * np.pi * s.radius ** 3
        if isinstance(s, Capsule):
            return np.pi * s.radius ** 2 * s.length + 4.0 / 3.0 * np.pi * s.radius ** 3
        raise InputError("unsupported object shape", field=f"objects.{self.name}.shape", value=s)

    @property
    def weight(self) -> float:
        """What its centre of mass is weighted by in a stack: ``mass``, or its volume [m³]
        (density 1) when no object of the problem has a mass."""
        return float(self.mass) if self.mass is not None else self.volume

    @property
    def com(self) -> np.ndarray:
        """Its centre of mass in its object frame (the centre of its shape)."""
        return np.zeros(3) if self.shape_offset is None else np.asarray(self.shape_offset, float)[:3, 3].copy()

    @property
    def size(self) -> np.ndarray:
        s = self.shape
        if isinstance(s, Box):
            return np.asarray(s.size, dtype=float)
        if isinstance(s, Sphere):
            return np.full(3, 2 * s.radius)
        if isinstance(s, Capsule):
            return np.array([2 * s.radius, 2 * s.radius, s.length + 2 * s.radius])
        raise InputError("unsupported object shape", field=f"objects.{self.name}.shape", value=s)


@dataclass(eq=False)
class World:
    robots: dict[str, RobotEntity] = field(default_factory=dict)
    surfaces: dict[str, Surface] = field(default_factory=dict)
    obstacles: dict[str, Obstacle] = field(default_factory=dict)
    objects: dict[str, MovableObject] = field(default_factory=dict)
    margin: float = 0.01
    #: ``centre`` (the thesis: each object's centre over its direct support) or ``stable`` (also
    #: the centre of mass of every stack over its support's top face shrunk by
    #: ``stability_margin``); a problem file's ``settings.placement``
    placement: str = "centre"
    stability_margin: float = 0.005

    def __post_init__(self) -> None:
        if self.placement not in ("centre", "stable"):
            raise InputError("unknown placement model; one of ['stable', 'centre']",
                             field="settings.placement", value=self.placement)
        masses = [o.mass is not None for o in self.objects.values()]
        if any(masses) and not all(masses):
            raise InputError("give every object a mass or none", field="objects.mass",
                             value=sorted(n for n, o in self.objects.items() if o.mass is None))
        names: list[str] = []
        for d in (self.robots, self.surfaces, self.obstacles, self.objects):
            names.extend(d)
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise InputError("entity names must be unique", field="names", value=sorted(dup))
        for n in names:
            if n.endswith("_init"):
                raise InputError("entity names must not end in '_init' (reserved)", field="names", value=n)

    def entity(self, name: str):
        for d in (self.robots, self.surfaces, self.obstacles, self.objects):
            if name in d:
                return d[name]
        raise UnknownNameError("unknown entity", field="entity", value=name)

    def support_shape(self, name: str) -> Box:
        """The box an object can be placed on: a surface or a (block) object."""
        if name in self.surfaces:
            return self.surfaces[name].shape
        if name in self.objects:
            return Box(tuple(self.objects[name].size))
        raise UnknownNameError("not a support", field="support", value=name)

    def __repr__(self) -> str:
        return (f"World(robots={list(self.robots)}, surfaces={list(self.surfaces)}, "
                f"obstacles={list(self.obstacles)}, objects={list(self.objects)})")
