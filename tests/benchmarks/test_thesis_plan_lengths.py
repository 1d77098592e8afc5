"""The eight chapter-5 problems rebuilt to the thesis' plan lengths (lab_5, work_1..5, field_4,
field_5): a plan one action shorter than the thesis' N, which the earlier layout (kept as
``<name>_reach``) admits, is infeasible now, for the reason the file's header gives, and the thesis-length plan of the header
is feasible. The planner's own plan length on each is checked by the slow test below and by the
chapter-5 benchmark (docs/benchmarks.md §3)."""

from __future__ import annotations

import pytest

from ftamp import api
from ftamp.benchmarks import PROBLEM_DIR
from ftamp.benchmarks.thesis import FNPP_TRNG
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem
from ftamp.symbolic import validate_plan


def _tower(robot_of, blocks, base):
    """pick / (handover) / place steps that stack ``blocks`` on ``base``: robot_of[b] = (picker,
    placer)."""
    out, below = [], base
    for b in blocks:
        picker, placer = robot_of[b]
        out.append(f"pick {b} {picker} {b}_init")
        if picker != placer:
            out.append(f"handover {b} {picker} {placer}")
        out.append(f"place {b} {placer} {below}")
        below = b
    return out


_STICK_TO_R = ["pick stick Q stick_init", "handover stick Q R",
               "push_start block1 R stick block1_init", "push_end block1 R stick pad_q"]
_R_PUSHES = ["pick stick R stick_init", "push_start block1 R stick block1_init",
             "push_end block1 R stick pad_q"]
_R_STACKS = {b: ("R", "R") for b in ("block2", "block3", "block4")}
_LAB5_W = {b: ("W", "Q") for b in ("block1", "block2", "block3", "block5", "block6")}

#: what Work_1..4 do besides moving block1 (the same in both plans)
_WORK_REST = {
    "work_1": [],
    "work_2": ["pick block2 E block2_init", "place block2 E pad_e"],
    "work_3": ["pick block2 Q block2_init", "place block2 Q block1"],
    "work_4": ["pick block2 W block2_init", "place block2 W pad_w", "pick block3 E block3_init",
               "place block3 E pad_e", "push_start block4 R stick block4_init",
               "push_end block4 R stick pad_r"],
}

#: name: (a plan one action shorter than the thesis' N; an entity its refutation must involve;
#: the thesis-length plan of the header). The shorter plan is one the earlier layout
#: (``<name>_reach``) admits, except for work_5, whose earlier goal differs (_REACH_PLAN)
CASES = {
    **{name: (_R_PUSHES + rest, "R", _STICK_TO_R + rest) for name, rest in _WORK_REST.items()},
    # work_5: the stick beside R, the tower on pad_r, its blocks beside R, every hand free at
    # the end; the shorter plan has R push block1 itself (towards R) and put the stick down
    "work_5": (["pick stick R stick_init", "push_start block1 R stick block1_init",
                "push_end block1 R stick pad_r", "place stick R table"]
               + _tower(_R_STACKS, ["block2", "block3", "block4"], "block1"),
               "R",
               ["pick stick R stick_init", "handover stick R Q",
                "push_start block1 Q stick block1_init", "push_end block1 Q stick pad_r"]
               + _tower(_R_STACKS, ["block2", "block3", "block4"], "block1")
               + ["place stick Q table"]),
    "lab_5": (["pick block4 Q block4_init", "place block4 Q goal_left"]   # W stacks the top block
              + _tower({**_LAB5_W, "block6": ("W", "W")},
                       ["block1", "block2", "block3", "block5", "block6"], "block4"),
              "W",
              ["pick block4 Q block4_init", "place block4 Q goal_left"]
              + _tower(_LAB5_W, ["block1", "block2", "block3", "block5", "block6"], "block4")),
    "field_4": (["start_move M", "end_move M", "pick B1 F B1_init", "place B1 F dock"]
                + _tower({"B2": ("M", "F"), "B3": ("M", "M")}, ["B2", "B3"], "B1"),   # M stacks B3
                "M",
                ["start_move M", "end_move M", "pick B1 F B1_init", "place B1 F dock"]
                + _tower({"B2": ("M", "F"), "B3": ("M", "F")}, ["B2", "B3"], "B1")),
    # the earlier layout's own 10-action plan: M puts B1 on the bench for F, then stacks
    "field_5": (["start_move M", "end_move M", "pick B1 M B1_init", "place B1 M bench",
                 "pick B2 M B2_init", "pick B1 F bench", "place B1 F dock", "place B2 M B1",
                 "pick B3 M B3_init", "place B3 M B2"],
                "M",
                ["start_move M", "end_move M"]
                + _tower({b: ("M", "F") for b in ("B1", "B2", "B3")}, ["B1", "B2", "B3"], "dock")),
}


#: work_5_reach has another goal (its tower on pad_r, a hand may hold the stick): the 10-action
#: plan the planner found there
_REACH_PLAN = {"work_5": ["pick stick Q stick_init", "push_start block1 Q stick block1_init",
                          "push_end block1 Q stick pad_r", "pick block2 R block2_init",
                          "place block2 R block1", "pick block3 R block3_init",
                          "place block3 R block2", "handover stick Q R", "pick block4 Q block4_init",
                          "place block4 Q block3"]}


def _reach_plan(name):
    """The plan one action shorter than N that ``<name>_reach`` admits."""
    return _REACH_PLAN.get(name, CASES[name][0])


def _valid(name, plan):
    dom = domain_from_problem(load_problem(PROBLEM_DIR / f"{name}.yaml"))
    v = validate_plan(dom.task, plan)
    assert v.valid, f"{name}: {v.reason}"


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_plan_lengths_of_the_cases_are_the_thesis(name):
    short, _, full = CASES[name]
    n = FNPP_TRNG[name][3]
    assert len(full) == n
    assert len(short) == n - 1
    _valid(name, short)
    _valid(name, full)
    _valid(f"{name}_reach", _reach_plan(name))
    assert load_problem(PROBLEM_DIR / f"{name}_reach.yaml").name == f"{name}_reach"


#: refutations that take 15-40 s (the long plans' extraction): opt-in with the slow tests
_SLOW = {"lab_5", "field_4", "field_5"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in _SLOW else n
                                  for n in sorted(CASES)])
def test_the_shorter_plan_is_infeasible(name):
    short, culprit, _ = CASES[name]
    why = api.explain(PROBLEM_DIR / f"{name}.yaml", short, seed=0, time_limit=60)
    assert why is not None, f"{name}: the shorter plan {short} is feasible"
    assert culprit in why.entities, (name, why.text())


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CASES))
def test_the_shorter_plan_is_feasible_on_the_reach_variant(name):
    sol = api.solve(PROBLEM_DIR / f"{name}_reach.yaml", plan=_reach_plan(name), trajectory=False, time_limit=60)
    assert sol.solved, sol.message


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CASES))
def test_the_thesis_length_plan_is_feasible(name):
    _, _, full = CASES[name]
    path = PROBLEM_DIR / f"{name}.yaml"
    sol = api.solve(path, plan=full, trajectory=False, time_limit=100)
    assert sol.solved, sol.message
    assert api.validate(path, sol).ok


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CASES))
def test_the_planner_finds_the_thesis_length(name):
    sol = api.solve(PROBLEM_DIR / f"{name}.yaml", solver="fnpp_trng", seed=0, trajectory=False,
                    time_limit=300)
    assert sol.solved, sol.message
    assert len(sol.plan) == FNPP_TRNG[name][3]
