"""plan_once: when the primary search finds no plan within ``planner_primary_limit`` (CPU
seconds), the fallback search answers with the time left (counted in
``Stats.planner_fallbacks``). A stage that runs out of its CPU budget is simulated by a spy that
runs the real search and answers TIMEOUT for the searches named; the CPU limit itself is tested
on real processes (tests/symbolic/test_process_limits.py)."""

import dataclasses

import pytest

import ftamp.solvers.planning as planning
from ftamp.errors import InputError
from ftamp.solvers.base import SolverConfig, Stats
from ftamp.solvers.context import RunContext
from ftamp.solvers.options import PlanningOptions
from ftamp.solvers.planning import plan_once
from ftamp.symbolic import PlannerStatus, validate_plan
from ftamp.symbolic.examples import stacking_task

#: the default primary search (the stage whose CPU budget is planner_primary_limit)
PRIMARY = PlanningOptions.planner_search


def _out_of_cpu(monkeypatch, searches, calls=None):
    """Make the stages in ``searches`` run out of their CPU budget (a stage without one, the
    last, answers); record (search, cfg) of every call in ``calls``."""
    real = planning.run_fast_downward

    def spy(task, cfg):
        if calls is not None:
            calls.append((cfg.search, cfg))
        res = real(task, cfg)
        if cfg.search in searches and cfg.cpu_limit_s is not None:  # only a budget runs out
            return dataclasses.replace(res, status=PlannerStatus.TIMEOUT, plan=None)
        return res

    monkeypatch.setattr(planning, "run_fast_downward", spy)


def _ctx(stats: Stats | None = None, **options) -> RunContext:
    ctx = RunContext(SolverConfig(time_limit=60.0), PlanningOptions(**options), solver="test")
    if stats is not None:
        ctx.stats = stats       # counters carried across calls, as within one run
    return ctx


def test_fallback_answers_when_the_primary_search_runs_out_of_time(monkeypatch):
    task = stacking_task(3)
    calls = []
    _out_of_cpu(monkeypatch, {PRIMARY}, calls)
    ctx = _ctx(planner_primary_limit=1.5)
    res = plan_once(task, ctx)
    # the budget is CPU time; the wall-clock limit is the run's
    assert calls[0][1].cpu_limit_s == 1.5 and calls[0][1].time_limit_s > 50
    assert res.status is PlannerStatus.SOLVED and validate_plan(task, res.plan).valid
    assert ctx.stats.planner_fallbacks == 1 and ctx.stats.planner_calls == 1


def test_no_fallback_without_timeout_or_when_disabled(monkeypatch):
    task = stacking_task(3)
    ctx = _ctx()
    res = plan_once(task, ctx)
    assert res.status is PlannerStatus.SOLVED and ctx.stats.planner_fallbacks == 0
    calls = []
    _out_of_cpu(monkeypatch, {PRIMARY}, calls)
    ctx = _ctx(planner_fallback=None)   # the only stage is the last: no CPU budget
    res = plan_once(task, ctx)
    assert calls[0][1].cpu_limit_s is None
    res = plan_once(task, ctx)
    assert res.status is PlannerStatus.SOLVED and ctx.stats.planner_fallbacks == 0


def test_bad_primary_limit_is_an_input_error():
    with pytest.raises(InputError, match="planner_primary_limit must be a positive"):
        PlanningOptions(planner_primary_limit=0)


def test_a_fallback_chain_runs_its_stages_in_order(monkeypatch):
    calls = []
    _out_of_cpu(monkeypatch, {PRIMARY, "lazy-astar-ff"}, calls)
    task = stacking_task(3)
    stats = Stats()
    opts = dict(planner_primary_limit=2, planner_stage_limit=3,
                planner_fallback="lazy-astar-ff>lazy-wastar-ff")
    res = plan_once(task, _ctx(stats, **opts))
    assert [s for s, _ in calls] == [PRIMARY, "lazy-astar-ff", "lazy-wastar-ff"]
    assert [c.cpu_limit_s for _, c in calls] == [2, 3, None]  # the last stage: the time left
    assert calls[2][1].time_limit_s > 50
    assert res.status is PlannerStatus.SOLVED and validate_plan(task, res.plan).valid
    assert stats.planner_fallbacks == 1 and stats.planner_calls == 1
    # with planner_skip_after=1, both stages that timed out are skipped in the next call
    calls.clear()
    plan_once(task, _ctx(stats, **opts, planner_skip_after=1))
    assert [s for s, _ in calls] == ["lazy-wastar-ff"] and stats.planner_fallbacks == 2


