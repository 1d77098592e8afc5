"""plan_once: when the primary search finds no plan within ``planner_primary_limit``, the
fallback search answers with the time left (counted in ``Stats.planner_fallbacks``)."""

import dataclasses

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


def test_a_fallback_chain_runs_its_stages_in_order(monkeypatch):
    import ftamp.solvers.single_plan as sp

    calls = []
    real = sp.run_fast_downward

    def spy(task, cfg):
        calls.append((cfg.search, cfg.time_limit_s))
        return real(task, cfg)

    monkeypatch.setattr(sp, "run_fast_downward", spy)
    task = stacking_task(3)
    stats = Stats()
    cfg = SolverConfig(planner_primary_limit=1e-4, planner_stage_limit=1e-4,
                       planner_fallback="lazy-astar-ff>lazy-wastar-ff")
    res = plan_once(task, cfg, Deadline(60.0), stats)
    assert [s for s, _ in calls] == ["astar-ff", "lazy-astar-ff", "lazy-wastar-ff"]
    assert calls[1][1] == 1e-4 and calls[2][1] > 1.0      # the last stage gets the time left
    assert res.status is PlannerStatus.SOLVED and validate_plan(task, res.plan).valid
    assert stats.planner_fallbacks == 1 and stats.planner_calls == 1
    # with planner_skip_after=1, both stages that timed out are skipped in the next call
    calls.clear()
    plan_once(task, dataclasses.replace(cfg, planner_skip_after=1), Deadline(60.0), stats)
    assert [s for s, _ in calls] == ["lazy-wastar-ff"] and stats.planner_fallbacks == 2


def test_planner_options_set_the_config_and_refuse_unknown_searches():
    import pytest

    from ftamp.errors import InputError
    from ftamp.solvers.base import planner_options

    cfg = planner_options(SolverConfig(options={"planner_fallback": "lazy-wastar2-ff",
                                                "planner_primary_limit": 5,
                                                "planner_search": "astar-hmax"}))
    assert (cfg.planner_fallback, cfg.planner_primary_limit, cfg.planner_search) == \
        ("lazy-wastar2-ff", 5, "astar-hmax")
    assert planner_options(SolverConfig(options={"planner_fallback": "none"})).planner_fallback is None
    with pytest.raises(InputError, match="unknown Fast Downward search") as e:
        planner_options(SolverConfig(options={"planner_fallback": "lazy-astar-ff>fastest"}))
    assert e.value.field == "options.planner_fallback"
    with pytest.raises(InputError, match="planner_stage_limit"):
        planner_options(SolverConfig(options={"planner_stage_limit": -1}))


def test_after_repeated_primary_timeouts_later_calls_start_with_the_fallback(monkeypatch):
    import ftamp.solvers.single_plan as sp

    calls = []
    real = sp.run_fast_downward

    def spy(task, cfg):
        calls.append(cfg.search)
        return real(task, cfg)

    monkeypatch.setattr(sp, "run_fast_downward", spy)
    task = stacking_task(3)
    stats = Stats()
    cfg = SolverConfig(planner_primary_limit=1e-4, planner_skip_after=2,
                       planner_fallback="lazy-wastar-ff")
    for _ in range(3):
        res = plan_once(task, cfg, Deadline(60.0), stats)
        assert res.status is PlannerStatus.SOLVED and validate_plan(task, res.plan).valid
    assert calls == ["astar-ff", "lazy-wastar-ff", "astar-ff", "lazy-wastar-ff", "lazy-wastar-ff"]
    assert stats.planner_fallbacks == 3 and stats.planner_calls == 3
    # a primary that answers resets the count
    stats, calls[:] = Stats(), []
    plan_once(task, SolverConfig(planner_skip_after=1), Deadline(60.0), stats)
    assert calls == ["astar-ff"] and stats.planner_stage_timeouts == {"astar-ff": 0}
