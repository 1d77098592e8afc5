"""Finding small infeasible subgraphs of a PNTC factored NLP (thesis ch. 5 and its appendix).

* :func:`time_search` — the double binary search on the time index: the smallest ``l`` with
  G[0..l] infeasible, then the largest ``f`` with G[f..l] infeasible: O(log K) NLP solves.
* relaxations loose → tight (:data:`~ftamp.pntc.relax.RELAXATION_ORDER`), each split into
  connected components that are checked separately (a minimal infeasible subgraph is connected);
* the convergence-point heuristic: the variables touched by the factors violated where the
  optimizer converged span a candidate, kept if it is still infeasible;
* :func:`deletion_filter` — the general fallback that guarantees minimality (w.r.t. the oracle),
  and :func:`quickxplain`, the same with O(k log(n/k)) checks for a conflict of k factors;
* :func:`proposal_extract` — the learned extraction of thesis ch. 9: a *conflict proposer*
  scores the variables, growing candidate sets are confirmed by the oracle and reduced
  (:func:`load_proposer` finds a proposer by name, so this module never imports torch).

Feasibility is decided by an :class:`Oracle`: the NLP solver with restarts, a cache of graphs
already solved in this run, and optionally the graph database.
"""

from __future__ import annotations

import dataclasses
import importlib
import time
from collections.abc import Mapping
from dataclasses import dataclass

from ftamp.nlp import FactoredNLP, NLPResult
from ftamp.pntc.builder import PNTCGraph
from ftamp.pntc.relax import Relaxation, relax
from ftamp.solvers.graph_db import GraphDatabase
from ftamp.solvers.options import ExtractionConfig

__all__ = ["Oracle", "Conflict", "ExtractionConfig", "extract_conflict", "time_search",
           "deletion_filter", "quickxplain", "proposal_extract", "load_proposer", "PROPOSERS",
           "REDUCERS", "ProposalStats"]


@dataclass
class Conflict:
    factors: list               #: the infeasible subgraph's factors (in the plan's graph)
    relaxation: str
    window: tuple[int, int]
    n_variables: int


class Oracle:
    """Feasibility of subgraphs in the run ``ctx``: DB lookup → cache → NLP solve (the run's
    restarts, ``seed``: the run's unless given). Answers are cached by the factors of the
    subgraph; each entry also holds the factors themselves, so that no factor id can be reused
    by another object while the entry lives."""

    def __init__(self, ctx, db: GraphDatabase | None = None, seed: int | None = None):
        self.ctx = ctx
        self.seed = ctx.seed if seed is None else seed
        self.db = db
        self._cache: dict = {}
        self._results: dict = {}
        self._alive: dict = {}
        self._screened: dict = {}   # key -> (factors, result) of screens that failed
        self.last: NLPResult | None = None

    @property
    def deadline(self):
        return self.ctx.deadline

    @property
    def stats(self):
        return self.ctx.stats

    def forget(self) -> None:
        """Drop the answers cached in this run (the database keeps its certified entries)."""
        self._cache.clear()
        self._results.clear()
        self._alive.clear()
        self._screened.clear()

    def _store(self, key, nlp: FactoredNLP, ok: bool, res: NLPResult | None) -> None:
        self._cache[key] = (ok, res)
        if res is not None:
            self._results[key] = res
        self._alive[key] = nlp.factors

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
        self._store(key, nlp, True, res)
        if self.db is not None:
            self.db.retract_infeasible(nlp)
            self.db.add(nlp, True, res.values)

    def result(self, nlp: FactoredNLP) -> NLPResult | None:
        """The solver's result on ``nlp`` (its convergence point), solving it if the answer so
        far came from the database or no solve happened yet."""
        key = frozenset(id(f) for f in nlp.factors)
        res = self._results.get(key)
        if res is None:
            res = self.ctx.solve_nlp(nlp, seed=self.seed)
            self._store(key, nlp, res.feasible, res)
        return res

    def feasible(self, nlp: FactoredNLP) -> bool:
        """Whether ``nlp`` is feasible: the database, then this run's answers, then a solve
        with the run's restarts (cached, and recorded in the database)."""
        return self._check(nlp, None)

    def screen(self, nlp: FactoredNLP, restarts: int) -> bool:
        """As :meth:`feasible`, but a solve makes only ``restarts`` attempts: True is as certain
        as :meth:`feasible`'s (a solution was found, or a certified answer is known); False
        only says that those attempts failed, and is kept apart from the certified answers —
        neither the cache :meth:`feasible` reads nor the database hears of it. With
        ``restarts`` ≥ the run's, it is :meth:`feasible`."""
        return self._check(nlp, restarts if restarts < self.ctx.config.restarts else None)

    def _check(self, nlp: FactoredNLP, restarts: int | None) -> bool:
        self.last = None
        if len(nlp) == 0:
            return True
        key = frozenset(id(f) for f in nlp.factors)
        if key in self._cache:
            ok, res = self._cache[key]
            self.last = res
            return ok
        if restarts is not None and key in self._screened:
            self.last = self._screened[key][1]
            return False
        warm = None
        if self.db is not None:
            known, warm = self.db.lookup(nlp, self.deadline)
            if known is not None:   # a subgraph of a solved graph, or containing a refuted one
                self._store(key, nlp, known, None)
                return known
        res = self.ctx.solve_nlp(nlp, init=warm, seed=self.seed, restarts=restarts)
        self.last = res
        if restarts is not None and not res.feasible:
            self._screened[key] = (nlp.factors, res)
            return False
        self._store(key, nlp, res.feasible, res)
        if self.db is not None and res.status.value in ("feasible", "infeasible"):
            self.db.add(nlp, res.feasible, res.values if res.feasible else None)
        return res.feasible


