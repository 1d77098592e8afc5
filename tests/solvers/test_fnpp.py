"""Conflict extraction, stutter-invariant conflicts, the deletion filter and the graph database
of the Factored-NLP Planner, on the Field scene (a fixed Panda F, a mobile Panda M)."""

from dataclasses import replace

import numpy as np
import pytest

from ftamp.benchmarks import problem_path
from ftamp.nlp.solver import AugmentedLagrangian
from ftamp.pntc.builder import (build_graph, build_partial_graph, merge_stutter, stutter_invariant,
                                trace_back)
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp
from ftamp.scene import load_problem
from ftamp.solvers.base import Deadline, SolverConfig
from ftamp.solvers.conflicts import ExtractionConfig, Oracle, deletion_filter, extract_conflict
from ftamp.solvers.context import RunContext
from ftamp.solvers.options import FNPPOptions, PlanningOptions
from ftamp.solvers.graph_db import GraphDatabase
from ftamp.symbolic import contains_sequence, forbid_sequence, validate_plan

# M parks once, picks B1 on the west table and places it on the east pad 5 m away: infeasible
# (no base pose reaches both); the second plan interleaves an unrelated action of F
PLAN = ["start_move M", "end_move M", "pick B1 M B1_init", "place B1 M east_pad"]
PLAN_INTERLEAVED = ["start_move M", "end_move M", "pick B1 M B1_init", "pick B2 F B2_init",
                    "place B2 F bench", "place B1 M east_pad"]
PLAN_OK = ["start_move M", "end_move M", "pick B1 M B1_init", "start_move M", "end_move M",
           "place B1 M east_pad"]


@pytest.fixture(scope="module")
def field2():
    return domain_from_problem(load_problem(problem_path("field_2")))


def _ctx(seed=0, progress=None, **options):
    return RunContext(SolverConfig(time_limit=120.0, seed=seed), FNPPOptions(**options),
                      solver="test", problem="field_2", progress=progress)


def _oracle(db=None, seed=0):
    return Oracle(_ctx(seed), db)


def _feasible(nlp, seed=0, restarts=4) -> bool:
    return AugmentedLagrangian(replace(SolverConfig().nlp, restarts=restarts)).solve(
        nlp, seed=seed).feasible


@pytest.fixture(scope="module")
def conflict(field2):
    g = build_graph(field2, field2.state_sequence(PLAN))
    kf = keyframes_nlp(g)
    c = extract_conflict(g, _oracle(), ExtractionConfig(), kf)
    return g, kf, c


def test_conflict_is_a_small_infeasible_subgraph_about_b1_and_m(conflict):
    g, kf, c = conflict
    assert c is not None
    sub = kf.subgraph(c.factors)
    assert 0 < len(sub) < len(kf) / 4
    assert not _feasible(sub)
    offset, seq, anchored = trace_back(g, c.factors)
    assert not anchored
    facts = {k for p in seq for k in p}
    assert facts <= {"parent_B1", "base_M"}, seq           # nothing about F, B2..B4
    assert seq[-1]["parent_B1"] == "east_pad"
    assert c.relaxation.startswith("no collision")        # reach alone decides it


def test_stutter_invariant_conflict_forbids_interleaved_plans(field2, conflict):
    g, _, c = conflict
    assert stutter_invariant(g, c.factors)
    _, seq, _ = trace_back(g, c.factors)
    task = field2.task
    pseq = [task.partial_state(p) for p in seq]
    check = validate_plan(task, PLAN_INTERLEAVED)
    assert check.valid, check.reason
    states2 = check.states
    # F's action repeats the partial state "M holds B1, parked": only repeat=True matches it
    assert not contains_sequence(states2, pseq)
    assert contains_sequence(states2, pseq, repeat=True)
    # ... and the interleaved plan is indeed geometrically infeasible (soundness on this case)
    g2 = build_graph(field2, field2.state_sequence(PLAN_INTERLEAVED))
    assert not _feasible(keyframes_nlp(g2))
    strict = forbid_sequence(task, seq)
    loose = forbid_sequence(task, seq, repeat=True)
    assert validate_plan(strict, PLAN_INTERLEAVED).valid
    assert not validate_plan(loose, PLAN_INTERLEAVED).valid
    assert not validate_plan(loose, PLAN).valid
    assert validate_plan(loose, PLAN_OK).valid             # driving in between is still allowed


