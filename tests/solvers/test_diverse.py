"""Diverse Planning for LGP (thesis ch. 4): the metareasoning DP, novelty, conflict extraction on
a scripted feasibility oracle, and the solver on real problems (keyframes only)."""

import random

import pytest

from ftamp.solvers import SolverConfig, get_solver
from ftamp.solvers.context import RunContext
from ftamp.solvers.diverse import (VARIANTS, DiverseOptions, DiversePlanner, PrefixChecker,
                                   find_conflict, prefix_novelty, select_plan)
from ftamp.solvers.diverse_meta import feasibility_rates, reward_estimate, solve_range_mdp
from ftamp.symbolic import validate_plan
from ftamp.symbolic.prefix_forbid import starts_with, starts_with_any


# ------------------------------------------------------------------------ metareasoning DP
def test_meta_dp_on_a_hand_made_range():
    """<1, 3> with R = (8, 4, 1), p_f(1) = 0.2, p_f(2) = 0.5, c = 1. By hand:
    V(1,2) = max(4, -1 + .2*4 + .8*8 = 6.2) = 6.2; V(2,3) = max(1, -1 + .5*1 + .5*4 = 1.5) = 1.5;
    V(1,3): stop 1, check 1: -1 + .2*1.5 + .8*8 = 5.7, check 2: -1 + .5*1 + .5*6.2 = 2.6.
    The optimal action checks prefix 1 — not the binary-search midpoint 2."""
    R = {1: 8.0, 2: 4.0, 3: 1.0}
    P = {1: 0.2, 2: 0.5}
    d = solve_range_mdp(1, 3, R.__getitem__, P.__getitem__, 1.0)
    assert d.check == 1
    assert d.value == pytest.approx(5.7)
    assert d.values[(1, 2)] == pytest.approx(6.2)
    assert d.values[(2, 3)] == pytest.approx(1.5)
    assert d.values[(3, 3)] == 1.0


def test_meta_dp_stops_when_checking_does_not_pay():
    R = {1: 10.0, 2: 2.0}
    # -1 + .5*2 + .5*10 = 5 > 2: check
    assert solve_range_mdp(1, 2, R.__getitem__, lambda k: 0.5, 1.0).check == 1
    # cost 4: 2 = 2, a tie: stop
    assert solve_range_mdp(1, 2, R.__getitem__, lambda k: 0.5, 4.0).check is None
    # likely feasible: -1 + .9*2 + .1*10 = 1.8 < 2: stop
    assert solve_range_mdp(1, 2, R.__getitem__, lambda k: 0.9, 1.0).check is None
    # equal rewards: a check never pays
    assert solve_range_mdp(1, 6, lambda k: 3.0, lambda k: 0.5, 0.1).check is None
    # free checks and decreasing rewards: keep searching
    assert solve_range_mdp(2, 6, lambda k: 10.0 - k, lambda k: 0.5, 0.0).check is not None
    assert solve_range_mdp(4, 4, lambda k: 1.0, lambda k: 0.5).check is None
    with pytest.raises(ValueError, match=r"need 1 <= l <= u, got <3, 2>"):
        solve_range_mdp(3, 2, lambda k: 1.0, lambda k: 0.5)


def test_estimators():
    cache = [("a",), ("a", "b"), ("a", "b", "c"), ("d",)]
    assert reward_estimate(("a",), cache) == pytest.approx(4 / 5)
    assert reward_estimate(("a", "b"), cache) == pytest.approx(3 / 5)
    assert reward_estimate(("x",), cache) == pytest.approx(1 / 5)
    assert reward_estimate(("x",), []) == 1.0
    p = feasibility_rates([(1, True), (1, True), (1, False), (2, False)], prior=0.3)
    assert p(1) == pytest.approx(2 / 3) and p(2) == 0.0 and p(5) == 0.3


