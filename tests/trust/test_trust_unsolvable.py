"""A goal that is unreachable whatever the geometry is a result reported quickly (``no_plan``),
not after running into the time limit: two blocks that must each stand on the other."""

from __future__ import annotations

import json
import time

import pytest

from ftamp.cli import EXIT_NO_PLAN, main
from ftamp.solution import SolveStatus
from ftamp.solvers import SolverConfig, get_solver
from trust_helpers import domain, two_block_text

LIMIT = 30.0     # a quick "no_plan" must come long before this
QUICK = 10.0     # "well under the limit" (generous for a loaded CI machine)


@pytest.fixture(scope="module")
def cycle_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("unsolvable") / "cycle.yaml"
    p.write_text(two_block_text("  parents: {A: B, B: A}\n  robots: {Q: free}", name="cycle"))
    return p


@pytest.fixture(scope="module")
def cycle_domain(cycle_file):
    return domain(cycle_file)


@pytest.mark.parametrize("solver", ["single_plan", "fnpp_t", "fnpp_trng", "one_way"])
def test_unreachable_goal_is_no_plan_quickly(cycle_domain, solver):
    t0 = time.perf_counter()
    sol = get_solver(solver).solve(cycle_domain, SolverConfig(time_limit=LIMIT, trajectory=False),
                                   problem_name="cycle")
    wall = time.perf_counter() - t0
    assert sol.status == SolveStatus.NO_PLAN, (sol.status, sol.message)
    assert wall < QUICK and sol.time_s < QUICK
    assert not sol.plan and not sol.keyframes
    assert sol.stats["planner_calls"] >= 1 and sol.stats["nlp_calls"] == 0  # no geometry needed
    assert sol.message


def test_mbts_unreachable_goal_is_no_plan_quickly(cycle_domain):
    """MBTS asks the task planner once before growing its tree: an unreachable goal is proved
    so (no_plan, no NLP, no tree), not a timeout."""
    t0 = time.perf_counter()
    sol = get_solver("mbts").solve(cycle_domain, SolverConfig(time_limit=3.0, trajectory=False),
                                   problem_name="cycle")
    assert sol.status == SolveStatus.NO_PLAN, (sol.status, sol.message)
    assert time.perf_counter() - t0 < 3.0 and "unreachable" in sol.message
    assert not sol.plan and sol.stats["plans_tried"] == 0 and sol.stats["nlp_calls"] == 0


def test_mbts_small_depth_bound_exhausts_tree_as_no_plan(cycle_domain):
    """With a depth bound small enough to exhaust, MBTS does say no_plan (and names the bound)."""
    sol = get_solver("mbts").solve(cycle_domain, SolverConfig(time_limit=LIMIT, trajectory=False,
                                                              options={"max_depth": 3}),
                                   problem_name="cycle")
    assert sol.status == SolveStatus.NO_PLAN and ("3" in sol.message or "unreachable" in sol.message)
    assert sol.time_s < QUICK


def test_cli_unreachable_goal_exit_1_and_json(cycle_file, capsys):
    code = main(["solve", str(cycle_file), "--json", "--no-trajectory", "--quiet",
                 "--time-limit", str(LIMIT)])
    out, err = capsys.readouterr()
    assert code == EXIT_NO_PLAN, err
    obj = json.loads(out)
    assert obj["status"] == "no_plan" and obj["exit_code"] == EXIT_NO_PLAN
    assert obj["plan"] == [] and obj["validated"] is None and obj["time_s"] < QUICK
    assert obj["problem"] == "cycle" and obj["problem_file"] == str(cycle_file)


def test_cli_time_limit_is_exit_1_with_status_timeout(capsys):
    code = main(["solve", "lab_5", "--json", "--no-trajectory", "--quiet", "--time-limit", "1"])
    out, err = capsys.readouterr()
    assert code == EXIT_NO_PLAN, err
    obj = json.loads(out)
    assert obj["status"] == "timeout" and obj["exit_code"] == EXIT_NO_PLAN
