"""``meta_conflicts``: the meta-solver with conflicts compiled into its task and numeric
expansions reused from the graph database. Where plain ``meta`` fails numeric expansions of an
infeasible prefix, it learns a conflict, never again chooses or creates a node containing it
(asserted on the recorded tree), solves and validates; the reuse answers an expansion from an
isomorphic solved sub-NLP; the run is deterministic; bad options and unsolvable problems are
results, not crashes."""

from __future__ import annotations

import time

import pytest

from ftamp.errors import InputError
from ftamp.solution import SolveStatus
from ftamp.solvers import SolverConfig, get_solver
from ftamp.solvers.meta_conflicts import MetaConflictsOptions
from ftamp.symbolic.forbid import contains_sequence
from ftamp.symbolic.sas import validate_plan

KF = SolverConfig(trajectory=False, time_limit=60.0)


def _domain(name_or_path):
    from ftamp.benchmarks import named_problem
    from ftamp.pntc.from_problem import domain_from_problem
    from ftamp.scene import load_problem

    return domain_from_problem(named_problem(name_or_path) if isinstance(name_or_path, str)
                               else load_problem(name_or_path))


@pytest.fixture(scope="module")
def occupied():
    return _domain("meta_occupied")


@pytest.fixture(scope="module")
def runs(occupied):
    """meta and meta_conflicts on meta_occupied (its direct plan is infeasible), seed 0."""
    return {s: get_solver(s).solve(occupied, KF, problem_name="meta_occupied")
            for s in ("meta", "meta_conflicts")}


def _plans(tree):
    """The action prefix of every tree node (a numeric node has its parent's)."""
    nodes = tree["nodes"]
    plans = []
    for rec in nodes:
        if rec["parent"] is None:
            plans.append(())
        elif rec["edge"] == "discrete":
            plans.append(plans[rec["parent"]] + (rec["action"],))
        else:
            plans.append(plans[rec["parent"]])
    return plans


def _contains(task, plan, conflict) -> bool:
    states = validate_plan(task, list(plan)).states
    seq = [task.partial_state(p) for p in conflict["partial_states"]]
    return contains_sequence(states, seq, repeat=conflict["repeat"], anchored=conflict["anchored"])


def test_plain_meta_fails_there_and_meta_conflicts_learns_a_conflict_and_solves(runs, occupied):
    from ftamp.validate import validate_solution

    plain, mc = runs["meta"], runs["meta_conflicts"]
    assert plain.status == SolveStatus.SOLVED and plain.stats["numeric_failures"] >= 1
    assert plain.conflicts == []
    assert mc.status == SolveStatus.SOLVED, mc.message
    assert mc.stats["conflicts"] >= 1 and mc.stats["task_versions"] == len(mc.conflicts)
    rep = validate_solution(occupied, mc)
    assert rep.ok, rep
    # the conflict is the one the problem is built around: block1 on the goal table while
    # block2 still stands there
    assert any("Collision" in " ".join(c["factors"]) for c in mc.conflicts)
    assert mc.plan[0].startswith("pick block2")
    # the conflict saved numeric expansions: fewer FAILs than plain meta
    assert mc.stats["numeric_failures"] < plain.stats["numeric_failures"]


def test_no_node_containing_a_conflict_is_chosen_or_kept_after_it_is_learned(runs, occupied):
    mc = runs["meta_conflicts"]
    tree = mc.stats["tree"]
    assert tree["conflicts"], "no conflict recorded in the tree"
    plans = _plans(tree)
    task = occupied.task
    checked = 0
    kept = [c for c in tree["conflicts"] if "released_pops" not in c]
    assert kept, "every conflict was released"
    for learned in kept:
        conflict = mc.conflicts[learned["index"]]
        failed = tree["nodes"][learned["node"]]
        assert failed["kind"] == "failed" and failed["conflict"] == learned["index"]
        # the FAILED prefix itself contains it
        assert _contains(task, plans[learned["node"]], conflict)
        for rec, plan in zip(tree["nodes"], plans):
            if not plan or not _contains(task, plan, conflict):
                continue
            checked += 1
            # chosen again after the conflict: never
            assert rec["last_chosen"] is None or rec["last_chosen"] < learned["pops"], rec
            if rec["id"] >= learned["nodes"]:      # created after it: dropped, never expanded
                assert rec["pruned"] and rec["chosen"] == 0, rec
    assert checked >= 1
    assert mc.stats["conflict_pruned"] >= 1
    # the solution does not contain a conflict either
    assert not any(_contains(task, mc.plan, c) for c in mc.conflicts)


def test_same_seed_same_tree(runs, occupied):
    again = get_solver("meta_conflicts").solve(occupied, KF, problem_name="meta_occupied")
    first = runs["meta_conflicts"]
    assert again.plan == first.plan and again.keyframes == first.keyframes
    assert again.stats["tree"] == first.stats["tree"]
    assert again.conflicts == first.conflicts