def test_merged_stutter_conflict_forbids_the_plan_that_holds_the_state_once(field2, conflict):
    """A conflict found in the interleaved plan repeats "M holds B1, parked" (F acts in
    between); merged, it is the conflict of the plan without F's actions: it forbids that plan
    too, and the graph its partial states generate is still infeasible."""
    g2 = build_graph(field2, field2.state_sequence(PLAN_INTERLEAVED))
    c2 = extract_conflict(g2, _oracle(), ExtractionConfig(), keyframes_nlp(g2))
    assert c2 is not None and stutter_invariant(g2, c2.factors)
    off, seq, _ = trace_back(g2, c2.factors)
    merged = merge_stutter(g2, c2.factors, off, seq)
    assert len(merged) < len(seq)
    assert all(a != b for a, b in zip(merged, merged[1:]))
    task = field2.task
    raw = forbid_sequence(task, seq, repeat=True)
    short = forbid_sequence(task, merged, repeat=True)
    assert validate_plan(raw, PLAN).valid                  # the raw trace asks for the repeats
    assert not validate_plan(short, PLAN).valid
    assert not validate_plan(short, PLAN_INTERLEAVED).valid
    assert validate_plan(short, PLAN_OK).valid             # driving in between is still allowed
    m = build_partial_graph(field2, merged)
    assert len(m.nlp) > 0 and not _feasible(keyframes_nlp(m))


def test_merge_stutter_keeps_states_tied_by_other_rules():
    """Equal consecutive partial states are merged only where equal / base_fixed alone span
    both steps; any other rule whose facts cover both keeps them apart."""
    from types import SimpleNamespace

    from ftamp.pntc.builder import FactorOrigin

    held = {"parent_B1": "M"}
    seq = [{"parent_B1": "B1_init"}, held, held, {"parent_B1": "east_pad"}]

    def graph(rule):
        fs = [object(), object()]
        origins = {fs[0]: FactorOrigin("kin", 1, ((1, (("parent_B1", "B1_init"),)),
                                                 (2, (("parent_B1", "M"),)))),
                   fs[1]: FactorOrigin(rule, 2, ((2, (("parent_B1", "M"),)),
                                                (3, (("parent_B1", "M"),))))}
        return SimpleNamespace(origin=origins.__getitem__), fs

    g, fs = graph("equal")
    assert merge_stutter(g, fs, 1, seq) == [seq[0], held, seq[3]]
    g, fs = graph("grasp")   # hypothetical: a non-tie rule reading both steps
    assert merge_stutter(g, fs, 1, seq) == seq
    g, fs = graph("equal")
    assert merge_stutter(g, fs, 0, [{}, {}, held]) == [{}, held]   # empty states merge too


def test_trajectory_factors_are_not_stutter_invariant_keyframe_rules_are(field2):
    from ftamp.pntc.builder import STUTTER_SAFE_RULES, BuildOptions

    g = build_graph(field2, field2.state_sequence(PLAN_OK), BuildOptions(trajectories=True,
                                                                         waypoints=4))
    rules = {g.origin(f).rule for f in g.nlp.factors}
    traj = [f for f in g.nlp.factors if g.origin(f).rule.startswith("traj")]
    assert traj and not stutter_invariant(g, traj[:1])
    kf = keyframes_nlp(g)
    assert stutter_invariant(g, kf.factors)
    # every rule PNTC emits is classified: safe, or a trajectory rule
    assert all(r in STUTTER_SAFE_RULES or "traj" in r for r in rules), rules
    push = domain_from_problem(load_problem(problem_path("push_1")))
    plan = [n for n in _push_plan(push)]
    gp = build_graph(push, push.state_sequence(plan))
    assert {gp.origin(f).rule for f in gp.nlp.factors} >= {"push_contact", "push_direction"}
    assert stutter_invariant(gp, gp.nlp.factors)


def _push_plan(domain):
    from ftamp.solvers.planning import plan_once
    from ftamp.symbolic import SASTask

    # any plan that pushes: search with the pick/handover operators of the ball removed
    task = domain.task
    ops = [o for o in task.operators if not o.name.startswith(("pick ball", "handover ball"))]
    t = SASTask(task.variables, tuple(ops), task.init, task.goal, task.name)
    r = plan_once(t, _ctx())
    assert r.plan, r
    return list(r.plan)


def test_deletion_filter_returns_a_minimal_infeasible_subgraph(conflict):
    _, kf, c = conflict
    oracle = _oracle()
    sub = deletion_filter(kf.subgraph(c.factors), oracle)
    assert len(sub) >= 1 and not oracle.feasible(sub)
    for i in range(len(sub)):
        rest = [f for j, f in enumerate(sub.factors) if j != i]
        assert not rest or oracle.feasible(sub.subgraph(rest))


