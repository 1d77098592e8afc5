"""One-way top-k: when a top-k call's answer proves the plan space exhausted."""

from types import SimpleNamespace

from ftamp.solvers.one_way import plan_space_exhausted


def _res(n_plans, time_s, rejected=()):
    return SimpleNamespace(plans=[("a",)] * n_plans, rejected=list(rejected), time_s=time_s)


def test_a_call_cut_by_the_planners_own_limit_is_no_proof():
    # 2 s left: the planner's own limit is 1 s and it returns its 80 plans after ~1.1 s
    assert not plan_space_exhausted(_res(80, 1.1), k=160, limit=2.0)
    assert not plan_space_exhausted(_res(80, 60.0), k=160, limit=120.0)


def test_fewer_plans_well_within_the_limit_exhaust_the_space():
    assert plan_space_exhausted(_res(3, 0.3), k=20, limit=60.0)
    assert plan_space_exhausted(_res(0, 0.2), k=20, limit=2.0)


def test_refused_plans_or_a_full_answer_are_no_proof():
    assert not plan_space_exhausted(_res(20, 0.3), k=20, limit=60.0)
    assert not plan_space_exhausted(_res(3, 0.3, rejected=["bad"]), k=20, limit=60.0)
