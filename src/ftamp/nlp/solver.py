"""Augmented-Lagrangian solver with Gauss-Newton / Levenberg-Marquardt inner steps.

The inner problem at iteration k minimises (thesis, background chapter, PHR form)::

    L_A(x) = Σ‖r_c(x)‖² + ρ/2 Σ (h_j(x) + λ_j/ρ)² + ρ/2 Σ max(0, g_j(x) + μ_j/ρ)²

i.e. a sum of squares ‖R(x)‖², minimised by damped Gauss-Newton steps on the sparse block
Jacobian, with box bounds handled by a projected step on the free variables (variables at a bound
whose gradient pushes outwards are frozen). Duals: λ ← λ + ρ h, μ ← max(0, μ + ρ g); ρ grows when
the violation does not shrink enough. Equalities are ``h = 0``, inequalities ``g ≤ 0``.

Infeasibility is a result, not an exception: when the violation stalls while ρ grows, the solver
stops with status ``INFEASIBLE`` and reports the violation of every factor at the convergence
point (conflict extraction uses it).
"""

from __future__ import annotations

import enum
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ftamp.errors import InvalidValueError
from ftamp.nlp.assembly import Assembly
from ftamp.nlp.compact import compact
from ftamp.nlp.factor import Equal, Factor, Kind, QuadraticCost, Ref
from ftamp.nlp.graph import FactoredNLP
from ftamp.parallel import fork_available, fork_map, fork_speculate
from ftamp.nlp.values import Values

__all__ = ["NLPStatus", "ALConfig", "NLPResult", "AugmentedLagrangian", "solve", "sample_values"]


class NLPStatus(enum.Enum):
    FEASIBLE = "feasible"                      #: every constraint within tolerance
    INFEASIBLE = "infeasible"                  #: converged to a point that violates constraints
    ITERATION_LIMIT = "iteration_limit"
    TIME_LIMIT = "time_limit"
    NUMERICAL_FAILURE = "numerical_failure"    #: NaN/inf in a factor, or a singular system


@dataclass(frozen=True)
class ALConfig:
    """Settings of :class:`AugmentedLagrangian`. Constraints and the NLP's own cost factors are
    solved as given; a solve with ``x_ref`` (projection) adds ‖x − x_ref‖² weighted by
    ``ref_weight``."""

    #: feasibility tolerance: FEASIBLE when every constraint's violation is ≤ this (1e-4)
    tol: float = 1e-4
    #: outer (multiplier and penalty) iterations per attempt (30)
    max_outer: int = 30
    #: Gauss-Newton steps per inner solve (50)
    max_inner: int = 50
    #: residual evaluations per attempt before it stops with ITERATION_LIMIT (2000)
    max_evaluations: int = 2000
    #: initial penalty weight ρ (10)
    rho0: float = 10.0
    #: factor by which ρ grows when the violation did not shrink enough (5)
    rho_factor: float = 5.0
    #: upper bound on ρ (1e7)
    rho_max: float = 1e7
    #: ρ grows unless the violation fell below this fraction of the previous one (0.3)
    shrink_required: float = 0.3
    #: INFEASIBLE once ρ ≥ this (1e3) ...
    infeasible_rho: float = 1e3
    #: ... and the violation stalled in this many outer iterations in a row (3)
    infeasible_patience: int = 3
    #: cost-free NLPs: INFEASIBLE after this many stalls of converged inner solves, any ρ (1)
    feasibility_patience: int = 1
    #: an outer iteration stalls when the violation stays above this fraction of the last (0.6)
    infeasible_stall: float = 0.6
    #: a violation below this never counts as a stall: slow convergence is no infeasibility (5e-3)
    stall_floor: float = 5e-3
    #: Levenberg-Marquardt damping at each inner solve's start (1; docs/benchmarks.md §6)
    damping0: float = 1.0
    #: stop an inner solve when a step gains less than this × L_A (1e-6; the planners use 1e-3)
    inner_rtol: float = 1e-6
    #: damping rule after an accepted step: 'threshold' or 'gain_ratio' (damping_after_accept)
    damping_update: str = "threshold"
    #: added to the damping on the Gauss-Newton diagonal, keeping the system regular (1e-6)
    regularization: float = 1e-6
    #: seconds per solve, every attempt and component together (60)
    time_limit: float = 60.0
    #: attempts per connected component: the given start, then seeded random ones (1)
    restarts: int = 1
    #: weight of ‖x − x_ref‖² in a projection solve (1)
    ref_weight: float = 1.0
    #: not read: the Assembly itself picks dense Jacobians (n ≤ 400, m·n ≤ 400 000) (600)
    dense_threshold: int = 600
    #: after each step, rotation vectors beyond 1.5π turn into the same rotation at ≤ π (True)
    wrap_rotvecs: bool = True
    #: with costs, one more outer iteration once feasible (False: stop there, as planners need)
    polish_cost: bool = False
    #: solve connected components separately, F(G) = ∧_j F(G_j), each with its restarts (True)
    split_components: bool = True
    #: solve the compacted NLP (Ref-fixed variables substituted, Equal-tied merged) (True)
    compact: bool = True
    #: forked processes for components and restarts (1: none); the result does not depend on it
    workers: int = 1
    #: residual rows from which a component or its restarts use workers (a fork: ~10–50 ms) (1500)
    parallel_min_rows: int = 1500

    def __post_init__(self) -> None:
        if self.damping_update not in ("gain_ratio", "threshold"):
            raise InvalidValueError("damping_update must be 'gain_ratio' or 'threshold'",
                                    field="damping_update", value=self.damping_update)


