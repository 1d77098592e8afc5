"""The validator checks that every robot starts at its q_init and bounds the joint steps between
waypoints by default (real pick_place solution, corrupted copies)."""

import numpy as np
import pytest

from ftamp.validate import ValidationTolerances, validate_solution


def test_real_solution_starts_at_q_init_and_has_small_steps(pp_domain, pp_solution):
    r = validate_solution(pp_domain, pp_solution)
    assert r.ok, str(r)
    assert r.checked["start_configs"] == 1
    bound = ValidationTolerances().max_joint_step   # checked by default
    assert bound is not None and r.metrics["max_joint_step"] < bound < 1.0


def test_first_keyframe_moved_off_q_init_fails(pp_domain, pp_solution):
    """Keyframe 0 and the first phase moved together (smoothly back to keyframe 1): everything
    else is consistent, only the start is wrong."""
    sol = pp_solution
    delta = np.zeros(7)
    delta[0] = 0.3
    sol.keyframes[0]["robots"]["Q"] = (np.asarray(sol.keyframes[0]["robots"]["Q"]) + delta).tolist()
    W = np.asarray(sol.trajectories[0]["Q"], dtype=float)
    n = len(W)
    W = W + np.outer(1.0 - np.arange(n) / (n - 1), delta)
    sol.trajectories[0]["Q"] = W.tolist()
    r = validate_solution(pp_domain, sol)
    assert not r.ok
    v = [v for v in r.violations if v.kind == "start"]
    assert v, str(r)
    assert v[0].step == 0 and v[0].entities == ("Q", "panda_joint1")
    assert v[0].magnitude == pytest.approx(0.3 - ValidationTolerances().start, abs=1e-6)
    assert "q_init" in v[0].message
    assert not r.of_kind("trajectory_boundary")


def test_two_radian_jump_fails_by_default(pp_domain, pp_solution):
    sol = pp_solution
    bound = ValidationTolerances().max_joint_step
    W = np.asarray(sol.trajectories[0]["Q"], dtype=float)
    i, j = len(W) // 2, 6   # mid-phase, the last wrist joint (limits about ±2.9 rad)
    lo, hi = pp_domain.world.robots["Q"].model.lower[j], pp_domain.world.robots["Q"].model.upper[j]
    W[i, j] += 2.0 if W[i, j] + 2.0 < hi else -2.0
    assert lo < W[i, j] < hi
    sol.trajectories[0]["Q"] = W.tolist()
    r = validate_solution(pp_domain, sol)
    steps = r.of_kind("joint_step")
    assert steps, str(r)
    assert steps[0].entities == ("Q", "panda_joint7")
    assert steps[0].magnitude == pytest.approx(2.0 - bound, abs=0.2)
    assert "panda_joint7" in steps[0].message and "max_joint_step" in steps[0].message
    assert r.metrics["max_joint_step"] > 1.9
    # turned off explicitly, the jump is not a joint_step violation
    off = validate_solution(pp_domain, sol, ValidationTolerances(max_joint_step=None))
    assert not off.of_kind("joint_step")
