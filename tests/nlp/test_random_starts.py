"""Single-start success of the solver's defaults on PNTC keyframe NLPs from random starts.

From uniformly random configurations, undamped first Gauss-Newton steps throw the arm into
folded configurations where a grasp, a Kin and a self-collision fight (local minima of the
violation at 1–6 cm). The default initial Levenberg-Marquardt damping makes the first steps
short; with the old 1e-3 the handover's random starts 11 and 14 (and pick_place's 1)
stall there. Measured, seeds 0..19 (held objects initialised at a valid grasp,
tests/pntc/test_held_init.py): pick_place 19 → 20, handover 18 → 20 of 20.
"""

import numpy as np
import pytest

from ftamp.benchmarks import problem_path
from ftamp.nlp import ALConfig, AugmentedLagrangian, sample_values
from ftamp.pntc.builder import build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp
from ftamp.scene import load_problem


def _keyframes(problem: str, plan: list[str]):
    dom = domain_from_problem(load_problem(problem_path(problem)))
    return keyframes_nlp(build_graph(dom, plan))


@pytest.mark.parametrize("problem, plan, need", [
    ("pick_place", ["pick B Q B_init", "place B Q red_table"], 20),
    ("two_robot_stack", ["pick B Q B_init", "handover B Q W", "place B W A"], 19),
])
def test_random_starts_mostly_reach_feasibility(problem, plan, need):
    nlp = _keyframes(problem, plan)
    solved = []
    for seed in range(20):
        init = sample_values(nlp, np.random.default_rng(seed))
        r = AugmentedLagrangian(ALConfig()).solve(nlp, init=init, seed=seed)
        if r.feasible:
            assert r.max_violation <= ALConfig().tol
        solved.append(r.feasible)
    assert sum(solved) >= need, [s for s, ok in enumerate(solved) if not ok]


def test_small_initial_damping_falls_into_the_folded_arm_minimum():
    """The handover from random start 34 (of 0..39, 34 and 36 do this with the fitted hand):
    the old initial damping stalls at centimetres with a collision, the Kin and the grasp of
    the pick violated; the default converges."""
    nlp = _keyframes("two_robot_stack", ["pick B Q B_init", "handover B Q W", "place B W A"])
    init = sample_values(nlp, np.random.default_rng(34))
    old = AugmentedLagrangian(ALConfig(damping0=1e-3)).solve(nlp, init=init, seed=34)
    new = AugmentedLagrangian(ALConfig()).solve(nlp, init=init, seed=34)
    assert not old.feasible and old.max_violation > 1e-2
    worst = {nlp.factors[i].ftype for i in np.argsort(-old.violations)[:3]}
    assert worst & {"TwoFingerGrasp", "Kin"}, worst
    assert new.feasible