def test_graph_database_answers_from_isomorphic_subgraphs(field2, conflict):
    _, kf_bad, c = conflict
    g = build_graph(field2, field2.state_sequence(PLAN_OK))
    kf = keyframes_nlp(g)
    res = AugmentedLagrangian(replace(SolverConfig().nlp, restarts=4)).solve(kf, seed=0)
    assert res.feasible
    db = GraphDatabase()
    db.add(kf, True, res.values)
    # a subgraph of the feasible graph (the first three steps) is known feasible, and the
    # warm start mapped through the isomorphism satisfies it
    part = kf.subgraph(lambda f: all(k.rsplit("_", 1)[-1] in ("0", "1", "2", "3") for k in f.keys))
    assert 0 < len(part) < len(kf)
    known, warm = db.lookup(part)
    assert known is True
    r = AugmentedLagrangian(replace(SolverConfig().nlp, max_outer=1, restarts=1)).solve(part, init=warm)
    assert r.max_violation < 1e-3
    # an infeasible conflict: every graph containing it is known infeasible; the plan's own
    # keyframe graph was never stored, so it is unknown before
    sub = kf_bad.subgraph(c.factors)
    assert db.lookup(kf_bad)[0] is None
    db.add(sub, False)
    assert db.lookup(kf_bad) == (False, None)
    assert db.hits_feasible == 1 and db.hits_infeasible == 1
    # past the solver's deadline the database answers "unknown" without matching
    from ftamp.solvers.base import Deadline

    assert db.lookup(kf_bad, Deadline(0.0)) == (None, None)
    assert db.lookup(part, Deadline(0.0)) == (None, None)
    assert db.lookup(kf_bad, Deadline(60.0)) == (False, None)
    assert db.hits_feasible == 1 and db.hits_infeasible == 2


def test_trajectories_are_validated_and_refined_between_waypoints(field2, monkeypatch):
    """M drives past the cart: at 20 waypoints per phase its base cuts the cart's corner
    between two waypoints (the validator checks there); the solver re-optimises the same
    keyframes with twice the waypoints and returns only a motion the validator accepts. Every
    body of a mobile robot is checked against tables (no 'mount' exclusions on the floor)."""
    import ftamp.solvers.trajectory as sp
    from ftamp.validate import validate_solution

    assert field2.world.robots["M"].mount_bodies == ()
    assert field2.world.robots["F"].mount_bodies != ()
    g = build_graph(field2, field2.state_sequence(PLAN_OK))
    # keyframes from seed 1: a base pose from which the straight drive cuts the corner (6 of
    # seeds 0..7 give one; seed 0's keyframes need no refinement)
    kf = AugmentedLagrangian(replace(SolverConfig().nlp, restarts=3)).solve(keyframes_nlp(g), seed=1)
    assert kf.feasible
    ctx = _ctx()
    stats = ctx.stats
    seen = []

    def spy(domain, sol, **kw):
        rep = validate_solution(domain, sol, **kw)
        seen.append((sol, rep))
        return rep

    monkeypatch.setattr(sp, "validate_solution", spy)
    sol = sp.finish_with_trajectory(field2, PLAN_OK, kf.values, ctx)
    assert sol is not None
    assert validate_solution(field2, sol).ok
    assert stats.trajectory_validation_time > 0
    # deterministic for these keyframes: rejected once at 20 waypoints, accepted at 40
    assert stats.trajectory_rejected == 1 and len(seen) == 2
    W = SolverConfig().waypoints
    rejected, rep = seen[0]
    bad = {v.step for v in rep.violations}
    assert bad and all(v.kind == "collision" and v.waypoint is not None for v in rep.violations)
    # only the phases that collided (phase k: to keyframe k) get twice the waypoints; the
    # others keep the motion the validator accepted, not solved again
    for k, (old, new) in enumerate(zip(rejected.trajectories, sol.trajectories), start=1):
        for r in new:
            if k in bad:
                assert len(new[r]) == 2 * W
            else:
                assert len(new[r]) == W
                np.testing.assert_allclose(new[r], old[r], atol=1e-12)
    assert len(bad) < len(sol.trajectories)