def time_search(graph: PNTCGraph, nlp: FactoredNLP, oracle: Oracle, known_infeasible: bool = False,
                screen_restarts: int = 0) -> tuple[FactoredNLP, tuple[int, int]] | None:
    """Double binary search on the time index over the factors of ``nlp`` (a subgraph of
    ``graph.nlp``). Returns the infeasible window subgraph and (f, l), or None if feasible.

    ``screen_restarts`` > 0: the checks on the way make that many attempts (an infeasible
    graph costs every attempt, a feasible one almost always succeeds at the first), and the
    window found is then confirmed with the run's restarts; should the confirmation solve it,
    the search runs again with the run's restarts throughout. The answer therefore meets the
    same standard as without screening: the window returned failed every restart, and the
    windows it was narrowed against were solved."""
    if screen_restarts > 0:
        check = lambda g: oracle.screen(g, screen_restarts)   # noqa: E731
    else:
        check = oracle.feasible
    K = graph.K
    if not known_infeasible and check(nlp):
        return None
    lo, hi = 0, K  # smallest l with window [0, l] infeasible lies in [lo, hi]
    while lo < hi:
        mid = (lo + hi) // 2
        if check(graph.window(0, mid, nlp)):
            lo = mid + 1
        else:
            hi = mid
    last = hi
    lo, hi = 0, last  # largest f with window [f, last] infeasible lies in [lo, hi]
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if check(graph.window(mid, last, nlp)):
            hi = mid - 1
        else:
            lo = mid
    first = lo
    window = graph.window(first, last, nlp)
    if screen_restarts > 0 and oracle.feasible(window):
        return time_search(graph, nlp, oracle, known_infeasible)
    return window, (first, last)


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
    t0, n0 = time.perf_counter(), oracle.stats.nlp_calls
    try:
        order = cfg.order if cfg.relaxations else (Relaxation(),)
        for r in order:
            h = relax(keyframes, r) if r != Relaxation() else keyframes
            comps = h.components() if cfg.relaxations else [h]
            for c in comps:
                if oracle.deadline.expired:
                    return None
                if cfg.time_search:
                    found = time_search(graph, c, oracle,
                                        screen_restarts=cfg.screen_restarts)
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
        oracle.stats.extraction_nlp_calls += oracle.stats.nlp_calls - n0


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


def quickxplain(nlp: FactoredNLP, oracle: Oracle) -> FactoredNLP:
    """Minimal infeasible subgraph w.r.t. the oracle by QuickXplain (Junker 2004; "General 2"
    of thesis ch. 9): divide and conquer over the factors in the NLP's order (so halves are
    time windows), checking a background set before recursing into the candidates. For a
    conflict of k of n factors it needs O(k log(n/k)) checks where :func:`deletion_filter`
    needs n; like it, it assumes ``nlp`` is infeasible and is minimal for the oracle."""

    def infeasible(factors: list) -> bool:
        return bool(factors) and not oracle.feasible(nlp.subgraph(factors))

    def qx(background: list, added: bool, candidates: list) -> list:
        # the minimal part of ``candidates`` that, with ``background``, is infeasible
        if added and infeasible(background):
            return []
        if len(candidates) == 1:
            return list(candidates)
        mid = len(candidates) // 2
        first, second = candidates[:mid], candidates[mid:]
        found2 = qx(background + first, True, second)
        found1 = qx(background + found2, bool(found2), first)
        return found1 + found2

    return nlp.subgraph(qx([], False, list(nlp.factors)))


