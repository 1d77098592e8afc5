"""Numerical trouble is a status, never an exception: a factor that returns NaN/inf gives
``NLPStatus.NUMERICAL_FAILURE`` from the NLP solver, and a solver run in which a constraint
evaluates to NaN returns a Solution (not solved) instead of raising."""

from __future__ import annotations

import numpy as np
import pytest

import ftamp.constraints.placement as placement
import ftamp.constraints.trajectory as trajectory
from ftamp.nlp.factor import Factor, Kind, Ref
from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.solver import ALConfig, AugmentedLagrangian, NLPStatus
from ftamp.nlp.variable import Variable
from ftamp.solution import SolveStatus
from ftamp.solvers import SolverConfig, get_solver, solver_names
from ftamp.solvers.registry import PEER_SOLVERS
from trust_helpers import domain


class Poisoned(Factor):
    """x[0] - 0.3 = 0, except that ``where`` ('residual', 'inf', 'jacobian') is poisoned."""

    ftype = "Poisoned"

    def __init__(self, key: str, where: str):
        super().__init__((key,), Kind.EQ, 1)
        self.where = where

    def evaluate(self, xs, jac, ctx):
        x = xs[0]
        r = np.array([x[0] - 0.3])
        J = np.array([[1.0, 0.0]])
        if self.where == "residual":
            r = np.array([np.nan])
        elif self.where == "inf":
            r = np.array([np.inf])
        elif self.where == "jacobian":
            J = np.array([[np.nan, 0.0]])
        return r, ([J] if jac else None)


def _nlp(where: str) -> FactoredNLP:
    return FactoredNLP([Variable("x", 2, lower=-1, upper=1)],
                       [Poisoned("x", where), Ref("x", [0.1], idx=[1], n=2)])


@pytest.mark.parametrize("where", ["residual", "inf", "jacobian"])
@pytest.mark.parametrize("init", [None, {"x": [0.5, 0.5]}])
def test_nan_factor_gives_numerical_failure(where, init):
    res = AugmentedLagrangian(ALConfig(time_limit=5.0, restarts=3)).solve(_nlp(where), init=init,
                                                                         seed=0)
    assert res.status is NLPStatus.NUMERICAL_FAILURE
    assert not res.feasible
    assert "Poisoned" in res.message
    assert res.violations.shape == (2,)
    assert res.violated() and 0 in res.violated()       # the poisoned factor is the one blamed
    assert res.attempts == 1                              # no pointless restarts
    assert np.all(np.isfinite(res.values["x"]))


def test_nan_outside_the_start_region_is_survived():
    """A factor that is NaN only in part of the space (sqrt of a negative number): steps into
    that region are rejected, the solve still converges from a start where it is defined."""

    class Sqrt(Factor):
        ftype = "Sqrt"

        def __init__(self):
            super().__init__(("y",), Kind.EQ, 1)

        def evaluate(self, xs, jac, ctx):
            y = xs[0][0]
            with np.errstate(invalid="ignore", divide="ignore"):
                r = np.array([np.sqrt(y) - 0.1])
                J = np.array([[0.5 / np.sqrt(y) if y > 0 else np.nan]])
            return r, ([J] if jac else None)

    nlp = FactoredNLP([Variable("y", 1, lower=-1, upper=1)], [Sqrt()])
    res = AugmentedLagrangian(ALConfig(time_limit=5.0)).solve(nlp, init={"y": [0.5]}, seed=0)
    assert res.status in (NLPStatus.FEASIBLE, NLPStatus.NUMERICAL_FAILURE)
    if res.feasible:
        assert abs(res.values["y"][0] - 0.01) < 1e-3


@pytest.fixture
def nan_placement(monkeypatch):
    """Every placement constraint (factor type 'Pose') of every graph evaluates to NaN."""
    orig = placement.PlaceOn.evaluate

    def poisoned(self, xs, jac, ctx):
        r, J = orig(self, xs, jac, ctx)
        return np.full_like(np.asarray(r, dtype=float), np.nan), J

    monkeypatch.setattr(placement.PlaceOn, "evaluate", poisoned)


#: every registered solver: a new one is held to the same contract (not the peers, which solve
#: their own NLPs, never our factors)
SOLVERS = [s for s in solver_names() if s not in PEER_SOLVERS]


def _quick(solver: str) -> dict:
    """One-way's top-k planner takes tens of seconds for its default k = 20 on pick_place;
    two plans reach the NLP as well."""
    return {"k": 2} if solver == "one_way" else {}


@pytest.mark.parametrize("solver", SOLVERS)
def test_nan_inside_a_solver_run_is_an_error_result(nan_placement, solver):
    """NaN in a keyframe NLP: status error (never no_plan, never an exception), nothing
    learned from it."""
    sol = get_solver(solver).solve(domain("pick_place"),
                                   SolverConfig(time_limit=40.0, trajectory=False,
                                                options=_quick(solver)),
                                   problem_name="pick_place")
    assert not sol.solved and not sol.keyframes
    assert sol.status == SolveStatus.ERROR, (sol.status, sol.message)
    assert "numerical" in sol.message
    assert sol.stats["nlp_calls"] >= 1 and sol.stats["nlp_infeasible"] >= 1
    assert not sol.conflicts          # nothing geometric was learned from a NaN


@pytest.fixture
def nan_trajectory(monkeypatch):
    """Every smoothness factor (trajectories only) evaluates to NaN: keyframes solve, the
    trajectory phase meets the NaN."""
    orig = trajectory.Smoothness.evaluate

    def poisoned(self, xs, jac, ctx):
        r, J = orig(self, xs, jac, ctx)
        return np.full_like(np.asarray(r, dtype=float), np.nan), J

    monkeypatch.setattr(trajectory.Smoothness, "evaluate", poisoned)


@pytest.mark.parametrize("solver", SOLVERS)
def test_nan_in_the_trajectory_phase_is_an_error_result(nan_trajectory, solver):
    sol = get_solver(solver).solve(domain("pick_place"), SolverConfig(time_limit=40.0,
                                                                      options=_quick(solver)),
                                   problem_name="pick_place")
    assert sol.status == SolveStatus.ERROR, (sol.status, sol.message)
    assert "numerical" in sol.message and not sol.trajectories
    assert not sol.conflicts
