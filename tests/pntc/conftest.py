import pytest

from ftamp.benchmarks import problem_path
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem


@pytest.fixture(scope="session")
def pick_place_domain():
    return domain_from_problem(load_problem(problem_path("pick_place")))


@pytest.fixture(scope="session")
def two_robot_domain():
    return domain_from_problem(load_problem(problem_path("two_robot_stack")))