@pytest.mark.parametrize("on", [False, True])
def test_conflict_preconditions_option_reaches_the_compilation(monkeypatch, on):
    """``options={"conflict_preconditions": ...}`` decides forbid_sequence's shortcut (default
    off for the FNPP); either way two_robot_stack is solved and validated."""
    import ftamp.solvers.fnpp as fnpp
    from ftamp import api

    seen = []
    real = fnpp.forbid_sequence

    def spy(task, seq, **kw):
        seen.append(kw.get("shortcut"))
        return real(task, seq, **kw)

    monkeypatch.setattr(fnpp, "forbid_sequence", spy)
    opts = {"conflict_preconditions": True} if on else {}
    sol = api.solve("two_robot_stack", solver="fnpp_trng", seed=0, time_limit=60,
                    trajectory=False, options=opts)
    assert sol.solved and seen and set(seen) == {on}
    assert api.validate("two_robot_stack", sol).ok


@pytest.mark.parametrize("search", [None, "lazy-wastar-ff"])
def test_planner_search_option_reaches_fast_downward(fd_searches, search):
    """``options={"planner_search": ...}`` picks the FNPP's Fast Downward search (default
    ``PlanningOptions.planner_search``); either way two_robot_stack is solved and validated."""
    from ftamp import api
    from ftamp.solvers import SolverConfig

    seen = fd_searches
    opts = {"planner_search": search} if search else {}
    sol = api.solve("two_robot_stack", solver="fnpp_trng", seed=0, time_limit=60,
                    trajectory=False, options=opts)
    assert sol.solved and seen
    assert set(seen) == {search or PlanningOptions().planner_search}
    assert api.validate("two_robot_stack", sol).ok


def test_graph_database_retracts_the_refutations_a_solution_contains(field2, conflict):
    _, kf_bad, c = conflict
    g = build_graph(field2, field2.state_sequence(PLAN_OK))
    kf = keyframes_nlp(g)
    part = kf.subgraph(lambda f: all(k.rsplit("_", 1)[-1] in ("0", "1", "2") for k in f.keys))
    db = GraphDatabase()
    db.add(part, False)                      # a solver failure on part of a feasible graph
    db.add(kf_bad.subgraph(c.factors), False)  # a real conflict, not inside kf
    assert db.lookup(kf)[0] is False
    assert db.retract_infeasible(kf) == 1
    assert db.lookup(kf)[0] is None and db.lookup(kf_bad)[0] is False


def _poisoned(field2):
    """PLAN_OK's keyframes, with an oracle that believes them infeasible (a false refutation,
    cached and in the database, as after an unlucky start)."""
    g = build_graph(field2, field2.state_sequence(PLAN_OK))
    kf = keyframes_nlp(g)
    db = GraphDatabase()
    oracle = _oracle(db)
    oracle._cache[frozenset(id(f) for f in kf.factors)] = (False, None)
    db.add(kf, False)
    return g, kf, oracle, db


def test_soft_conflict_retry_releases_a_false_refutation(field2):
    from ftamp.solvers.fnpp import FactoredNLPPlanner

    g, kf, oracle, db = _poisoned(field2)
    planner = FactoredNLPPlanner("fnpp_trng")
    c = extract_conflict(g, oracle, planner.default_options.extraction, kf)
    assert c is not None                     # the false refutation is taken for a conflict
    events, seen = [], {}
    ctx = _ctx(progress=lambda ev: events.append(ev["event"]), soft_conflicts=2)
    out = planner._soften(c, g, kf, oracle, lambda c: "key", seen, ctx)
    assert out is None and events == ["soft_conflict_released"] and seen == {"key": 1}
    res = oracle.result(kf)                  # the retry's solution, not a new solve
    assert res.feasible and oracle.feasible(kf)
    assert db.lookup(kf)[0] is True


def test_soft_conflict_stays_when_every_retry_fails(field2, conflict):
    from ftamp.solvers.fnpp import FactoredNLPPlanner

    g, kf, c = conflict                      # M cannot reach both tables from one parking
    oracle = _oracle()
    planner = FactoredNLPPlanner("fnpp_trng")
    seen, events = {}, []
    ctx = _ctx(progress=lambda ev: events.append(ev["event"]), soft_conflicts=2)
    n0 = ctx.stats.nlp_calls
    out = planner._soften(c, g, kf, oracle, lambda c: "key", seen, ctx)
    assert out is c and seen == {"key": 2} and not events
    assert ctx.stats.nlp_calls == n0 + 2  # one solve per other seed (in the retries' run)
    # the retries are spent: the same conflict is returned without solving again
    assert planner._soften(c, g, kf, oracle, lambda c: "key", seen, ctx) is c
    assert ctx.stats.nlp_calls == n0 + 2


