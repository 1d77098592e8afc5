"""Unit tests of conflict extraction (ftamp.solvers.conflicts) on small hand-made factored NLPs:
the oracle's cache and database, the double binary search on the time index, the deletion
filter and extract_conflict without relaxations.

A chain x_0 .. x_K of scalars: Ref factors pin some x_k, Equal factors tie x_k = x_{k+1}. Two
Refs with different values joined by Equals are infeasible together, so the minimal
infeasible subgraph and its time window are known exactly."""

from __future__ import annotations

import pytest

from ftamp.nlp import ALConfig, FactoredNLP
from ftamp.nlp.factor import Equal, Ref
from ftamp.nlp.variable import Variable
from ftamp.solvers.base import SolverConfig
from ftamp.solvers.conflicts import (ExtractionConfig, Oracle, deletion_filter, extract_conflict,
                                     quickxplain, time_search)
from ftamp.solvers.context import RunContext
from ftamp.solvers.graph_db import GraphDatabase
from ftamp.solvers.options import FNPPOptions


class ChainGraph:
    """The part of a PNTC graph that the time search reads: K and the time window of a
    factor (its span: the steps of the variables it touches)."""

    def __init__(self, K: int, pins: dict[int, float], ties: list[int]):
        self.K = K
        vs = [Variable(f"x_{k}", 1, lower=-10, upper=10, time=k) for k in range(K + 1)]
        fs = [Ref(f"x_{k}", [v], name=f"Pin({k})") for k, v in sorted(pins.items())]
        fs += [Equal(f"x_{k}", f"x_{k + 1}", 1, name=f"Tie({k})") for k in ties]
        self.nlp = FactoredNLP(vs, fs, "chain")

    def span(self, f) -> tuple[int, int]:
        steps = [int(k.rsplit("_", 1)[1]) for k in f.keys]
        return min(steps), max(steps)

    def window(self, first: int, last: int, nlp=None) -> FactoredNLP:
        nlp = self.nlp if nlp is None else nlp
        return nlp.subgraph(lambda f: first <= self.span(f)[0] and self.span(f)[1] <= last)


def _ctx(seed: int = 0) -> RunContext:
    return RunContext(SolverConfig(time_limit=60.0, seed=seed, restarts=2), FNPPOptions(),
                      solver="test")


def _names(nlp) -> set[str]:
    return {f.name for f in nlp.factors}


# x_0 = 0 and x_1 = 0 are fine; x_3 = 1 and x_4 = 2 tied by x_3 = x_4: the conflict is window [3, 4]
CONFLICT_34 = dict(K=6, pins={0: 0.0, 1: 0.0, 3: 1.0, 4: 2.0, 6: 5.0}, ties=[0, 3, 5])


def test_oracle_caches_answers_and_counts_solves():
    g = ChainGraph(**CONFLICT_34)
    ctx = _ctx()
    oracle = Oracle(ctx)
    bad = g.window(3, 4)
    good = g.window(0, 2)
    assert oracle.feasible(good) and not oracle.feasible(bad)
    assert ctx.stats.nlp_calls == 2 and ctx.stats.nlp_feasible == 1
    assert oracle.last is not None and not oracle.last.feasible
    # the same factors again: from the cache, no solve
    assert oracle.feasible(g.nlp.subgraph(list(good.factors))) and not oracle.feasible(bad)
    assert ctx.stats.nlp_calls == 2
    # result() returns the cached convergence point
    assert oracle.result(bad) is not None and ctx.stats.nlp_calls == 2
    assert oracle.feasible(FactoredNLP())             # the empty graph needs no solve
    assert ctx.stats.nlp_calls == 2


def test_oracle_takes_the_database_answer_and_solves_on_result():
    g = ChainGraph(**CONFLICT_34)
    db = GraphDatabase()
    db.add(g.window(3, 4), False)
    ctx = _ctx()
    oracle = Oracle(ctx, db)
    assert not oracle.feasible(g.nlp)                  # contains the stored conflict
    assert ctx.stats.nlp_calls == 0 and db.hits_infeasible == 1
    res = oracle.result(g.nlp)                         # the convergence point needs a solve
    assert res is not None and not res.feasible and ctx.stats.nlp_calls == 1


