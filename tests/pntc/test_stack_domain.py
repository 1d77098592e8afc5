"""Holding a stack (``actions.pick.stacks``; thesis ch. 4, Blocks): the discrete model, and a
solved pick of a block that carries another, checked by the independent validator."""

import pytest

from ftamp.errors import ProblemFileError
from ftamp.nlp import solve
from ftamp.pntc.builder import build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp
from ftamp.scene.loader import problem_from_text
from ftamp.solution import solution_from_values
from ftamp.symbolic import validate_plan
from ftamp.validate import validate_solution

# Two Pandas; A and B on the table in front of Q, C starts on B, a pad in front of W
SCENE = """
name: stacks
robots:
  - {name: Q, kind: panda, base: {xyz: [-0.4, -0.3, 0.6], yaw_deg: 90}}
  - {name: W, kind: panda, base: {xyz: [0.4, -0.3, 0.6], yaw_deg: 90}}
surfaces:
  - {name: table, size: [2.3, 1.24, 0.1], pose: {xyz: [0.0, 0.0, 0.55]}}
  - {name: pad, size: [0.1, 0.1, 0.02], pose: {xyz: [0.0, 0.1, 0.61]}}
objects:
  - {name: A, kind: block, size: [0.05, 0.05, 0.05], init_parent: table, init_pose: {at: [-0.3, 0.15]}}
  - {name: B, kind: block, size: [0.05, 0.05, 0.05], init_parent: table, init_pose: {at: [-0.55, 0.1]}}
  - {name: C, kind: block, size: [0.05, 0.05, 0.05], init_parent: B, init_pose: {at: [0.0, 0.0]}}
goal:
  parents: {A: pad, B: A}
actions:
  pick: {PICK}
  place: {}
  handover: {}
"""
# B on A, then A with B on it onto the pad: only when stacks may be picked
STACK_PLAN = ["pick C Q C_init", "place C Q table", "pick B Q B_init", "place B Q A",
              "pick_stack A Q A_init", "place_stack A Q pad"]


def _applies(task, plan) -> bool:
    """Every step applicable (the goal need not hold)."""
    check = validate_plan(task, plan)
    return check.valid or check.failed_step == len(plan)


def _domain(pick="{stacks: true}"):
    return domain_from_problem(problem_from_text(SCENE.replace("{PICK}", pick)))


@pytest.fixture(scope="module")
def dom():
    return _domain()


def test_a_stack_is_picked_only_with_stacks(dom):
    assert validate_plan(dom.task, STACK_PLAN).valid
    states = dom.state_sequence(STACK_PLAN)
    assert states[5]["parent_A"] == "Q" and states[5]["parent_B"] == "A"   # B rides on A
    assert states[5]["clear_A"] == "stack" and states[6]["clear_A"] == "no"
    plain = _domain("{}")
    check = validate_plan(plain.task, STACK_PLAN)
    assert not check.valid and check.failed_step == 4      # top only: no pick_stack
    assert not any(o.name.startswith(("pick_stack", "place_stack")) for o in plain.task.operators)
    # a plain pick wants a clear block, a plain place a block held without a stack
    assert not _applies(dom.task, STACK_PLAN[:4] + ["pick A Q A_init"])
    assert not _applies(dom.task, STACK_PLAN[:5] + ["place A Q pad"])
    assert not any(e.conditions for o in dom.task.operators for e in o.effects)


def test_nothing_is_taken_off_or_put_on_a_held_stack(dom):
    held = STACK_PLAN[:5]                         # Q holds A with B on it
    assert not _applies(dom.task, held + ["pick B W A"])
    assert not _applies(dom.task, held + ["pick C W table", "place C W A"])
    # the top of a carried stack is not held itself: it may take a block (the chains carry it)
    assert _applies(dom.task, held + ["pick C W table", "place C W B"])
    assert _applies(dom.task, held + ["handover A Q W", "place_stack A W pad"])


def test_a_block_that_starts_under_another_waits_until_that_one_moved(dom):
    """C starts on B at its initial world pose (parent C_init), not in B's frame: B may not be
    picked before C was, or C would float."""
    assert not _applies(dom.task, ["pick B Q B_init"])
    assert not _applies(dom.task, ["pick_stack B Q B_init"])
    assert _applies(dom.task, ["pick C Q C_init", "place C Q table", "pick B Q B_init"])
    assert _applies(dom.task, ["pick C Q C_init", "place C Q A", "pick B Q B_init"])


def test_top_only_and_stacks_exclude_each_other():
    with pytest.raises(ProblemFileError, match="stacks"):
        _domain("{top_only: true, stacks: true}")
    with pytest.raises(ProblemFileError, match="stacks") as e:
        _domain("{stacks: 3}")
    assert "true or false" in str(e.value)
    with pytest.raises(ProblemFileError, match="stacks"):
        problem_from_text(SCENE.replace("pick: {PICK}", "pick: {}").replace(
            "place: {}", "place: {stacks: true}"))         # a pick option only


def test_a_held_stack_moves_with_its_base_and_validates(dom):
    g = build_graph(dom, STACK_PLAN)
    r = solve(keyframes_nlp(g), seed=0, restarts=4)
    assert r.feasible, r
    sol = solution_from_values(g, r.values, problem="stacks", solver="test", seed=0,
                               plan=STACK_PLAN)
    rep = validate_solution(dom, sol)
    assert rep.ok, rep
    # B kept its pose on A while Q carried A to the pad
    import numpy as np
    TA4, TB4 = sol.object_pose(4, "A"), sol.object_pose(4, "B")
    TA6, TB6 = sol.object_pose(6, "A"), sol.object_pose(6, "B")
    np.testing.assert_allclose(np.linalg.inv(TA4) @ TB4, np.linalg.inv(TA6) @ TB6, atol=1e-4)
    assert np.linalg.norm(TA6[:2, 3] - TA4[:2, 3]) > 0.1


def test_the_carried_stack_moves_along_the_trajectories(dom):
    """Trajectories with B riding on A (PNTC chains in every waypoint's collision rules), checked
    by the validator, whose held objects follow the gripper through their parents."""
    from ftamp.solvers.base import SolverConfig
    from ftamp.solvers.context import RunContext
    from ftamp.solvers.options import PlanningOptions
    from ftamp.solvers.trajectory import finish_with_trajectory

    g = build_graph(dom, STACK_PLAN)
    r = solve(keyframes_nlp(g), seed=0, restarts=4)
    ctx = RunContext(SolverConfig(time_limit=120.0), PlanningOptions(), solver="test",
                     problem="stacks")
    sol = finish_with_trajectory(dom, STACK_PLAN, r.values, ctx)
    assert sol is not None
    rep = validate_solution(dom, sol)
    assert rep.ok, rep
    assert rep.checked["trajectory_collision_configs"] > 0


def test_a_stack_is_never_placed_on_its_own_top(dom):
    """place_stack goes onto surfaces only: X carrying Y placed on Y would be a cycle of
    parents, which the builder refuses by name."""
    from ftamp.errors import InputError

    held = STACK_PLAN[:5]                                   # Q holds A with B on it
    assert not any(o.name.startswith("place_stack") and o.name.split()[-1] in ("A", "B", "C")
                   for o in dom.task.operators)
    assert not _applies(dom.task, held + ["place_stack A Q B"])
    states = dom.state_sequence(STACK_PLAN)
    bad = [dict(s) for s in states]
    bad[-1]["parent_A"] = "B"                               # A on B on A
    with pytest.raises(InputError, match="cycle"):
        build_graph(dom, bad)
