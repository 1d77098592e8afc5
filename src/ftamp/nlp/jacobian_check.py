"""Finite-difference check of factor Jacobians (run in tests on every factor type)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ftamp.nlp.factor import EvalContext, Factor

__all__ = ["JacobianCheck", "check_factor_jacobian"]


@dataclass(frozen=True)
class JacobianCheck:
    max_abs_error: float
    max_rel_error: float
    worst_variable: int

    def ok(self, tol: float = 1e-5) -> bool:
        return self.max_abs_error <= tol or self.max_rel_error <= tol


def check_factor_jacobian(factor: Factor, xs: Sequence[np.ndarray], eps: float = 1e-6) -> JacobianCheck:
    """Central differences of ``factor`` at ``xs`` against its analytic Jacobian blocks."""
    xs = [np.asarray(x, dtype=float).copy() for x in xs]
    _, Js = factor.evaluate(xs, True, EvalContext(True))
    worst_abs, worst_rel, worst_var = 0.0, 0.0, -1
    for i, x in enumerate(xs):
        num = np.zeros((factor.dim, x.size))
        for j in range(x.size):
            xp = [y.copy() for y in xs]
            xm = [y.copy() for y in xs]
            xp[i][j] += eps
            xm[i][j] -= eps
            rp, _ = factor.evaluate(xp, False, EvalContext(False))
            rm, _ = factor.evaluate(xm, False, EvalContext(False))
            num[:, j] = (np.asarray(rp) - np.asarray(rm)) / (2 * eps)
        err = float(np.max(np.abs(num - np.asarray(Js[i])))) if num.size else 0.0
        scale = float(np.max(np.abs(num))) if num.size else 0.0
        rel = err / max(scale, 1e-12)
        if err > worst_abs:
            worst_abs, worst_var = err, i
        worst_rel = max(worst_rel, min(rel, err))
    return JacobianCheck(worst_abs, worst_rel, worst_var)
