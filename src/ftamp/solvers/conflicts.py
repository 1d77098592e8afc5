"""Finding small infeasible subgraphs of a PNTC factored NLP (thesis ch. 5 and its appendix).

* :func:`time_search` — the double binary search on the time index: the smallest ``l`` with
  G[0..l] infeasible, then the largest ``f`` with G[f..l] infeasible: O(log K) NLP solves.
* relaxations loose → tight (:data:`~ftamp.pntc.relax.RELAXATION_ORDER`), each split into
  connected components that are checked separately (a minimal infeasible subgraph is connected);
* the convergence-point heuristic: the variables touched by the factors violated where the
  optimizer converged span a candidate, kept if it is still infeasible;
* :func:`deletion_filter` — the general fallback that guarantees minimality (w.r.t. the oracle).

Feasibility is decided by an :class:`Oracle`: the NLP solver with restarts, a cache of graphs
already solved in this run, and optionally the graph database.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

from ftamp.nlp import FactoredNLP, NLPResult
from ftamp.nlp.solver import ALConfig, AugmentedLagrangian
from ftamp.pntc.builder import PNTCGraph, _last_step
from ftamp.pntc.relax import RELAXATION_ORDER, Relaxation, relax
from ftamp.nlp import NLPStatus
from ftamp.solvers.base import Deadline, NumericalTrouble, Stats
from ftamp.solvers.graph_db import GraphDatabase

__all__ = ["Oracle", "Conflict", "ExtractionConfig", "extract_conflict", "time_search",
           "deletion_filter", "factor_span"]


@dataclass(frozen=True)
class ExtractionConfig:
    time_search: bool = True
    relaxations: bool = True
    convergence_heuristic: bool = True
    graph_database: bool = True
    order: tuple[Relaxation, ...] = RELAXATION_ORDER


@dataclass
class Conflict:
    factors: list               #: the infeasible subgraph's factors (in the plan's graph)
    relaxation: str
    window: tuple[int, int]
    n_variables: int


class Oracle:
    """Feasibility of subgraphs: DB lookup → cache → NLP solve with restarts."""

    def __init__(self, nlp_config: ALConfig, restarts: int, seed: int, stats: Stats,
                 deadline: Deadline, db: GraphDatabase | None = None):
        self.cfg = nlp_config
        self.restarts = restarts
        self.seed = seed
        self.stats = stats
        self.deadline = deadline
        self.db = db
        # keyed by the ids of the factors; each entry also holds the factors themselves, so that
        # no id can be reused by another object while the entry lives
        self._cache: dict = {}
        self._results: dict = {}
        self._alive: dict = {}
        self.last: NLPResult | None = None

    def forget(self) -> None:
        """Drop the answers cached in this run (the database keeps its certified entries)."""
        self._cache.clear()
        self._results.clear()
        self._alive.clear()

    def certify(self, nlp: FactoredNLP, res: NLPResult) -> None:
        """Record ``res``, a feasible solution of ``nlp`` found elsewhere (a soft conflict's
        retry with another seed), as this oracle's answer: cached feasible with its solution,
        every cached refutation of a subgraph of ``nlp`` dropped (those were solver failures),
        and in the database the infeasible entries it contains retracted and ``nlp`` added as
        feasible."""
        if not res.feasible:
            raise ValueError("certify() needs a feasible result")
        key = frozenset(id(f) for f in nlp.factors)
        for k in [k for k, (ok, _) in self._cache.items() if not ok and k <= key]:
            del self._cache[k]
            self._results.pop(k, None)
            self._alive.pop(k, None)
        self._cache[key] = (True, res)
        self._results[key] = res
        self._alive[key] = nlp.factors
        if self.db is not None:
            self.db.retract_infeasible(nlp)
            self.db.add(nlp, True, res.values)

    def result(self, nlp: FactoredNLP) -> NLPResult | None:
        """The solver's result on ``nlp`` (its convergence point), solving it if the answer so
        far came from the database or no solve happened yet."""
        key = frozenset(id(f) for f in nlp.factors)
        res = self._results.get(key)
        if res is None:
            cfg = replace(self.cfg, restarts=self.restarts,
                          time_limit=max(0.05, min(self.cfg.time_limit, self.deadline.remaining)))
            res = AugmentedLagrangian(cfg).solve(nlp, seed=self.seed)
            self.stats.count_nlp(res, len(nlp.variables))
            if res.status is NLPStatus.NUMERICAL_FAILURE:
                raise NumericalTrouble(res.message)
            self._results[key] = res
            self._cache[key] = (res.feasible, res)
            self._alive[key] = nlp.factors
        return res

    def feasible(self, nlp: FactoredNLP) -> bool:
        self.last = None
        if len(nlp) == 0:
            return True
        key = frozenset(id(f) for f in nlp.factors)
        if key in self._cache:
            ok, res = self._cache[key]
            self.last = res
            return ok
        warm = None
        if self.db is not None:
            known, warm = self.db.lookup(nlp, self.deadline)
            if known is False:
                self._cache[key] = (False, None)
                self._alive[key] = nlp.factors
                return False
            if known is True:  # a subgraph of a solved graph: feasible, certified by its solution
                self._cache[key] = (True, None)
                self._alive[key] = nlp.factors
                return True
        cfg = replace(self.cfg, restarts=self.restarts,
                      time_limit=max(0.05, min(self.cfg.time_limit, self.deadline.remaining)))
        res = AugmentedLagrangian(cfg).solve(nlp, init=warm, seed=self.seed)
        self.stats.count_nlp(res, len(nlp.variables))
        if res.status is NLPStatus.NUMERICAL_FAILURE:
            raise NumericalTrouble(res.message)
        self.last = res
        ok = res.feasible
        self._cache[key] = (ok, res)
        self._results[key] = res
        self._alive[key] = nlp.factors
        if self.db is not None and res.status.value in ("feasible", "infeasible"):
            self.db.add(nlp, ok, res.values if ok else None)
        return ok


def factor_span(graph: PNTCGraph, f) -> tuple[int, int]:
    o = graph.origin(f)
    steps = [o.step, _last_step(o)] + [k for k, _ in o.facts]
    return min(steps), max(steps)


def _window(graph: PNTCGraph, nlp: FactoredNLP, first: int, last: int) -> FactoredNLP:
    def inside(f):
        lo, hi = factor_span(graph, f)
        return first <= lo and hi <= last
    return nlp.subgraph(inside)


def time_search(graph: PNTCGraph, nlp: FactoredNLP, oracle: Oracle, known_infeasible: bool = False
                ) -> tuple[FactoredNLP, tuple[int, int]] | None:
    """Double binary search on the time index over the factors of ``nlp`` (a subgraph of
    ``graph.nlp``). Returns the infeasible window subgraph and (f, l), or None if feasible."""
    K = graph.K
    if not known_infeasible and oracle.feasible(nlp):
        return None
    lo, hi = 0, K  # smallest l with window [0, l] infeasible lies in [lo, hi]
    while lo < hi:
        mid = (lo + hi) // 2
        if oracle.feasible(_window(graph, nlp, 0, mid)):
            lo = mid + 1
        else:
            hi = mid
    last = hi
    lo, hi = 0, last  # largest f with window [f, last] infeasible lies in [lo, hi]
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if oracle.feasible(_window(graph, nlp, mid, last)):
            hi = mid - 1
        else:
            lo = mid
    first = lo
    return _window(graph, nlp, first, last), (first, last)


def _convergence_candidate(sub: FactoredNLP, oracle: Oracle) -> FactoredNLP | None:
    """Variables touched by the factors violated at the convergence point, and every factor
    of ``sub`` among them; kept if still infeasible and smaller."""
    res = oracle.result(sub)
    if res is None or res.feasible:
        return None
    keys = {k for f in res.violated_factors() for k in f.keys}
    if not keys:
        return None
    cand = sub.induced(keys)
    if len(cand) >= len(sub) or len(cand) == 0:
        return None
    if not oracle.feasible(cand):
        return cand
    return None


def extract_conflict(graph: PNTCGraph, oracle: Oracle, cfg: ExtractionConfig,
                     keyframes: FactoredNLP) -> Conflict | None:
    """A small infeasible subgraph of the plan's keyframe graph, or None if it is feasible."""
    t0 = time.perf_counter()
    try:
        order = cfg.order if cfg.relaxations else (Relaxation(),)
        for r in order:
            h = relax(keyframes, r) if r != Relaxation() else keyframes
            comps = h.components() if cfg.relaxations else [h]
            for c in comps:
                if oracle.deadline.expired:
                    return None
                if cfg.time_search:
                    found = time_search(graph, c, oracle)
                    if found is None:
                        continue
                    sub, window = found
                else:
                    if oracle.feasible(c):
                        continue
                    sub, window = c, (0, graph.K)
                if cfg.convergence_heuristic:
                    cand = _convergence_candidate(sub, oracle)
                    if cand is not None:
                        sub = cand
                return Conflict(list(sub.factors), r.name, window, len(sub.variables))
        return None
    finally:
        oracle.stats.extraction_time += time.perf_counter() - t0


def deletion_filter(nlp: FactoredNLP, oracle: Oracle) -> FactoredNLP:
    """Minimal infeasible subgraph w.r.t. the oracle: drop each factor in turn and keep it out
    if the rest is still infeasible (assumes ``nlp`` is infeasible)."""
    factors = list(nlp.factors)
    i = 0
    while i < len(factors):
        trial = factors[:i] + factors[i + 1:]
        if trial and not oracle.feasible(nlp.subgraph(trial)):
            factors = trial
        else:
            i += 1
    return nlp.subgraph(factors)