@dataclass
class NLPResult:
    """Outcome of a solve. ``violations[i]`` is the violation of ``nlp.factors[i]`` at the
    returned point (max |h| for equalities, max(g, 0) for inequalities, 0 for costs)."""

    status: NLPStatus
    values: Values                #: the returned point (the best attempt's)
    violations: np.ndarray        #: per factor of the NLP, at ``values``
    max_violation: float          #: the largest of ``violations``
    cost: float                   #: sum of squared cost residuals at ``values``
    iterations: int               #: accepted inner steps of the returned attempt(s)
    outer_iterations: int         #: of the returned attempt (the most of any component)
    evaluations: int              #: residual evaluations over every attempt
    time_s: float                 #: wall-clock seconds of the solve
    attempts: int = 1             #: attempts made (the most of any component)
    message: str = ""             #: why the solve stopped
    factors: tuple[Factor, ...] = field(default=(), repr=False)  #: the factors ``violations`` refer to

    @property
    def feasible(self) -> bool:
        return self.status is NLPStatus.FEASIBLE

    def violated(self, tol: float | None = None) -> list[int]:
        """Indices of the factors violated by more than ``tol`` (default: 10× the solve tol)."""
        t = 1e-3 if tol is None else tol
        return [int(i) for i in np.flatnonzero(self.violations > t)]

    def violated_factors(self, tol: float | None = None) -> list[Factor]:
        return [self.factors[i] for i in self.violated(tol)]

    def __repr__(self) -> str:
        return (f"NLPResult({self.status.value}, max_violation={self.max_violation:.2e}, "
                f"iterations={self.iterations}, evaluations={self.evaluations}, "
                f"time={self.time_s * 1e3:.1f} ms, attempts={self.attempts})")


def sample_values(nlp: FactoredNLP, rng: np.random.Generator, given: Mapping | None = None) -> Values:
    """Random initial values for every variable of ``nlp``, keeping those in ``given``."""
    out = Values()
    for v in nlp.variables:
        if given is not None and v.key in given:
            out[v.key] = given[v.key]
        else:
            out[v.key] = v.sample(rng)
    return out


