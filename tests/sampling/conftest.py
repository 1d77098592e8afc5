"""Fixtures of the sampling tests: the pick_place keyframe NLP (built once) and a toy NLP that
solves in milliseconds."""

import numpy as np
import pytest

from ftamp.nlp import FactoredNLP, Factor, Kind, Variable

PICK_PLACE_PLAN = "pick B Q B_init;place B Q red_table"


@pytest.fixture(scope="session")
def pick_place():
    from ftamp.benchmarks import named_problem
    from ftamp.pntc.from_problem import domain_from_problem
    from ftamp.sampling import SamplingProblem

    return SamplingProblem.from_plan(domain_from_problem(named_problem("pick_place")),
                                     PICK_PLACE_PLAN, name="pick_place")


class Circle(Factor):
    """|x|² − 1 = 0 (1 equality row)."""

    ftype = "Circle"

    def __init__(self, key):
        super().__init__((key,), Kind.EQ, 1)

    def evaluate(self, xs, jac, ctx):
        x = xs[0]
        return np.array([x @ x - 1.0]), ([2.0 * x[None, :]] if jac else None)


class Offset(Factor):
    """b − a − d = 0 (2 equality rows)."""

    ftype = "Offset"

    def __init__(self, a, b, d):
        super().__init__((a, b), Kind.EQ, 2)
        self.d = np.asarray(d, dtype=float)

    def evaluate(self, xs, jac, ctx):
        return xs[1] - xs[0] - self.d, ([-np.eye(2), np.eye(2)] if jac else None)


def toy_nlp(offset=(0.5, 0.0)) -> FactoredNLP:
    """a on the unit circle, b = a + offset, c on the unit circle: 3 variables of 2 DOF."""
    vs = [Variable(k, 2, lower=-2.0, upper=2.0) for k in ("a", "b", "c")]
    return FactoredNLP(vs, [Circle("a"), Offset("a", "b", offset), Circle("c")], name="toy")


@pytest.fixture
def toy():
    from ftamp.sampling import SamplingProblem

    return SamplingProblem.from_nlp(toy_nlp(), name="toy")
