"""rai's ``NLP_Solver`` (package ``robotic`` 0.4.2) on the flat NLP, Augmented Lagrangian.

What rai 0.4.2's ``setPyProblem`` needs (found by probing; the error messages name them): a
Python object with the *members* ``dimension`` (int), ``types`` (list of ``ry.OT``, one per
feature row) and ``bounds`` (2 × n array: lower row, upper row; ±inf allowed), and the methods
``evaluate(x) -> (phi, J)`` with a *dense* ``J`` (a scipy sparse matrix fails to convert) and
``getInitializationSample() -> x``; it also looks up ``getFHessian`` (optional). Our rows map to
``OT.eq`` (h = 0), ``OT.ineq`` (g ≤ 0) and ``OT.sos`` (sum of squares: the cost rows, plus
``sqrt(regularization)·(x − x0)`` as a tiny proximity regulariser). The solver method is set
with ``setSolver(OptMethod.AugmentedLag)`` *after* ``setOptions`` (``setOptions`` resets it).
rai has no time limit: a Python exception raised in ``evaluate`` propagates out of ``solve``,
which is how the time limit is enforced.
"""

from __future__ import annotations

import time
from collections.abc import Mapping

import numpy as np
import robotic as ry

from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.peers import PeerResult, PeerStatus, finish
from ftamp.nlp.peers.flat import FlatNLP, PeerTimeout

__all__ = ["solve_with_rai", "RaiPyNLP"]


class RaiPyNLP:
    """The Python NLP object rai's ``NLP_Solver.setPyProblem`` reads."""

    def __init__(self, flat: FlatNLP, regularization: float):
        self.flat = flat
        self.dimension = int(flat.n)
        self._rows = np.concatenate([flat.eq, flat.ineq, flat.cost]).astype(int)
        self.types = ([ry.OT.eq] * flat.eq.size + [ry.OT.ineq] * flat.ineq.size
                      + [ry.OT.sos] * flat.cost.size)
        self._s = float(np.sqrt(regularization)) if regularization > 0 else 0.0
        if self._s:
            self.types += [ry.OT.sos] * flat.n
        self.bounds = np.vstack([flat.lower, flat.upper]).astype(float)
        self.last_x = flat.x0.copy()

    def getDimension(self) -> int:
        return self.dimension

    def getFeatureTypes(self):
        return self.types

    def getBounds(self):
        return self.bounds

    def getInitializationSample(self):
        return self.flat.x0.copy()

    def evaluate(self, x):
        x = np.asarray(x, dtype=float).reshape(-1)
        self.last_x = x.copy()
        r, _ = self.flat.evaluate(x, jac=True)
        J = self.flat.jacobian_dense(x)
        phi = r[self._rows]
        Jp = J[self._rows]
        if self._s:
            phi = np.concatenate([phi, self._s * (x - self.flat.x0)])
            Jp = np.vstack([Jp, self._s * np.eye(self.dimension)])
        return phi, np.ascontiguousarray(Jp)


def solve_with_rai(nlp: FactoredNLP, init: Mapping, tol: float = 1e-4, time_limit: float = 60.0,
                   max_evaluations: int = 2000, regularization: float = 1e-6,
                   accept_tol: float | None = None, options: Mapping | None = None) -> PeerResult:
    """Solve ``nlp`` from ``init`` with rai's Augmented Lagrangian. ``options`` are extra
    ``NLP_Solver.setOptions`` keywords. ``accept_tol`` defaults to ``10·tol``."""
    t0 = time.perf_counter()
    flat = FlatNLP(nlp, init, time_limit)
    acc = 10 * tol if accept_tol is None else accept_tol
    prob = RaiPyNLP(flat, regularization)
    status_bad, message, x = PeerStatus.INFEASIBLE, "", None
    try:
        s = ry.NLP_Solver()
        s.setPyProblem(prob)
        o = {"verbose": 0, "stopTolerance": float(tol), "stopEvals": int(max_evaluations)}
        if options:
            o.update(options)
        s.setOptions(**o)
        s.setSolver(ry.OptMethod.AugmentedLag)  # after setOptions, which resets the method
        s.setInitialization(flat.x0.copy())
        ret = s.solve()
        x = np.asarray(ret.x, dtype=float).reshape(-1)
        message = (f"rai feasible={ret.feasible} eq={ret.eq:.3g} ineq={ret.ineq:.3g} "
                   f"evals={ret.evals}")
        if ret.evals >= max_evaluations:
            status_bad = PeerStatus.FAILED
            message += " (evaluation limit)"
    except PeerTimeout:
        x, status_bad, message = prob.last_x, PeerStatus.TIMEOUT, f"time limit {time_limit:g} s"
    except RuntimeError as e:
        x, status_bad = prob.last_x, PeerStatus.FAILED
        message = f"rai error: {str(e).splitlines()[0] if str(e) else type(e).__name__}"
    return finish("rai", flat, x, time.perf_counter() - t0, acc, status_bad, message)