# ------------------------------------------------------------------------- novelty, select
def test_prefix_novelty_and_selection():
    tested = [("a", "b", "c"), ("a", "x")]
    assert prefix_novelty(("a", "b", "d"), tested) == -3
    assert prefix_novelty(("e",), tested) == -1
    assert prefix_novelty(("a", "b"), tested) == -3   # a proper prefix of a tested plan
    assert prefix_novelty(("a", "b", "c", "d"), tested) == -4
    assert prefix_novelty(("a",), []) == 0
    cands = [("a", "b", "d"), ("e", "f", "g"), ("e",), ("a", "q")]
    rng = random.Random(0)
    assert select_plan(cands, tested, rng, costs=[3, 3, 1, 2]) == ("e",)
    picks = {select_plan(cands, tested, random.Random(s)) for s in range(30)}
    assert picks == {("e", "f", "g"), ("e",)}   # ties by the seed only


# ----------------------------------------------------- conflict extraction, scripted oracle
class ScriptedChecker(PrefixChecker):
    """Feasibility by script: the Keyframes-NLP of π|_k is feasible iff k < first_bad; the
    Pose-NLP of π|_k is infeasible iff k >= pose_bad."""

    def __init__(self, first_bad: int, pose_bad: int = 10 ** 9, use_pose: bool = True):
        self.first_bad = first_bad
        self.pose_bad = pose_bad
        self.use_pose = use_pose
        self.cache, self.source, self.values, self.pose = {}, {}, {}, {}
        self.pose_calls = self.keyframe_calls = 0
        self.kf_checked = []

    def _pose_feasible(self, prefix):
        self.pose_calls += 1
        return len(prefix) < self.pose_bad

    def _keyframes(self, prefix):
        self.keyframe_calls += 1
        self.kf_checked.append(len(prefix))
        return len(prefix) < self.first_bad, {}


PLAN = tuple(f"a{i}" for i in range(1, 9))  # K = 8


@pytest.mark.parametrize("first_bad", range(1, 9))
def test_eager_finds_the_shortest_infeasible_prefix_by_binary_search(first_bad):
    c = ScriptedChecker(first_bad, use_pose=False)
    assert c.check(PLAN, 8) is False
    assert find_conflict(PLAN, c, DiverseOptions(extraction="eager")) == first_bad
    assert c.keyframe_calls <= 1 + 3  # the full plan, then ceil(log2 8) checks
    assert c.kf_checked[1] == 4  # the first midpoint of <1, 8>
    # monotone cache: every prefix of length >= first_bad is known infeasible, shorter feasible
    assert c.known(PLAN, 8) is False and (first_bad == 1 or c.known(PLAN, first_bad - 1))


def test_lazy_lazy_pose_and_meta_extremes():
    c = ScriptedChecker(3, use_pose=False)
    c.check(PLAN, 8)
    assert find_conflict(PLAN, c, DiverseOptions(extraction="lazy")) == 8
    c = ScriptedChecker(3, pose_bad=5)
    assert c.check(PLAN, 8) is False and c.keyframe_calls == 0 and c.pose_calls == 5
    assert c.source[PLAN[:5]] == "pose"
    assert find_conflict(PLAN, c, DiverseOptions(extraction="lazy_pose")) == 5
    assert find_conflict(PLAN, c, DiverseOptions(extraction="eager")) == 3
    # meta: with only the plan itself cached every prefix has the same r̂: stopping is optimal
    c = ScriptedChecker(3, use_pose=False)
    c.check(PLAN, 8)
    assert find_conflict(PLAN, c, DiverseOptions(extraction="meta", meta_reward_scale=1e3)) == 8
    assert c.keyframe_calls == 1

    def with_history():
        """Earlier plans left plan[:j] + (z,) (feasible) and plan[:j] + (w,) (infeasible) in the
        cache: shorter conflicts would have pruned more of them, p̂_f = 1/2."""
        c = ScriptedChecker(3, use_pose=False)
        for j in range(1, 8):
            c.cache[PLAN[:j] + ("z",)] = True
            c.cache[PLAN[:j] + ("w",)] = False
        c.check(PLAN, 8)
        return c

    # a large reward scale and cheap checks: search to the end (the shortest conflict) ...
    c = with_history()
    assert find_conflict(PLAN, c, DiverseOptions(extraction="meta", meta_reward_scale=1e3)) == 3
    # ... a zero reward scale: stop at once
    c = with_history()
    assert find_conflict(PLAN, c, DiverseOptions(extraction="meta", meta_reward_scale=0.0)) == 8
    assert c.keyframe_calls == 1


