"""scipy's SLSQP on the flat NLP.

``minimize(method='SLSQP')`` with one ``'eq'`` constraint dict (``h(x) = 0``) and one ``'ineq'``
dict; scipy's convention is ``c(x) ≥ 0``, so it receives ``−g`` and ``−∂g``. Analytic Jacobians
(dense: SLSQP is a dense method), the variables' box bounds (infinite ones as ``None``).
Objective: ``‖r_cost‖² + regularization · ‖x − x0‖²``; for a pure feasibility NLP only the tiny
regulariser remains (it makes the minimiser unique and costs nothing measurable).
The time limit is enforced by aborting from inside the callbacks.
"""

from __future__ import annotations

import time
from collections.abc import Mapping

import numpy as np
from scipy.optimize import minimize

from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.peers import PeerResult, PeerStatus, finish
from ftamp.nlp.peers.flat import FlatNLP, PeerTimeout

__all__ = ["solve_with_slsqp"]


def solve_with_slsqp(nlp: FactoredNLP, init: Mapping, tol: float = 1e-4, time_limit: float = 60.0,
                     max_iter: int = 1000, regularization: float = 1e-6,
                     accept_tol: float | None = None) -> PeerResult:
    """Solve ``nlp`` from ``init`` with SLSQP. ``accept_tol`` (default ``10·tol``) is the
    violation, by our assembly, under which the result counts as feasible."""
    t0 = time.perf_counter()
    flat = FlatNLP(nlp, init, time_limit)
    acc = 10 * tol if accept_tol is None else accept_tol
    eq, iq, co = flat.eq, flat.ineq, flat.cost
    x0 = flat.x0
    last = {"x": x0.copy()}

    def f(x):
        last["x"] = np.array(x, dtype=float)
        r = flat.residual(x)
        rc = r[co]
        d = x - x0
        return float(rc @ rc) + regularization * float(d @ d)

    def df(x):
        g = 2.0 * regularization * (x - x0)
        if co.size:
            r = flat.residual(x)
            g = g + 2.0 * (flat.jacobian_dense(x)[co].T @ r[co])
        return g

    cons = []
    if eq.size:
        cons.append({"type": "eq", "fun": lambda x: flat.residual(x)[eq],
                     "jac": lambda x: flat.jacobian_dense(x)[eq]})
    if iq.size:
        cons.append({"type": "ineq", "fun": lambda x: -flat.residual(x)[iq],
                     "jac": lambda x: -flat.jacobian_dense(x)[iq]})
    bounds = [(None if not np.isfinite(lo) else float(lo), None if not np.isfinite(hi) else float(hi))
              for lo, hi in zip(flat.lower, flat.upper)]
    status_bad, message, x = PeerStatus.INFEASIBLE, "", None
    try:
        res = minimize(f, x0, jac=df, method="SLSQP", bounds=bounds, constraints=cons,
                       options={"maxiter": int(max_iter), "ftol": float(tol)})
        x = res.x
        message = f"scipy status {res.status}: {res.message} (nit={res.nit})"
        if res.status == 9:  # iteration limit
            status_bad = PeerStatus.FAILED
    except PeerTimeout:
        x, status_bad, message = last["x"], PeerStatus.TIMEOUT, f"time limit {time_limit:g} s"
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as e:
        x, status_bad, message = last["x"], PeerStatus.FAILED, f"{type(e).__name__}: {e}"
    return finish("slsqp", flat, x, time.perf_counter() - t0, acc, status_bad, message)
