"""Primitive shapes: frozen, hashable descriptions with a cached coal geometry.

Every shape is centred at its frame origin. A :class:`Capsule` and a :class:`Cylinder` have
their axis along local z; ``length`` is the distance between the two sphere centres of a capsule
(the total extent along z is ``length + 2·radius``) and the full height of a cylinder.

A :class:`Box` may have rounded edges (``rounding`` = r, rai's ``ssBox`` with a corner radius): the
points within r of a core box ``size − 2r``, so the outer size stays ``size``. Exact distances (coal:
the core box with a swept-sphere radius) see the rounded shape; everything that treats it as the
plain box of its outer size (bounds, pictures, support polygons) is conservative, because that box
contains it. Rounded edges give contact normals that turn continuously around an edge, where a sharp
box's jump between faces: robot bodies that slide along obstacles (the Panda's fingers) use them.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Union

import coal
import numpy as np

from ftamp.errors import InvalidValueError

__all__ = ["Box", "Capsule", "Cylinder", "Shape", "Sphere", "aabb", "bounding_radius"]


def _positive(value: float, field: str) -> float:
    v = float(value)
    if not np.isfinite(v) or v <= 0.0:
        raise InvalidValueError("must be a positive finite number", field=field, value=value)
    return v


@dataclass(frozen=True)
class Box:
    """Axis-aligned box (in its own frame) of full side lengths ``size = (sx, sy, sz)``, its
    edges rounded with radius ``rounding`` (0: sharp; below half the smallest side)."""

    size: tuple[float, float, float]
    rounding: float = 0.0

    def __post_init__(self) -> None:
        s = tuple(np.asarray(self.size, dtype=float).reshape(-1).tolist())
        if len(s) != 3:
            raise InvalidValueError("box size needs 3 entries", field="size", value=self.size)
        object.__setattr__(self, "size", tuple(_positive(v, "size") for v in s))
        r = float(self.rounding)
        if not np.isfinite(r) or r < 0.0 or 2.0 * r >= min(self.size):
            raise InvalidValueError("box rounding must be >= 0 and below half the smallest side",
                                    field="rounding", value=self.rounding)
        object.__setattr__(self, "rounding", r)

    @property
    def half_extents(self) -> np.ndarray:
        return 0.5 * np.asarray(self.size)

    @property
    def bounding_radius(self) -> float:
        """Radius of the smallest sphere about the origin that contains the box."""
        return float(np.linalg.norm(self.half_extents))

    def to_coal(self) -> coal.CollisionGeometry:
        """Cached ``coal.Box`` (shared between equal shapes; do not mutate); a rounded box is
        its core with a swept-sphere radius."""
        return _coal_geometry(self)

    def local_aabb_half(self, R: np.ndarray) -> np.ndarray:
        return np.abs(R) @ self.half_extents


@dataclass(frozen=True)
class Sphere:
    """Sphere of ``radius`` about the frame origin."""

    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive(self.radius, "radius"))

    @property
    def bounding_radius(self) -> float:
        return self.radius

    def to_coal(self) -> coal.CollisionGeometry:
        return _coal_geometry(self)

    def local_aabb_half(self, R: np.ndarray) -> np.ndarray:
        return np.full(3, self.radius)


@dataclass(frozen=True)
class Capsule:
    """Capsule along local z: segment from ``-length/2`` to ``+length/2`` swept by ``radius``."""

    length: float
    radius: float

    def __post_init__(self) -> None:
        length = float(self.length)
        if not np.isfinite(length) or length < 0.0:
            raise InvalidValueError("must be a finite number >= 0", field="length", value=self.length)
        object.__setattr__(self, "length", length)
        object.__setattr__(self, "radius", _positive(self.radius, "radius"))

    @property
    def bounding_radius(self) -> float:
        return 0.5 * self.length + self.radius

    def to_coal(self) -> coal.CollisionGeometry:
        return _coal_geometry(self)

    def local_aabb_half(self, R: np.ndarray) -> np.ndarray:
        return np.abs(R[:, 2]) * 0.5 * self.length + self.radius


@dataclass(frozen=True)
class Cylinder:
    """Cylinder along local z of full height ``length`` and ``radius``."""

    length: float
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "length", _positive(self.length, "length"))
        object.__setattr__(self, "radius", _positive(self.radius, "radius"))

    @property
    def bounding_radius(self) -> float:
        return float(np.hypot(0.5 * self.length, self.radius))

    def to_coal(self) -> coal.CollisionGeometry:
        return _coal_geometry(self)

    def local_aabb_half(self, R: np.ndarray) -> np.ndarray:
        a = R[:, 2]
        return np.abs(a) * 0.5 * self.length + self.radius * np.sqrt(np.clip(1.0 - a * a, 0.0, 1.0))


Shape = Union[Box, Sphere, Capsule, Cylinder]


@functools.lru_cache(maxsize=4096)
def _coal_geometry(shape: Shape) -> coal.CollisionGeometry:
    if isinstance(shape, Box):
        r = shape.rounding
        if r == 0.0:
            return coal.Box(*shape.size)
        g = coal.Box(*(np.asarray(shape.size) - 2.0 * r))
        g.setSweptSphereRadius(r)
        return g
    if isinstance(shape, Sphere):
        return coal.Sphere(shape.radius)
    if isinstance(shape, Capsule):
        return coal.Capsule(shape.radius, shape.length)
    if isinstance(shape, Cylinder):
        return coal.Cylinder(shape.radius, shape.length)
    raise InvalidValueError("unknown shape type", field="shape", value=type(shape).__name__)


def bounding_radius(shape: Shape) -> float:
    """Radius of a sphere about the shape's origin that contains the shape."""
    return shape.bounding_radius


def aabb(shape: Shape, pose) -> tuple[np.ndarray, np.ndarray]:
    """World axis-aligned bounding box ``(lo, hi)`` of ``shape`` at ``pose`` (4×4, SE3, 6-vector)."""
    from ftamp.geometry.se3 import as_se3

    M = as_se3(pose)
    R = np.asarray(M.rotation)
    c = np.asarray(M.translation)
    h = shape.local_aabb_half(R)
    return c - h, c + h
