"""The simplest TAMP solver: one task plan from Fast Downward, then its factored NLP.

It succeeds only when the first plan is geometrically feasible; the planners of the thesis
differ in what they learn when it is not. Useful as a smoke test and as the lower bound of
every benchmark table.
"""

from __future__ import annotations

import dataclasses
import logging
import time

import numpy as np

from ftamp.nlp import FactoredNLP
from ftamp.nlp.factor import Ref
from ftamp.nlp.variable import VarType
from ftamp.nlp.solver import AugmentedLagrangian
from ftamp.pntc.builder import BuildOptions, build_graph
from ftamp.pntc.relax import interpolate_trajectories, keyframes_nlp
from ftamp.solution import Solution, SolveStatus, solution_from_values
from ftamp.nlp import NLPStatus
from ftamp.solvers.base import Deadline, NumericalTrouble, SolverConfig, Stats, planner_failure_solution, run_guarded
from ftamp.symbolic import FastDownwardConfig, PlannerStatus, eliminate_redundant_actions, run_fast_downward
from ftamp.validate import validate_solution

__all__ = ["SinglePlanSolver", "finish_with_trajectory", "plan_once"]

log = logging.getLogger(__name__)


def plan_once(task, cfg: SolverConfig, deadline: Deadline, stats: Stats):
    """One task-planner call: Fast Downward with ``cfg.planner_search`` for at most
    ``cfg.planner_primary_limit`` seconds, then, while a stage times out and time is left, the
    same task with each search of ``cfg.planner_fallback`` in turn (``"a>b"``: a chain), every
    stage but the last for at most ``cfg.planner_stage_limit`` seconds, the last for the rest
    (at most 60 s per call). A stage other than the last that timed out in the run's last
    ``cfg.planner_skip_after`` calls in a row (0: never) is skipped: the reformulated tasks only
    grow. A plan from a fallback stage is shortened by greedy action elimination."""
    t = time.perf_counter()
    limit = max(1.0, min(deadline.remaining, 60.0))
    chain = [s.strip() for s in (cfg.planner_fallback or "").split(">") if s.strip()]
    stages = [cfg.planner_search] + [s for s in chain if s != cfg.planner_search]
    timeouts = stats.planner_stage_timeouts
    n = cfg.planner_skip_after
    live = [s for s in stages[:-1] if not (0 < n <= timeouts.get(s, 0))] + stages[-1:]
    res, search = None, stages[0]
    for i, search in enumerate(live):
        last = i == len(live) - 1
        budget = max(1.0, min(deadline.remaining, 60.0)) if i else limit
        if not last:
            budget = min(budget, cfg.planner_primary_limit if search == stages[0]
                         else cfg.planner_stage_limit)
        res = run_fast_downward(task, FastDownwardConfig(search=search, time_limit_s=budget))
        if not last:
            timeouts[search] = timeouts.get(search, 0) + 1 if res.status is PlannerStatus.TIMEOUT else 0
        if (last or res.status is not PlannerStatus.TIMEOUT or deadline.remaining <= 1.0
                or (i == 0 and budget >= limit)):
            break
        log.info("planner: %s found no plan in %.0f s; %s", search, budget, live[i + 1])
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


