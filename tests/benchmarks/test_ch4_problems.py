"""The chapter-4 benchmark problem files (Diverse Planning for LGP): Blocks-0..5 and Hanoi-0..2.

Each file loads, and its discrete plan length N0 (optimal, Fast Downward A*) is the value
documented in the file's header. Push-1..11 need sticks, balls and the push action, which the
discrete domain does not support yet, so they have no files.
"""

from __future__ import annotations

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


@pytest.mark.parametrize("name", [f"blocks_{k}" for k in range(6)])
def test_blocks_sizes(name):
    p = load_problem(PROBLEM_DIR / f"{name}.yaml")
    assert 6 <= len(p.objects) <= 12                      # "up to 12 movable objects"
    assert sorted(r.name for r in p.robots) == ["Q", "W"]
    assert sorted(a.name for a in p.actions) == ["pick", "place"]


def test_blocks_grow():
    sizes = [len(load_problem(PROBLEM_DIR / f"blocks_{k}.yaml").objects) for k in range(6)]
    assert sizes == sorted(sizes) and sizes[-1] == 12


@pytest.mark.parametrize("name", ["hanoi_0", "hanoi_1", "hanoi_2"])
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
    with pytest.raises(InputError):
        d.state_sequence(["pick C Q C_init", "place C Q table_b", "pick B Q B_init",
                          "place B Q table_b"])


def test_hanoi_held_cube_is_no_peg():
    """Nothing is placed on a cube another arm is holding."""
    d = domain_from_problem(load_problem(PROBLEM_DIR / "hanoi_0.yaml"))
    with pytest.raises(InputError):
        d.state_sequence(["pick B Q B_init", "pick A W A_init", "place B Q A"])