def test_oracle_certify_drops_refutations_inside_a_solution():
    g = ChainGraph(K=2, pins={0: 0.0, 2: 0.0}, ties=[0, 1])
    ctx = _ctx()
    db = GraphDatabase()
    oracle = Oracle(ctx, db)
    part = g.window(0, 1)
    key = frozenset(id(f) for f in part.factors)
    oracle._cache[key] = (False, None)                 # a false refutation, as after bad luck
    db.add(part, False)
    assert not oracle.feasible(part)
    res = Oracle(_ctx(seed=5)).result(g.nlp)
    assert res.feasible
    with pytest.raises(ValueError, match="needs a feasible result"):
        oracle.certify(g.nlp, Oracle(_ctx()).result(ChainGraph(**CONFLICT_34).nlp))
    oracle.certify(g.nlp, res)
    assert oracle.feasible(part) and oracle.feasible(g.nlp)
    assert db.lookup(part)[0] is True and not db.infeasible


@pytest.mark.parametrize("K, bad", [(6, (3, 4)), (8, (0, 1)), (8, (7, 8)), (5, (2, 2))])
def test_time_search_finds_the_infeasible_window_with_log_solves(K, bad):
    first, last = bad
    pins = {first: 1.0, last: 2.0} if first != last else {}
    ties = list(range(first, last))
    g = ChainGraph(K, pins, ties)
    if first == last:   # one step contradicts itself: two pins on one variable
        g.nlp = FactoredNLP(g.nlp.variables, list(g.nlp.factors) + [
            Ref(f"x_{first}", [1.0], name="PinA"), Ref(f"x_{first}", [2.0], name="PinB")])
    ctx = _ctx()
    found = time_search(g, g.nlp, Oracle(ctx))
    assert found is not None
    sub, window = found
    assert window == bad
    assert ctx.stats.nlp_infeasible >= 1
    # 1 full solve + two binary searches over at most K + 1 steps
    assert ctx.stats.nlp_calls <= 1 + 2 * (K.bit_length() + 1)
    assert not Oracle(_ctx()).feasible(sub)
    assert all(first <= g.span(f)[0] and g.span(f)[1] <= last for f in sub.factors)


def test_time_search_returns_none_on_a_feasible_graph():
    g = ChainGraph(K=4, pins={0: 0.0, 4: 0.0}, ties=[0, 1, 2, 3])
    ctx = _ctx()
    assert time_search(g, g.nlp, Oracle(ctx)) is None
    assert ctx.stats.nlp_calls == 1


def test_deletion_filter_is_minimal():
    g = ChainGraph(**CONFLICT_34)
    oracle = Oracle(_ctx())
    sub = deletion_filter(g.nlp, oracle)
    assert _names(sub) == {"Pin(3)", "Pin(4)", "Tie(3)"}
    assert not oracle.feasible(sub)
    for f in sub.factors:
        assert oracle.feasible(sub.subgraph([h for h in sub.factors if h is not f]))


@pytest.mark.parametrize("K, pins, conflict", [
    (4, {3: 1.0, 4: 0.0}, {"Pin(3)", "Pin(4)", "Tie(3)"}),
    (12, {9: 0.0, 11: 2.0}, {"Pin(9)", "Pin(11)", "Tie(9)", "Tie(10)"}),
    (40, {0: 3.0, 1: 0.0}, {"Pin(0)", "Pin(1)", "Tie(0)"}),
    (40, {20: 0.0, 21: 1.0}, {"Pin(20)", "Pin(21)", "Tie(20)"}),
])
def test_quickxplain_is_minimal_with_fewer_checks_than_the_deletion_filter(K, pins, conflict):
    """QuickXplain ("General 2" of thesis ch. 9) returns a minimal infeasible subgraph — the
    one the chain has, wherever it lies — with fewer NLP solves than the deletion filter."""
    g = ChainGraph(K=K, pins=pins, ties=list(range(K)))
    ctx_q, ctx_d = _ctx(), _ctx()
    oracle = Oracle(ctx_q)
    sub = quickxplain(g.nlp, oracle)
    assert _names(sub) == conflict
    assert _names(deletion_filter(g.nlp, Oracle(ctx_d))) == conflict
    assert not oracle.feasible(sub)
    for f in sub.factors:
        assert oracle.feasible(sub.subgraph([h for h in sub.factors if h is not f]))
    if K >= 40:                          # 42 factors, 3 in the conflict
        assert 2 * ctx_q.stats.nlp_calls < ctx_d.stats.nlp_calls, \
            (ctx_q.stats.nlp_calls, ctx_d.stats.nlp_calls)


