"""Push_1..11 (thesis ch. 4) and Work_1..5 (thesis ch. 5) problem files: they load, their domain
has the push operators, N0 (optimal, Fast Downward astar(hmax)) is the one in each header
(Work: the thesis' N0 2, 4, 4, 8, 8), and a push plan is discretely valid."""

from __future__ import annotations

import pytest

from ftamp.benchmarks import PROBLEM_DIR
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem
from ftamp.symbolic import FastDownwardConfig, run_fast_downward, validate_plan
from ftamp.symbolic.downward import PlannerStatus

HMAX = FastDownwardConfig(search="astar-hmax")
N0 = {"push_1": 2, "push_2": 2, "push_3": 2, "push_4": 2, "push_5": 4, "push_6": 4, "push_7": 4,
      "push_8": 2, "push_9": 6, "push_10": 2, "push_11": 4,
      "work_1": 2, "work_2": 4, "work_3": 4, "work_4": 8, "work_5": 8}


@pytest.mark.parametrize("name", sorted(N0))
def test_loads_and_n0_matches(name):
    p = load_problem(PROBLEM_DIR / f"{name}.yaml")
    assert p.name == name and p.description
    assert f"N0 = {N0[name]} " in (PROBLEM_DIR / f"{name}.yaml").read_text()
    dom = domain_from_problem(p)
    assert any(o.name.startswith("push_start") for o in dom.task.operators)
    r = run_fast_downward(dom.task, HMAX)
    assert r.status is PlannerStatus.SOLVED
    assert len(r.plan) == N0[name]


@pytest.mark.parametrize("name,plan", [
    ("push_1", ["pick stick Q stick_init", "push_start ball Q stick ball_init", "push_end ball Q stick area_r"]),
    # push the ball into reach (area_m), put the stick down, then pick the ball
    ("push_4", ["pick stick W stick_init", "push_start ball W stick ball_init", "push_end ball W stick area_m",
                "place stick W table", "pick ball Q area_m", "place ball Q A"]),
    ("work_1", ["pick stick Q stick_init", "push_start block1 Q stick block1_init",
                "push_end block1 Q stick pad_q"]),
])
def test_push_plans_are_valid_and_reach_the_goal(name, plan):
    dom = domain_from_problem(load_problem(PROBLEM_DIR / f"{name}.yaml"))
    v = validate_plan(dom.task, plan)
    assert v.valid, v.reason
