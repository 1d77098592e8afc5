"""Factors on trajectory variables: waypoints of one entity between two keyframes.

A trajectory variable ``τ`` of a robot with ``n`` joints and ``W`` waypoints is the vector
``[τ_0, …, τ_{W−1}]`` (W·n entries). ``TrajBoundary`` ties its first waypoint to the keyframe
before and its last to the keyframe after; ``Smoothness`` is the squared-acceleration cost by
finite differences; ``ZeroVelocity`` keeps every waypoint of an object's relative-pose trajectory
equal to the keyframe value (the object does not move w.r.t. its parent during the phase).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ftamp.nlp.factor import Factor, Kind

__all__ = ["TrajBoundary", "Smoothness", "ZeroVelocity", "MaxStep"]


class TrajBoundary(Factor):
    """τ[w] − x = 0 for waypoint ``w`` (0 = start, −1 = end)."""

    ftype = "Boundary"
    __slots__ = ("n", "W", "w", "_Jt", "_Jx")

    def __init__(self, tau_key: str, key: str, n: int, W: int, end: bool, name: str | None = None):
        self.n, self.W = int(n), int(W)
        self.w = W - 1 if end else 0
        super().__init__((tau_key, key), Kind.EQ, n, name)
        Jt = np.zeros((n, n * W))
        Jt[:, self.w * n:(self.w + 1) * n] = np.eye(n)
        self._Jt, self._Jx = Jt, -np.eye(n)

    def label(self) -> tuple:
        return (self.ftype, "end" if self.w else "start")

    def expected_dims(self):
        return (self.n * self.W, self.n)

    def evaluate(self, xs, jac, ctx):
        tau, x = xs
        n, w = self.n, self.w
        return tau[w * n:(w + 1) * n] - x, ([self._Jt, self._Jx] if jac else None)


def _second_difference(W: int, n: int) -> np.ndarray:
    D = np.zeros((W - 2, W))
    for i in range(W - 2):
        D[i, i], D[i, i + 1], D[i, i + 2] = 1.0, -2.0, 1.0
    return np.kron(D, np.eye(n))


class Smoothness(Factor):
    """Cost ‖w · Δ²τ‖²: squared accelerations (second differences) of the waypoints."""

    ftype = "Smoothness"
    __slots__ = ("_A",)

    def __init__(self, tau_key: str, n: int, W: int, weight: float = 1.0, name: str | None = None):
        if W < 3:
            raise ValueError("Smoothness needs at least 3 waypoints")
        self._A = weight * _second_difference(W, n)
        super().__init__((tau_key,), Kind.COST, self._A.shape[0], name)

    def expected_dims(self):
        return (self._A.shape[1],)

    def evaluate(self, xs, jac, ctx):
        return self._A @ xs[0], ([self._A] if jac else None)


class ZeroVelocity(Factor):
    """τ[i] − x = 0 for every waypoint i (W·d equalities)."""

    ftype = "ZeroVelocity"
    __slots__ = ("W", "d", "_Jt", "_Jx")

    def __init__(self, tau_key: str, key: str, d: int, W: int, name: str | None = None):
        self.W, self.d = int(W), int(d)
        super().__init__((tau_key, key), Kind.EQ, W * d, name)
        self._Jt = np.eye(W * d)
        self._Jx = -np.tile(np.eye(d), (W, 1))

    def expected_dims(self):
        return (self.W * self.d, self.d)

    def evaluate(self, xs, jac, ctx):
        tau, x = xs
        return tau - np.tile(x, self.W), ([self._Jt, self._Jx] if jac else None)


class MaxStep(Factor):
    """|τ[i+1] − τ[i]| ≤ δ per joint: keeps consecutive waypoints close, so that collision
    checks at the waypoints say something about the motion between them."""

    ftype = "MaxStep"
    __slots__ = ("_D", "delta")

    def __init__(self, tau_key: str, n: int, W: int, delta: float, name: str | None = None):
        D = np.zeros((W - 1, W))
        for i in range(W - 1):
            D[i, i], D[i, i + 1] = -1.0, 1.0
        D = np.kron(D, np.eye(n))
        self._D = np.vstack([D, -D])
        self.delta = float(delta)
        super().__init__((tau_key,), Kind.INEQ, self._D.shape[0], name)

    def expected_dims(self):
        return (self._D.shape[1],)

    def evaluate(self, xs, jac, ctx):
        return self._D @ xs[0] - self.delta, ([self._D] if jac else None)