# --------------------------------------------------------------------------- real problems
@pytest.fixture(scope="module")
def domains():
    import ftamp.benchmarks
    from ftamp.pntc.from_problem import domain_from_problem
    from ftamp.scene import load_problem

    return {n: domain_from_problem(load_problem(ftamp.benchmarks.problem_path(n)))
            for n in ("pick_place", "two_robot_stack")}


FAST = SolverConfig(trajectory=False, restarts=1, time_limit=600.0)


def _check_solution(sol, domain):
    assert sol.solved, sol.message
    task = domain.task
    assert validate_plan(task, sol.plan).valid
    prefixes = [tuple(c["prefix"]) for c in sol.conflicts]
    assert not starts_with_any(sol.plan, prefixes)
    for c in sol.conflicts:
        assert starts_with(c["plan"], c["prefix"]) and c["prefix"]
    s = sol.stats
    assert s["keyframe_nlp_calls"] >= 1 and s["plans_tried"] >= 1
    assert s["nlp_calls"] == s["pose_nlp_calls"] + s["keyframe_nlp_calls"]  # no trajectories
    assert s["plans_found"] >= s["plans_tried"]


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_variants_solve_pick_place(domains, variant):
    sol = get_solver(variant).solve(domains["pick_place"], FAST, problem_name="pick_place")
    _check_solution(sol, domains["pick_place"])
    assert sol.plan == ["pick B Q B_init", "place B Q red_table"]
    assert sol.solver == variant
    assert (sol.stats["pose_nlp_calls"] > 0) == (VARIANTS[variant].extraction != "lazy")


@pytest.mark.parametrize("variant", ["diverse_n1_eager", "diverse_n4_eager", "diverse_n4_meta"])
def test_variants_solve_two_robot_stack(domains, variant):
    sol = get_solver(variant).solve(domains["two_robot_stack"], FAST, problem_name="two_robot_stack")
    _check_solution(sol, domains["two_robot_stack"])
    assert sol.conflicts  # the first plans are infeasible: something was learned
    if VARIANTS[variant].extraction == "eager":
        # binary search finds the shortest infeasible prefix <pick B W B_init>: W cannot reach B
        # (metareasoning may stop earlier, at a longer prefix, when checking does not pay)
        assert min(c["length"] for c in sol.conflicts) == 1


def test_lazy_pose_conflicts_are_tested_plans_or_pose_refuted_prefixes(domains):
    """Lazy-pose on two_robot_stack: no Pose-NLP refutes anything there, so every conflict is
    a whole tested plan; the planner then keeps returning W-first plans with one more handover
    (``pick B W B_init, handover B W Q, handover B Q W, …``) and the run does not finish within
    minutes — the weakness of lazy extraction the thesis reports. Checked over a short run."""
    d = domains["two_robot_stack"]
    sol = get_solver("diverse_n4_lazy_pose").solve(
        d, SolverConfig(trajectory=False, restarts=1, time_limit=6.0), problem_name="trs")
    assert sol.status in ("timeout", "solved")
    assert sol.conflicts
    for c in sol.conflicts:
        assert c["prefix"] == c["plan"] or c["kind"] == "pose"
        assert validate_plan(d.task, c["plan"]).valid


def test_same_seed_same_run(domains):
    d = domains["pick_place"]
    solver = DiversePlanner("n4_random", DiverseOptions(n_plans=4, extraction="eager",
                                                        tie_break="random"))
    runs = [solver.solve(d, SolverConfig(trajectory=False, restarts=2, seed=s), problem_name="pp")
            for s in (3, 3, 4)]
    assert runs[0].solved and runs[0].plan == runs[1].plan
    keys = ("nlp_calls", "pose_nlp_calls", "keyframe_nlp_calls", "plans_found", "plans_tried")
    assert [runs[0].stats[k] for k in keys] == [runs[1].stats[k] for k in keys]
    assert runs[0].keyframes == runs[1].keyframes
    assert runs[2].solved


