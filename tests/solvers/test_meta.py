"""The TAMP meta-solver on the TAMP Computation Tree (thesis ch. 7): its three policies solve
real problems (validated), expand where their policy says, are deterministic for a seed, refuse
bad options, and end an unsolvable problem as a result, within its time limit."""

from __future__ import annotations

import time

import pytest

from ftamp.errors import InputError
from ftamp.solution import SolveStatus
from ftamp.solvers import SolverConfig, get_solver
from ftamp.solvers.meta import MetaOptions, MetaSolver

KF = SolverConfig(trajectory=False, time_limit=60.0)
NAMES = ["meta", "meta_opt", "meta_sampling"]


def _domain(name_or_path):
    from ftamp.benchmarks import named_problem
    from ftamp.pntc.from_problem import domain_from_problem
    from ftamp.scene import load_problem

    return domain_from_problem(named_problem(name_or_path) if isinstance(name_or_path, str)
                               else load_problem(name_or_path))


@pytest.fixture(scope="module")
def domains():
    return {p: _domain(p) for p in ("pick_place", "two_robot_stack")}


@pytest.fixture(scope="module")
def results(domains):
    """Each policy on each problem, solved once for the tests of this module."""
    return {(s, p): get_solver(s).solve(d, KF, problem_name=p)
            for s in NAMES for p, d in domains.items()}


@pytest.mark.parametrize("problem", ["pick_place", "two_robot_stack"])
@pytest.mark.parametrize("name", NAMES)
def test_each_policy_solves_and_the_validator_accepts(results, domains, name, problem):
    from ftamp.validate import validate_solution

    sol = results[(name, problem)]
    assert sol.status == SolveStatus.SOLVED, sol.message
    assert sol.solver == name and sol.keyframes
    assert validate_solution(domains[problem], sol).ok
    st = sol.stats
    assert st["numeric_expansions"] >= 1 and st["nodes"] >= 1 and st["discrete_expansions"] >= 1
    assert st["numeric_expansions"] == st["numeric_inner"] + st["numeric_goal"]
    assert st["numeric_failures"] < st["numeric_expansions"]
    assert st["nlp_calls"] == st["numeric_expansions"]        # one NLP per numeric expansion
    if problem == "pick_place":
        assert sol.plan == ["pick B Q B_init", "place B Q red_table"]


@pytest.mark.parametrize("problem", ["pick_place", "two_robot_stack"])
def test_sampling_expands_inner_nodes_and_opt_only_goal_nodes(results, problem):
    samp = results[("meta_sampling", problem)].stats
    opt = results[("meta_opt", problem)].stats
    assert samp["numeric_inner"] >= len(results[("meta_sampling", problem)].plan) - 1 >= 1
    assert opt["numeric_inner"] == 0 and opt["numeric_goal"] >= 1
    # sampling: one free state at a time, discrete expansion only of nodes without free states
    assert samp["discrete_expansions"] <= samp["numeric_expansions"] - samp["numeric_failures"] + 1


def test_opt_solves_the_whole_plan_in_one_nlp(domains, monkeypatch):
    """Spy on the NLPs: Opt's numeric expansions hold every keyframe of a complete plan,
    Sampling's those of one step (and the fixed states of the step before, pinned)."""
    from ftamp.solvers.context import RunContext

    seen = []
    orig = RunContext.solve_nlp

    def spy(self, nlp, init=None, seed=None):
        seen.append(sorted({v.time for v in nlp.variables}))
        return orig(self, nlp, init=init, seed=seed)

    monkeypatch.setattr(RunContext, "solve_nlp", spy)
    get_solver("meta_opt").solve(domains["pick_place"], KF, problem_name="pick_place")
    assert seen == [[0, 1, 2]]
    seen.clear()
    get_solver("meta_sampling").solve(domains["pick_place"], KF, problem_name="pick_place")
    assert seen == [[0, 1], [1, 2]]


