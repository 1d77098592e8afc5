"""The run frame's warm start (option ``warm_start``, ftamp.solvers.warm_start), torch-free: an
NLP that matches is solved from the warm start's guesses, one attempt each until one is
feasible (the warm start is told the time left and the caller's start); any other NLP exactly
as without one."""

from __future__ import annotations

import numpy as np
import pytest

from ftamp import api
from ftamp.errors import InputError
from ftamp.nlp import ALConfig, AugmentedLagrangian
from ftamp.nlp.factor import Ref
from ftamp.nlp.graph import FactoredNLP
from ftamp.pntc.builder import build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp
from ftamp.solvers import SolverConfig
from ftamp.solvers.context import RunContext
from ftamp.solvers.options import PlanningOptions

PLAN = ["pick B Q B_init", "place B Q red_table"]


class Guesses:
    """A bound warm start that matches the NLPs with exactly ``keys`` and proposes ``guess``."""

    def __init__(self, keys, guess):
        self.keys = set(keys)
        self.guess = guess
        self.asked = []
        self.time_limits = []

    def starts(self, nlp, n, seed, time_limit=None, init=None):
        self.asked.append((n, seed))
        self.time_limits.append(time_limit)
        if set(nlp.keys) != self.keys:
            return None
        # as the DGCS warm start does: a given start over the guesses
        return [{**self.guess, **(init or {})} for _ in range(n)]


@pytest.fixture(scope="module")
def keyframes():
    dom = domain_from_problem(api.load("pick_place"))
    nlp = keyframes_nlp(build_graph(dom, PLAN))
    sol = AugmentedLagrangian(ALConfig()).solve(nlp, seed=0)
    assert sol.feasible
    return nlp, sol


def _ctx(restarts=3):
    return RunContext(SolverConfig(restarts=restarts, time_limit=60), PlanningOptions(),
                      solver="test")


def test_a_matching_nlp_starts_from_the_guess(keyframes):
    nlp, sol = keyframes
    ctx = _ctx()
    ctx.warm_start = Guesses(nlp.keys, sol.values)
    res = ctx.solve_nlp(nlp, seed=5)
    assert res.feasible and res.attempts == 1
    assert res.evaluations <= 3      # started at a solution: nothing to do
    for k in nlp.keys:
        assert np.allclose(res.values[k], sol.values[k], atol=1e-6)
    assert ctx.warm_start.asked == [(3, 5)]
    assert 0 < ctx.warm_start.time_limits[0] <= 60     # the time the run has left
    d = ctx.stats_dict()
    assert (d["warm_matched"], d["warm_starts"], d["warm_solved"]) == (1, 1, 1)
    assert d["nlp_calls"] == 1


def test_a_given_start_overrides_the_guesses_on_its_variables(keyframes):
    nlp, sol = keyframes
    ctx = _ctx()
    far = {k: np.asarray(v) + 0.3 for k, v in sol.values.items()}
    ctx.warm_start = Guesses(nlp.keys, far)
    res = ctx.solve_nlp(nlp, init=dict(sol.values), seed=0)
    assert res.feasible and res.evaluations <= 3


def test_every_guess_is_tried_before_an_infeasible_answer(keyframes):
    nlp, sol = keyframes
    k = nlp.keys[0]
    bad = FactoredNLP(nlp.variables, list(nlp.factors) + [
        Ref(k, np.asarray(sol.values[k]) + 1.0, name="a"),
        Ref(k, np.asarray(sol.values[k]) - 1.0, name="b")])
    ctx = _ctx(restarts=3)
    ctx.warm_start = Guesses(bad.keys, sol.values)
    res = ctx.solve_nlp(bad)
    assert not res.feasible and res.attempts == 3
    d = ctx.stats_dict()
    assert (d["warm_matched"], d["warm_starts"], d["warm_solved"]) == (1, 3, 0)


def test_an_nlp_that_does_not_match_is_solved_as_without(keyframes):
    nlp, _ = keyframes
    plain = _ctx().solve_nlp(nlp, seed=2)
    ctx = _ctx()
    ctx.warm_start = Guesses(["other"], {})
    res = ctx.solve_nlp(nlp, seed=2)
    assert res.evaluations == plain.evaluations and res.attempts == plain.attempts
    assert all(np.array_equal(res.values[k], plain.values[k]) for k in nlp.keys)
    assert ctx.stats_dict()["warm_matched"] == 0


def test_every_planning_solver_takes_the_option_and_a_missing_file_is_bad_input(tmp_path):
    missing = tmp_path / "none.npz"
    with pytest.raises(InputError) as exc:
        api.solve("pick_place", plan=PLAN, trajectory=False,
                  options={"warm_start": str(missing)})
    assert str(missing) in str(exc.value)
    from ftamp.solvers import SOLVERS, get_solver
    for name in SOLVERS:
        slv = get_solver(name)
        if "warm_start" in slv.default_options.names():
            continue
        assert name.startswith("rai"), name     # the peer runs its own NLPs
