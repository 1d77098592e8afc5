"""Sampling-based seeds of the trajectory variables (ftamp.pntc.paths): on the cross-box maze
the straight line from the disc's start to the box crosses walls; the seeded waypoints avoid
them, deterministically, and a phase whose line is free keeps it."""

from __future__ import annotations

import numpy as np
import pytest

from ftamp import api
from ftamp.nlp import ALConfig, AugmentedLagrangian
from ftamp.pntc.builder import BuildOptions, build_graph
from ftamp.pntc.paths import PathConfig, PhaseChecker, rrt_connect, seed_paths
from ftamp.pntc.relax import interpolate_trajectories, keyframes_nlp

PLAN = ["pick obj ego obj_init", "place obj ego goal"]


@pytest.fixture(scope="module")
def maze():
    dom = api._domain(api.load("puzzle_cross_box"))
    states = dom.state_sequence(PLAN)
    kf = AugmentedLagrangian(ALConfig()).solve(keyframes_nlp(build_graph(dom, states)), seed=0)
    assert kf.feasible
    g = build_graph(dom, states, BuildOptions(trajectories=True), reference=kf.values)
    return g, kf.values, interpolate_trajectories(g, kf.values)


def _waypoints(g, values, robot, k):
    vs = sorted((v for v in g.nlp.variables if v.entity == robot and v.time == k
                 and v.meta.get("waypoint") is not None), key=lambda v: v.meta["waypoint"])
    return [np.asarray(values[v.key]) for v in vs]


def test_the_maze_blocks_the_line_and_the_seed_goes_round(maze):
    g, kf, init = maze
    out, rep = seed_paths(g, kf, init, np.random.default_rng(0), PathConfig(budget_s=1.5))
    assert ("ego", 1) in rep.blocked and ("ego", 1) in rep.seeded
    chk = PhaseChecker(g, init, "ego", 1)
    line = _waypoints(g, init, "ego", 1)
    path = _waypoints(g, out, "ego", 1)
    # the ends stay the keyframes; the line's interior hits a wall, the path's does not,
    # except next to the pick, where the disc touches the box it grasps
    assert np.allclose(path[0], kf["ego_0"]) and np.allclose(path[-1], kf["ego_1"])
    assert not all(chk.free(q) for q in line[1:-1])
    mask, depth = chk.contact(path[-1])
    assert mask.any() and depth > 0
    for q in path[1:-1]:
        near = np.linalg.norm(q - path[-1]) <= 1.5 * depth + PathConfig().step
        assert chk.free(q, mask if near else None)
    # the same seed, the same path
    again, _ = seed_paths(g, kf, init, np.random.default_rng(0), PathConfig(budget_s=1.5))
    assert all(np.array_equal(a, b) for a, b in zip(path, _waypoints(g, again, "ego", 1)))


def test_rrt_connect_joins_two_rooms_through_a_door_and_gives_up_on_a_wall():
    def door(q):   # a wall at x = 0 with a door at |y| < 0.1
        return abs(q[0]) > 0.05 or abs(q[1]) < 0.1
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    a, b = np.array([-0.5, 0.8]), np.array([0.5, -0.8])
    path = rrt_connect(a, b, door, lo, hi, np.random.default_rng(1), step=0.1, max_nodes=3000,
                       deadline=float("inf"))
    assert path is not None and np.allclose(path[0], a) and np.allclose(path[-1], b)
    for p, q in zip(path, path[1:]):
        assert np.linalg.norm(q - p) <= 0.1 + 1e-9
        # checked at the planner's resolution, step / 4 (a finer one may clip a corner)
        assert all(door(p + (q - p) * t) for t in np.linspace(0, 1, 5))
    assert rrt_connect(a, b, lambda q: abs(q[0]) > 0.05, lo, hi, np.random.default_rng(1),
                       step=0.1, max_nodes=500, deadline=float("inf")) is None


def test_a_free_line_is_kept_and_a_blocked_arm_motion_is_seeded():
    """pick_place: the approach to the block is a free line (kept as it is); carrying the block
    to the pad, the straight line in joint space sweeps it through the table edge (seeded)."""
    dom = api._domain(api.load("pick_place"))
    plan = ["pick B Q B_init", "place B Q red_table"]
    states = dom.state_sequence(plan)
    kf = AugmentedLagrangian(ALConfig()).solve(keyframes_nlp(build_graph(dom, states)), seed=0)
    g = build_graph(dom, states, BuildOptions(trajectories=True), reference=kf.values)
    init = interpolate_trajectories(g, kf.values)
    out, rep = seed_paths(g, kf.values, init, np.random.default_rng(0))
    assert ("Q", 1) not in rep.blocked
    assert all(np.array_equal(a, b) for a, b in zip(_waypoints(g, init, "Q", 1),
                                                    _waypoints(g, out, "Q", 1)))
    for r, k in rep.seeded:
        chk = PhaseChecker(g, init, r, k)
        path = _waypoints(g, out, r, k)
        ends = [chk.contact(q) for q in (path[0], path[-1])]
        for q in path[1:-1]:
            skip = np.zeros(chk.n_factors, bool)
            for q_end, (mask, depth) in zip((path[0], path[-1]), ends):
                if np.linalg.norm(q - q_end) <= 1.5 * depth + PathConfig().step:
                    skip |= mask
            assert chk.free(q, skip)