def test_same_seed_same_plan_keyframes_and_counters(results, domains):
    first = results[("meta", "two_robot_stack")]
    again = get_solver("meta").solve(domains["two_robot_stack"], KF, problem_name="two_robot_stack")
    assert again.plan == first.plan
    assert again.keyframes == first.keyframes
    keys = ("numeric_expansions", "numeric_inner", "numeric_goal", "numeric_failures",
            "discrete_expansions", "nodes", "max_level", "task_heuristic_calls", "nlp_calls")
    assert {k: again.stats[k] for k in keys} == {k: first.stats[k] for k in keys}


@pytest.mark.parametrize("options, field, value", [
    ({"policy": "greedy"}, "options.policy", "greedy"),
    ({"max_level": -1}, "options.max_level", -1),
    ({"max_depth": 0}, "options.max_depth", 0),
])
def test_bad_options_are_input_errors_naming_the_value(options, field, value):
    with pytest.raises(InputError) as e:
        get_solver("meta").options(SolverConfig(options=options))
    assert e.value.field == field and e.value.value == value
    assert str(value) in str(e.value) and "solver meta" in str(e.value)
    with pytest.raises(InputError, match="greedy"):
        MetaSolver("greedy")
    with pytest.raises(InputError, match="max_level"):
        MetaOptions(max_level=-3)


def test_variants_are_policy_defaults():
    assert get_solver("meta").options().policy == "meta"
    assert get_solver("meta_opt").options().policy == "opt"
    assert get_solver("meta_sampling").options().policy == "sampling"
    assert get_solver("meta_opt").options(SolverConfig(options={"policy": "meta"})).policy == "meta"


@pytest.fixture(scope="module")
def out_of_reach(tmp_path_factory):
    from ftamp.benchmarks import problem_path

    text = problem_path("pick_place").read_text()
    moved = text.replace("init_pose: {at: [-0.3, 0.1], yaw_deg: 0}",
                         "init_pose: {at: [-1.05, 0.55], yaw_deg: 0}")
    assert moved != text
    p = tmp_path_factory.mktemp("meta") / "far.yaml"
    p.write_text(moved)
    return _domain(p)


@pytest.mark.parametrize("name", NAMES)
def test_unsolvable_geometry_is_a_result_within_the_time_limit(out_of_reach, name):
    limit = 4.0
    t0 = time.perf_counter()
    sol = get_solver(name).solve(out_of_reach, SolverConfig(trajectory=False, time_limit=limit,
                                                            options={"max_level": 2}),
                                 problem_name="far")
    wall = time.perf_counter() - t0
    assert sol.status in (SolveStatus.NO_PLAN, SolveStatus.TIMEOUT), (sol.status, sol.message)
    assert not sol.keyframes and sol.message
    assert wall < limit + 3.0
    assert sol.stats["numeric_expansions"] >= 1 and \
        sol.stats["numeric_failures"] == sol.stats["numeric_expansions"]
    if name != "meta_opt":       # the block is never picked: one node, tried at levels 0..2
        assert sol.status == SolveStatus.NO_PLAN and sol.stats["numeric_expansions"] == 3


@pytest.mark.parametrize("name", NAMES)
def test_unreachable_goal_is_no_plan_at_the_first_planner_call(tmp_path, name):
    from ftamp.benchmarks import problem_path

    text = problem_path("pick_place").read_text()
    closed = text.replace("place: {targets: [table, red_table]}", "place: {targets: [table]}")
    assert closed != text
    p = tmp_path / "closed.yaml"
    p.write_text(closed)
    sol = get_solver(name).solve(_domain(p), SolverConfig(trajectory=False, time_limit=30.0),
                                 problem_name="closed")
    assert sol.status == SolveStatus.NO_PLAN and "unreachable" in sol.message
    assert sol.stats["planner_calls"] == 1 and sol.stats["nlp_calls"] == 0
    assert sol.stats["numeric_expansions"] == 0 and sol.time_s < 10.0
