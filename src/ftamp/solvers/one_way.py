"""One-way top-k (thesis ch. 5, Benchmark): top-k task plans from forbid-iterative (Katz et al.),
each checked as a whole; the NLP only blocks the plans it evaluated (no conflicts are learned).
When the k plans are exhausted, k doubles and the already evaluated plans are skipped.
"""

from __future__ import annotations

from ftamp.pntc.builder import build_graph
from ftamp.pntc.relax import keyframes_nlp
from ftamp.solution import Solution, SolveStatus
from ftamp.solvers.base import SolverConfig, run_guarded
from ftamp.solvers.conflicts import Oracle
from ftamp.solvers.registry import register
from ftamp.solvers.single_plan import _nlp_cfg, finish_with_trajectory
from ftamp.symbolic import PlannerStatus, topk_forbiditerative, topk_symk

__all__ = ["OneWayTopK", "plan_space_exhausted"]


def plan_space_exhausted(res, k: int, limit: float) -> bool:
    """Whether a top-k call that returned no new plan proves that no further plan exists:
    fewer plans than asked, none refused, and it ended well before its time limit. A call cut by
    its limit also returns fewer plans with status SOLVED — no proof. The top-k planner's own
    limit is 0.9 × ``limit`` in whole seconds (at least 1 s), so with 2 s left it stops after 1 s:
    "within 0.9 × limit" took that cut for exhaustion and answered no_plan on lab_5, work_2
    and work_3 at 98 s (docs/benchmarks.md §3). Hence: before 0.45 × ``limit``."""
    return len(res.plans) < k and not res.rejected and res.time_s < 0.45 * limit


class OneWayTopK:
    name = "one_way"
    description = "One-way top-k: top-k plans (forbid-iterative), each NLP blocks only its own plan"

    def solve(self, domain, config: SolverConfig | None = None, progress=None, *,
              problem_name: str = "") -> Solution:
        return run_guarded(self, domain, config, progress, problem_name)

    def _solve(self, domain, cfg, dl, stats, progress, problem_name) -> Solution:
        import time

        oracle = Oracle(_nlp_cfg(cfg, dl), cfg.restarts, cfg.seed, stats, dl)
        k = int(cfg.options.get("k", 20))
        planner = cfg.options.get("topk_planner", "forbiditerative")
        tried: set[tuple] = set()
        rejected = 0
        while not dl.expired:
            t = time.perf_counter()
            limit = max(1.0, min(dl.remaining, 120.0))
            if planner == "symk":
                res = topk_symk(domain.task, k, time_limit_s=limit)
            else:
                res = topk_forbiditerative(domain.task, k, time_limit_s=limit)
            stats.planner_calls += 1
            stats.planner_time += time.perf_counter() - t
            rejected += len(res.rejected)
            new = [tuple(p) for p in res.plans if tuple(p) not in tried]
            if not new and res.status not in (PlannerStatus.SOLVED, PlannerStatus.UNSOLVABLE,
                                              PlannerStatus.TIMEOUT):
                return Solution(problem_name, self.name, cfg.seed, SolveStatus.ERROR,
                                stats=dict(stats.to_dict(), rejected_plans=rejected),
                                time_s=dl.elapsed, message=f"top-k planner: {res.status.value}")
            if not new:
                if res.status is PlannerStatus.TIMEOUT or dl.expired:
                    break
                if plan_space_exhausted(res, k, limit):
                    return Solution(problem_name, self.name, cfg.seed, SolveStatus.NO_PLAN,
                                    stats=stats.to_dict(), time_s=dl.elapsed,
                                    message=f"all {len(tried)} task plans are infeasible")
                k *= 2
                continue
            for plan in new:
                if dl.expired:
                    break
                tried.add(plan)
                stats.plans_tried += 1
                g = build_graph(domain, list(plan))
                res_kf = oracle.result(keyframes_nlp(g))
                if progress is not None:
                    progress({"event": "plan", "plan": list(plan), "feasible": bool(res_kf and res_kf.feasible),
                              "elapsed": dl.elapsed, "limit": cfg.time_limit, "nlp_count": stats.nlp_calls,
                              "plans": stats.plans_tried})
                if res_kf is not None and res_kf.feasible:
                    sol = finish_with_trajectory(domain, list(plan), res_kf.values, cfg, dl, stats,
                                                 problem=problem_name, solver=self.name)
                    if sol is not None:
                        sol.time_s = dl.elapsed
                        sol.stats = dict(stats.to_dict(), rejected_plans=rejected)
                        return sol
            k *= 2
        return Solution(problem_name, self.name, cfg.seed, SolveStatus.TIMEOUT,
                        stats=dict(stats.to_dict(), rejected_plans=rejected), time_s=dl.elapsed,
                        message="no plan within the time limit")


register("one_way", OneWayTopK.description, OneWayTopK)
