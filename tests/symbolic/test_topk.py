"""Top-k planners (SymK, forbiditerative): plans mapped back, validated, rejected when invalid."""

import stat

import pytest

from ftamp.errors import InputError
from ftamp.symbolic import (PlannerStatus, SASTask, find_symk_binary, topk_forbiditerative,
                            topk_symk, validate_plan)
from ftamp.symbolic.examples import stacking_task


def cond_task() -> SASTask:
    b = SASTask.builder("cond")
    b.add_variable("parent_B", ["B_init", "table", "Q", "W"])
    b.add_variable("robot_Q", ["free", "full"])
    b.add_variable("robot_W", ["free", "full"])
    b.add_variable("lamp", ["off", "on"])
    b.set_init({"parent_B": "B_init", "robot_Q": "free", "robot_W": "free", "lamp": "off"})
    b.set_goal({"parent_B": "table", "lamp": "on"})
    for r in "QW":
        b.add_operator(f"pick B {r}", pre={"parent_B": "B_init", f"robot_{r}": "free"},
                       eff={"parent_B": r, f"robot_{r}": "full"})
        b.add_operator(f"place B {r}", pre={"parent_B": r},
                       eff={"parent_B": "table", f"robot_{r}": "free"})
    b.add_operator("switch", cond_eff=[({"robot_Q": "full"}, {"lamp": "on"}),
                                       ({"robot_W": "full"}, {"lamp": "on"})])
    return b.build()


def _check(task, res, k):
    assert res.status is PlannerStatus.SOLVED, (res.message, res.stderr_tail)
    assert 1 <= len(res.plans) <= k and len(res.plans) == len(res.costs)
    assert len(set(res.plans)) == len(res.plans)
    for plan, cost in zip(res.plans, res.costs):
        check = validate_plan(task, plan)
        assert check.valid and check.cost == cost


def test_symk_topk_conditional_effects():
    assert find_symk_binary().is_file()
    t = cond_task()
    res = topk_symk(t, 4, time_limit_s=30)
    _check(t, res, 4)
    assert len(res.plans) == 4 and res.rejected == ()
    assert list(res.costs) == sorted(res.costs)
    assert set(res.plans[:2]) == {("pick B Q", "switch", "place B Q"),
                                  ("pick B W", "switch", "place B W")}


def test_symk_fewer_plans_than_k_when_loopless_and_bounded():
    b = SASTask.builder("two")
    b.add_variable("x", ["a", "b"])
    b.set_init({"x": "a"})
    b.set_goal({"x": "b"})
    b.add_operator("one", pre={"x": "a"}, eff={"x": "b"})
    b.add_operator("two", pre={"x": "a"}, eff={"x": "b"})
    res = topk_symk(b.build(), 10, loopless=True, time_limit_s=30)
    assert res.status is PlannerStatus.SOLVED, (res.message, res.stderr_tail)
    assert len(res.plans) == 2 and set(res.plans) == {("one",), ("two",)}


def test_symk_unsolvable():
    b = SASTask.builder("none")
    b.add_variable("x", ["a", "b"])
    b.set_init({"x": "a"})
    b.set_goal({"x": "b"})
    b.add_operator("stay", pre={"x": "a"}, eff={"x": "a"})
    res = topk_symk(b.build(), 3, time_limit_s=30)
    assert res.status is PlannerStatus.UNSOLVABLE, (res.message, res.stderr_tail)
    assert res.plans == () and res.rejected == ()


def test_symk_invalid_plans_are_rejected(tmp_path):
    t = cond_task()
    fake = tmp_path / "fake_symk"
    fake.write_text("#!/bin/sh\ncat > /dev/null\nwhile [ $# -gt 0 ]; do\n"
                    "  if [ \"$1\" = --internal-plan-file ]; then out=$2; fi; shift\ndone\n"
                    "printf '(pick B Q)\\n(switch)\\n(place B Q)\\n' > \"$out.1\"\n"
                    "printf '(pick B Q)\\n(place B Q)\\n(switch)\\n' > \"$out.2\"\n"
                    "printf '(teleport)\\n' > \"$out.3\"\nexit 0\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    res = topk_symk(t, 3, binary=str(fake))
    assert res.status is PlannerStatus.SOLVED, (res.message, res.stderr_tail)
    assert res.plans == (("pick B Q", "switch", "place B Q"),)
    assert [r.plan for r in res.rejected] == [("pick B Q", "place B Q", "switch"), ("teleport",)]
    assert "goal" in res.rejected[0].reason and "unknown" in res.rejected[1].reason


def test_symk_timeout():
    t = stacking_task(9, robots=("Q", "W", "R"))
    res = topk_symk(t, 1000, time_limit_s=0.3)
    assert res.status is PlannerStatus.TIMEOUT, (res.message, res.stderr_tail)
    assert res.plans == ()


def test_forbiditerative_topk():
    t = stacking_task(1)
    res = topk_forbiditerative(t, 3, time_limit_s=30)
    _check(t, res, 3)
    assert len(res.plans) == 3 and res.planner == "forbiditerative-topk"
    assert set(res.plans[:2]) == {("pick A Q A_init", "place A Q table_0"),
                                  ("pick A W A_init", "place A W table_0")}


def test_forbiditerative_topk_conditional_effects_caveat():
    # forbiditerative's top-k search uses stubborn-set pruning, which is unsound with
    # conditional effects: on this solvable task (SymK finds 4 plans above) it reports no plan.
    # The wrapper must say so in its message and never invent plans. A crash (status CRASH)
    # gets the same message but not this status.
    t = cond_task()
    res = topk_forbiditerative(t, 3, time_limit_s=30)
    assert res.status is PlannerStatus.UNSOLVABLE, (res.message, res.stderr_tail)
    assert res.plans == () and res.rejected == ()
    assert "conditional effects" in res.message and "not a proof" in res.message
    # forbiditerative exits 0 even when its translator dies on a broken PDDL file: only its
    # stderr tells that apart from a search that found nothing
    assert "Traceback" not in res.stderr_tail, res.stderr_tail


def test_forbiditerative_diverse_only_valid_plans():
    # the diverse search (no stubborn sets) does find plans of the conditional-effect task;
    # every plan it returns is valid, and the two cheapest are among them
    t = cond_task()
    res = topk_forbiditerative(t, 4, mode="diverse", time_limit_s=30)
    _check(t, res, 4)
    assert len(res.plans) == 4 and res.planner == "forbiditerative-diverse"
    assert {("pick B Q", "switch", "place B Q"), ("pick B W", "switch", "place B W")} <= set(res.plans)
    for rej in res.rejected:
        assert rej.reason


def test_bad_arguments():
    with pytest.raises(InputError, match="value 0: number of plans must be a positive int"):
        topk_symk(cond_task(), 0)
    with pytest.raises(InputError, match="value 'random': unknown forbiditerative mode"):
        topk_forbiditerative(cond_task(), 2, mode="random")