def test_planner_options_are_typed_and_refuse_unknown_searches():
    base = PlanningOptions()
    opts = base.parse({"planner_fallback": "lazy-wastar2-ff", "planner_primary_limit": 5,
                       "planner_search": "astar-hmax"}, solver="fnpp_trng")
    assert (opts.planner_fallback, opts.planner_primary_limit, opts.planner_search) == \
        ("lazy-wastar2-ff", 5.0, "astar-hmax")
    assert isinstance(opts.planner_primary_limit, float)
    assert base.parse({"planner_fallback": "none"}, solver="x").planner_fallback is None
    with pytest.raises(InputError, match=r"unknown Fast Downward search .*\(solver fnpp_trng\)") as e:
        base.parse({"planner_fallback": "lazy-astar-ff>fastest"}, solver="fnpp_trng")
    assert e.value.field == "options.planner_fallback"
    with pytest.raises(InputError, match="planner_stage_limit must be a positive"):
        base.parse({"planner_stage_limit": -1}, solver="x")


def test_after_repeated_primary_timeouts_later_calls_start_with_the_fallback(monkeypatch):
    calls = []
    _out_of_cpu(monkeypatch, {PRIMARY}, calls)
    task = stacking_task(3)
    ctx = _ctx(planner_skip_after=2, planner_fallback="lazy-wastar-ff")
    for _ in range(3):
        res = plan_once(task, ctx)
        assert res.status is PlannerStatus.SOLVED and validate_plan(task, res.plan).valid
    assert [s for s, _ in calls] == [PRIMARY, "lazy-wastar-ff", PRIMARY, "lazy-wastar-ff",
                                     "lazy-wastar-ff"]
    assert ctx.stats.planner_fallbacks == 3 and ctx.stats.planner_calls == 3
    # a primary that answers resets the count
    monkeypatch.undo()
    spied = []
    _out_of_cpu(monkeypatch, set(), spied)
    ctx = _ctx(planner_skip_after=1)
    plan_once(task, ctx)
    assert [s for s, _ in spied] == [PRIMARY] and ctx.stats.planner_stage_timeouts == {PRIMARY: 0}


def test_the_primary_budget_grows_with_what_its_last_answer_took(monkeypatch):
    """The first search may take planner_primary_growth times the CPU time of its last answer
    (never less than planner_primary_limit); a timeout does not raise it."""
    task = stacking_task(3)
    real = planning.run_fast_downward
    budgets, answers = [], iter([(PlannerStatus.SOLVED, 1.5), (PlannerStatus.SOLVED, 0.2),
                                 (PlannerStatus.TIMEOUT, 9.0), (PlannerStatus.SOLVED, 0.1)])

    def spy(task, cfg):
        res = real(task, cfg)
        if cfg.search != PRIMARY:
            return res
        budgets.append(cfg.cpu_limit_s)
        status, cpu = next(answers)
        return dataclasses.replace(res, status=status, cpu_s=cpu,
                                   plan=res.plan if status is PlannerStatus.SOLVED else None)

    monkeypatch.setattr(planning, "run_fast_downward", spy)
    stats = Stats()
    for _ in range(4):
        plan_once(task, _ctx(stats, planner_primary_limit=2, planner_primary_growth=3))
    assert budgets == [2, 4.5, 2, 2] and stats.planner_primary_cpu == 0.1
    # growth 0: the fixed budget
    budgets.clear()
    answers = iter([(PlannerStatus.SOLVED, 5.0), (PlannerStatus.SOLVED, 5.0)])
    stats = Stats()
    for _ in range(2):
        plan_once(task, _ctx(stats, planner_primary_limit=2, planner_primary_growth=0))
    assert budgets == [2, 2]


def test_a_search_reports_its_cpu_time():
    res = planning.run_fast_downward(stacking_task(4, table_regions=2),
                                     planning.FastDownwardConfig(search=PRIMARY))
    assert res.status is PlannerStatus.SOLVED and 0.0 < res.cpu_s <= res.time_s + 0.05
