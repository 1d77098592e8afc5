"""Multi-Bound Tree Search: pruning in the tree, the three variants on a real problem, the depth
bound and its options."""

from __future__ import annotations

import pytest

from ftamp.errors import InputError
from ftamp.solution import SolveStatus
from ftamp.solvers import SolverConfig, get_solver
from ftamp.solvers.mbts import MultiBoundTreeSearch, _Node, _prune_prefix

KF = SolverConfig(trajectory=False, time_limit=60.0)


@pytest.fixture(scope="module")
def pick_place():
    from ftamp.benchmarks import named_problem
    from ftamp.pntc.from_problem import domain_from_problem

    return domain_from_problem(named_problem("pick_place"))


def test_pruning_a_prefix_prunes_every_node_below_it():
    root = _Node((), ())
    a = _Node((1,), ("a",), root)
    ab = _Node((2,), ("a", "b"), a)
    abc = _Node((3,), ("a", "b", "c"), ab)
    other = _Node((4,), ("x",), root)
    assert not any(n.is_pruned() for n in (root, a, ab, abc, other))
    _prune_prefix(abc, 2)              # the prefix ("a", "b") is infeasible
    assert ab.pruned and not a.pruned
    assert abc.is_pruned() and ab.is_pruned() and not a.is_pruned() and not other.is_pruned()


@pytest.mark.parametrize("name", ["mbts", "mbts_0", "mbts_1", "mbts_2"])
def test_variants_find_the_shortest_plan_of_pick_place(pick_place, name):
    from ftamp.validate import validate_solution

    sol = get_solver(name).solve(pick_place, KF, problem_name="pick_place")
    assert sol.status == SolveStatus.SOLVED, sol.message
    assert sol.solver == name
    assert sol.plan == ["pick B Q B_init", "place B Q red_table"]   # BFS: shortest first
    assert validate_solution(pick_place, sol).ok
    assert sol.stats["plans_tried"] >= 1 and sol.stats["nlp_calls"] >= 2   # pose + keyframes
    assert sol.stats["planner_calls"] == 1                         # the reachability check


def test_variant_1_checks_the_pose_bound_of_inner_nodes(pick_place):
    s0 = get_solver("mbts_0").solve(pick_place, KF, problem_name="pick_place")
    s1 = get_solver("mbts_1").solve(pick_place, KF, problem_name="pick_place")
    # mbts_1 solves a Pose-NLP for every expanded inner node, mbts_0 only for goal nodes
    assert s1.stats["nlp_calls"] > s0.stats["nlp_calls"]


def test_depth_bound_exhausts_the_tree_as_no_plan(pick_place):
    sol = get_solver("mbts").solve(pick_place, SolverConfig(trajectory=False, time_limit=60.0,
                                                            options={"max_depth": 1}),
                                   problem_name="pick_place")
    assert sol.status == SolveStatus.NO_PLAN and "depth ≤ 1" in sol.message
    assert not sol.plan and sol.stats["plans_tried"] == 0


def test_options_are_checked_before_solving():
    with pytest.raises(InputError, match=r"max_depth must be a positive integer \(solver mbts\)"):
        get_solver("mbts").options(SolverConfig(options={"max_depth": 0}))
    with pytest.raises(InputError, match=r"unknown option for solver mbts_1"):
        get_solver("mbts_1").options(SolverConfig(options={"soft_conflicts": 1}))
    with pytest.raises(ValueError, match="MBTS variant must be 0, 1 or 2"):
        MultiBoundTreeSearch(3)


def test_same_seed_same_run(pick_place):
    a = get_solver("mbts_2").solve(pick_place, KF, problem_name="pick_place")
    b = get_solver("mbts_2").solve(pick_place, KF, problem_name="pick_place")
    assert a.plan == b.plan and a.keyframes == b.keyframes
    assert a.stats["nlp_calls"] == b.stats["nlp_calls"]
