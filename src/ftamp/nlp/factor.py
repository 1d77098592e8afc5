"""Constraint and cost factors.

A factor is an evaluator plus the ordered keys of the variables it touches (Drake's ``Binding``,
rai's ``featureVariables``). The one evaluation contract is::

    evaluate(xs, jac, ctx) -> (residual[dim], [J_i (dim × n_i) per variable] or None)

with ``kind``: ``EQ`` (residual = 0), ``INEQ`` (residual ≤ 0) or ``COST`` (minimise ‖residual‖²).
Jacobians are computed only when ``jac`` is true. ``ctx`` is an :class:`EvalContext` whose cache
lives for one evaluation point, so that factors sharing e.g. the forward kinematics of one robot
configuration compute it once.

Factor *type* identity matters (the graph database matches on it, the GNN shares one network per
type): ``ftype`` is a class attribute, and :meth:`Factor.label` adds the parameters that change
the geometry (entity names, frames) but never the time index.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Sequence
from typing import Any, ClassVar

import numpy as np

from ftamp.errors import NLPStructureError

__all__ = ["Kind", "Factor", "EvalContext", "Ref", "Equal", "QuadraticCost", "LinearIneq"]


class Kind(enum.Enum):
    EQ = "eq"
    INEQ = "ineq"
    COST = "cost"
    MIXED = "mixed"  #: the first ``n_eq`` rows are equalities, the others inequalities


class EvalContext:
    """Per-evaluation-point cache shared by the factors evaluated at the same point."""

    __slots__ = ("cache", "jac")

    def __init__(self, jac: bool = False):
        self.cache: dict[Any, Any] = {}
        self.jac = jac

    def get(self, key: Any, compute: Callable[[], Any]) -> Any:
        c = self.cache
        if key in c:
            return c[key]
        v = compute()
        c[key] = v
        return v


class Factor:
    """Base class of every factor. Subclasses set ``ftype`` and implement :meth:`evaluate`."""

    ftype: ClassVar[str] = "factor"
    __slots__ = ("keys", "kind", "dim", "name", "n_eq")

    def __init__(self, keys: Sequence[str], kind: Kind, dim: int, name: str | None = None,
                 n_eq: int | None = None):
        if not keys:
            raise NLPStructureError(f"{self.ftype}: a factor needs at least one variable key")
        if len(set(keys)) != len(keys):
            raise NLPStructureError(f"{self.ftype}: duplicate variable keys {list(keys)}")
        if not isinstance(kind, Kind):
            raise NLPStructureError(f"{self.ftype}: kind must be a Kind, got {kind!r}")
        if int(dim) != dim or dim <= 0:
            raise NLPStructureError(f"{self.ftype}: output dimension must be positive, got {dim!r}")
        if kind is Kind.MIXED:
            if n_eq is None or not 0 <= n_eq <= dim:
                raise NLPStructureError(f"{self.ftype}: a MIXED factor needs 0 <= n_eq <= dim, got {n_eq!r}")
        self.n_eq = int(n_eq) if kind is Kind.MIXED else (dim if kind is Kind.EQ else 0)
        self.keys: tuple[str, ...] = tuple(keys)
        self.kind = kind
        self.dim = int(dim)
        self.name = name or f"{self.ftype}({', '.join(self.keys)})"

    # -- the evaluation contract -------------------------------------------------------------
    def evaluate(self, xs: Sequence[np.ndarray], jac: bool, ctx: EvalContext
                 ) -> tuple[np.ndarray, list[np.ndarray] | None]:
        raise NotImplementedError

    def jacobian_columns(self) -> tuple | None:
        """Structural sparsity: per variable, the column indices its Jacobian block can have
        non-zero (None for a variable, or for the whole factor, means dense). Blocks are still
        returned dense; the assembly keeps only these columns."""
        return None

    def expected_dims(self) -> tuple[int, ...] | None:
        """Sizes of the variables this factor expects (checked when added to a graph)."""
        return None

    def label(self) -> tuple:
        """Label for subgraph matching: the type and the parameters that change its meaning."""
        return (self.ftype,)

    def violation(self, r: np.ndarray) -> float:
        """Violation of this factor for its residual ``r``: max |h| over equality rows and
        max(g, 0) over inequality rows; 0 for costs."""
        k = self.kind
        if k is Kind.EQ:
            return float(np.max(np.abs(r)))
        if k is Kind.INEQ:
            return max(0.0, float(np.max(r)))
        if k is Kind.MIXED:
            ne = self.n_eq
            v = float(np.max(np.abs(r[:ne]))) if ne else 0.0
            if ne < r.size:
                v = max(v, float(np.max(r[ne:])))
            return max(v, 0.0)
        return 0.0

    def __repr__(self) -> str:
        return f"<{self.name} {self.kind.value} dim={self.dim}>"


# --- generic factors that the NLP layer itself needs (fixing, merging, projecting) ------------

class Ref(Factor):
    """Fix a variable (or some of its entries) to a given value: x[idx] - value = 0."""

    ftype = "Ref"
    __slots__ = ("value", "idx", "_J")

    def __init__(self, key: str, value: Sequence[float], idx: Sequence[int] | None = None, *,
                 n: int | None = None, name: str | None = None):
        value = np.asarray(value, dtype=float).reshape(-1)
        self.value = value
        self.idx = None if idx is None else np.asarray(idx, dtype=int)
        super().__init__((key,), Kind.EQ, value.size, name)
        nvar = n if n is not None else (value.size if self.idx is None else int(self.idx.max()) + 1)
        self._J = np.eye(nvar)[self.idx] if self.idx is not None else np.eye(value.size)

    def expected_dims(self):
        return (self._J.shape[1],) if self.idx is not None else (self.value.size,)

    def label(self) -> tuple:
        return (self.ftype, tuple(np.round(self.value, 9)),
                None if self.idx is None else tuple(self.idx.tolist()))

    def evaluate(self, xs, jac, ctx):
        x = xs[0]
        r = (x if self.idx is None else x[self.idx]) - self.value
        return r, ([self._J] if jac else None)


class Equal(Factor):
    """Two variables of the same size are equal: x_a - x_b = 0 (time consistency)."""

    ftype = "Equal"
    __slots__ = ("_I", "_mI")

    def __init__(self, key_a: str, key_b: str, dim: int, name: str | None = None):
        super().__init__((key_a, key_b), Kind.EQ, dim, name)
        self._I = np.eye(dim)
        self._mI = -self._I

    def expected_dims(self):
        return (self.dim, self.dim)

    def evaluate(self, xs, jac, ctx):
        return xs[0] - xs[1], ([self._I, self._mI] if jac else None)


class QuadraticCost(Factor):
    """Cost ‖W (x - target)‖² on one variable (regularisation, projection onto a reference)."""

    ftype = "QuadraticCost"
    __slots__ = ("target", "W")

    def __init__(self, key: str, target: Sequence[float], weight: float | Sequence[float] = 1.0,
                 name: str | None = None):
        target = np.asarray(target, dtype=float).reshape(-1)
        w = np.broadcast_to(np.asarray(weight, dtype=float), target.shape)
        self.target = target
        self.W = np.diag(w)
        super().__init__((key,), Kind.COST, target.size, name)

    def expected_dims(self):
        return (self.target.size,)

    def evaluate(self, xs, jac, ctx):
        return self.W @ (xs[0] - self.target), ([self.W] if jac else None)


class LinearIneq(Factor):
    """A x - b ≤ 0 on one variable."""

    ftype = "LinearIneq"
    __slots__ = ("A", "b")

    def __init__(self, key: str, A, b, name: str | None = None):
        self.A = np.atleast_2d(np.asarray(A, dtype=float))
        self.b = np.asarray(b, dtype=float).reshape(-1)
        super().__init__((key,), Kind.INEQ, self.A.shape[0], name)

    def expected_dims(self):
        return (self.A.shape[1],)

    def evaluate(self, xs, jac, ctx):
        return self.A @ xs[0] - self.b, ([self.A] if jac else None)