class _Stop(Exception):
    def __init__(self, status: NLPStatus, message: str):
        self.status = status
        self.message = message


class AugmentedLagrangian:
    """``AugmentedLagrangian(config).solve(nlp, init, seed)`` → :class:`NLPResult`."""

    def __init__(self, config: ALConfig | None = None,
                 callback: Callable[[dict], None] | None = None):
        self.config = config or ALConfig()
        self.callback = callback

    # -- public -------------------------------------------------------------------------------
    def solve(self, nlp: FactoredNLP, init: Mapping | None = None, seed: int = 0,
              x_ref: Mapping | None = None) -> NLPResult:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise InvalidValueError("the seed must be a non-negative integer", field="seed", value=seed)
        if init is not None:
            for k in nlp.keys:
                if k in init and not np.all(np.isfinite(np.asarray(init[k], dtype=float))):
                    raise InvalidValueError("initial value is not finite", source="init", field=k,
                                            value=np.asarray(init[k], dtype=float).tolist())
        if self.config.compact and any(isinstance(f, (Ref, Equal)) for f in nlp.factors):
            return self._solve_compacted(nlp, init, seed, x_ref)
        return self._solve_split(nlp, init, seed, x_ref)

    def _solve_compacted(self, nlp, init, seed, x_ref) -> NLPResult:
        t0 = time.perf_counter()
        c = compact(nlp)
        rep_init = None if init is None else {c.rep.get(k, k): v for k, v in init.items()
                                              if k not in c.fixed}
        rep_ref = None if x_ref is None else {c.rep.get(k, k): v for k, v in x_ref.items()
                                              if k not in c.fixed}
        if len(c.nlp.variables) and len(c.nlp):
            inner = self._solve_split(c.nlp, rep_init, seed, rep_ref)
            vals = inner.values
        else:
            inner = None
            vals = sample_values(c.nlp, np.random.default_rng([int(seed), 0]), rep_init)
        full = c.expand(vals)
        # the original factors' violations: the compacted ones' (the same numbers), the rest
        # evaluated alone (evaluating the whole original graph takes seconds on trajectory graphs)
        viol, cost = c.violations(vals, inner.violations if inner is not None
                                  else np.zeros(len(c.nlp.factors)))
        if not np.all(np.isfinite(viol)) or not np.isfinite(cost):
            viol = np.full(len(nlp.factors), np.inf)
            cost = 0.0
        mv = float(viol.max()) if viol.size else 0.0
        if inner is None:
            status = NLPStatus.FEASIBLE if mv <= self.config.tol else NLPStatus.INFEASIBLE
            message = "fixed by Ref/Equal alone"
            iters = outer = evals = 0
            attempts = 1
        else:
            status, message = inner.status, inner.message
            iters, outer, evals, attempts = inner.iterations, inner.outer_iterations, inner.evaluations, inner.attempts
        if c.constant_violation > self.config.tol:
            status, message = NLPStatus.INFEASIBLE, (
                f"contradictory fixed values (violation {c.constant_violation:.3g})")
        elif status is NLPStatus.FEASIBLE and mv > 10 * self.config.tol:  # pragma: no cover - guard
            status, message = NLPStatus.INFEASIBLE, "violation of the expanded solution"
        return NLPResult(status, full, viol, mv, cost, iters, outer, evals,
                         time.perf_counter() - t0, attempts, message, nlp.factors)

    def _solve_split(self, nlp: FactoredNLP, init, seed: int, x_ref) -> NLPResult:
        if self.config.split_components and len(nlp) > 1:
            comps = nlp.components(constraints_only=False)
            if len(comps) > 1:
                return self._solve_components(nlp, comps, init, seed, x_ref)
        return self._solve_connected(nlp, init, seed, x_ref, time.perf_counter() + self.config.time_limit)

    def _solve_components(self, nlp, comps, init, seed, x_ref) -> NLPResult:
        t0 = time.perf_counter()
        deadline = t0 + self.config.time_limit
        index = {id(f): i for i, f in enumerate(nlp.factors)}
        values = Values()
        viol = np.zeros(len(nlp.factors))
        status, message = NLPStatus.FEASIBLE, "constraints within tolerance"
        iters = outer = evals = attempts = 0
        cost = 0.0
        rank = {NLPStatus.FEASIBLE: 0, NLPStatus.ITERATION_LIMIT: 1, NLPStatus.INFEASIBLE: 2,
                NLPStatus.TIME_LIMIT: 3, NLPStatus.NUMERICAL_FAILURE: 4}
        def solve_one(ci):
            comp = comps[ci]
            sub_init = None if init is None else {k: init[k] for k in comp.keys if k in init}
            sub_ref = None if x_ref is None else {k: x_ref[k] for k in comp.keys if k in x_ref}
            return self._solve_connected(comp, sub_init or None, seed * 1009 + ci, sub_ref, deadline)

        pre: dict[int, NLPResult] = {}
        if self.config.workers > 1:
            rows = [sum(f.dim for f in c.factors) for c in comps]
            big = sorted((ci for ci in range(len(comps)) if rows[ci] >= self.config.parallel_min_rows),
                         key=lambda ci: -rows[ci])
            if len(big) >= 2:
                def job(ci):
                    r = solve_one(ci)
                    r.factors = ()  # factors stay in the parent (they do not pickle)
                    return r
                for ci, r in zip(big, fork_map(job, big, self.config.workers)):
                    r.factors = comps[ci].factors
                    pre[ci] = r
        for ci, comp in enumerate(comps):
            if ci in pre:
                r = pre[ci]
            elif time.perf_counter() > deadline:
                r = None
            else:
                r = solve_one(ci)
            if r is None:  # out of time before this component: sample values, flag the limit
                given = None if init is None else {k: init[k] for k in comp.keys if k in init}
                vals = sample_values(comp, np.random.default_rng([int(seed), ci]), given)
                values.update(vals)
                status, message = NLPStatus.TIME_LIMIT, "time limit"
                continue
            values.update(r.values)
            for f, v in zip(comp.factors, r.violations):
                viol[index[id(f)]] = v
            iters += r.iterations
            outer = max(outer, r.outer_iterations)
            evals += r.evaluations
            attempts = max(attempts, r.attempts)
            cost += r.cost
            if rank[r.status] > rank[status]:
                status, message = r.status, r.message
        return NLPResult(status, values, viol, float(viol.max()) if viol.size else 0.0, cost,
                         iters, outer, evals, time.perf_counter() - t0, attempts,
                         f"{len(comps)} components: {message}", nlp.factors)

    def _solve_connected(self, nlp: FactoredNLP, init, seed: int, x_ref, deadline: float) -> NLPResult:
        cfg = self.config
        t0 = time.perf_counter()
        work = nlp
        if x_ref is not None:
            extra = [QuadraticCost(k, x_ref[k], cfg.ref_weight, name=f"Proj({k})")
                     for k in nlp.keys if k in x_ref]
            work = FactoredNLP(nlp.variables, list(nlp.factors) + extra, nlp.name)
        asm = Assembly(work)
        n_orig = len(nlp.factors)
        best: NLPResult | None = None
        total_evals = 0
        attempts = 0

        def start(attempt: int) -> np.ndarray:
            rng = np.random.default_rng([int(seed), attempt])
            if attempt == 0 and init is not None:
                vals = sample_values(nlp, rng, init)
                for k in nlp.keys:
                    if k in init:
                        a = np.asarray(init[k], dtype=float).reshape(-1)
                        if not np.all(np.isfinite(a)):
                            raise InvalidValueError("initial value is not finite", source="init",
                                                    field=k, value=a.tolist())
            else:
                vals = sample_values(nlp, rng)
            return np.clip(asm.to_vector(vals), asm.lower, asm.upper)

        # restarts of a large component: the next `workers − 1` attempts run speculatively in
        # forked processes beside this one; results are taken in attempt order, and the first
        # that ends the serial loop ends it here too (the speculative ones are killed): the same
        # result as one at a time
        n_att = max(1, cfg.restarts)
        width = cfg.workers if (cfg.workers > 1 and n_att > 1 and asm.m >= cfg.parallel_min_rows
                                and fork_available()) else 1
        attempt, done = 0, False

        def take(res: NLPResult) -> bool:
            nonlocal best, attempts, total_evals, done
            attempts += 1
            total_evals += res.evaluations
            res.violations = res.violations[:n_orig]
            res.factors = nlp.factors
            if best is None or _better(res, best):
                best = res
            done = (res.status in (NLPStatus.FEASIBLE, NLPStatus.TIME_LIMIT, NLPStatus.NUMERICAL_FAILURE)
                    or time.perf_counter() > deadline)
            return not done

        while attempt < n_att and not done:
            batch = list(range(attempt, min(n_att, attempt + width)))
            starts = {a: start(a) for a in batch}
            # a child runs to the same deadline; one silent 10 s past it is stuck: solved here
            fork_speculate(lambda a: self._solve_once(asm, starts[a], deadline), batch, take,
                           wait_s=max(0.0, deadline - time.perf_counter()) + 10.0)
            attempt = batch[-1] + 1
        assert best is not None
        best.attempts = attempts
        best.evaluations = total_evals
        best.time_s = time.perf_counter() - t0
        return best

    # -- one attempt ----------------------------------------------------------------------------
    def _solve_once(self, asm: Assembly, x: np.ndarray, deadline: float) -> NLPResult:
        cfg = self.config
        t0 = time.perf_counter()
        eq, iq, co = asm.eq_rows, asm.ineq_rows, asm.cost_rows
        lam = np.zeros(eq.size)
        mu = np.zeros(iq.size)
        rho = cfg.rho0
        evals0 = asm.n_evaluations
        state = {"inner": 0, "outer": 0, "converged": False}
        status, message = NLPStatus.ITERATION_LIMIT, "outer iteration limit"
        ev = asm.evaluate(x, jac=True)
        viol_hist: list[float] = []
        stalls = 0
        try:
            if ev.bad_factor >= 0:
                raise _Stop(NLPStatus.NUMERICAL_FAILURE,
                            f"factor {asm.factors[ev.bad_factor].name} returned NaN/inf")
            for outer in range(cfg.max_outer):
                state["outer"] = outer + 1
                x, ev = self._inner(asm, x, ev, lam, mu, rho, deadline, state)
                r = ev.r
                h, g = r[eq], r[iq]
                viol = max(float(np.max(np.abs(h))) if h.size else 0.0,
                           float(np.max(g)) if g.size else 0.0, 0.0)
                if self.callback is not None:
                    self.callback({"outer": outer, "violation": viol, "rho": rho,
                                   "inner": state["inner"]})
                if viol <= cfg.tol:
                    if co.size == 0 or not cfg.polish_cost or (viol_hist and viol_hist[-1] <= cfg.tol):
                        status, message = NLPStatus.FEASIBLE, "constraints within tolerance"
                        break
                lam = lam + rho * h
                mu = np.maximum(0.0, mu + rho * g)
                if viol_hist and viol > cfg.infeasible_stall * viol_hist[-1] and viol > cfg.stall_floor:
                    stalls += 1
                else:
                    stalls = 0
                quick = (cfg.feasibility_patience > 0 and co.size == 0 and state["converged"]
                         and stalls >= cfg.feasibility_patience)
                if viol > cfg.tol and (quick or (rho >= cfg.infeasible_rho
                                                 and stalls >= cfg.infeasible_patience)):
                    status, message = NLPStatus.INFEASIBLE, (
                        f"violation stalled at {viol:.3g} with rho={rho:.3g}")
                    viol_hist.append(viol)
                    break
                if not viol_hist or viol > cfg.shrink_required * viol_hist[-1]:
                    rho = min(rho * cfg.rho_factor, cfg.rho_max)
                viol_hist.append(viol)
                if asm.n_evaluations - evals0 >= cfg.max_evaluations:
                    status, message = NLPStatus.ITERATION_LIMIT, "evaluation limit"
                    break
            else:
                if viol_hist and viol_hist[-1] > cfg.tol and rho >= cfg.infeasible_rho:
                    status, message = NLPStatus.INFEASIBLE, "outer iterations exhausted while infeasible"
        except _Stop as s:
            status, message = s.status, s.message
        except (np.linalg.LinAlgError, sla.LinAlgError, RuntimeError) as e:  # singular systems
            status, message = NLPStatus.NUMERICAL_FAILURE, f"linear algebra failure: {e}"
        viols = asm.factor_violations(ev.r) if np.all(np.isfinite(ev.r)) else np.full(len(asm.factors), np.inf)
        cost = float(ev.r[co] @ ev.r[co]) if co.size else 0.0
        return NLPResult(status, asm.to_values(x), viols,
                         float(viols.max()) if viols.size else 0.0, cost,
                         state["inner"], state["outer"], asm.n_evaluations - evals0,
                         time.perf_counter() - t0, message=message)

    # -- inner Gauss-Newton/LM on the augmented Lagrangian ----------------------------------------
    def _residual(self, asm: Assembly, r: np.ndarray, lam, mu, rho):
        """Row weights and stacked residual R of the augmented Lagrangian."""
        s = np.sqrt(0.5 * rho)
        w = np.ones(asm.m)
        R = r.copy()
        eq, iq = asm.eq_rows, asm.ineq_rows
        if eq.size:
            R[eq] = s * (r[eq] + lam / rho)
            w[eq] = s
        if iq.size:
            z = r[iq] + mu / rho
            active = z > 0
            R[iq] = np.where(active, s * z, 0.0)
            w[iq] = np.where(active, s, 0.0)
        return w, R

    def _inner(self, asm: Assembly, x, ev, lam, mu, rho, deadline, state):
        cfg = self.config
        lo, hi = asm.lower, asm.upper
        damping = cfg.damping0
        w, R = self._residual(asm, ev.r, lam, mu, rho)
        phi = float(R @ R)
        dense = asm.dense
        state["converged"] = False
        for it in range(cfg.max_inner):
            if time.perf_counter() > deadline:
                raise _Stop(NLPStatus.TIME_LIMIT, "time limit")
            if dense:
                Ra = R
                JR = ev.J * w[:, None]
                grad = JR.T @ Ra
                H = JR.T @ JR
            else:
                # rows of weight 0 (inactive inequalities: most collision rows of a large graph)
                # add nothing to the Gauss-Newton system: only the others are multiplied
                act = np.flatnonzero(w)
                Ra = R[act]
                Ja = ev.J[act]
                JR = sp.csr_matrix((Ja.data * np.repeat(w[act], np.diff(Ja.indptr)), Ja.indices,
                                    Ja.indptr), shape=Ja.shape)
                grad = JR.T @ Ra
                H = (JR.T @ JR).tocsc()
            # Bounds: freeze variables at a bound whose gradient points outwards.
            free = ~(((x <= lo) & (grad > 0)) | ((x >= hi) & (grad < 0)))
            nfree = int(free.sum())
            allfree = nfree == asm.n
            gfree = grad if allfree else grad[free]
            if nfree == 0 or float(np.max(np.abs(gfree))) < 1e-12 * (1.0 + phi):
                state["converged"] = True
                break
            if dense:
                Hf = H if allfree else H[np.ix_(free, free)]
            else:
                Hf = H if allfree else H[free][:, free]
            eye = None
            accepted = False
            for _ in range(12):
                d = damping + cfg.regularization
                if dense:
                    A = Hf.copy()
                    A[np.diag_indices_from(A)] += d
                    try:
                        df = np.linalg.solve(A, -gfree)
                    except (np.linalg.LinAlgError, sla.LinAlgError):
                        damping *= 10.0
                        continue
                else:
                    if eye is None:
                        eye = sp.identity(nfree, format="csc")
                    df = spla.spsolve(Hf + eye * d, -gfree, permc_spec="MMD_AT_PLUS_A")
                if not np.all(np.isfinite(df)):
                    damping *= 10.0
                    continue
                if allfree:
                    x_new = np.clip(x + df, lo, hi)
                else:
                    delta = np.zeros(asm.n)
                    delta[free] = df
                    x_new = np.clip(x + delta, lo, hi)
                step = x_new - x
                if cfg.wrap_rotvecs and asm.rotvec_starts.size:
                    asm.wrap_rotvecs(x_new)
                ev_new = asm.evaluate(x_new, jac=True)
                if ev_new.bad_factor >= 0:
                    damping *= 10.0
                    continue
                w_new, R_new = self._residual(asm, ev_new.r, lam, mu, rho)
                phi_new = float(R_new @ R_new)
                if phi_new < phi:
                    lin = Ra + JR @ step
                    pred = phi - float(lin @ lin)
                    ratio = (phi - phi_new) / pred if pred > 0 else 1.0
                    damping = damping_after_accept(damping, ratio, cfg.damping_update)
                    accepted = True
                    state["inner"] += 1
                    small = float(np.max(np.abs(step))) < 1e-10 * (1.0 + float(np.max(np.abs(x))))
                    # gains below 0.1·ρ·tol² cannot move a violation across the tolerance
                    tiny_gain = (phi - phi_new) < cfg.inner_rtol * phi + 0.1 * rho * cfg.tol ** 2
                    x, ev, w, R, phi = x_new, ev_new, w_new, R_new, phi_new
                    if small or tiny_gain:
                        state["converged"] = True
                        return x, ev
                    break
                damping *= 10.0
                if damping > 1e12:
                    break
            if not accepted:  # no descent step at any damping: a local minimum of L_A
                state["converged"] = True
                break
        return x, ev


