"""plan_once: when the primary search finds no plan within ``planner_primary_limit``, the
fallback search answers with the time left (counted in ``Stats.planner_fallbacks``)."""

from ftamp.solvers.base import Deadline, SolverConfig, Stats
from ftamp.solvers.single_plan import plan_once
from ftamp.symbolic import PlannerStatus, validate_plan
from ftamp.symbolic.examples import stacking_task


def test_fallback_answers_when_the_primary_search_runs_out_of_time():
    task = stacking_task(3)
    stats = Stats()
    # a primary budget no Fast Downward process can meet (process start alone takes longer)
    cfg = SolverConfig(planner_primary_limit=1e-4)
    res = plan_once(task, cfg, Deadline(60.0), stats)
    assert res.status is PlannerStatus.SOLVED and validate_plan(task, res.plan).valid
    assert stats.planner_fallbacks == 1 and stats.planner_calls == 1


def test_no_fallback_without_timeout_or_when_disabled():
    task = stacking_task(3)
    stats = Stats()
    res = plan_once(task, SolverConfig(), Deadline(60.0), stats)
    assert res.status is PlannerStatus.SOLVED and stats.planner_fallbacks == 0
    stats = Stats()
    res = plan_once(task, SolverConfig(planner_primary_limit=1e-4, planner_fallback=None),
                    Deadline(60.0), stats)
    assert res.status is PlannerStatus.SOLVED and stats.planner_fallbacks == 0


def test_bad_primary_limit_is_an_input_error():
    import pytest

    from ftamp.errors import InputError

    with pytest.raises(InputError, match="planner_primary_limit"):
        SolverConfig(planner_primary_limit=0)
