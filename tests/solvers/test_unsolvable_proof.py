"""A problem that is infeasible for a reason the conflicts prove — every pick of a goal block
refuted — ends no_plan at once: the conflicts that operator preconditions can express make the
goal unreachable in the delete relaxation, without a search that exhausts the states."""

from __future__ import annotations

from ftamp.benchmarks import problem_path
from ftamp.scene.loader import problem_from_text
from ftamp.solution import SolveStatus
from ftamp.solvers import SolverConfig, get_solver
from ftamp.symbolic import forbid_sequence, forbid_transition
from ftamp.symbolic.examples import stacking_task


def test_relaxed_reachability_sees_a_transition_forbidden_by_preconditions():
    task = stacking_task(2)
    assert task.relaxed_goal_reachable()
    t = task
    for r in ("Q", "W"):   # no robot can take A from where it starts
        t = forbid_transition(t, [{"parent_A": "A_init"}, {"parent_A": r}])
        assert t is not None
    assert not t.relaxed_goal_reachable()
    # the tracking-variable compilation forbids the same plans, but the relaxation cannot see it
    tracked = task
    for r in ("Q", "W"):
        tracked = forbid_sequence(tracked, [{"parent_A": "A_init"}, {"parent_A": r}],
                                  shortcut=False)
    assert tracked.relaxed_goal_reachable()
    # three partial states: not expressible by preconditions
    assert forbid_transition(task, [{"parent_A": "A_init"}, {"parent_A": "Q"},
                                    {"parent_A": "table"}]) is None


def test_every_pick_refuted_is_no_plan_within_a_few_planner_calls():
    """lab_3 with block2 moved out of both robots' reach (it must end on block4)."""
    text = problem_path("lab_3").read_text()
    assert "init_pose: {at: [0.8, 0.3], yaw_deg: 90}" in text
    prob = problem_from_text(text.replace("init_pose: {at: [0.8, 0.3], yaw_deg: 90}",
                                          "init_pose: {at: [1.12, 0.58], yaw_deg: 90}"),
                             source="lab_3_unreachable")
    from ftamp.pntc.from_problem import domain_from_problem

    sol = get_solver("fnpp_trng").solve(domain_from_problem(prob),
                                        SolverConfig(time_limit=100.0, trajectory=False),
                                        problem_name="lab_3_unreachable")
    assert sol.status == SolveStatus.NO_PLAN, sol.message
    assert "refute" in sol.message
    assert sol.stats["planner_calls"] <= 4 and sol.stats["planner_fallbacks"] == 0
    refuted = {tuple(sorted(p.items())) for c in sol.conflicts for p in c["partial_states"]}
    assert (("parent_block2", "Q"),) in refuted and (("parent_block2", "W"),) in refuted
