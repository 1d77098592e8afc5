"""IPOPT (3.14, bundled with ``casadi`` 3.8.2, MUMPS linear solver) on the flat NLP.

Route that works with a black-box Python function and an analytic sparse Jacobian: a
``casadi.Callback`` ``res(x) -> r`` (all residual rows) whose ``has_jacobian``/``get_jacobian``
return a second ``Callback`` ``jac_res(x, r) -> ∂r/∂x`` with the fixed sparsity pattern of our
assembly (CSC). The NLP handed to ``nlpsol('ipopt')`` is built on MX from one call node::

    f = ‖r[cost]‖² + regularization · ‖x − x0‖²,   g = [r[eq]; r[ineq]],
    lbg = [0; −∞], ubg = [0; 0],   lbx/ubx = the variable bounds.

casadi derives ∇f and the constraint Jacobian from the Jacobian callback (no finite differences:
``enable_fd`` is off). There is no second-order information, so IPOPT runs with
``hessian_approximation = 'limited-memory'`` (L-BFGS). Pitfalls found: the Jacobian callback may
not be named ``'jac'`` (reserved), and every callback object ``get_jacobian`` returns must be
kept alive by Python for the lifetime of the solver (else "Callback object has been deleted").
The time limit is IPOPT's ``max_wall_time``; the banner and iteration output are switched off.
"""

from __future__ import annotations

import time
from collections.abc import Mapping

import casadi as ca
import numpy as np

from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.peers import PeerResult, PeerStatus, finish
from ftamp.nlp.peers.flat import FlatNLP

__all__ = ["solve_with_ipopt"]

_OK = {"Solve_Succeeded", "Solved_To_Acceptable_Level"}
_INFEASIBLE = {"Infeasible_Problem_Detected", "Restoration_Failed", "Search_Direction_Becomes_Too_Small",
               "Feasible_Point_Found"}
_TIMEOUT = {"Maximum_WallTime_Exceeded", "Maximum_CpuTime_Exceeded"}


class _JacCallback(ca.Callback):
    def __init__(self, name: str, flat: FlatNLP, sparsity: "ca.Sparsity"):
        ca.Callback.__init__(self)
        self.flat = flat
        self.S = sparsity
        self.construct(name, {"enable_fd": False})

    def get_n_in(self):
        return 2

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.flat.n, 1) if i == 0 else ca.Sparsity(self.flat.m, 1)

    def get_sparsity_out(self, i):
        return self.S

    def eval(self, arg):
        x = np.asarray(arg[0], dtype=float).reshape(-1)
        return [ca.DM(self.S, self.flat.jacobian_csc_data(x))]


class _ResCallback(ca.Callback):
    def __init__(self, name: str, flat: FlatNLP):
        ca.Callback.__init__(self)
        self.flat = flat
        self.S = ca.Sparsity(flat.m, flat.n, flat.csc_indptr.tolist(), flat.csc_indices.tolist())
        self._keep: list[_JacCallback] = []
        self.construct(name, {"enable_fd": False})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.flat.n, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.flat.m, 1)

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        cb = _JacCallback(name, self.flat, self.S)
        self._keep.append(cb)  # casadi holds no reference: keep it alive
        return cb

    def eval(self, arg):
        x = np.asarray(arg[0], dtype=float).reshape(-1)
        return [self.flat.residual(x)]


def solve_with_ipopt(nlp: FactoredNLP, init: Mapping, tol: float = 1e-4, time_limit: float = 60.0,
                     max_iter: int = 3000, regularization: float = 1e-6,
                     accept_tol: float | None = None, options: Mapping | None = None) -> PeerResult:
    """Solve ``nlp`` from ``init`` with casadi's IPOPT (L-BFGS Hessian). ``options`` are extra
    ``ipopt.*`` options (without the prefix). ``accept_tol`` defaults to ``10·tol``."""
    t0 = time.perf_counter()
    flat = FlatNLP(nlp, init, None)
    acc = 10 * tol if accept_tol is None else accept_tol
    res_cb = _ResCallback("ftamp_res", flat)
    x = ca.MX.sym("x", flat.n)
    r = res_cb(x)
    d = x - ca.DM(flat.x0)
    f = regularization * ca.sumsqr(d)
    if flat.cost.size:
        f = f + ca.sumsqr(r[flat.cost.tolist()])
    rows = np.concatenate([flat.eq, flat.ineq]).astype(int)
    g = r[rows.tolist()] if rows.size else ca.MX(0, 1)
    lbg = np.concatenate([np.zeros(flat.eq.size), np.full(flat.ineq.size, -np.inf)])
    ubg = np.zeros(rows.size)
    ip = {"print_level": 0, "sb": "yes", "tol": float(tol), "constr_viol_tol": float(tol),
          "hessian_approximation": "limited-memory", "max_iter": int(max_iter),
          "max_wall_time": float(time_limit)}
    if options:
        ip.update(options)
    opts = {"print_time": False, "verbose": False, "error_on_fail": False,
            **{f"ipopt.{k}": v for k, v in ip.items()}}
    lbx = np.where(np.isfinite(flat.lower), flat.lower, -np.inf)
    ubx = np.where(np.isfinite(flat.upper), flat.upper, np.inf)
    xs, status_bad, message = None, PeerStatus.FAILED, ""
    try:
        solver = ca.nlpsol("ftamp_ipopt", "ipopt", {"x": x, "f": f, "g": g}, opts)
        sol = solver(x0=flat.x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        xs = np.asarray(sol["x"], dtype=float).reshape(-1)
        st = solver.stats()
        rs = str(st.get("return_status", ""))
        message = f"ipopt {rs} (iter={st.get('iter_count', '?')})"
        if rs in _OK or rs in _INFEASIBLE:
            status_bad = PeerStatus.INFEASIBLE
        elif rs in _TIMEOUT:
            status_bad = PeerStatus.TIMEOUT
    except RuntimeError as e:  # casadi wraps errors of the callbacks and of IPOPT
        message = f"casadi error: {str(e).splitlines()[0] if str(e) else type(e).__name__}"
    elapsed = time.perf_counter() - t0
    if status_bad is PeerStatus.FAILED and elapsed > time_limit:
        status_bad = PeerStatus.TIMEOUT
    return finish("ipopt", flat, xs, elapsed, acc, status_bad, message)
