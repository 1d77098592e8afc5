"""The chapter-4 benchmark problem files (Diverse Planning for LGP): Blocks-0..5 (and their
reach-split variants), Hanoi-0..2.

Each file loads, and its discrete plan length N0 (optimal, Fast Downward A*) is the value
documented in the file's header. The Push problems are tested with the push model
(tests/benchmarks/test_push_work_problems.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from ftamp.benchmarks import PROBLEM_DIR, builtin_problems
from ftamp.errors import InputError
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem
from ftamp.symbolic import FastDownwardConfig, run_fast_downward
from ftamp.symbolic.downward import PlannerStatus

HMAX = FastDownwardConfig(search="astar-hmax")
#: optimal as well, and much stronger than hmax on the 10/12-block instances (hmax needs ~13 s
#: on blocks_2 and finds no plan within 120 s on blocks_3..5)
LMCUT = FastDownwardConfig(search="astar(lmcut())")

#: N0 per file and the optimal search that measures it (see each file's header)
N0 = {
    "blocks_0": (4, HMAX), "blocks_1": (6, HMAX), "blocks_2": (8, LMCUT), "blocks_3": (12, LMCUT),
    "blocks_4": (12, LMCUT), "blocks_5": (20, LMCUT),
    "hanoi_0": (4, HMAX), "hanoi_1": (8, HMAX), "hanoi_2": (12, HMAX),
}
#: the reach-split variants are the same discrete problems (only the geometry differs)
N0.update({f"blocks_split_{k}": N0[f"blocks_{k}"] for k in range(6)})
N0.update({f"hanoi_split_{k}": N0[f"hanoi_{k}"] for k in range(3)})
HANOI = ["hanoi_0", "hanoi_1", "hanoi_2"]
HANOI_SPLIT = [f"hanoi_split_{k}" for k in range(3)]
BLOCKS = [f"blocks_{k}" for k in range(6)]
SPLIT = [f"blocks_split_{k}" for k in range(6)]


def _plan(problem, config):
    r = run_fast_downward(domain_from_problem(problem).task, config)
    assert r.status is PlannerStatus.SOLVED
    return list(r.plan)


def test_all_files_are_builtin():
    assert set(N0) <= set(builtin_problems())


@pytest.mark.parametrize("name", sorted(N0))
def test_problem_loads_and_n0_matches(name):
    p = load_problem(PROBLEM_DIR / f"{name}.yaml")
    assert p.name == name
    assert p.description
    n0, config = N0[name]
    assert len(_plan(p, config)) == n0


@pytest.mark.parametrize("name", ["blocks_0", "blocks_1", "hanoi_0", "hanoi_1", "hanoi_2"])
def test_lmcut_agrees_with_hmax(name):
    p = load_problem(PROBLEM_DIR / f"{name}.yaml")
    assert len(_plan(p, LMCUT)) == N0[name][0]


@pytest.mark.parametrize("name", BLOCKS + SPLIT)
def test_blocks_sizes(name):
    p = load_problem(PROBLEM_DIR / f"{name}.yaml")
    assert 6 <= len(p.objects) <= 12                      # "up to 12 movable objects"
    assert sorted(r.name for r in p.robots) == ["Q", "W"]
    assert sorted(a.name for a in p.actions) == ["pick", "place"]


@pytest.mark.parametrize("names", [BLOCKS, SPLIT])
def test_blocks_grow(names):
    sizes = [len(load_problem(PROBLEM_DIR / f"{n}.yaml").objects) for n in names]
    assert sizes == sorted(sizes) and sizes[-1] == 12


def _base_distances(p):
    """Horizontal distance of every cube's initial footprint and every pad from each robot's base."""
    bases = {r.name: np.asarray(r.base.xyz[:2]) for r in p.robots}
    pts = {o.name: np.asarray(_world_xy(p, o.name)) for o in p.objects}
    pts.update({s.name: np.asarray(s.pose.xyz[:2]) for s in p.surfaces if s.name != "table"})
    return {(n, r): float(np.linalg.norm(x - b)) for n, x in pts.items() for r, b in bases.items()}


def _world_xy(p, name):
    objs = {o.name: o for o in p.objects}
    o, xy = objs[name], np.zeros(2)
    while o is not None:
        xy = xy + np.asarray(o.init_pose.xyz[:2])
        o = objs.get(o.init_parent)
    return xy


@pytest.mark.parametrize("pair", list(zip(BLOCKS, SPLIT)))
def test_blocks_share_the_workspace_and_split_does_not(pair):
    """blocks_k: every cube and pad within 0.85 m of both bases, where both arms pick a cube (the
    measured reach, see the files' header); blocks_split_k: every cube near one arm and >= 1.1 m
    from the other; the same discrete problem."""
    shared, split = (load_problem(PROBLEM_DIR / f"{n}.yaml") for n in pair)
    assert max(_base_distances(shared).values()) <= 0.85
    d = _base_distances(split)
    for o in split.objects:
        assert min(d[(o.name, "Q")], d[(o.name, "W")]) < 0.75 < 1.1 <= max(d[(o.name, "Q")], d[(o.name, "W")])
    assert shared.goal == split.goal
    assert {o.name: o.init_parent for o in shared.objects} == {o.name: o.init_parent for o in split.objects}


@pytest.mark.parametrize("name", HANOI + HANOI_SPLIT)
def test_hanoi_rules(name):
    p = load_problem(PROBLEM_DIR / f"{name}.yaml")
    # equal-size objects, all starting in one tower on table_a
    assert len({tuple(o.size) for o in p.objects}) == 1
    assert sum(o.init_parent == "table_a" for o in p.objects) == 1
    acts = {a.name: a for a in p.actions}
    assert acts["pick"].top_only
    assert dict(acts["place"].capacity) == {"table_a": 1, "table_b": 1, "table_c": 1}
    assert "table" not in acts["place"].targets
    d = domain_from_problem(p)
    # the bare (main) table is no support
    names = {o.name for o in d.task.operators}
    assert not any(n.startswith("place") and n.endswith(" table") for n in names)


def test_hanoi_second_tower_is_rejected():
    """Placing a cube on an occupied table is not applicable (capacity 1 = clear_ variable)."""
    d = domain_from_problem(load_problem(PROBLEM_DIR / "hanoi_1.yaml"))
    states = d.state_sequence(["pick C Q C_init", "place C Q table_b", "pick B Q B_init",
                               "place B Q C"])
    assert states[-1]["parent_B"] == "C"
    with pytest.raises(InputError, match=r"step 3: operator 'place B Q table_b' not applicable, "
                                         r"precondition \{'clear_table_b': 'yes'\}"):
        d.state_sequence(["pick C Q C_init", "place C Q table_b", "pick B Q B_init",
                          "place B Q table_b"])


def test_hanoi_held_cube_is_no_peg():
    """Nothing is placed on a cube another arm is holding."""
    d = domain_from_problem(load_problem(PROBLEM_DIR / "hanoi_0.yaml"))
    with pytest.raises(InputError, match=r"step 2: operator 'place B Q A' not applicable, "
                                         r"precondition \{'clear_A': 'yes'\} fails in \{'clear_A': 'held'\}"):
        d.state_sequence(["pick B Q B_init", "pick A W A_init", "place B Q A"])


def _pick_feasible(problem, cube, robot, seeds=3) -> bool:
    from ftamp.nlp.solver import AugmentedLagrangian
    from ftamp.pntc.builder import build_graph
    from ftamp.pntc.relax import keyframes_nlp
    from ftamp.solvers.base import SolverConfig

    g = build_graph(domain_from_problem(problem), [f"pick {cube} {robot} {cube}_init"])
    nlp = keyframes_nlp(g)
    return any(AugmentedLagrangian(SolverConfig().nlp).solve(nlp, seed=s).feasible
               for s in range(seeds))


def test_far_arm_picks_in_the_shared_workspace_only():
    """The farthest cube of the other arm's side: picked in blocks_3, out of reach in its split
    variant (3 random starts each)."""
    shared = load_problem(PROBLEM_DIR / "blocks_3.yaml")
    split = load_problem(PROBLEM_DIR / "blocks_split_3.yaml")
    d = _base_distances(shared)
    far_l = max((o.name for o in shared.objects if o.name.startswith("L")), key=lambda n: d[(n, "W")])
    far_r = max((o.name for o in shared.objects if o.name.startswith("R")), key=lambda n: d[(n, "Q")])
    assert _pick_feasible(shared, far_l, "W") and _pick_feasible(shared, far_r, "Q")
    assert not _pick_feasible(split, far_l, "W") and not _pick_feasible(split, far_r, "Q")


@pytest.mark.parametrize("pair", list(zip(HANOI, HANOI_SPLIT)))
def test_hanoi_tables_shared_and_split(pair):
    """hanoi_k: the three tables within both arms' reach; hanoi_split_k: table_a near Q only,
    table_c near W only; the same discrete problem."""
    shared, split = (load_problem(PROBLEM_DIR / f"{n}.yaml") for n in pair)
    d = _base_distances(shared)
    assert max(v for (n, _), v in d.items() if n.startswith("table_")) <= 0.85
    d = _base_distances(split)
    assert d[("table_a", "Q")] < 0.75 and d[("table_a", "W")] >= 1.1
    assert d[("table_c", "W")] < 0.75 and d[("table_c", "Q")] >= 1.1
    assert shared.goal == split.goal
    assert {o.name: o.init_parent for o in shared.objects} == {o.name: o.init_parent for o in split.objects}
