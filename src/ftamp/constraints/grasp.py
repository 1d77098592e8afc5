"""Grasp models on the relative pose ``b`` of an object w.r.t. the gripper frame.

The gripper frame is the Panda's ``panda_hand_tcp``: z is the approach direction (out of the
hand), the fingers close along y. ``b = [t, ω]`` is the object pose in that frame; all models
below are written on the gripper origin expressed in the object frame, p = −Rᵀt, and on gripper
axes expressed in the object frame, which makes their meaning read directly off the box.

* :class:`TopGrasp` — approach from above (gripper z = −object z), fingers across the slide
  axis, the tool point ``depth`` below the top face (by default :func:`top_grasp_depth` of the
  object's height: 2 cm, less for objects under 5 cm), sliding within the box along ``axis``.
* :class:`TwoFingerGrasp` — the fingers close along object axis ``axis`` (either sign), the tool
  point centred between them and inside the box along the two other axes (any approach
  direction perpendicular to the fingers).
* :class:`TouchGrasp` — the tool point on the surface of the box (signed distance 0).

A box wider than the gripper opening along the closing direction adds a constant positive
residual (the grasp is impossible, and the solver reports it as infeasible).
"""

from __future__ import annotations

import numpy as np

from ftamp.constraints._rot import local_in_parent, rotated_axis_inverse, rot_and_jr
from ftamp.nlp.factor import Factor, Kind

__all__ = ["TopGrasp", "TwoFingerGrasp", "TouchGrasp", "PANDA_MAX_OPENING", "GRASP_DEPTH",
           "GRASP_CLEARANCE", "box_sdf", "top_grasp_depth"]

PANDA_MAX_OPENING = 0.08  #: Franka hand: 2 × 0.04 m finger travel
GRASP_DEPTH = 0.02        #: [m] tool point below the top face of a top grasp (objects >= 5 cm)
GRASP_CLEARANCE = 0.005   #: [m] tool point above the half height of a low object


def top_grasp_depth(height: float, depth: float = GRASP_DEPTH,
                    clearance: float = GRASP_CLEARANCE) -> float:
    """Depth of the tool point below the top face for an object of ``height``:
    ``min(depth, height/2 − clearance)`` (never below 0). An object 5 cm tall or more is held
    2 cm below its top as before; a lower one at its upper half, ``clearance`` above its middle,
    so that the fingertips (≈1 cm beyond the tool point) stay off the surface it rests on — a
    4 cm cube is held 1.5 cm below its top, 2.5 cm above its support."""
    return float(max(min(depth, 0.5 * float(height) - clearance), 0.0))

_AX = {"x": 0, "y": 1, "z": 2}
_E = np.eye(3)


def _axis(axis: str | int) -> int:
    if isinstance(axis, str):
        if axis not in _AX:
            from ftamp.errors import InputError
            raise InputError("grasp axis must be 'x', 'y' or 'z'", field="axis", value=axis)
        return _AX[axis]
    return int(axis)


class _RelativePoseFactor(Factor):
    __slots__ = ("size", "entity")

    def expected_dims(self):
        return (6,)

    def label(self) -> tuple:
        return (self.ftype,)


class TopGrasp(_RelativePoseFactor):
    """Rows: gripper z = −object z (3 eq), fingers ⟂ slide axis (1 eq), tool point ``depth``
    below the top face (1 eq), centred across the slide axis (1 eq); within the slide range
    (2 ineq), box fits the opening (1 ineq, constant)."""

    ftype = "Grasp"
    __slots__ = ("axis", "depth", "margin", "opening")

    def __init__(self, key: str, size, axis: str | int = "x", depth: float | None = None,
                 margin: float = 0.01, opening: float = PANDA_MAX_OPENING, entity: str = "",
                 name: str | None = None):
        self.size = np.asarray(size, dtype=float)
        self.axis = _axis(axis)
        if self.axis == 2:
            from ftamp.errors import InputError
            raise InputError("a top grasp slides along 'x' or 'y'", field="axis", value=axis)
        # None: fitted to the object's height (top_grasp_depth)
        self.depth = top_grasp_depth(self.size[2]) if depth is None else float(depth)
        self.margin = float(margin)
        self.opening = float(opening)
        self.entity = entity
        super().__init__((key,), Kind.MIXED, 9, name, n_eq=6)

    def label(self) -> tuple:
        return ("Grasp", "top")

    def evaluate(self, xs, jac, ctx):
        x = xs[0]
        R, Jr = rot_and_jr(x[3:6])
        _, p, Jp = local_in_parent(x, jac)
        a = self.axis
        c = 1 - a  # the other horizontal axis: the fingers close along it
        h = self.size / 2
        z_o, Jz = rotated_axis_inverse(R, Jr, _E[2])      # gripper z in object frame
        y_o, Jy = rotated_axis_inverse(R, Jr, _E[1])      # gripper y (fingers) in object frame
        slide = max(h[a] - self.margin, 0.0)
        r = np.empty(9)
        r[0:3] = z_o + _E[2]
        r[3] = y_o[a]
        r[4] = p[2] - (h[2] - self.depth)
        r[5] = p[c]
        r[6] = p[a] - slide
        r[7] = -p[a] - slide
        r[8] = self.size[c] - self.opening
        if not jac:
            return r, None
        J = np.zeros((9, 6))
        J[0:3, 3:] = Jz
        J[3, 3:] = Jy[a]
        J[4] = Jp[2]
        J[5] = Jp[c]
        J[6] = Jp[a]
        J[7] = -Jp[a]
        return r, [J]