def damping_after_accept(damping: float, ratio: float, rule: str = "threshold") -> float:
    """Levenberg-Marquardt damping after an accepted step whose gain ratio ϱ (actual over
    predicted decrease of the merit) is ``ratio``. 'threshold' (the default) divides it by 3 when
    ϱ > 0.25 and doubles it otherwise; 'gain_ratio' (Nielsen's rule) scales it by
    max(1/3, 1 − (2ϱ − 1)³): mediocre steps keep it, poor ones raise it up to 2×. A rejected
    step multiplies it by 10 either way (in the solver). Why the default: docs/benchmarks.md §6."""
    if rule == "gain_ratio":
        damping *= max(1.0 / 3.0, 1.0 - (2.0 * min(ratio, 1.0) - 1.0) ** 3)
    else:
        damping = damping / 3.0 if ratio > 0.25 else damping * 2.0
    return max(damping, 1e-9)


def _better(a: NLPResult, b: NLPResult) -> bool:
    if a.feasible != b.feasible:
        return a.feasible
    if a.feasible:
        return a.cost < b.cost
    return a.max_violation < b.max_violation


def solve(nlp: FactoredNLP, init: Mapping | None = None, seed: int = 0,
          config: ALConfig | None = None, x_ref: Mapping | None = None, **overrides) -> NLPResult:
    """Solve ``nlp`` with the Augmented-Lagrangian solver. Keyword overrides patch the config."""
    cfg = config or ALConfig()
    if overrides:
        cfg = replace(cfg, **overrides)
    return AugmentedLagrangian(cfg).solve(nlp, init, seed, x_ref)
