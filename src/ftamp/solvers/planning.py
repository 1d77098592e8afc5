"""The task-planner call every planner shares: Fast Downward with a chain of fallback searches."""

from __future__ import annotations

import dataclasses
import logging
import time

from ftamp.symbolic import FastDownwardConfig, PlannerStatus, eliminate_redundant_actions, run_fast_downward

__all__ = ["plan_once"]

log = logging.getLogger(__name__)

def plan_once(task, ctx):
    """One task-planner call of the run ``ctx`` (its options: :class:`~ftamp.solvers.options.
    PlanningOptions`): Fast Downward with ``planner_search`` for at most
    ``planner_primary_limit`` CPU seconds (or ``planner_primary_growth`` times the CPU time of
    its last answer in this run, if more), then, while a stage times out and time is left, the
    same task with each search of ``planner_fallback`` in turn (``"a>b"``: a chain), every stage
    but the last for at most ``planner_stage_limit`` CPU seconds, the last for all the time left
    (its timeout ends the run, so no time is kept back from it). The run's deadline caps every
    stage's wall-clock time. A stage other than the last that timed out in the run's last
    ``planner_skip_after`` calls in a row (0: never) is skipped: the reformulated tasks only
    grow. A plan from a fallback stage is shortened by greedy action elimination."""
    opts, deadline, stats = ctx.options, ctx.deadline, ctx.stats
    t = time.perf_counter()
    limit = max(1.0, deadline.remaining)
    chain = [s.strip() for s in (opts.planner_fallback or "").split(">") if s.strip()]
    stages = [opts.planner_search] + [s for s in chain if s != opts.planner_search]
    timeouts = stats.planner_stage_timeouts
    n = opts.planner_skip_after
    live = [s for s in stages[:-1] if not (0 < n <= timeouts.get(s, 0))] + stages[-1:]
    res, search = None, stages[0]
    for i, search in enumerate(live):
        last = i == len(live) - 1
        wall = max(1.0, deadline.remaining) if i else limit
        cpu = None   # a stage's budget is CPU time: which stage answers must not depend on load
        if not last:
            cpu = (max(opts.planner_primary_limit,
                       opts.planner_primary_growth * stats.planner_primary_cpu)
                   if search == stages[0] else opts.planner_stage_limit)
            if cpu >= wall:
                cpu = None
        res = run_fast_downward(task, FastDownwardConfig(search=search, time_limit_s=wall,
                                                         cpu_limit_s=cpu))
        if not last:
            timeouts[search] = timeouts.get(search, 0) + 1 if res.status is PlannerStatus.TIMEOUT else 0
        if search == stages[0] and res.status is PlannerStatus.SOLVED:
            stats.planner_primary_cpu = res.cpu_s
        if (last or res.status is not PlannerStatus.TIMEOUT or deadline.remaining <= 1.0
                or cpu is None):
            break
        log.info("planner: %s found no plan in %.0f CPU s; %s", search, cpu, live[i + 1])
    if search != stages[0]:
        stats.planner_fallbacks += 1
        if res.status is PlannerStatus.SOLVED:  # greedier plans make detours: shorten them
            short = tuple(eliminate_redundant_actions(task, res.plan))
            if len(short) < len(res.plan):
                log.info("planner: %d redundant actions eliminated", len(res.plan) - len(short))
                res = dataclasses.replace(res, plan=short, cost=task.plan_cost(short))
    stats.planner_calls += 1
    stats.planner_time += time.perf_counter() - t
    return res
