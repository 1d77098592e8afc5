"""Static stability of the stacks of a solution, recomputed from its world poses alone (no code
shared with the solvers' :mod:`ftamp.constraints.stability`).

At a keyframe, an object X *rests on* S when its parent is the surface or block S, or when it
is at ``X_init`` on its initial support S. The *stack on* X is X and every object resting on it,
transitively. Its centre of mass — each object of uniform density, weighted by its ``mass`` or,
without masses, by its volume — is projected along gravity (world −z) onto the plane of S's top
face; the stack's *margin* is how far inside that face the projection lies (the distance to the
nearest edge, negative outside: the stack topples).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ftamp.geometry.shapes import Box, Capsule, Sphere

__all__ = ["StackMargin", "stack_margins"]


@dataclass(frozen=True)
class StackMargin:
    step: int
    entity: str                   #: X, the bottom of the stack
    support: str                  #: S, what X rests on
    members: tuple[str, ...]      #: X and all on it
    margin: float                 #: [m] inside S's top face (< 0: outside)
    initial: bool                 #: every member at its initial location (the problem's stack)


def _volume(shape) -> float:
    if isinstance(shape, Box):
        sx, sy, sz = (float(v) for v in shape.size)
        return sx * sy * sz
    if isinstance(shape, Sphere):
        return 4.0 / 3.0 * np.pi * float(shape.radius) ** 3
    if isinstance(shape, Capsule):
        r, h = float(shape.radius), float(shape.length)
        return np.pi * r * r * h + 4.0 / 3.0 * np.pi * r ** 3
    raise TypeError(f"no volume for {shape!r}")


def _weight(obj) -> float:
    m = getattr(obj, "mass", None)
    return float(m) if m is not None else _volume(obj.shape)


def _centre(obj, T: np.ndarray) -> np.ndarray:
    """World centre of mass of the object at world pose T: the centre of its shape."""
    off = obj.shape_offset
    return T[:3, 3].copy() if off is None else (T @ np.asarray(off, float))[:3, 3]


def _resting_on(world, x: str, parent: str) -> str | None:
    if parent == f"{x}_init":
        return world.objects[x].init_support
    if parent in world.surfaces:
        return parent
    if parent in world.objects and world.objects[parent].kind == "block":
        return parent
    return None  # held by a robot or pushed by a stick


def stack_margins(world, states, poses) -> list[StackMargin]:
    """The margin of the stack on every object resting on a surface or block, at every keyframe
    (``states[k]``: the parents; ``poses[k][x]``: 4×4 world poses of the objects)."""
    out = []
    for k, (state, P) in enumerate(zip(states, poses)):
        on: dict[str, str] = {}
        for x in world.objects:
            s = _resting_on(world, x, state.get(f"parent_{x}", ""))
            if s is not None:
                on[x] = s
        above: dict[str, list[str]] = {}
        for x, s in on.items():
            above.setdefault(s, []).append(x)
        for x, s in on.items():
            members, todo = [x], [x]
            while todo:
                for y in above.get(todo.pop(), []):
                    if y not in members:
                        members.append(y)
                        todo.append(y)
            wts = np.array([_weight(world.objects[y]) for y in members])
            c = sum(wi * _centre(world.objects[y], P[y]) for wi, y in zip(wts, members)) / wts.sum()
            if s in world.surfaces:
                Ts, half = world.surfaces[s].pose, 0.5 * np.asarray(world.surfaces[s].shape.size, float)
            else:
                obj = world.objects[s]
                Ts = P[s] if obj.shape_offset is None else P[s] @ np.asarray(obj.shape_offset, float)
                half = 0.5 * np.asarray(world.support_shape(s).size, float)
            R, p = Ts[:3, :3], Ts[:3, 3]
            n = R[:, 2]                                   # the top face's normal (world)
            top = p + half[2] * n                         # a point of the top face's plane
            if abs(n[2]) < 1e-9:
                margin = -np.inf                          # a vertical "top face" holds nothing
            else:
                t = float(n @ (top - c)) / float(n[2])    # c + t e_z lies on the plane
                q = R.T @ (c + np.array([0.0, 0.0, t]) - p)
                margin = float(min(half[0] - abs(q[0]), half[1] - abs(q[1])))
            initial = all(state.get(f"parent_{y}") == f"{y}_init" for y in members)
            out.append(StackMargin(k, x, s, tuple(members), margin, initial))
    return out
