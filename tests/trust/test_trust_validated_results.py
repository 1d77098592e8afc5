"""Every solver's solution passes the independent validator (ftamp.validate): keyframes-only
runs of every solver on pick_place and two_robot_stack, and one full run with trajectories."""

from __future__ import annotations

import pytest

from ftamp.solution import SolveStatus
from ftamp.validate import validate_solution
from trust_helpers import domain, run

# restarts=1 keeps two_robot_stack affordable; the mbts run is the one of the determinism tests
# (fnpp_t on two_robot_stack takes ~30 s: left out, fnpp_trng covers the fnpp code path there)
CASES = ([(s, "pick_place") for s in ("single_plan", "fnpp_t", "fnpp_trng", "mbts", "one_way")]
         + [(s, "two_robot_stack") for s in ("single_plan", "fnpp_trng", "mbts", "one_way")])
#: the name a solver writes into its solutions where it differs from the registered one
WRITES: dict[str, str] = {}  # every solver writes its own registered name


@pytest.mark.parametrize("solver,problem", CASES)
def test_solution_passes_independent_validator(solver, problem):
    sol, _ = run(solver, problem, seed=0, restarts=1)
    assert sol.status in (SolveStatus.SOLVED, SolveStatus.NO_PLAN), (sol.status, sol.message)
    if not sol.solved:
        # single_plan only tries the first task plan, which on two_robot_stack is infeasible
        assert (solver, problem) == ("single_plan", "two_robot_stack"), sol.message
        assert not sol.keyframes
        return
    assert sol.solver == WRITES.get(solver, solver) and sol.problem == problem and sol.seed == 0
    assert len(sol.keyframes) == len(sol.plan) + 1 == len(sol.states)
    assert not sol.trajectories
    rep = validate_solution(domain(problem), sol)
    assert rep.ok, [str(v) for v in rep.violations]


def test_full_run_with_trajectories_passes_validator():
    sol, _ = run("fnpp_trng", "pick_place", seed=0, trajectory=True)
    assert sol.solved, sol.message
    assert len(sol.trajectories) == len(sol.plan)
    for phase in sol.trajectories:
        for robot, wps in phase.items():
            assert len(wps) >= 2 and all(len(q) == len(sol.keyframes[0]["robots"][robot])
                                         for q in wps)
    rep = validate_solution(domain("pick_place"), sol)
    assert rep.ok, [str(v) for v in rep.violations]
    # the validator really looked at the motion, not only at the keyframes
    assert rep.checked.get("trajectory_phases", 0) == len(sol.plan)
    assert rep.checked.get("trajectory_collision_configs", 0) > 0
