"""Joint limits and partial equalities (e.g. a mobile base that stays put)."""

from __future__ import annotations

import numpy as np

from ftamp.nlp.factor import Factor, Kind

__all__ = ["JointLimits", "PartialEqual"]


class JointLimits(Factor):
    """lower − q ≤ 0 and q − upper ≤ 0 (2n inequalities). Keyframe variables also carry the
    limits as bounds; the factor exists for solvers and validators that want them as rows."""

    ftype = "JointLimits"
    __slots__ = ("lower", "upper", "_J")

    def __init__(self, key: str, lower, upper, name: str | None = None):
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        n = self.lower.size
        super().__init__((key,), Kind.INEQ, 2 * n, name)
        self._J = np.vstack([-np.eye(n), np.eye(n)])

    def expected_dims(self):
        return (self.lower.size,)

    def evaluate(self, xs, jac, ctx):
        q = xs[0]
        return np.concatenate([self.lower - q, q - self.upper]), ([self._J] if jac else None)


class PartialEqual(Factor):
    """x_a[idx] − x_b[idx] = 0 (a mobile base that does not move between two keyframes)."""

    ftype = "PartialEqual"
    __slots__ = ("idx", "_Ja", "_Jb", "tag")

    def __init__(self, key_a: str, key_b: str, n: int, idx, tag: str = "", name: str | None = None):
        self.idx = np.asarray(idx, dtype=int)
        self.tag = tag
        super().__init__((key_a, key_b), Kind.EQ, self.idx.size, name)
        E = np.eye(n)[self.idx]
        self._Ja, self._Jb = E, -E

    def label(self) -> tuple:
        return (self.ftype, self.tag)

    def evaluate(self, xs, jac, ctx):
        return xs[0][self.idx] - xs[1][self.idx], ([self._Ja, self._Jb] if jac else None)
