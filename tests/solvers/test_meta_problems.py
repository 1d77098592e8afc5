"""The meta-solver's 7 problems (thesis ch. 7, "Benchmark"): each is a small built-in problem
(≤ 2 robots, ≤ 2 objects) that ``meta`` solves in keyframes within 4 actions, validated, and
each is hard in the way the thesis describes — shown on the solution found (precise placement
on the small table, the free corners of the cluttered one) or on a plan that is proven
geometrically infeasible (the handover of a block too small for two hands, the place on an
occupied table)."""

from __future__ import annotations

import numpy as np
import pytest

from ftamp.solution import SolveStatus
from ftamp.solvers import SolverConfig, get_solver

PROBLEMS = ["meta_small", "meta_cluttered", "meta_handover", "meta_transfer",
            "meta_transfer_obs", "meta_stack", "meta_occupied"]
KF = SolverConfig(trajectory=False, time_limit=60.0, seed=0)
HANDOVER = ["pick block1 W block1_init", "handover block1 W Q", "place block1 Q red_table"]


def _problem(name):
    from ftamp.benchmarks import named_problem

    return named_problem(name)


@pytest.fixture(scope="module")
def solved():
    """{problem: (domain, solution of meta, seed 0)} — each problem solved once."""
    from ftamp.pntc.from_problem import domain_from_problem

    out = {}
    for p in PROBLEMS:
        dom = domain_from_problem(_problem(p))
        out[p] = (dom, get_solver("meta").solve(dom, KF, problem_name=p))
    return out


def _centre_on(sol, obj, surface_xy):
    """The object's centre at the last keyframe, relative to a surface's centre (x, y)."""
    p = np.asarray(sol.keyframes[-1]["objects"][obj][:2], dtype=float)
    return p - np.asarray(surface_xy, dtype=float)


def _surface(problem, name):
    return next(s for s in problem.surfaces if s.name == name)


@pytest.mark.parametrize("name", PROBLEMS)
def test_each_problem_is_small_and_meta_solves_it_validated(solved, name):
    from ftamp.validate import validate_solution

    prob = _problem(name)
    assert len(prob.robots) <= 2 and len(prob.objects) <= 2
    assert prob.settings.placement == "centre"
    dom, sol = solved[name]
    assert sol.status == SolveStatus.SOLVED, sol.message
    assert 2 <= len(sol.plan) <= 4 and len(sol.keyframes) == len(sol.plan) + 1
    assert not sol.trajectories
    rep = validate_solution(dom, sol)
    assert rep.ok, rep.violations[:3]
    assert sol.stats["numeric_expansions"] >= 1


def test_small_table_fits_both_blocks_only_placed_precisely(solved):
    """7 x 7 cm pad: both centres over it (±3.5 cm), at least 7 cm apart (two 6 cm wide blocks
    and the 1 cm margin, in any orientation) — so at least one is at the pad's edge."""
    prob = _problem("meta_small")
    pad = _surface(prob, "red_table")
    half = pad.size[0] / 2
    assert pad.size[:2] == (0.07, 0.07)
    _, sol = solved["meta_small"]
    c = [_centre_on(sol, b, pad.pose.xyz[:2]) for b in ("block1", "block2")]
    for ci in c:
        assert np.all(np.abs(ci) <= half + 1e-3), ci
    assert np.linalg.norm(c[0] - c[1]) >= 0.07 - 1e-3
    assert max(float(np.max(np.abs(ci))) for ci in c) >= half - 0.005


def test_cluttered_table_takes_one_block_in_each_free_corner(solved):
    """The obstacles fill the centre and the (+, +) and (−, −) corners of the pad: one block
    ends in the (+, −) corner, the other in the (−, +) corner."""
    prob = _problem("meta_cluttered")
    pad = _surface(prob, "red_table")
    assert len(prob.obstacles) == 3
    _, sol = solved["meta_cluttered"]
    quads = sorted(tuple(np.sign(_centre_on(sol, b, pad.pose.xyz[:2])).astype(int))
                   for b in ("block1", "block2"))
    assert quads == [(-1, 1), (1, -1)], quads


def test_handover_needs_the_long_block_and_precise_grasps(solved, tmp_path):
    """meta_handover is solved by the handover; the same scene with the 0.15 m block of
    meta_transfer is not: two top grasps leave the hands in collision."""
    from ftamp import api
    from ftamp.benchmarks import problem_path

    _, sol = solved["meta_handover"]
    assert sol.plan == HANDOVER
    text = problem_path("meta_handover").read_text()
    short = text.replace("size: [0.06, 0.21, 0.09]", "size: [0.06, 0.15, 0.09]")
    assert short != text
    p = tmp_path / "short_handover.yaml"
    p.write_text(short)
    why = api.explain(p, HANDOVER, time_limit=30.0)
    assert why is not None
    assert "Collision(Q,W@2)" in why.factors
    assert sum(f.startswith("Grasp(block1") for f in why.factors) == 2


@pytest.mark.parametrize("name", ["meta_transfer", "meta_transfer_obs"])
def test_transfer_goes_through_the_auxiliary_table(solved, name):
    """The block is too small to hand over: the 3-action handover plan is proven infeasible (the
    hands collide), and meta's plan passes the block from W to Q over the auxiliary table."""
    from ftamp import api

    _, sol = solved[name]
    assert sol.plan == ["pick block1 W block1_init", "place block1 W aux_table",
                        "pick block1 Q aux_table", "place block1 Q red_table"]
    why = api.explain(name, HANDOVER, time_limit=30.0)
    assert why is not None and "Collision(Q,W@2)" in why.factors
    if name == "meta_transfer":    # nor can one arm do it alone: W does not reach the red table
        assert api.explain(name, ["pick block1 W block1_init", "place block1 W red_table"],
                           time_limit=30.0) is not None


def test_stack_builds_the_tower_on_the_small_table(solved):
    prob = _problem("meta_stack")
    pad = _surface(prob, "red_table")
    _, sol = solved["meta_stack"]
    assert sol.plan[-1] == "place block2 W block1"
    assert "place block1 W red_table" in sol.plan
    c1 = _centre_on(sol, "block1", pad.pose.xyz[:2])
    assert np.all(np.abs(c1) <= pad.size[0] / 2 + 1e-3)
    z = [sol.keyframes[-1]["objects"][b][2] for b in ("block1", "block2")]
    assert z[1] == pytest.approx(z[0] + 0.09, abs=2e-3)


def test_occupied_table_needs_the_obstacle_moved_first(solved):
    """The direct plan is proven infeasible (block1 does not fit beside block2 on the pad);
    meta's plan first moves block2 to the table."""
    from ftamp import api

    direct = ["pick block1 W block1_init", "place block1 W red_table"]
    why = api.explain("meta_occupied", direct, time_limit=30.0)
    assert why is not None
    assert "Collision(block1,block2@2)" in why.factors and "block2" in why.entities
    _, sol = solved["meta_occupied"]
    assert sol.plan[:2] == ["pick block2 W block2_init", "place block2 W table"]
    assert sol.plan[-1] == "place block1 W red_table"