def finish_with_trajectory(domain, plan, keyframe_values, cfg: SolverConfig, deadline: Deadline,
                           stats: Stats, *, problem: str, solver: str):
    """From feasible keyframes to a Solution: optimise trajectories (if asked) warm-started
    from the keyframes; if that fails, retry from keyframes solved with another seed
    (``options["trajectory_attempts"]``, default 2) before returning None (the caller then
    gives the plan up)."""
    states = domain.state_sequence(plan)
    if not cfg.trajectory:
        g = build_graph(domain, states)
        return solution_from_values(g, keyframe_values, problem=problem, solver=solver,
                                    seed=cfg.seed, plan=plan, stats=stats.to_dict())
    attempts = max(1, int(cfg.options.get("trajectory_attempts", 2)))
    refine = False
    phase_w: dict[int, int] = {}   # phases refined after a collision between waypoints
    prev = None                    # (build options, values, phases refined) of the rejected motion
    attempt = 0
    while attempt < attempts or refine:
        if attempt > 0 and not refine:
            phase_w, prev = {}, None
            # other keyframes (another seed) before the plan is given up
            kf = AugmentedLagrangian(_nlp_cfg(cfg, deadline)).solve(
                keyframes_nlp(build_graph(domain, states)), seed=cfg.seed + 7919 * attempt)
            stats.count_nlp(kf, len(kf.values))
            if kf.status is NLPStatus.NUMERICAL_FAILURE:
                raise NumericalTrouble(kf.message)
            if not kf.feasible or deadline.expired:
                return None
            keyframe_values = kf.values
        opts = BuildOptions(trajectories=True, waypoints=cfg.waypoints,
                            phase_waypoints=tuple(sorted(phase_w.items())))
        g = build_graph(domain, states, opts, reference=keyframe_values)
        init = interpolate_trajectories(g, keyframe_values)
        kept: dict = {}
        if prev is not None:
            # the rejected motion, resampled, warm-starts the refined phases; the phases the
            # validator accepted keep their motion (fixed below, not solved again)
            init = _resampled(prev[0], prev[1], g, init)
            kept = {v.key: init[v.key] for v in g.nlp.variables
                    if v.vtype == VarType.TRAJECTORY and v.time not in prev[2]}
        al = AugmentedLagrangian(_nlp_cfg(cfg, deadline))
        # first with the keyframes fixed: the phases then are independent components, solved
        # one by one (bench/trajectory_fixed_keyframes.py: lab_1 0.7 s instead of 2.4 s); if that
        # fails, keyframes and trajectories jointly
        fixed = FactoredNLP(g.nlp.variables, list(g.nlp.factors) + [
            Ref(k, keyframe_values[k], name=f"Keyframe({k})")
            for k in g.nlp.keys if k in keyframe_values] + [
            Ref(k, v, name=f"Accepted({k})") for k, v in kept.items()], g.nlp.name)
        r = al.solve(fixed, init=init, seed=cfg.seed)
        stats.count_nlp(r, len(g.nlp.variables))
        if r.status is NLPStatus.NUMERICAL_FAILURE:
            raise NumericalTrouble(r.message)
        if not r.feasible and not deadline.expired:
            r = AugmentedLagrangian(_nlp_cfg(cfg, deadline)).solve(g.nlp, init=init, seed=cfg.seed)
            stats.count_nlp(r, len(g.nlp.variables))
            if r.status is NLPStatus.NUMERICAL_FAILURE:
                raise NumericalTrouble(r.message)
        refine = False
        if r.feasible:
            sol = solution_from_values(g, r.values, problem=problem, solver=solver, seed=cfg.seed,
                                       plan=plan, trajectory_values=r.values, stats=stats.to_dict())
            # the optimiser constrains the waypoints with capsules; the independent validator
            # checks the meshes between waypoints too: only a motion it accepts is returned
            rep = validate_solution(domain, sol, workers=cfg.workers)
            stats.trajectory_validation_time += rep.time_s
            if rep.ok:
                return sol
            stats.trajectory_rejected += 1
            # a collision between waypoints (e.g. a mobile base cutting a table's corner): the
            # same keyframes once more, with twice the waypoints in the phases that collide
            # (phase k: to keyframe k) and the other phases warm-started from this motion
            bad = {v.step for v in rep.violations}
            refine = all(v.kind == "collision" and v.waypoint is not None and v.step is not None
                         for v in rep.violations) and all(
                opts.waypoints_of(k) < 4 * cfg.waypoints for k in bad)
            if refine:
                phase_w = {**phase_w, **{k: 2 * opts.waypoints_of(k) for k in bad}}
                prev = (opts, r.values, bad)
                # (the same keyframes unless the joint solve above moved them)
                keyframe_values = type(keyframe_values)(
                    {k: r.values.get(k, v) for k, v in keyframe_values.items()})
            log.info("trajectory rejected by the validator (%s); %s", rep.violations[0],
                     "again with " + ", ".join(f"{w} waypoints in phase {k}" for k, w in
                                               sorted(phase_w.items()) if k in bad)
                     if refine else "next attempt")
        if deadline.expired:
            return None
        if not refine:
            attempt += 1
    return None


def _resampled(opts_old, values, g_new, init):
    """``init`` with every robot waypoint of ``g_new`` taken from the motion ``values`` built
    with ``opts_old``: copied where a phase keeps its waypoint count, linearly resampled (in
    joint space, the motion the validator checks) where it changed."""
    out = init.copy()
    for v in g_new.nlp.variables:
        w = v.meta.get("waypoint")
        if w is None or v.entity not in g_new.domain.world.robots:
            continue
        k = v.time
        n_old, n_new = opts_old.waypoints_of(k), g_new.options.waypoints_of(k)
        t = w * (n_old - 1) / (n_new - 1)
        i = min(int(np.floor(t)), n_old - 2)
        a = t - i
        try:
            qa = np.asarray(values[f"tau_{v.entity}_{k}_{i}"])
            qb = np.asarray(values[f"tau_{v.entity}_{k}_{i + 1}"])
        except KeyError:
            continue
        out[v.key] = (1 - a) * qa + a * qb
    return out


def _nlp_cfg(cfg: SolverConfig, deadline: Deadline):
    from dataclasses import replace

    return replace(cfg.nlp, restarts=cfg.restarts, workers=cfg.workers,
                   time_limit=max(0.05, min(cfg.nlp.time_limit, deadline.remaining)))


class SinglePlanSolver:
    name = "single_plan"
    description = "one Fast Downward plan, then its keyframe and trajectory NLP (no learning)"

    def solve(self, domain, config: SolverConfig | None = None, progress=None, *,
              problem_name: str = "") -> Solution:
        return run_guarded(self, domain, config, progress, problem_name)

    def _solve(self, domain, cfg, dl, stats, progress, problem_name) -> Solution:
        res = plan_once(domain.task, cfg, dl, stats)
        if res.status is not PlannerStatus.SOLVED:
            return planner_failure_solution(self, problem_name, cfg, stats, dl, res.status)
        plan = list(res.plan)
        stats.plans_tried += 1
        g = build_graph(domain, plan)
        kf = AugmentedLagrangian(_nlp_cfg(cfg, dl)).solve(keyframes_nlp(g), seed=cfg.seed)
        stats.count_nlp(kf, len(g.nlp.variables))
        if kf.status is NLPStatus.NUMERICAL_FAILURE:
            raise NumericalTrouble(kf.message)
        if progress:
            progress({"event": "nlp", "plan": plan, "feasible": kf.feasible, "elapsed": dl.elapsed,
                      "limit": cfg.time_limit})
        if kf.feasible:
            sol = finish_with_trajectory(domain, plan, kf.values, cfg, dl, stats,
                                         problem=problem_name, solver=self.name)
            if sol is not None:
                sol.time_s = dl.elapsed
                sol.stats = stats.to_dict()
                return sol
        timeout = dl.expired
        return Solution(problem_name, self.name, cfg.seed,
                        SolveStatus.TIMEOUT if timeout else SolveStatus.NO_PLAN, plan=plan,
                        stats=stats.to_dict(), time_s=dl.elapsed,
                        message="no plan within the time limit" if timeout else
                        "the first task plan is geometrically infeasible (this solver tries one plan)")
