"""SAS+ and PDDL writers; PDDL cross-checked with unified-planning's parser and validator."""

import pytest

from ftamp.symbolic import (SASTask, fact_predicate, pddl_action_name, run_fast_downward, to_pddl,
                            to_sas, validate_plan)
from ftamp.symbolic.examples import stacking_task

up = pytest.importorskip("unified_planning")
from unified_planning.engines import ValidationResultStatus  # noqa: E402
from unified_planning.io import PDDLReader  # noqa: E402
from unified_planning.plans import ActionInstance, SequentialPlan  # noqa: E402
from unified_planning.shortcuts import PlanValidator, get_environment  # noqa: E402

get_environment().credits_stream = None


def cond_task() -> SASTask:
    b = SASTask.builder("cond")
    b.add_variable("parent_B", ["B_init", "table", "Q"])
    b.add_variable("robot_Q", ["free", "full"])
    b.add_variable("lamp", ["off", "on"])
    b.set_init({"parent_B": "B_init", "robot_Q": "free", "lamp": "off"})
    b.set_goal({"parent_B": "table", "lamp": "on"})
    b.add_operator("pick", pre={"parent_B": "B_init", "robot_Q": "free"},
                   eff={"parent_B": "Q", "robot_Q": "full"})
    b.add_operator("place", pre={"parent_B": "Q"}, eff={"parent_B": "table", "robot_Q": "free"},
                   cost=2)
    # toggles the lamp only while the robot is full
    b.add_operator("switch", cond_eff=[({"robot_Q": "full"}, {"lamp": "on"})])
    return b.build()


def test_sas_text_layout_and_determinism():
    t = cond_task()
    text = to_sas(t)
    assert text == to_sas(cond_task())  # byte-identical for an equal task
    lines = text.splitlines()
    assert lines[:7] == ["begin_version", "3", "end_version", "begin_metric", "1", "end_metric", "3"]
    assert lines[7:14] == ["begin_variable", "parent_B", "-1", "3", "Atom parent_B(B_init)",
                           "Atom parent_B(table)", "Atom parent_B(Q)"]
    i = lines.index("begin_state")
    assert lines[i - 1] == "0"  # no mutex groups
    assert lines[i:i + 5] == ["begin_state", "0", "0", "0", "end_state"]
    assert lines[i + 5:i + 9] == ["begin_goal", "2", "0 1", "2 1"]
    j = lines.index("switch")
    # no prevail, one effect with one condition (robot_Q = full), lamp -1 -> on, cost 1
    assert lines[j + 1:j + 6] == ["0", "1", "1 1 1 2 -1 1", "1", "end_operator"]
    j = lines.index("place")
    assert lines[j + 1:j + 6] == ["0", "2", "0 0 2 1", "0 1 -1 0", "2"]
    assert lines[-1] == "0" and text.endswith("\n")


def test_prevail_vs_prepost():
    b = SASTask.builder()
    b.add_variable("x", ["a", "b"])
    b.add_variable("y", ["a", "b"])
    b.set_init({"x": "a", "y": "a"})
    b.add_operator("o", pre={"x": "a", "y": "a"}, eff={"y": "b"})
    lines = to_sas(b.build()).splitlines()
    j = lines.index("o")
    assert lines[j + 1:j + 5] == ["1", "0 0", "1", "0 1 0 1"]


def _up_parse(tmp_path, task):
    exp = to_pddl(task)
    (tmp_path / "d.pddl").write_text(exp.domain)
    (tmp_path / "p.pddl").write_text(exp.problem)
    problem = PDDLReader().parse_problem(str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"))
    return exp, problem


def _up_validate(problem, task, plan):
    actions = [problem.action(pddl_action_name(task, [o.name for o in task.operators].index(n)))
               for n in plan]
    with PlanValidator(problem_kind=problem.kind, plan_kind=SequentialPlan(()).kind) as v:
        return v.validate(problem, SequentialPlan([ActionInstance(a) for a in actions]))


def test_pddl_export_parses_with_unified_planning(tmp_path):
    t = cond_task()
    exp, problem = _up_parse(tmp_path, t)
    assert ":conditional-effects" in exp.domain and ":action-costs" in exp.domain
    assert len(problem.actions) == 3
    # one boolean fluent per SAS+ fact; UP turns total-cost into an action-costs metric
    assert len(problem.fluents) == sum(len(v.values) for v in t.variables)
    (metric,) = problem.quality_metrics
    assert {a.name: int(str(metric.get_action_cost(a))) for a in problem.actions} == {
        "o0-pick": 1, "o1-place": 2, "o2-switch": 1}
    assert exp.operator_name("(o2-SWITCH)") == "switch"
    assert exp.operator_name("o0-pick ") == "pick"
    assert exp.operator_name("(o9-nothing)") is None
    assert fact_predicate(t, 0, 1) == "v0_1-parent_b-table"
    assert to_pddl(t).domain == exp.domain and to_pddl(t).problem == exp.problem


@pytest.mark.parametrize("task_fn", [cond_task, lambda: stacking_task(3, table_regions=2)])
def test_fd_plans_are_valid_for_ours_and_up(tmp_path, task_fn):
    t = task_fn()
    r = run_fast_downward(t)
    assert r.plan is not None
    assert validate_plan(t, r.plan).valid
    _, problem = _up_parse(tmp_path, t)
    res = _up_validate(problem, t, r.plan)
    assert res.status == ValidationResultStatus.VALID


def test_broken_plans_rejected_by_both(tmp_path):
    t = cond_task()
    _, problem = _up_parse(tmp_path, t)
    # switching after placing does not light the lamp: conditional effect must not fire
    broken = ["pick", "place", "switch"]
    assert not validate_plan(t, broken).valid
    assert _up_validate(problem, t, broken).status == ValidationResultStatus.INVALID
    inapplicable = ["place", "pick"]
    assert validate_plan(t, inapplicable).failed_step == 0
    assert _up_validate(problem, t, inapplicable).status == ValidationResultStatus.INVALID
    good = ["pick", "switch", "place"]
    assert validate_plan(t, good).valid
    assert _up_validate(problem, t, good).status == ValidationResultStatus.VALID


def test_unit_cost_pddl_has_no_action_costs(tmp_path):
    t = stacking_task(2)
    exp, problem = _up_parse(tmp_path, t)
    assert ":action-costs" not in exp.domain and ":conditional-effects" not in exp.domain
    assert len(problem.actions) == len(t.operators)
