"""Real pick_place solutions (with and without trajectories), solved once per session."""

import copy

import pytest

import ftamp.benchmarks
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem


@pytest.fixture(scope="session")
def pp_domain():
    return domain_from_problem(load_problem(ftamp.benchmarks.problem_path("pick_place")))


@pytest.fixture(scope="session")
def _pp_solutions(pp_domain):
    from ftamp.solvers import SolverConfig, get_solver

    solver = get_solver("single_plan")
    full = solver.solve(pp_domain, SolverConfig(), problem_name="pick_place")
    kf = solver.solve(pp_domain, SolverConfig(trajectory=False), problem_name="pick_place")
    assert full.solved and kf.solved, (full.message, kf.message)
    return full, kf


@pytest.fixture
def pp_solution(_pp_solutions):
    """A fresh deep copy per test (tests corrupt it)."""
    return copy.deepcopy(_pp_solutions[0])


@pytest.fixture
def pp_keyframes(_pp_solutions):
    return copy.deepcopy(_pp_solutions[1])
