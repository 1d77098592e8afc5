"""The flat view of a :class:`~ftamp.nlp.FactoredNLP` that every peer solver is given.

Every peer sees the *same* NLP as our solver: the variables of :class:`~ftamp.nlp.Assembly` in
its order, its box bounds, and its residual rows split by kind (equalities ``h = 0``,
inequalities ``g ≤ 0``, cost rows minimised as ``‖r_c‖²``), with the analytic Jacobians of the
factors. :class:`FlatNLP` caches the last evaluation point, so that solvers that ask for the
objective, the constraints and their Jacobians in separate calls (SLSQP, IPOPT) evaluate the
factors once per point. Verification of a returned point always goes through our assembly.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ftamp.errors import InvalidValueError
from ftamp.nlp.assembly import Assembly
from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.values import Values

__all__ = ["FlatNLP", "PeerTimeout", "KindViolations"]


class PeerTimeout(Exception):
    """Raised inside a peer's callback when its time limit has passed (aborts the peer)."""


@dataclass(frozen=True)
class KindViolations:
    """Violation of a point, per factor kind, as computed by our assembly."""

    eq: float        #: max |h| over equality rows
    ineq: float      #: max(g, 0) over inequality rows
    bounds: float    #: max distance outside the box bounds (before clipping)
    per_factor: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))

    @property
    def max(self) -> float:
        return max(self.eq, self.ineq)


class FlatNLP:
    """Vector view of ``nlp`` with evaluation caching, a deadline and our verification."""

    def __init__(self, nlp: FactoredNLP, init: Mapping, time_limit: float | None = None):
        self.nlp = nlp
        self.asm = Assembly(nlp)
        a = self.asm
        vals = Values({k: init[k] for k in nlp.keys if k in init})
        missing = [k for k in nlp.keys if k not in vals]
        if missing:
            raise InvalidValueError("initial values missing for some variables", source="init",
                                    field=missing[0], value=len(missing))
        vals.check_finite("init")
        self.x0 = np.clip(a.to_vector(vals), a.lower, a.upper)
        self.n, self.m = a.n, a.m
        self.eq, self.ineq, self.cost = a.eq_rows, a.ineq_rows, a.cost_rows
        self.lower, self.upper = a.lower, a.upper
        self.deadline = None if time_limit is None else time.perf_counter() + float(time_limit)
        self.evaluations = 0
        self._x: np.ndarray | None = None
        self._r: np.ndarray | None = None
        self._J: np.ndarray | sp.csr_matrix | None = None
        # CSC sparsity pattern of the full Jacobian (row-major CSR of the assembly re-sorted).
        csr = sp.csr_matrix((np.arange(1, a.nnz + 1, dtype=float), a._indices, a._indptr),
                            shape=(a.m, a.n))
        csc = csr.tocsc()
        csc.sort_indices()
        self.csc_indptr = csc.indptr.astype(np.int64)
        self.csc_indices = csc.indices.astype(np.int64)
        self._csc_from_csr = (csc.data - 1).astype(np.int64)  # CSR data index of each CSC entry
        self.csc_cols = np.repeat(np.arange(a.n), np.diff(self.csc_indptr))

    # -- evaluation -----------------------------------------------------------------------------
    def check_deadline(self) -> None:
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise PeerTimeout("time limit")

    def evaluate(self, x: np.ndarray, jac: bool = True):
        """Residuals ``r`` (all rows) and, if ``jac``, the Jacobian (dense or CSR), cached."""
        x = np.asarray(x, dtype=float).reshape(-1)
        if self._x is not None and np.array_equal(x, self._x) and (not jac or self._J is not None):
            return self._r, self._J
        self.check_deadline()
        ev = self.asm.evaluate(x, jac=jac)
        self.evaluations += 1
        self._x = x.copy()
        self._r = ev.r.copy()
        if jac:
            J = ev.J
            self._J = J.copy() if J is not None else None
        else:
            self._J = None
        return self._r, self._J

    def residual(self, x) -> np.ndarray:
        return self.evaluate(x, jac=False)[0]

    def jacobian_dense(self, x) -> np.ndarray:
        J = self.evaluate(x, jac=True)[1]
        return J if isinstance(J, np.ndarray) else J.toarray()

    def jacobian_csc_data(self, x) -> np.ndarray:
        """Jacobian entries in the order of the CSC pattern (``csc_indptr``, ``csc_indices``)."""
        J = self.evaluate(x, jac=True)[1]
        if isinstance(J, np.ndarray):
            return J[self.csc_indices, self.csc_cols]
        return J.data[self._csc_from_csr]

    # -- verification ---------------------------------------------------------------------------
    def verify(self, x: np.ndarray) -> tuple[np.ndarray, KindViolations]:
        """Clip ``x`` to the bounds and compute its violation per kind with our assembly
        (a fresh evaluation, not the peer's last cached one)."""
        x = np.asarray(x, dtype=float).reshape(-1)
        out_of_box = float(np.max(np.maximum(self.lower - x, 0.0) + np.maximum(x - self.upper, 0.0),
                                  initial=0.0))
        xc = np.clip(x, self.lower, self.upper)
        if not np.all(np.isfinite(xc)):
            pf = np.full(len(self.asm.factors), np.inf)
            return xc, KindViolations(np.inf, np.inf, out_of_box, pf)
        r = self.asm.evaluate(xc, jac=False).r
        if not np.all(np.isfinite(r)):
            pf = np.full(len(self.asm.factors), np.inf)
            return xc, KindViolations(np.inf, np.inf, out_of_box, pf)
        eq = float(np.max(np.abs(r[self.eq]), initial=0.0))
        iq = float(max(np.max(r[self.ineq], initial=0.0), 0.0))
        return xc, KindViolations(eq, iq, out_of_box, self.asm.factor_violations(r))

    def to_values(self, x: np.ndarray) -> Values:
        return self.asm.to_values(np.asarray(x, dtype=float))

    def __repr__(self) -> str:
        return (f"FlatNLP(n={self.n}, eq={self.eq.size}, ineq={self.ineq.size}, "
                f"cost={self.cost.size}, nnz={self.asm.nnz})")
