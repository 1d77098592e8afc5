"""The geometry of the world's objects as Π's rules read it."""

from __future__ import annotations

import numpy as np

from ftamp.geometry.shapes import Capsule

__all__ = ["object_extents"]


def object_extents(obj) -> np.ndarray:
    """Extents of a movable object in its own frame (a capsule stick lies along its local x)."""
    if isinstance(obj.shape, Capsule) and obj.shape_offset is not None:
        L, r = obj.shape.length, obj.shape.radius
        return np.abs(obj.shape_offset[:3, :3]) @ np.array([2 * r, 2 * r, L + 2 * r])
    return obj.size
