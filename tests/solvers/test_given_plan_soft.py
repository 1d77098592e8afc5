"""The given-plan solver confirms a conflict from other seeds before it answers "infeasible",
as the Factored-NLP Planner does (option ``soft_conflicts``): sample_handover_7's fixed plan is
feasible, but seed 2's extraction confirms a false conflict within the run's restarts."""

from ftamp import api


def test_a_false_conflict_is_released_and_the_plan_solved():
    prob = api.load("sample_handover_7")
    plan = list(prob.plan)
    hard = api.solve(prob, plan=plan, seed=2, time_limit=60, trajectory=False,
                     options={"soft_conflicts": 0})
    assert hard.status.value == "no_plan" and len(hard.conflicts) == 1
    soft = api.solve(prob, plan=plan, seed=2, time_limit=60, trajectory=False)
    assert soft.solved and api.validate(prob, soft).ok
    assert soft.stats["soft_released"] >= 1 and soft.conflicts == []
