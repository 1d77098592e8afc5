"""The chapter-5 benchmark problem files and the scalability generators: they load, and the
discrete plan length N0 (optimal, Fast Downward astar(hmax)) is the documented one."""

from __future__ import annotations

import re

import pytest

from ftamp.benchmarks import PROBLEM_DIR, builtin_problems
from ftamp.benchmarks.generators import (
    CLUTTER_SIZES, PACKED_SIZES, TOWER_SIZES, cluttered_table_problem, scalability_names, scalability_problem,
    tower_problem, write_family,
)
from ftamp.errors import InputError
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem
from ftamp.symbolic import run_fast_downward
from ftamp.symbolic.downward import FastDownwardConfig, PlannerStatus

#: N0 per file: thesis Table (Lab 2, 2, 4, 4, 12; Field 2, 2, 4, 6, 6); the real-world-like
#: problems: see each file's header (hanoi_tower: capacity-1 pegs are encoded as clear_S)
N0 = {"lab_1": 2, "lab_2": 2, "lab_3": 4, "lab_4": 4, "lab_5": 12,
      "field_1": 2, "field_2": 2, "field_3": 4, "field_4": 6, "field_5": 6,
      "tower_6": 12, "remove2_stack4": 8, "hanoi_tower": 12, "remove_transfer": 8}
OPTIMAL = FastDownwardConfig(search="astar-hmax")


def _n0(problem, config=OPTIMAL) -> int:
    r = run_fast_downward(domain_from_problem(problem).task, config)
    assert r.status is PlannerStatus.SOLVED
    return len(r.plan)


def test_all_files_are_builtin():
    assert set(N0) <= set(builtin_problems())


@pytest.mark.parametrize("name", sorted(N0))
def test_problem_loads_and_n0_matches(name):
    p = load_problem(PROBLEM_DIR / f"{name}.yaml")
    assert p.name == name
    assert p.description
    assert _n0(p) == N0[name]


@pytest.mark.parametrize("name", ["lab_2", "lab_3", "lab_4", "lab_5"])
def test_lab_problems_keep_six_blocks(name):
    assert len(load_problem(PROBLEM_DIR / f"{name}.yaml").objects) == 6


@pytest.mark.parametrize("name", [f"field_{k}" for k in range(1, 6)])
def test_field_problems_have_a_fixed_and_a_mobile_panda(name):
    p = load_problem(PROBLEM_DIR / f"{name}.yaml")
    assert sorted(r.kind for r in p.robots) == ["mobile_panda", "panda"]
    assert "move" in [a.name for a in p.actions]


@pytest.mark.parametrize("n", [4, 10, 32])
def test_tower_family_size_and_n0(n):
    p = tower_problem(n)
    assert len(p.objects) == n
    assert len(p.goal.parents_dict()) == n // 2
    # every goal block must be picked and placed: n is a lower bound, so lama reaching it is optimal
    assert _n0(p, FastDownwardConfig(search="lama-first")) == n


@pytest.mark.parametrize("k", [0, 1, 6])
def test_cluttered_family_size_and_n0(k):
    p = cluttered_table_problem(k)
    assert len(p.objects) == 6 + k
    assert sum(o.init_parent.startswith("spot") for o in p.objects) == k
    assert _n0(p, FastDownwardConfig(search="lama-first")) == 12


@pytest.mark.parametrize("bad, reason", [(0, "n_blocks must be an even integer >= 2"),
                                         (3, "n_blocks must be an even integer >= 2"),
                                         (34, "at most 16 blocks fit in the arms' reach"),
                                         (-2, "n_blocks must be an even integer >= 2"),
                                         (2.0, "n_blocks must be an even integer >= 2"),
                                         (True, "n_blocks must be an even integer >= 2")])
def test_tower_rejects_bad_sizes(bad, reason):
    with pytest.raises(InputError, match=re.escape(f"field 'n_blocks', value {bad!r}: {reason}")):
        tower_problem(bad)


@pytest.mark.parametrize("bad", [-1, 7, 1.0])
def test_cluttered_rejects_bad_sizes(bad):
    msg = f"field 'n_obstacles', value {bad!r}: n_obstacles must be an integer in 0..6"
    with pytest.raises(InputError, match=re.escape(msg)):
        cluttered_table_problem(bad)


def test_family_names_and_files(tmp_path):
    names = scalability_names()
    assert names == ([f"tower_{n}" for n in TOWER_SIZES] + [f"cluttered_{n}" for n in CLUTTER_SIZES]
                     + [f"packed_{n}" for n in PACKED_SIZES])
    paths = write_family(tmp_path)
    assert [p.stem for p in paths] == names
    for p in paths:
        back = load_problem(p)
        assert back == scalability_problem(p.stem)
    with pytest.raises(InputError, match=r"value 'tower_x': unknown scalability problem \(known: tower_4,"):
        scalability_problem("tower_x")


def test_family_members_are_named_problems_everywhere(tmp_path):
    """tower_N / cluttered_N resolve by name in the API, the benchmark harness and the CLI's
    list; an unknown name lists them."""
    from ftamp import api
    from ftamp.benchmarks import named_problem, problem_names
    from ftamp.benchmarks.harness import run_one
    from ftamp.errors import UnknownNameError

    names = problem_names()
    assert set(scalability_names()) <= set(names) and set(builtin_problems()) <= set(names)
    assert api.load("tower_8").name == "tower_8" == named_problem("tower_8").name
    assert len(api.load("cluttered_2").objects) == len(cluttered_table_problem(2).objects)
    with pytest.raises(UnknownNameError, match="cluttered_6"):
        api.load("tower_5")
    rec = run_one("tower_4", "fnpp_trng", 0, 60.0, trajectory=False)
    assert rec["problem"] == "tower_4" and rec["solved"] and rec["validated"]
    assert rec["plan_length"] == 4


def test_hanoi_tower_top_disk_can_be_lifted_off_the_stack():
    """The fingers reach below the grasp's tool point: disks must be tall enough that lifting the
    top one does not push the fingers into the disk below (0.05 m disks: 0 of 10 starts)."""
    from ftamp.nlp.solver import AugmentedLagrangian
    from ftamp.pntc.builder import build_graph
    from ftamp.pntc.relax import keyframes_nlp
    from ftamp.solvers.base import SolverConfig

    dom = domain_from_problem(load_problem(PROBLEM_DIR / "hanoi_tower.yaml"))
    nlp = keyframes_nlp(build_graph(dom, ["pick small W small_init"]))
    assert sum(AugmentedLagrangian(SolverConfig().nlp).solve(nlp, seed=s).feasible
               for s in range(3)) >= 2
