"""The planning problems of the conflict sets (bench/conflicts_planner.py --set): a random
scene with the goal a feasible random walk reaches, a function of the seed alone."""

from ftamp import api
from ftamp.learning.conflicts.problems import ProblemSpec, planning_problem, random_problem
from ftamp.scene.problem import problem_to_dict


def test_planning_problem_is_deterministic_and_has_a_tower_goal():
    a, b = planning_problem(1), planning_problem(1)
    assert a is not None and problem_to_dict(a) == problem_to_dict(b)
    assert a.name == "conflicts_plan_1"
    goal = dict(a.goal.parents)
    objects = {o.name for o in a.objects}
    robots = {r.name for r in a.robots}
    assert goal and not (set(goal.values()) & robots)          # nothing held at the end
    assert set(goal.values()) & objects                         # some object on another
    # the scene is the dataset's scene of the same seed; only the goal differs
    base = problem_to_dict(random_problem(1))
    mine = problem_to_dict(a)
    assert mine["objects"] == base["objects"] and mine["robots"] == base["robots"]
    # it has a solution, and the planner finds one
    sol = api.solve(a, solver="fnpp_trng", seed=0, time_limit=60, trajectory=False)
    assert sol.solved and sol.plan_length >= len(goal)


def test_no_tower_possible_gives_none():
    # one block and no obstacle: no object can stand on another
    spec = ProblemSpec(n_blocks=1, n_obstacles=0, n_robots=1, min_actions=2, max_actions=4)
    assert planning_problem(0, spec, walks=5) is None


def test_dataset_spec_follows_the_registry():
    from ftamp.learning.conflicts.data import dataset_spec

    assert dataset_spec("gnn_train") == ProblemSpec()
    assert (dataset_spec("gnn_actions").min_actions, dataset_spec("gnn_actions").max_actions) == (8, 10)
    assert dataset_spec("gnn_blocks").n_blocks == 5 and dataset_spec("gnn_robots").n_robots == 3