def test_extract_conflict_without_relaxations():
    g = ChainGraph(**CONFLICT_34)
    ctx = _ctx()
    cfg = ExtractionConfig(time_search=True, relaxations=False, convergence_heuristic=False,
                           graph_database=False)
    c = extract_conflict(g, Oracle(ctx), cfg, g.nlp)
    assert c is not None and c.window == (3, 4) and c.relaxation == "no trajectory"
    assert _names(FactoredNLP(g.nlp.variables, c.factors)) == {"Pin(3)", "Pin(4)", "Tie(3)"}
    assert c.n_variables == 2
    assert ctx.stats.extraction_time > 0
    # every NLP of this run was solved inside the extraction, and counted as such
    assert ctx.stats.extraction_nlp_calls == ctx.stats.nlp_calls > 0
    # without the time search: the whole (infeasible) graph
    c = extract_conflict(g, Oracle(_ctx()), ExtractionConfig(time_search=False, relaxations=False,
                                                             convergence_heuristic=False), g.nlp)
    assert c is not None and c.window == (0, g.K) and len(c.factors) == len(g.nlp)
    # a feasible graph has no conflict
    ok = ChainGraph(K=3, pins={0: 1.0}, ties=[0, 1, 2])
    assert extract_conflict(ok, Oracle(_ctx()), cfg, ok.nlp) is None


def test_extract_conflict_stops_at_the_deadline():
    g = ChainGraph(**CONFLICT_34)
    ctx = RunContext(SolverConfig(time_limit=1e-9), FNPPOptions(), solver="test")
    cfg = ExtractionConfig(relaxations=False, convergence_heuristic=False, graph_database=False)
    assert extract_conflict(g, Oracle(ctx), cfg, g.nlp) is None
    assert ctx.stats.nlp_calls == 0


def _ctx_iterating(restarts: int = 3) -> RunContext:
    """A run whose NLP solver finds the chain's contradictions by iterating (no compaction:
    that would see two pins on one merged variable at once), so infeasible costs every
    attempt, as it does on a real keyframe graph."""
    return RunContext(SolverConfig(time_limit=60.0, restarts=restarts,
                                   nlp=ALConfig(compact=False)), FNPPOptions(), solver="test")


@pytest.mark.parametrize("K, bad", [(6, (3, 4)), (8, (0, 1)), (8, (7, 8))])
def test_screened_time_search_finds_the_same_window_in_fewer_attempts(K, bad):
    first, last = bad
    g = ChainGraph(K, {0: 0.0, first: 1.0, last: 2.0}, list(range(first, last)) + [K - 1])
    plain, screened = _ctx_iterating(), _ctx_iterating()
    want = time_search(g, g.nlp, Oracle(plain))
    got = time_search(g, g.nlp, Oracle(screened), screen_restarts=1)
    assert got is not None and got[1] == want[1] == bad
    assert _names(got[0]) == _names(want[0])
    # the confirmation of the window is the only check that makes every restart
    assert screened.stats.nlp_attempts < plain.stats.nlp_attempts
    assert not Oracle(_ctx()).feasible(got[0])


def test_a_failed_screen_is_no_certified_answer():
    g = ChainGraph(**CONFLICT_34)
    db = GraphDatabase()
    ctx = _ctx_iterating(restarts=2)
    oracle = Oracle(ctx, db)
    assert not oracle.screen(g.nlp, 1)
    assert ctx.stats.nlp_attempts == 1 and not db.infeasible
    assert not oracle.screen(g.nlp, 1) and ctx.stats.nlp_calls == 1   # remembered as a screen
    assert not oracle.feasible(g.nlp)          # ... but the certified answer is solved for
    assert ctx.stats.nlp_calls == 2 and ctx.stats.nlp_attempts == 1 + 2 and db.infeasible
    # a screen with the run's restarts is the certified check itself
    other = Oracle(_ctx_iterating(restarts=2))
    assert not other.screen(g.nlp, 2) and not other.feasible(g.nlp)
    assert other.ctx.stats.nlp_calls == 1


class _PessimisticOracle(Oracle):
    """Every screen fails: the worst a screen can do (say infeasible of a feasible graph)."""

    def screen(self, nlp, restarts):
        return False


@pytest.mark.parametrize("pins, ties, want", [
    ({0: 0.0, 1: 0.0, 3: 1.0, 4: 2.0, 6: 5.0}, [0, 3, 5], (3, 4)),
    ({0: 0.0, 4: 0.0}, [0, 1, 2, 3], None),
])
def test_a_wrong_screen_is_caught_by_the_confirmation(pins, ties, want):
    g = ChainGraph(K=6, pins=pins, ties=ties)
    found = time_search(g, g.nlp, _PessimisticOracle(_ctx()), screen_restarts=1)
    assert (found and found[1]) == want