def test_graph_database_match_gives_up_within_its_budget():
    """Many nodes of one label make subgraph matching exponential (a tower's identical blocks
    over many keyframes); a match past its budget or the deadline counts as not found."""
    import time

    import networkx as nx

    from ftamp.solvers.graph_db import _signature

    def labelled(g):
        nx.set_node_attributes(g, "x", "label")
        nx.set_edge_attributes(g, 0, "arg")
        return g

    # no 6-clique in the complete 5-partite graph on 40 nodes, but 8^5 5-cliques to try
    big = labelled(nx.complete_multipartite_graph(8, 8, 8, 8, 8))
    small = labelled(nx.complete_graph(6))
    db = GraphDatabase(match_budget=5_000)
    t = time.perf_counter()
    assert db._contains(big, small, _signature(big), _signature(small)) is None
    assert db.aborted == 1 and time.perf_counter() - t < 5.0
    small = labelled(nx.complete_graph(5))     # an easy match still succeeds
    assert db._contains(big, small, _signature(big), _signature(small)) is not None
    assert db.aborted == 1


def test_a_large_conflict_is_retried_by_default(field2):
    """A refutation of (at least half of) the whole keyframe NLP is what a local optimum of a
    long plan looks like: the default options re-solve it from other seeds before forbidding
    it, also with soft_conflicts=0 (hard small conflicts)."""
    from ftamp.solvers.fnpp import FactoredNLPPlanner, is_large

    g, kf, oracle, db = _poisoned(field2)
    planner = FactoredNLPPlanner("fnpp_trng")
    c = extract_conflict(g, oracle, planner.default_options.extraction, kf)
    assert c is not None and is_large(c, kf)
    ctx = _ctx(soft_conflicts=0)             # large ones: 2 by default
    assert ctx.options.soft_large_conflicts == 2
    assert planner._soften(c, g, kf, oracle, lambda c: "key", {}, ctx) is None
    assert ctx.stats.soft_retries == 1 and ctx.stats.soft_released == 1
    assert oracle.feasible(kf) and db.lookup(kf)[0] is True
    # switched off, the same false refutation is forbidden as it is
    g, kf, oracle, _ = _poisoned(field2)
    c = extract_conflict(g, oracle, planner.default_options.extraction, kf)
    off = _ctx(soft_conflicts=0, soft_large_conflicts=0)
    assert planner._soften(c, g, kf, oracle, lambda c: "key", {}, off) is c
    assert off.stats.soft_retries == 0


def test_a_small_real_conflict_is_retried_by_default_and_kept(field2, conflict):
    from ftamp.solvers.fnpp import FactoredNLPPlanner, is_large

    g, kf, c = conflict                      # a few factors about B1 and M
    assert not is_large(c, kf)
    planner = FactoredNLPPlanner("fnpp_trng")
    ctx = _ctx()                             # soft_conflicts=2 by default
    assert ctx.options.soft_conflicts == 2
    n0 = ctx.stats.nlp_calls
    assert planner._soften(c, g, kf, _oracle(), lambda c: "key", {}, ctx) is c
    assert ctx.stats.soft_retries == 2 and ctx.stats.soft_released == 0
    assert ctx.stats.nlp_calls == n0 + 2
    # hard conflicts (the thesis'): forbidden at once
    hard = _ctx(soft_conflicts=0)
    n0 = hard.stats.nlp_calls
    assert planner._soften(c, g, kf, _oracle(), lambda c: "key", {}, hard) is c
    assert hard.stats.nlp_calls == n0 and hard.stats.soft_retries == 0


def test_no_plan_left_releases_a_false_conflict():
    """meta_cluttered seed 1: both blocks' corner placements fail from most starts, so the
    soft retries confirm a false conflict and the task runs out of plans; a release round
    solves it from a new seed, and the planner goes on to a solution. With no release
    rounds the answer is the false "no plan"."""
    from ftamp import api

    hard = api.solve("meta_cluttered", solver="fnpp_trng", seed=1, time_limit=60,
                     trajectory=False, options={"release_rounds": 0})
    assert hard.status.value == "no_plan" and hard.stats["conflicts_released"] == 0
    sol = api.solve("meta_cluttered", solver="fnpp_trng", seed=1, time_limit=60,
                    trajectory=False)
    assert sol.solved and sol.stats["conflicts_released"] >= 1


def test_release_rounds_must_not_be_negative():
    from ftamp.errors import InputError

    with pytest.raises(InputError, match="release_rounds"):
        FNPPOptions(release_rounds=-1).check()