class TwoFingerGrasp(_RelativePoseFactor):
    """Rows: gripper y ∥ object ``axis`` (2 eq: the two other components of gripper y vanish),
    tool point centred along ``axis`` (1 eq); tool point inside the box along the two other
    axes (4 ineq), box fits the opening (1 ineq, constant)."""

    ftype = "Grasp"
    __slots__ = ("axis", "margin", "opening")

    def __init__(self, key: str, size, axis: str | int = "y", margin: float = 0.01,
                 opening: float = PANDA_MAX_OPENING, entity: str = "", name: str | None = None):
        self.size = np.asarray(size, dtype=float)
        self.axis = _axis(axis)
        self.margin = float(margin)
        self.opening = float(opening)
        self.entity = entity
        super().__init__((key,), Kind.MIXED, 8, name, n_eq=3)

    def label(self) -> tuple:
        return ("Grasp", "two_finger")

    def evaluate(self, xs, jac, ctx):
        x = xs[0]
        R, Jr = rot_and_jr(x[3:6])
        _, p, Jp = local_in_parent(x, jac)
        k = self.axis
        o1, o2 = [i for i in range(3) if i != k]
        h = self.size / 2
        y_o, Jy = rotated_axis_inverse(R, Jr, _E[1])
        l1 = max(h[o1] - self.margin, 0.0)
        l2 = max(h[o2] - self.margin, 0.0)
        r = np.array([y_o[o1], y_o[o2], p[k], p[o1] - l1, -p[o1] - l1, p[o2] - l2, -p[o2] - l2,
                      self.size[k] - self.opening])
        if not jac:
            return r, None
        J = np.zeros((8, 6))
        J[0, 3:] = Jy[o1]
        J[1, 3:] = Jy[o2]
        J[2] = Jp[k]
        J[3] = Jp[o1]
        J[4] = -Jp[o1]
        J[5] = Jp[o2]
        J[6] = -Jp[o2]
        return r, [J]


def box_sdf(p: np.ndarray, half: np.ndarray) -> tuple[float, np.ndarray]:
    """Signed distance of a point to an axis-aligned box centred at 0, and its gradient."""
    q = np.abs(p) - half
    s = np.where(p >= 0, 1.0, -1.0)
    if np.any(q > 0):
        qp = np.maximum(q, 0.0)
        d = float(np.linalg.norm(qp))
        return d, s * qp / d
    i = int(np.argmax(q))
    g = np.zeros(3)
    g[i] = s[i]
    return float(q[i]), g


class TouchGrasp(_RelativePoseFactor):
    """The tool point lies on the object's surface: sdf(p) = 0 (1 eq) — the box's, or with
    ``radius`` the sphere's (a ball: its bounding box's surface is up to (√3 − 1)·r away)."""

    ftype = "Grasp"
    __slots__ = ("radius",)

    def __init__(self, key: str, size, entity: str = "", name: str | None = None,
                 radius: float | None = None):
        self.size = np.asarray(size, dtype=float)
        self.radius = None if radius is None else float(radius)
        self.entity = entity
        super().__init__((key,), Kind.EQ, 1, name)

    def label(self) -> tuple:
        return ("Grasp", "touch") if self.radius is None else ("Grasp", "touch", "sphere")

    def evaluate(self, xs, jac, ctx):
        _, p, Jp = local_in_parent(xs[0], jac)
        if self.radius is not None:
            n = float(np.linalg.norm(p))
            d = n - self.radius
            g = p / n if n > 1e-12 else np.array([0.0, 0.0, 1.0])
        else:
            d, g = box_sdf(p, self.size / 2)
        return np.array([d]), ([g[None, :] @ Jp] if jac else None)