def test_an_expansion_is_answered_from_an_isomorphic_solved_sub_nlp():
    """meta_handover, seed 0: the prefix (pick W, handover W Q) fails as a one-step expansion;
    its check solves the prefix's keyframe graph without pins, and the prefix's node with both
    steps free later asks for the same NLP (isomorphic, the step-0 pins being the scene's): it
    takes that solution, mapped, without an NLP solve. With the reuse off it is solved; both
    validate."""
    from ftamp.validate import validate_solution

    dom = _domain("meta_handover")
    on = get_solver("meta_conflicts").solve(dom, KF, problem_name="meta_handover")
    off = get_solver("meta_conflicts").solve(dom, SolverConfig(
        trajectory=False, time_limit=60.0, options={"reuse": False}), problem_name="meta_handover")
    assert on.status == SolveStatus.SOLVED and off.status == SolveStatus.SOLVED
    assert on.stats["reuse_hits"] >= 1 and on.stats["reuse_lookups"] >= on.stats["reuse_hits"]
    assert off.stats["reuse_hits"] == 0 and off.stats["reuse_lookups"] == 0
    assert validate_solution(dom, on).ok
    # an expansion answered by the database costs no NLP: NLP calls minus extraction solves
    # count the solved expansions only
    assert on.stats["numeric_expansions"] > on.stats["reuse_hits"]


@pytest.mark.parametrize("options, field, value", [
    ({"policy": "opt"}, "options.policy", "opt"),
    ({"conflict_after": 0}, "options.conflict_after", 0),
    ({"soft_conflicts": -1}, "options.soft_conflicts", -1),
    ({"max_level": -2}, "options.max_level", -2),
])
def test_bad_options_are_input_errors_naming_the_value(options, field, value):
    with pytest.raises(InputError) as e:
        get_solver("meta_conflicts").options(SolverConfig(options=options))
    assert e.value.field == field and e.value.value == value
    assert str(value) in str(e.value) and "meta_conflicts" in str(e.value)
    with pytest.raises(InputError, match="conflict_after"):
        MetaConflictsOptions(conflict_after=-1)


def test_registered_with_typed_options():
    opts = get_solver("meta_conflicts").options()
    assert isinstance(opts, MetaConflictsOptions) and opts.policy == "meta"
    assert opts.conflicts and opts.reuse
    with pytest.raises(InputError, match="relaxation_order|unknown"):
        get_solver("meta_conflicts").options(SolverConfig(options={"conflict": True}))


def test_unsolvable_geometry_ends_as_no_plan_by_its_conflicts(tmp_path):
    """The block out of reach: the first FAIL's prefix (the pick) is a conflict; compiled, no
    plan remains and the tree is exhausted — a no_plan well within the limit."""
    from ftamp.benchmarks import problem_path

    text = problem_path("pick_place").read_text()
    moved = text.replace("init_pose: {at: [-0.3, 0.1], yaw_deg: 0}",
                         "init_pose: {at: [-1.05, 0.55], yaw_deg: 0}")
    assert moved != text
    p = tmp_path / "far.yaml"
    p.write_text(moved)
    limit = 60.0
    t0 = time.perf_counter()
    sol = get_solver("meta_conflicts").solve(_domain(p), SolverConfig(trajectory=False,
                                                                      time_limit=limit),
                                             problem_name="far")
    wall = time.perf_counter() - t0
    assert sol.status == SolveStatus.NO_PLAN, (sol.status, sol.message)
    assert not sol.keyframes and sol.conflicts and wall < limit
    # the pick's conflict is re-solved each round, never released but by the fallback, and
    # the tree that follows (as meta's) runs empty too
    assert sol.stats["fallbacks"] == 1 and sol.stats["conflicts_released"] == len(sol.conflicts)


@pytest.mark.slow
def test_a_false_conflict_is_released_when_the_tree_runs_empty():
    """meta_cluttered, seed 0: the joint placement of both blocks in the cluttered corners fails
    from every seed the extraction and the soft check try, so both orders of the plan are
    compiled away and the tree runs empty; a re-solve from a new seed finds one feasible, it is
    released, the dropped nodes come back, and the run solves (validated)."""
    from ftamp.validate import validate_solution

    dom = _domain("meta_cluttered")
    sol = get_solver("meta_conflicts").solve(dom, KF, problem_name="meta_cluttered")
    assert sol.status == SolveStatus.SOLVED, sol.message
    assert sol.stats["conflicts_released"] >= 1
    tree = sol.stats["tree"]
    assert any("released_pops" in c for c in tree["conflicts"])
    assert any(n.get("restored") for n in tree["nodes"])
    assert validate_solution(dom, sol).ok
    off = get_solver("meta_conflicts").solve(dom, SolverConfig(
        trajectory=False, time_limit=60.0, options={"release_rounds": 0, "fallback": False}),
        problem_name="meta_cluttered")
    assert off.status == SolveStatus.NO_PLAN and off.stats["conflicts_released"] == 0
