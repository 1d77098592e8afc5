"""One-way top-k (thesis ch. 5, Benchmark): top-k task plans from forbid-iterative (Katz et al.),
each checked as a whole; the NLP only blocks the plans it evaluated (no conflicts are learned).
When the k plans are exhausted, k doubles and the already evaluated plans are skipped.
"""

from __future__ import annotations

import time

from ftamp.pntc.builder import build_graph
from ftamp.pntc.relax import keyframes_nlp
from ftamp.solution import Solution, SolveStatus
from ftamp.solvers.conflicts import Oracle
from ftamp.solvers.context import RunContext, Solver
from ftamp.solvers.options import OneWayOptions
from ftamp.solvers.trajectory import finish_with_trajectory
from ftamp.symbolic import PlannerStatus, topk_forbiditerative, topk_symk

__all__ = ["OneWayTopK", "plan_space_exhausted"]

#: the longest single top-k call, in seconds
MAX_CALL_S = 120.0


def plan_space_exhausted(res, k: int, limit: float) -> bool:
    """Whether a top-k call that returned no new plan proves that no further plan exists:
    fewer plans than asked, none refused, and it ended well before its time limit. A call cut by
    its limit also returns fewer plans with status SOLVED — no proof. The top-k planner's own
    limit is 0.9 × ``limit`` in whole seconds (at least 1 s), so with 2 s left it stops after
    1 s, at half the limit: only an answer before 0.45 × ``limit`` is a proof."""
    return len(res.plans) < k and not res.rejected and res.time_s < 0.45 * limit


class OneWayTopK(Solver):
    name = "one_way"
    description = "One-way top-k: top-k plans (forbid-iterative), each NLP blocks only its own plan"
    default_options = OneWayOptions()

    def _solve(self, domain, ctx: RunContext) -> Solution:
        dl, stats = ctx.deadline, ctx.stats
        oracle = Oracle(ctx)
        k = ctx.options.k
        topk = topk_symk if ctx.options.topk_planner == "symk" else topk_forbiditerative
        tried: set[tuple] = set()
        rejected = 0
        ctx.add_stats(lambda: {"rejected_plans": rejected})
        while not dl.expired:
            t = time.perf_counter()
            limit = max(1.0, min(dl.remaining, MAX_CALL_S))
            res = topk(domain.task, k, time_limit_s=limit)
            stats.planner_calls += 1
            stats.planner_time += time.perf_counter() - t
            rejected += len(res.rejected)
            new = [tuple(p) for p in res.plans if tuple(p) not in tried]
            if not new and res.status not in (PlannerStatus.SOLVED, PlannerStatus.UNSOLVABLE,
                                              PlannerStatus.TIMEOUT):
                return ctx.finish(SolveStatus.ERROR, f"top-k planner: {res.status.value}")
            if not new:
                if res.status is PlannerStatus.TIMEOUT or dl.expired:
                    break
                if plan_space_exhausted(res, k, limit):
                    return ctx.finish(SolveStatus.NO_PLAN,
                                      f"all {len(tried)} task plans are infeasible")
                k *= 2
                continue
            for plan in new:
                if dl.expired:
                    break
                tried.add(plan)
                stats.plans_tried += 1
                res_kf = oracle.result(keyframes_nlp(build_graph(domain, list(plan))))
                feasible = bool(res_kf and res_kf.feasible)
                ctx.report("plan", plan=list(plan), feasible=feasible)
                if feasible:
                    motion = finish_with_trajectory(domain, list(plan), res_kf.values, ctx)
                    if motion is not None:
                        return ctx.finish(SolveStatus.SOLVED, plan=list(plan), motion=motion)
            k *= 2
        return ctx.finish(SolveStatus.TIMEOUT, "no plan within the time limit")
