"""Same problem, same solver configuration, same seed → the same result: plan, conflicts
(partial-state sequences) and keyframe values, in this process and in a fresh interpreter
(another PYTHONHASHSEED, through the command line)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from ftamp import api
from ftamp.validate import validate_solution
from trust_helpers import domain, run

COUNTERS = ("planner_calls", "nlp_calls", "nlp_feasible", "nlp_infeasible", "conflicts",
            "plans_tried", "db_queries", "db_hits_feasible", "db_hits_infeasible", "nlp_by_size")


def _flat_keyframes(sol) -> np.ndarray:
    vals = []
    for kf in sol.keyframes:
        for group in ("robots", "objects"):
            for name in sorted(kf[group]):
                vals.extend(kf[group][name])
    return np.asarray(vals, dtype=float)


def assert_same_result(a, b):
    assert a.status == b.status
    assert a.plan == b.plan
    assert a.states == b.states
    assert a.conflicts == b.conflicts                     # partial states, kind, offset, plan
    assert [sorted(k["robots"]) for k in a.keyframes] == [sorted(k["robots"]) for k in b.keyframes]
    assert [sorted(k["objects"]) for k in a.keyframes] == [sorted(k["objects"]) for k in b.keyframes]
    xa, xb = _flat_keyframes(a), _flat_keyframes(b)
    assert xa.shape == xb.shape and xa.size > 0
    np.testing.assert_allclose(xa, xb, rtol=0, atol=1e-9)
    for c in COUNTERS:
        assert a.stats.get(c) == b.stats.get(c), c


@pytest.fixture(scope="module")
def lab1_seed3():
    sol, _ = run("fnpp_trng", "lab_1", cached=False, seed=3, time_limit=100.0)
    assert sol.solved, sol.message
    return sol


def test_fnpp_trng_lab1_same_seed_same_result_in_process(lab1_seed3):
    again, _ = run("fnpp_trng", "lab_1", cached=False, seed=3, time_limit=100.0)
    assert_same_result(lab1_seed3, again)
    assert lab1_seed3.conflicts, "lab_1 needs a handover: fnpp learns at least one conflict"
    assert all(c["partial_states"] for c in lab1_seed3.conflicts)


def test_fnpp_trng_lab1_same_seed_same_result_in_fresh_cli_process(lab1_seed3, tmp_path):
    out = tmp_path / "run"
    env = dict(os.environ, PYTHONHASHSEED="271828")  # other set/dict orders than this process
    p = subprocess.run([sys.executable, "-m", "ftamp.cli", "solve", "lab_1", "--json",
                        "--no-trajectory", "--seed", "3", "--quiet", "--out", str(out)],
                       capture_output=True, text=True, timeout=300, env=env)
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)
    assert obj["status"] == "solved" and obj["seed"] == 3 and obj["solver"] == "fnpp_trng"
    assert obj["plan"] == lab1_seed3.plan
    assert obj["nlp_count"] == lab1_seed3.stats["nlp_calls"]
    other = api.load_solution(out / "solution.json")
    assert other.seed == 3 and not other.trajectories
    assert_same_result(lab1_seed3, other)


def test_fnpp_trng_lab1_other_seed_still_validates(lab1_seed3):
    sol, _ = run("fnpp_trng", "lab_1", seed=0)
    assert sol.solved, sol.message
    assert sol.seed == 0
    rep = validate_solution(domain("lab_1"), sol)
    assert rep.ok, [str(v) for v in rep.violations]


@pytest.fixture(scope="module")
def mbts_stack():
    # restarts=1 keeps this affordable; determinism is about the same config giving the same run
    sol, _ = run("mbts", "two_robot_stack", seed=0, restarts=1)
    assert sol.solved, sol.message
    return sol


def test_mbts_two_robot_stack_same_seed_same_result(mbts_stack):
    again, _ = run("mbts", "two_robot_stack", cached=False, seed=0, restarts=1)
    assert_same_result(mbts_stack, again)


def test_mbts_other_seed_still_validates():
    for problem in ("pick_place",):
        sol, _ = run("mbts", problem, seed=7)
        assert sol.solved, sol.message
        rep = validate_solution(domain(problem), sol)
        assert rep.ok, [str(v) for v in rep.violations]
