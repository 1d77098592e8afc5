"""The Pose bound of keyframe k is the subgraph of the Keyframes-NLP induced by the variables of
step k's factors: it sees where an object really is when it is picked (its initial pose, or the
placement it was put down with at k-1), so an out-of-reach pick is refuted by it alone."""

import pytest

from ftamp.benchmarks import problem_path
from ftamp.nlp import solve
from ftamp.pntc.builder import build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp, pose_nlp
from ftamp.scene import load_problem


@pytest.fixture(scope="module")
def hanoi():
    # Q reaches table_a and table_b, W table_b and table_c (the reach-split Hanoi-0)
    return domain_from_problem(load_problem(problem_path("hanoi_split_0")))


def _feasible(nlp) -> bool:
    return solve(nlp, seed=0, restarts=3).feasible


@pytest.mark.parametrize("plan,ok", [
    (["pick B W B_init"], False),                       # W cannot reach table_a
    (["pick B Q B_init"], True),
    (["pick B Q B_init", "place B Q table_b", "pick A Q A_init", "place A Q table_a",
      "pick A W table_a"], False),                       # put down on table_a, W cannot pick it
    (["pick B Q B_init", "place B Q table_b", "pick A Q A_init", "place A Q table_a",
      "pick A Q table_a"], True),
])
def test_pose_bound_sees_where_the_object_is(hanoi, plan, ok):
    g = build_graph(hanoi, plan)
    p = pose_nlp(g, len(plan))
    kf = keyframes_nlp(g)
    assert {id(f) for f in p.factors} <= {id(f) for f in kf.factors}   # a relaxation
    assert all(f.ftype != "Equal" for f in p.factors)
    assert _feasible(p) == ok