#: conflict proposers by name: ``module:class`` with a ``from_file(path)`` constructor and
#: ``scores(graph, nlp) -> {variable key: feasibility score}``; imported only when asked for
PROPOSERS = {"gnn": "ftamp.learning.conflicts.proposer:GNNProposer"}


def load_proposer(model: str, kind: str = "gnn"):
    """The proposer ``kind`` reading the model file ``model`` (``default``: the packaged one);
    importing it is what imports torch."""
    module, _, cls = PROPOSERS[kind].partition(":")
    return getattr(importlib.import_module(module), cls).from_file(model)


#: Reduce of the learned extraction: ``expert`` = the planner's own extraction (GNN+e),
#: ``deletion`` = the deletion filter (GNN+g1)
REDUCERS = ("expert", "deletion")


@dataclass
class ProposalStats:
    """Counters of the learned extraction in one run (the planner reports them)."""

    #: candidate subgraphs solved
    proposals: int = 0
    #: ... that the oracle found feasible (rejected proposals: never compiled into the task)
    proposals_feasible: int = 0

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def proposal_extract(graph: PNTCGraph, oracle: Oracle, cfg: ExtractionConfig,
                     keyframes: FactoredNLP, scores: Mapping[str, float], *,
                     reduce: str = "expert", delta: float = 0.5, growth: float = 1.2,
                     counts: ProposalStats | None = None) -> Conflict | None:
    """Thesis ch. 9, Algorithm "Conflict Extraction with a Graph Neural Network": with the
    feasibility scores ŷ of the variables of ``keyframes`` (a variable without a score counts
    as 1), X_δ = {x : ŷ(x) < δ}; every connected component of G[X_δ] not tried yet is solved,
    and the first the oracle finds infeasible is reduced (``reduce``: one of :data:`REDUCERS`)
    and returned; with ``expert`` the extraction itself is the Solve (see the code).
    δ grows ×``growth`` per round until X_δ holds every variable, so a keyframe graph whose
    components are all feasible returns None, as :func:`extract_conflict` does. A candidate is
    only a proposal: nothing the oracle does not find infeasible is returned. ``counts``: where
    to count the candidates solved and rejected."""
    if reduce not in REDUCERS:
        raise ValueError(f"reduce must be one of {REDUCERS}, not {reduce!r}")
    counts = counts if counts is not None else ProposalStats()
    t0 = time.perf_counter()
    # the expert Reduce inside counts its own time and NLPs; this call's whole replaces them
    before, n_before = oracle.stats.extraction_time, oracle.stats.extraction_nlp_calls
    n0 = oracle.stats.nlp_calls
    try:
        keys = keyframes.keys
        tried: set[frozenset] = set()
        d = delta
        while True:
            cand = [k for k in keys if scores.get(k, 1.0) < d]
            for comp in (keyframes.induced(cand).components() if cand else []):
                key = frozenset(id(f) for f in comp.factors)
                if not comp.factors or key in tried:
                    continue
                tried.add(key)
                if oracle.deadline.expired:
                    return None
                counts.proposals += 1
                if reduce == "expert":
                    # Solve and Reduce in one: the extraction checks the candidate's
                    # relaxations loose -> tight, the last one being the candidate itself, and
                    # returns None iff all are feasible -- so an infeasible candidate costs no
                    # solve of it whole (the expensive kind: every restart fails)
                    c = extract_conflict(graph, oracle, cfg, comp)
                    if c is None:
                        counts.proposals_feasible += 1
                        continue
                    sub = comp.subgraph(c.factors)
                else:
                    if oracle.feasible(comp):
                        counts.proposals_feasible += 1
                        continue
                    sub = deletion_filter(comp, oracle)
                times = [v.time for v in sub.variables if v.time is not None]
                window = (min(times), max(times)) if times else (0, graph.K)
                return Conflict(list(sub.factors), f"proposal + {reduce}", window,
                                len(sub.variables))
            if len(cand) == len(keys):
                return None
            d *= growth
    finally:
        oracle.stats.extraction_time = before + (time.perf_counter() - t0)
        oracle.stats.extraction_nlp_calls = n_before + (oracle.stats.nlp_calls - n0)
