"""Factors on trajectories: the waypoints of one entity between two keyframes.

The trajectory of a robot in the phase that ends at keyframe k is a sequence of waypoint
variables ``tau_{R}_{k}_{w}``, w = 0..W−1, each a joint vector (one variable per waypoint keeps
every Jacobian block compact; drawings group them into one τ node as in the thesis figures).
``Boundary`` ties the first waypoint to keyframe k−1 and the last to keyframe k; ``Smoothness``
is the squared acceleration of three consecutive waypoints; ``ZeroVelocity`` keeps an object's
relative pose constant during a phase; ``MaxStep`` bounds the joint motion between waypoints.
"""

from __future__ import annotations

import numpy as np

from ftamp.nlp.factor import Equal, Factor, Kind

__all__ = ["Boundary", "Smoothness", "ZeroVelocity", "MaxStep"]


class Boundary(Equal):
    """τ_w − x = 0 between a boundary waypoint and a keyframe variable."""

    ftype = "Boundary"
    __slots__ = ("end",)

    def __init__(self, tau_key: str, key: str, dim: int, end: bool, name: str | None = None):
        super().__init__(tau_key, key, dim, name)
        self.end = bool(end)

    def label(self) -> tuple:
        return (self.ftype, "end" if self.end else "start")


class ZeroVelocity(Equal):
    """τ_w − x = 0: an object's relative pose at a waypoint equals its keyframe value."""

    ftype = "ZeroVelocity"


class Smoothness(Factor):
    """Cost ‖w (τ_{w−1} − 2 τ_w + τ_{w+1})‖²: squared acceleration by finite differences."""

    ftype = "Smoothness"
    __slots__ = ("_J",)

    def __init__(self, k0: str, k1: str, k2: str, n: int, weight: float = 1.0, name: str | None = None):
        super().__init__((k0, k1, k2), Kind.COST, n, name)
        I = weight * np.eye(n)
        self._J = [I, -2.0 * I, I]

    def expected_dims(self):
        return (self.dim,) * 3

    def evaluate(self, xs, jac, ctx):
        w = self._J[0][0, 0]
        return w * (xs[0] - 2.0 * xs[1] + xs[2]), (self._J if jac else None)


class MaxStep(Factor):
    """|τ_{w+1} − τ_w| ≤ δ per joint (2n inequalities)."""

    ftype = "MaxStep"
    __slots__ = ("delta", "_J")

    def __init__(self, k0: str, k1: str, n: int, delta: float, name: str | None = None):
        super().__init__((k0, k1), Kind.INEQ, 2 * n, name)
        self.delta = float(delta)
        I = np.eye(n)
        self._J = [np.vstack([-I, I]), np.vstack([I, -I])]

    def expected_dims(self):
        return (self.dim // 2,) * 2

    def evaluate(self, xs, jac, ctx):
        d = xs[1] - xs[0]
        return np.concatenate([d, -d]) - self.delta, (self._J if jac else None)
