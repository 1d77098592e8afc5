"""From feasible keyframes to a validated motion: the trajectory phase every solver shares."""

from __future__ import annotations

import logging
import time

import numpy as np

from ftamp.nlp import FactoredNLP
from ftamp.nlp.factor import Ref
from ftamp.nlp.variable import VarType
from ftamp.pntc.builder import BuildOptions, build_graph
from ftamp.pntc.paths import seed_paths
from ftamp.pntc.relax import interpolate_trajectories, keyframes_nlp
from ftamp.solution import Solution, solution_from_values
from ftamp.validate import validate_solution

__all__ = ["finish_with_trajectory"]

log = logging.getLogger(__name__)

#: a phase is refined (its waypoints doubled) at most up to this many times the default count
MAX_REFINE = 4


def finish_with_trajectory(domain, plan, keyframe_values, ctx) -> Solution | None:
    """The motion of ``plan`` from its feasible keyframes, or None (the caller then gives the
    plan up). Without trajectories (``ctx.config.trajectory`` off) the keyframes themselves.
    Otherwise the trajectories are optimised warm-started from the keyframes — first with the
    keyframes fixed (the phases are then independent components, solved one by one), then
    jointly — and the motion is returned only if the independent validator accepts it: the
    optimiser models the robot with capsules at the waypoints, the validator checks the meshes
    between waypoints too. A motion it rejects for collisions between waypoints is optimised
    again with twice the waypoints in the phases that collide (the other phases kept); any
    other rejection retries from keyframes solved with another seed, up to the option
    ``trajectory_attempts`` in all. The returned Solution carries the motion only; the run
    context completes it (:meth:`~ftamp.solvers.context.RunContext.finish`)."""
    cfg, deadline, stats = ctx.config, ctx.deadline, ctx.stats
    states = domain.state_sequence(plan)
    if not cfg.trajectory:
        g = build_graph(domain, states)
        return solution_from_values(g, keyframe_values, problem=ctx.problem, solver=ctx.solver,
                                    seed=ctx.seed, plan=plan)
    attempts = ctx.options.trajectory_attempts
    refine = False
    phase_w: dict[int, int] = {}   # phases refined after a collision between waypoints
    prev = None                    # (build options, values, phases refined) of the rejected motion
    attempt = 0
    while attempt < attempts or refine:
        if attempt > 0 and not refine:
            phase_w, prev = {}, None
            kf = ctx.solve_nlp(keyframes_nlp(build_graph(domain, states)),
                               seed=ctx.seed + 7919 * attempt)
            if not kf.feasible or deadline.expired:
                return None
            keyframe_values = kf.values
        opts = BuildOptions(trajectories=True, waypoints=cfg.waypoints,
                            phase_waypoints=tuple(sorted(phase_w.items())))
        g = build_graph(domain, states, opts, reference=keyframe_values)
        init = interpolate_trajectories(g, keyframe_values)
        kept: dict = {}
        if prev is None and ctx.options.path_seeds:
            # at most a quarter of the time left for the paths of this attempt
            until = time.perf_counter() + 0.25 * deadline.remaining
            init, rep = seed_paths(g, keyframe_values, init,
                                   np.random.default_rng([ctx.seed, attempt]), deadline=until)
            stats.path_seeded += len(rep.seeded)
            stats.path_blocked += len(rep.blocked)
            stats.path_time += rep.time_s
        if prev is not None:
            # the rejected motion, resampled, warm-starts the refined phases; the phases the
            # validator accepted keep their motion (fixed below, not solved again)
            init = _resampled(prev[0], prev[1], g, init)
            kept = {v.key: init[v.key] for v in g.nlp.variables
                    if v.vtype == VarType.TRAJECTORY and v.time not in prev[2]}
        fixed = FactoredNLP(g.nlp.variables, list(g.nlp.factors) + [
            Ref(k, keyframe_values[k], name=f"Keyframe({k})")
            for k in g.nlp.keys if k in keyframe_values] + [
            Ref(k, v, name=f"Accepted({k})") for k, v in kept.items()], g.nlp.name)
        r = ctx.solve_nlp(fixed, init=init)
        if not r.feasible and not deadline.expired:
            r = ctx.solve_nlp(g.nlp, init=init)
        refine = False
        if r.feasible:
            sol = solution_from_values(g, r.values, problem=ctx.problem, solver=ctx.solver,
                                       seed=ctx.seed, plan=plan, trajectory_values=r.values)
            rep = validate_solution(domain, sol, workers=cfg.workers)
            stats.trajectory_validation_time += rep.time_s
            if rep.ok:
                return sol
            stats.trajectory_rejected += 1
            bad = {v.step for v in rep.violations}
            refine = all(v.kind == "collision" and v.waypoint is not None and v.step is not None
                         for v in rep.violations) and all(
                opts.waypoints_of(k) < MAX_REFINE * cfg.waypoints for k in bad)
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
