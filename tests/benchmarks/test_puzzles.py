"""The puzzle problems (the rai group's "effort level search" puzzles, ported as built-in
problem files ``puzzle_*.yaml`` with a planar disc robot from ``models/``): each loads, passes
``ftamp check`` (exit 0), has its disc as a one-body URDF robot that collides with the walls,
and the maze puzzle solves in keyframes and validates."""

from __future__ import annotations

import pytest

from ftamp.benchmarks import named_problem, problem_names

PUZZLES = ["puzzle_2blocks", "puzzle_around2", "puzzle_cross_box",
           "puzzle_quim", "puzzle_sofa"]


def test_the_ported_puzzles_are_the_built_in_puzzle_files():
    assert sorted(n for n in problem_names() if n.startswith("puzzle_")) == PUZZLES


@pytest.mark.parametrize("name", PUZZLES)
def test_each_puzzle_loads_and_passes_the_check(name, capsys):
    from ftamp.cli import main
    from ftamp.pntc.from_problem import domain_from_problem

    prob = named_problem(name)
    assert prob.name == name and len(prob.robots) == 1
    assert main(["check", name]) == 0
    assert capsys.readouterr().out.startswith(f"ok: {name}")
    ego = domain_from_problem(prob).world.robots["ego"]
    bodies = ego.model.collision_bodies
    # the disc: one cylinder on the gripper link, exempt against what it holds only
    assert [b.name for b in bodies] == ["ego"] and ego.hand_bodies == ("ego",)
    assert ego.model.self_collision_pairs == ()
    assert ego.model.reach_bound > 1.0        # the prismatic joints' travel is in the bound


def test_the_disc_collides_with_the_walls():
    """A keyframe with the disc inside a wall violates the robot-static factor."""
    import numpy as np

    from ftamp.nlp.assembly import Assembly
    from ftamp.pntc.builder import build_graph
    from ftamp.pntc.from_problem import domain_from_problem
    from ftamp.pntc.relax import keyframes_nlp

    dom = domain_from_problem(named_problem("puzzle_cross_box"))
    kf = keyframes_nlp(build_graph(dom, ["pick obj ego obj_init"]))
    names = [f.name for f in kf.factors]
    assert "Collision(ego,static@1)" in names
    f = next(f for f in kf.factors if f.name == "Collision(ego,static@1)")
    one = kf.subgraph([f])
    asm = Assembly(one)
    q_key = next(k for k in one.keys)
    inside = {q_key: np.array([-0.5, 1.0])}      # the centre of wall2_h
    clear = {q_key: np.array([1.0, -1.0])}       # open floor
    viol = [float(np.max(asm.factor_violations(asm.evaluate(asm.to_vector(v), jac=False).r)))
            for v in (inside, clear)]
    assert viol[0] > 0.1 and viol[1] <= 1e-9


def test_the_maze_puzzle_solves_in_keyframes_and_validates():
    from ftamp.pntc.from_problem import domain_from_problem
    from ftamp.solution import SolveStatus
    from ftamp.solvers import SolverConfig, get_solver
    from ftamp.validate import validate_solution

    dom = domain_from_problem(named_problem("puzzle_cross_box"))
    sol = get_solver("meta_conflicts").solve(dom, SolverConfig(trajectory=False, time_limit=60.0),
                                             problem_name="puzzle_cross_box")
    assert sol.status == SolveStatus.SOLVED, sol.message
    assert sol.plan == ["pick obj ego obj_init", "place obj ego goal"]
    rep = validate_solution(dom, sol)
    assert rep.ok, rep