def test_trajectory_and_options(domains):
    d = domains["pick_place"]
    sol = get_solver("diverse_n1_eager").solve(
        d, SolverConfig(restarts=1, options={"n_plans": 2, "extraction": "lazy"}),
        problem_name="pick_place")
    assert sol.solved and sol.trajectories
    assert sol.stats["pose_nlp_calls"] == 0 and sol.stats["plans_found"] == 2
    assert sol.stats["nlp_calls"] == sol.stats["keyframe_nlp_calls"] + 1  # + the trajectory NLP


def test_no_plan_when_every_first_action_is_infeasible(domains):
    """A scripted checker that refutes every prefix: conflicts of length 1 exhaust the task."""
    d = domains["pick_place"]

    class Refuting(PrefixChecker):
        def _pose_feasible(self, prefix):
            self.pose_calls += 1
            return False

    import ftamp.solvers.diverse as mod

    orig = mod.PrefixChecker
    mod.PrefixChecker = Refuting
    try:
        sol = DiversePlanner("diverse_n4_eager").solve(d, FAST, problem_name="pp")
    finally:
        mod.PrefixChecker = orig
    assert sol.status == "no_plan"
    assert all(c["length"] == 1 and c["kind"] == "pose" for c in sol.conflicts)
    assert sol.stats["keyframe_nlp_calls"] == 0


# ------------------------------------------------------------------------ pose patterns
def test_pose_pattern_is_general_and_forbids_the_pick_anywhere():
    """A prefix refuted by its Pose-NLP (W picks B where only Q reaches) is traced to the two
    facts that make it infeasible, without the collision factors' facts about every other
    object; forbidding that sequence removes the pick from any plan, at any step, and keeps
    the others (beyond the thesis: ``pose_patterns``)."""
    from ftamp.benchmarks import problem_path
    from ftamp.pntc.from_problem import domain_from_problem
    from ftamp.scene import load_problem
    from ftamp.solvers.diverse import _pose_pattern
    from ftamp.symbolic import forbid_sequence

    d = domain_from_problem(load_problem(problem_path("hanoi_split_0")))
    ctx = RunContext(SolverConfig(trajectory=False, time_limit=60.0), DiverseOptions(),
                     solver="test")
    checker = PrefixChecker(d, ctx, True)
    bad = ("pick B Q B_init", "place B Q table_b", "pick A W A_init")   # table_a: Q's side
    assert checker.check(bad, 3) is False and checker.source[bad] == "pose"
    trace = _pose_pattern(checker, bad)
    seq = [dict(p) for p in trace.partial_states]
    assert seq == [{"parent_A": "A_init"}, {"parent_A": "W"}]
    t = forbid_sequence(d.task, seq, repeat=trace.repeat)
    tail = ["place A W table_c", "pick B W table_b", "place B W A"]
    for plan in (list(bad) + tail,                                    # at step 3
                 ["pick B Q B_init", "place B Q table_b", "pick B Q table_b", "place B Q table_b",
                  "pick A W A_init"] + tail):                         # at step 5
        assert validate_plan(d.task, plan).valid and not validate_plan(t, plan).valid
    ok = ["pick B Q B_init", "place B Q table_b", "pick A Q A_init", "place A Q B",
          "pick A W B", "place A W table_c", "pick B W table_b", "place B W A"]
    assert validate_plan(t, ok).valid


@pytest.mark.parametrize("variant, options, expect", [
    ("diverse_n4_meta_patterns", {}, "lazy-wastar-ff"),
    ("diverse_n4_meta", {}, "wastar-ff"),
    ("diverse_n4_meta_patterns", {"planner_search": "wastar-ff"}, "wastar-ff"),
])
def test_each_variant_plans_with_its_search(domains, fd_searches, variant, options, expect):
    """The pattern variant's repeated forbidding uses lazy weighted A*, the thesis' variants
    eager weighted A*; ``options={"planner_search": ...}`` overrides either."""
    from dataclasses import replace

    seen = fd_searches
    sol = get_solver(variant).solve(domains["two_robot_stack"], replace(FAST, options=options),
                                    problem_name="two_robot_stack")
    _check_solution(sol, domains["two_robot_stack"])
    assert seen and set(seen) == {expect}
