"""The simplest TAMP solver: one task plan from Fast Downward, then its factored NLP.

It succeeds only when the first plan is geometrically feasible; the planners of the thesis
differ in what they learn when it is not. Useful as a smoke test and as the lower bound of
every benchmark table.
"""

from __future__ import annotations

from ftamp.pntc.builder import build_graph
from ftamp.pntc.relax import keyframes_nlp
from ftamp.solution import Solution, SolveStatus
from ftamp.solvers.context import RunContext, Solver
from ftamp.solvers.options import PlanningOptions
from ftamp.solvers.planning import plan_once
from ftamp.solvers.trajectory import finish_with_trajectory
from ftamp.symbolic import PlannerStatus

__all__ = ["SinglePlanSolver"]


class SinglePlanSolver(Solver):
    name = "single_plan"
    description = "one Fast Downward plan, then its keyframe and trajectory NLP (no learning)"
    default_options = PlanningOptions()

    def _solve(self, domain, ctx: RunContext) -> Solution:
        res = plan_once(domain.task, ctx)
        if res.status is not PlannerStatus.SOLVED:
            return ctx.planner_failed(res.status)
        plan = list(res.plan)
        ctx.stats.plans_tried += 1
        kf = ctx.solve_nlp(keyframes_nlp(build_graph(domain, plan)))
        ctx.report("nlp", plan=plan, feasible=kf.feasible)
        if kf.feasible:
            motion = finish_with_trajectory(domain, plan, kf.values, ctx)
            if motion is not None:
                return ctx.finish(SolveStatus.SOLVED, plan=plan, motion=motion)
        if ctx.deadline.expired:
            return ctx.finish(SolveStatus.TIMEOUT, "no plan within the time limit", plan=plan)
        return ctx.finish(SolveStatus.NO_PLAN, "the first task plan is geometrically infeasible "
                          "(this solver tries one plan)", plan=plan)
