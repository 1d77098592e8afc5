"""Fast Downward adapter: configs, statuses, limits, plan validation, no orphans."""

import os
import stat

import pytest

from ftamp.errors import PlannerError
from ftamp.symbolic import (FastDownwardConfig, PlannerStatus, SASTask, find_downward_binary,
                            parse_plan_text, run_fast_downward, status_from_exit_code,
                            validate_plan)
from ftamp.symbolic.examples import stacking_task


def _children() -> list[int]:
    me = str(os.getpid())
    kids = []
    for p in os.listdir("/proc"):
        if p.isdigit():
            try:
                with open(f"/proc/{p}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if fields[1] == me and fields[0] != "Z":
                kids.append(int(p))
    return kids


def test_binary_is_found():
    assert find_downward_binary().is_file()


@pytest.mark.parametrize("search", ["lama-first", "gbfs-ff", "lazy-gbfs-ff", "astar-blind",
                                    "wastar-ff", "lazy-wastar-ff", "astar-ff", "astar-ff-h",
                                    "eager_greedy([ff()])"])
def test_configs_find_valid_plans(search):
    t = stacking_task(3, table_regions=2)
    r = run_fast_downward(t, FastDownwardConfig(search=search))
    assert r.status is PlannerStatus.SOLVED, r.stderr_tail
    assert r.exit_code == 0 and r.rejected == ()
    check = validate_plan(t, r.plan)
    assert check.valid and r.cost == check.cost
    if search in ("astar-blind", "astar-ff", "astar-ff-h"):
        assert r.cost == 6  # optimal: pick+place per object (the A* orders on FF find it too)


def test_optimal_search_respects_costs():
    b = SASTask.builder("costs")
    b.add_variable("x", ["a", "b"])
    b.set_init({"x": "a"})
    b.set_goal({"x": "b"})
    b.add_operator("expensive", pre={"x": "a"}, eff={"x": "b"}, cost=5)
    b.add_operator("cheap", pre={"x": "a"}, eff={"x": "b"}, cost=2)
    r = run_fast_downward(b.build(), FastDownwardConfig(search="astar-blind"))
    assert r.plan == ("cheap",) and r.cost == 2


def test_unsolvable():
    b = SASTask.builder("unsolvable")
    b.add_variable("x", ["a", "b", "c"])
    b.set_init({"x": "a"})
    b.set_goal({"x": "c"})
    b.add_operator("go", pre={"x": "a"}, eff={"x": "b"})
    for search in ("lama-first", "astar-blind"):
        r = run_fast_downward(b.build(), FastDownwardConfig(search=search))
        assert r.status is PlannerStatus.UNSOLVABLE and r.plan is None
        assert r.exit_code in (11, 12)


def test_timeout_kills_the_process_group():
    t = stacking_task(9, robots=("Q", "W", "R"))
    r = run_fast_downward(t, FastDownwardConfig(search="astar-blind", time_limit_s=0.3))
    assert r.status is PlannerStatus.TIMEOUT and r.plan is None and r.exit_code is None
    assert _children() == []


def test_memory_limit_gives_out_of_memory():
    t = stacking_task(9, robots=("Q", "W", "R"))
    r = run_fast_downward(t, FastDownwardConfig(search="astar-blind", time_limit_s=30,
                                                memory_limit_mb=20))
    assert r.status is PlannerStatus.OUT_OF_MEMORY and r.exit_code == 22
    assert "memory" in r.stdout_tail.lower() + r.stderr_tail.lower()


def test_bad_search_string_is_a_crash_not_an_exception():
    r = run_fast_downward(stacking_task(2), FastDownwardConfig(search="nonsense(("))
    assert r.status is PlannerStatus.CRASH and r.exit_code == 33 and r.plan is None
    assert r.stderr_tail


def _fake_binary(tmp_path, plan_lines: str, code: int = 0) -> str:
    script = tmp_path / "fake_downward"
    script.write_text("#!/bin/sh\ncat > /dev/null\nwhile [ $# -gt 0 ]; do\n"
                      "  if [ \"$1\" = --internal-plan-file ]; then out=$2; fi; shift\ndone\n"
                      f"printf '{plan_lines}' > \"$out\"\nexit {code}\n")
    script.chmod(script.stat().st_mode | stat.S_IEXEC)
    return str(script)


def test_invalid_plan_from_planner_is_rejected(tmp_path):
    t = stacking_task(2)
    fake = _fake_binary(tmp_path, "(place A Q table_0)\\n; cost = 1 (unit cost)\\n")
    r = run_fast_downward(t, FastDownwardConfig(binary=fake))
    assert r.status is PlannerStatus.CRASH and r.plan is None
    assert r.rejected[0].plan == ("place A Q table_0",)
    assert "not applicable" in r.rejected[0].reason


def test_valid_plan_from_fake_binary_and_missing_plan(tmp_path):
    t = stacking_task(1)
    ok = _fake_binary(tmp_path, "(pick A Q A_init)\\n(place A W table_0)\\n")
    assert run_fast_downward(t, FastDownwardConfig(binary=ok)).status is PlannerStatus.CRASH
    ok = _fake_binary(tmp_path, "(pick A Q A_init)\\n(place A Q table_0)\\n")
    r = run_fast_downward(t, FastDownwardConfig(binary=ok))
    assert r.status is PlannerStatus.SOLVED and r.plan == ("pick A Q A_init", "place A Q table_0")
    with pytest.raises(PlannerError, match="cannot run Fast Downward binary .*missing"):
        run_fast_downward(t, FastDownwardConfig(binary=str(tmp_path / "missing")))


def test_exit_code_mapping_and_plan_parsing():
    assert status_from_exit_code(0) is PlannerStatus.SOLVED
    assert status_from_exit_code(11) is PlannerStatus.UNSOLVABLE
    assert status_from_exit_code(12) is PlannerStatus.UNSOLVABLE
    assert status_from_exit_code(22) is PlannerStatus.OUT_OF_MEMORY
    assert status_from_exit_code(23) is PlannerStatus.TIMEOUT
    for code in (32, 33, 34, -11, 99):
        assert status_from_exit_code(code) is PlannerStatus.CRASH
    assert status_from_exit_code(None, timed_out=True) is PlannerStatus.TIMEOUT
    assert parse_plan_text("(a b)\n( c )\n; cost = 2 (unit cost)\n") == ("a b", "c")
    with pytest.raises(PlannerError, match="unreadable plan line 'garbage'"):
        parse_plan_text("garbage\n")
