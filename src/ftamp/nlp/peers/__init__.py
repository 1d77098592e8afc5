"""Peer NLP solvers on the same flat NLP as ours, for benchmarks and cross-checks.

Each adapter ``solve_with_X(nlp, init, tol=1e-4, time_limit=...) -> PeerResult`` hands the
*same* problem to another solver — the variables and bounds of :class:`~ftamp.nlp.Assembly`,
its equality / inequality / cost rows and the factors' analytic Jacobians — and verifies the
returned point with our assembly (:attr:`PeerResult.max_violation` is ours, never the peer's).

* :func:`solve_with_slsqp` — ``scipy.optimize.minimize(method='SLSQP')`` (dense).
* :func:`solve_with_ipopt` — IPOPT 3.14 bundled in ``casadi`` through a ``casadi.Callback``
  with a sparse Jacobian callback; limited-memory BFGS Hessian.
* :func:`solve_with_rai` — rai's ``NLP_Solver`` (package ``robotic``), Augmented Lagrangian,
  through ``setPyProblem``.

A peer *sampler* as well: :func:`rai_nlp_sampler` — rai's ``NLP_Sampler`` (what PyPI's
``optsam`` re-exports), which draws many feasible points of one NLP
(:mod:`ftamp.nlp.peers.rai_sampler`).

The peers are optional: this package imports without ``robotic`` or ``casadi``; an adapter
whose package is missing raises :class:`PeerUnavailable` (see :func:`available_peers`).
"""

from __future__ import annotations

import enum
import importlib
import importlib.util
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.peers.flat import FlatNLP, KindViolations, PeerTimeout
from ftamp.nlp.values import Values

__all__ = ["PeerStatus", "PeerResult", "PeerUnavailable", "FlatNLP", "KindViolations",
           "available_peers", "peer_solver", "PEERS", "solve_with_slsqp", "solve_with_ipopt",
           "solve_with_rai", "rai_nlp_sampler"]


class PeerUnavailable(ImportError):
    """The Python package of a peer solver is not installed (or cannot be loaded)."""


class PeerStatus(str, enum.Enum):
    FEASIBLE = "feasible"      #: our assembly verifies the returned point (≤ accept_tol)
    INFEASIBLE = "infeasible"  #: the peer stopped at a point that violates constraints
    FAILED = "failed"          #: the peer errored, hit an iteration/evaluation limit or NaN
    TIMEOUT = "timeout"        #: the time limit ran out


@dataclass(frozen=True)
class PeerResult:
    """Outcome of one peer solve. ``max_violation``/``violation`` are recomputed by our
    assembly at the returned point (clipped to the bounds)."""

    solver: str
    status: PeerStatus
    values: Values
    max_violation: float
    time_s: float
    evaluations: int
    message: str = ""
    violation: KindViolations | None = field(default=None, repr=False)
    cost: float = 0.0

    @property
    def feasible(self) -> bool:
        return self.status is PeerStatus.FEASIBLE

    def __repr__(self) -> str:
        return (f"PeerResult({self.solver}, {self.status.value}, max_violation="
                f"{self.max_violation:.2e}, time={self.time_s * 1e3:.1f} ms, "
                f"evaluations={self.evaluations}, message={self.message!r})")


def finish(solver: str, flat: FlatNLP, x: np.ndarray | None, time_s: float, accept_tol: float,
           status_if_violated: PeerStatus, message: str) -> PeerResult:
    """Verify ``x`` with our assembly and build the :class:`PeerResult`."""
    if x is None:
        x = flat.x0
    xc, viol = flat.verify(x)
    mv = viol.max
    status = PeerStatus.FEASIBLE if mv <= accept_tol else status_if_violated
    cost = 0.0
    if flat.cost.size and np.isfinite(mv):
        r = flat.asm.evaluate(xc, jac=False).r[flat.cost]
        cost = float(r @ r)
    return PeerResult(solver, status, flat.to_values(xc), mv, time_s, flat.evaluations,
                      message, viol, cost)


def _has(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def available_peers() -> dict[str, str | None]:
    """``{name: None if usable else reason}`` for every peer (imports the packages to check)."""
    out: dict[str, str | None] = {"slsqp": None}
    for name, mod in (("ipopt", "casadi"), ("rai", "robotic")):
        if not _has(mod):
            out[name] = f"python package '{mod}' is not installed (pip install -r requirements-peers.lock)"
            continue
        try:
            importlib.import_module(mod)
            out[name] = None
        except Exception as e:  # e.g. robotic without the system liblapack3
            out[name] = f"'{mod}' fails to import: {e}"
    return out


def solve_with_slsqp(nlp: FactoredNLP, init: Mapping, **kw):
    """See :func:`ftamp.nlp.peers.scipy_slsqp.solve_with_slsqp`."""
    from ftamp.nlp.peers.scipy_slsqp import solve_with_slsqp as f
    return f(nlp, init, **kw)


def solve_with_ipopt(nlp: FactoredNLP, init: Mapping, **kw):
    """See :func:`ftamp.nlp.peers.ipopt_casadi.solve_with_ipopt` (needs ``casadi``)."""
    if not _has("casadi"):
        raise PeerUnavailable("solve_with_ipopt needs the 'casadi' package (casadi==3.8.2)")
    from ftamp.nlp.peers.ipopt_casadi import solve_with_ipopt as f
    return f(nlp, init, **kw)


def solve_with_rai(nlp: FactoredNLP, init: Mapping, **kw):
    """See :func:`ftamp.nlp.peers.rai_nlp.solve_with_rai` (needs ``robotic``)."""
    if not _has("robotic"):
        raise PeerUnavailable("solve_with_rai needs the 'robotic' package (robotic==0.4.2)")
    try:
        from ftamp.nlp.peers.rai_nlp import solve_with_rai as f
    except ImportError as e:
        raise PeerUnavailable(f"'robotic' fails to import (apt package liblapack3?): {e}") from e
    return f(nlp, init, **kw)


def rai_nlp_sampler(nlp: FactoredNLP, seed: int = 0, options: dict | None = None):
    """See :class:`ftamp.nlp.peers.rai_sampler.RaiNLPSampler` (needs ``robotic``)."""
    if not _has("robotic"):
        raise PeerUnavailable("rai_nlp_sampler needs the 'robotic' package (robotic==0.4.2)")
    try:
        from ftamp.nlp.peers.rai_sampler import RaiNLPSampler
    except ImportError as e:
        raise PeerUnavailable(f"'robotic' fails to import (apt package liblapack3?): {e}") from e
    return RaiNLPSampler(nlp, seed=seed, options=options)


#: name -> adapter
PEERS: dict[str, Callable[..., PeerResult]] = {
    "slsqp": solve_with_slsqp, "ipopt": solve_with_ipopt, "rai": solve_with_rai}


def peer_solver(name: str) -> Callable[..., PeerResult]:
    from ftamp.errors import UnknownNameError
    try:
        return PEERS[name]
    except KeyError:
        raise UnknownNameError(f"unknown peer solver (known: {', '.join(PEERS)})",
                               source="peers", field="solver", value=name) from None
