"""Diverse Planning for LGP (thesis ch. 4; Ortiz-Haro, Karpas, Toussaint, Katz, ICAPS 2022).

The loop of the thesis' pseudocode ("Pseudocode for Diverse Planning for LGP"):

1. FORBID(Π, LP ∪ MC): :func:`~ftamp.symbolic.prefix_forbid.forbid_prefixes` compiles the
   conflicts MC (infeasible prefixes) as prefixes and the found plans LP as whole plans into one
   prefix tree (exact variant, see that module);
2. Diverse-Plan(Π^f, N): repeated forbidding — Fast Downward (option ``planner_search``:
   the thesis' variants eager weighted A* on FF, ``wastar-ff``, the pattern variant its lazy
   form, ``lazy-wastar-ff``) plans, the plan joins the forbidden plans, plan again, N times; every
   plan is mapped back to the original operator names and validated against the original task
   (new, valid, starting with no conflict) — a plan failing that stops the run with ``error``;
3. SELECT(LP, T): among the found plans not tested yet and starting with no conflict, the one of
   largest prefix novelty np(π, T) = −min{k | ∀π' ∈ T: π'|_k ≠ π|_k} w.r.t. the tested plans T,
   ties broken by ``random.Random(seed)`` — by default (``tie_break="cost"``, a deviation) the
   cheapest of the tied plans first: repeated whole-plan forbidding makes FD return the first
   plan plus a loop (``…, pick B, place B back``), and with T empty all N plans tie;
4. MOTION-Feasible?(π): Feas(π|_k) is the feasibility of the Keyframes-NLP of the prefix's graph
   ``build_graph(domain, π[:k])``; with the Pose bound on (all strategies but ``lazy``) the
   Pose-NLPs of keyframes 1..k are checked first — an infeasible Pose-NLP of keyframe j proves
   π|_j infeasible without a Keyframes-NLP. Every checked prefix is cached with its outcome; by
   the prefix theorem a cached infeasible π|_j answers every k >= j and a cached feasible π|_j
   every k <= j without a solve;
5. a feasible plan goes to trajectory optimisation (``finish_with_trajectory``); if that fails
   the whole plan becomes a conflict (Trajectory-NLP(π) infeasible);
6. FIND-CONFLICT(π) for an infeasible π, over the range ⟨l, u⟩ of candidate lengths of the
   shortest infeasible prefix (π|_{l-1} feasible, π|_u infeasible, both from the cache):

   * ``lazy``: the full plan (the shortest infeasible prefix already known: π itself);
   * ``lazy_pose``: as lazy, with the Pose bound: the shortest prefix the Pose-NLPs refuted,
     else the full plan;
   * ``eager``: binary search ``m = ⌊(l+u)/2⌋`` until ``l = u`` — the shortest infeasible prefix;
   * ``meta``: in each range the optimal action of the metareasoning MDP
     (:mod:`ftamp.solvers.diverse_meta`) with r̂ and p̂_f from the cache: stop (add π|_u) or
     check some ``m`` in ``[l, u)``.

Beyond the thesis, ``pose_patterns`` (variant ``diverse_n4_meta_patterns``, or
option ``pose_patterns=true``): a prefix refuted by the Pose-NLP of its last keyframe is
traced back, as the Factored-NLP Planner's conflicts, to the partial states that generate the
Pose-NLP's factors (e.g. "A at A_init" then "W holds A"), and that sequence is forbidden *at
any step* (``forbid_sequence``, stutter-invariant when its rules allow) in the task the
prefixes are compiled over — sound because the same factors appear in the Keyframes-NLP of
every plan that passes through those partial states. An infeasible pick then comes back under
no other prefix. Anchored traces (depending on the initial configuration) stay prefixes.

Options: :class:`~ftamp.solvers.options.DiverseOptions`; the variants are its defaults
(:data:`VARIANTS`). Stats: the common counters plus ``pose_nlp_calls``, ``keyframe_nlp_calls`` (NLP solves of each
bound; trajectory NLPs are in ``nlp_calls`` only), ``plans_found``, ``cache_size``,
``pose_patterns`` (sequences forbidden at any step).
"""

from __future__ import annotations

import logging
import random
import time
from collections.abc import Sequence

from ftamp.pntc.builder import build_graph
from ftamp.pntc.relax import keyframes_nlp, pose_nlp
from ftamp.solution import Solution, SolveStatus
from ftamp.solvers.base import OutOfTime
from ftamp.solvers.context import ConflictRecord, RunContext, Solver
from ftamp.solvers.diverse_meta import feasibility_rates, reward_estimate, solve_range_mdp
from ftamp.solvers.options import DIVERSE_EXTRACTIONS as EXTRACTIONS
from ftamp.solvers.options import DiverseOptions
from ftamp.solvers.planning import plan_once
from ftamp.solvers.trajectory import finish_with_trajectory
from ftamp.symbolic import PlannerStatus, forbid_sequence, validate_plan
from ftamp.symbolic.prefix_forbid import forbid_prefixes, starts_with_any

log = logging.getLogger(__name__)

__all__ = ["DiverseOptions", "DiversePlanner", "PrefixChecker", "prefix_novelty", "select_plan",
           "find_conflict", "VARIANTS", "EXTRACTIONS"]

Seq = tuple[str, ...]


def _lcp(a: Sequence[str], b: Sequence[str]) -> int:
    n = 0
    for x, y in zip(a, b):
        if x != y:
            break
        n += 1
    return n


def prefix_novelty(plan: Sequence[str], tested: Sequence[Sequence[str]]) -> int:
    """np(π, LP) = −min{k ∈ ℕ | ∀π' ∈ LP: π'|_k ≠ π|_k} (π|_k = π for k > |π|): minus one more
    than the longest prefix ``plan`` shares with a tested plan; 0 when nothing was tested."""
    if not tested:
        return 0
    return -max(_lcp(plan, t) + 1 for t in tested)


def select_plan(candidates: Sequence[Seq], tested: Sequence[Seq], rng: random.Random,
                costs: Sequence[float] | None = None) -> Seq:
    """SELECT: the candidate of maximal prefix novelty; with ``costs``, ties go to the cheapest;
    the remaining ties are broken by ``rng`` (in the order of ``candidates``)."""
    scores = [prefix_novelty(p, tested) for p in candidates]
    best = max(scores)
    ties = [i for i, s in enumerate(scores) if s == best]
    if costs is not None:
        cheapest = min(costs[i] for i in ties)
        ties = [i for i in ties if costs[i] == cheapest]
    return candidates[ties[0]] if len(ties) == 1 else candidates[rng.choice(ties)]


class PrefixChecker:
    """Feas(π|_k) through the bounds, with the cache of checked prefixes.

    ``cache[prefix] = feasible`` for every prefix decided by a Keyframes-NLP or refuted by a
    Pose-NLP; ``source[prefix]`` says which ("keyframes" / "pose"); ``values`` the keyframe
    solutions of the feasible ones."""

    def __init__(self, domain, ctx: RunContext, use_pose: bool):
        self.domain = domain
        self.ctx = ctx
        self.use_pose = use_pose
        self.cache: dict[Seq, bool] = {}
        self.source: dict[Seq, str] = {}
        self.values: dict[Seq, object] = {}
        self.pose: dict[Seq, bool] = {}
        self.pose_calls = 0
        self.keyframe_calls = 0
        self._graphs: dict[Seq, object] = {}

    def _graph(self, prefix: Seq):
        g = self._graphs.get(prefix)
        if g is None:
            g = build_graph(self.domain, list(prefix))
            self._graphs[prefix] = g
        return g

    def _solve(self, nlp):
        """An NLP of a prefix check. NaN/inf raises NumericalTrouble (never cached as an
        infeasible prefix); an infeasible answer cut by the time limit raises OutOfTime."""
        if self.ctx.deadline.expired:
            raise OutOfTime
        res = self.ctx.solve_nlp(nlp)
        if not res.feasible and self.ctx.deadline.expired:
            raise OutOfTime  # cut by the time limit: not an answer to cache
        return res

    def known(self, plan: Seq, k: int) -> bool | None:
        """Feas(π|_k) from the cache and monotonicity, or None."""
        for j in range(1, k + 1):
            if self.cache.get(plan[:j]) is False:
                return False
        for j in range(k, len(plan) + 1):
            if self.cache.get(plan[:j]) is True:
                return True
        return None

    def interval(self, plan: Seq) -> tuple[int, int | None]:
        """⟨l, u⟩: 1 + the longest cached feasible prefix length, the shortest cached
        infeasible one (None if none)."""
        K = len(plan)
        feas = [j for j in range(1, K + 1) if self.cache.get(plan[:j]) is True]
        infeas = [j for j in range(1, K + 1) if self.cache.get(plan[:j]) is False]
        return (max(feas) + 1 if feas else 1), (min(infeas) if infeas else None)

    def _pose_feasible(self, prefix: Seq) -> bool:
        """The Pose-NLP of the last keyframe of ``prefix``."""
        self.pose_calls += 1
        return self._solve(pose_nlp(self._graph(prefix), len(prefix))).feasible

    def _keyframes(self, prefix: Seq):
        """(feasible, values) of the Keyframes-NLP of ``prefix``."""
        self.keyframe_calls += 1
        res = self._solve(keyframes_nlp(self._graph(prefix)))
        return res.feasible, (res.values if res.feasible else None)

    def check(self, plan: Seq, k: int) -> bool:
        """Feas(π|_k); solves Pose-NLPs of keyframes 1..k (if on) and then the Keyframes-NLP,
        unless the cache answers. Raises OutOfTime at the time limit."""
        plan = tuple(plan)
        ans = self.known(plan, k)
        if ans is not None:
            return ans
        if self.use_pose:
            for j in range(1, k + 1):
                pre = plan[:j]
                if pre in self.pose or pre in self.cache:
                    continue
                ok = self._pose_feasible(pre)
                self.pose[pre] = ok
                if not ok:
                    self.cache[pre] = False
                    self.source[pre] = "pose"
                    return False
        pre = plan[:k]
        ok, values = self._keyframes(pre)
        self.cache[pre] = ok
        self.source[pre] = "keyframes"
        if ok:
            self.values[pre] = values
        return ok


VARIANTS = {
    "diverse_n1_eager": DiverseOptions(n_plans=1, extraction="eager"),
    "diverse_n4_eager": DiverseOptions(n_plans=4, extraction="eager"),
    "diverse_n4_meta": DiverseOptions(n_plans=4, extraction="meta"),
    "diverse_n4_lazy_pose": DiverseOptions(n_plans=4, extraction="lazy_pose"),
    # lazy weighted A*: the 2nd-4th plans of an iteration come in milliseconds on the large
    # reformulated tasks; the thesis' variants keep its eager search (docs/benchmarks.md)
    "diverse_n4_meta_patterns": DiverseOptions(n_plans=4, extraction="meta", pose_patterns=True,
                                               planner_search="lazy-wastar-ff"),
}

DESCRIPTIONS = {
    "diverse_n1_eager": "Diverse Planning for LGP: 1 plan per iteration, eager (minimal) prefix conflicts",
    "diverse_n4_eager": "Diverse Planning for LGP: 4 plans per iteration, novelty selection, eager conflicts",
    "diverse_n4_meta": "Diverse Planning for LGP: 4 plans per iteration, metareasoning conflict extraction",
    "diverse_n4_lazy_pose": "Diverse Planning for LGP: 4 plans per iteration, lazy conflicts with the Pose bound",
    "diverse_n4_meta_patterns": "Diverse Planning for LGP, N=4 meta, with Pose-NLP conflicts forbidden at any step "
                                "(beyond the thesis)",
}


class DiversePlanner(Solver):
    """Diverse Planning for LGP; every field of :class:`DiverseOptions` may be set by name."""

    def __init__(self, variant: str = "diverse_n4_meta", options: DiverseOptions | None = None):
        self.name = variant
        self.default_options = options or VARIANTS[variant]
        self.description = DESCRIPTIONS.get(variant, "Diverse Planning for LGP")

    def _solve(self, domain, ctx: RunContext) -> Solution:
        dc: DiverseOptions = ctx.options
        dl, stats = ctx.deadline, ctx.stats
        checker = PrefixChecker(domain, ctx, dc.uses_pose)
        rng = random.Random(ctx.seed)
        task = domain.task
        base = task                    # task with the Pose patterns forbidden (pose_patterns)
        found: list[Seq] = []          # LP
        found_set: set[Seq] = set()
        tested: list[Seq] = []         # T
        tested_set: set[Seq] = set()
        conflicts: list[Seq] = []      # MC
        exhausted = False
        ctx.add_stats(lambda: {
            "pose_nlp_calls": checker.pose_calls, "keyframe_nlp_calls": checker.keyframe_calls,
            "plans_found": len(found), "cache_size": len(checker.cache),
            "pose_patterns": sum(c.kind == "pose_pattern" for c in ctx.conflicts)})

        while not dl.expired:
            # FORBID + Diverse-Plan: N new plans by repeated forbidding
            if not exhausted:
                for _ in range(dc.n_plans):
                    comp = forbid_prefixes(base, conflicts, found)
                    res = plan_once(comp.task, ctx)
                    if res.status is PlannerStatus.UNSOLVABLE:
                        exhausted = True
                        break
                    if res.status is not PlannerStatus.SOLVED:
                        if dl.expired or res.status is PlannerStatus.TIMEOUT:
                            return ctx.finish(SolveStatus.TIMEOUT, f"task planner: {res.status.value}")
                        return ctx.finish(SolveStatus.ERROR, f"task planner: {res.status.value} "
                                          f"({res.message})")
                    plan = comp.to_original(res.plan)
                    why = _reject_reason(task, plan, conflicts, found_set)
                    if why:
                        log.error("diverse planner: rejected plan %s: %s", plan, why)
                        return ctx.finish(SolveStatus.ERROR, f"planner returned a bad plan: {why}",
                                          plan=plan)
                    found.append(plan)
                    found_set.add(plan)
                    ctx.report("plan_found", plan=list(plan))
            # SELECT
            candidates = [p for p in found
                          if p not in tested_set and not starts_with_any(p, conflicts)
                          and (base is task or validate_plan(base, p).valid)]
            if not candidates:
                if exhausted:
                    return ctx.finish(SolveStatus.NO_PLAN, "no plan within limits: every task "
                                      "plan is geometrically infeasible (or the goal is unreachable)")
                continue
            costs = [task.plan_cost(p) for p in candidates] if dc.tie_break == "cost" else None
            plan = select_plan(candidates, tested, rng, costs)
            tested.append(plan)
            tested_set.add(plan)
            stats.plans_tried += 1
            ctx.report("plan", plan=list(plan))
            # MOTION-Feasible?
            t0 = time.perf_counter()
            ok = checker.check(plan, len(plan))
            if ok:
                stats.extraction_time += time.perf_counter() - t0
                motion = finish_with_trajectory(domain, list(plan), checker.values[plan], ctx)
                if motion is not None:
                    ctx.report("solved", plan=list(plan))
                    return ctx.finish(SolveStatus.SOLVED, plan=list(plan), motion=motion)
                conflict, kind = plan, "trajectory"
            else:
                k = find_conflict(plan, checker, dc)
                stats.extraction_time += time.perf_counter() - t0
                conflict = plan[:k]
                kind = checker.source.get(conflict, "keyframes")
                if dc.pose_patterns and kind == "pose":
                    trace = _pose_pattern(checker, conflict)
                    if trace is not None:
                        base = forbid_sequence(base, [dict(p) for p in trace.partial_states],
                                               repeat=trace.repeat)
                        ctx.add_conflict(ConflictRecord("pose_pattern", plan, trace,
                                                        prefix=conflict, extraction=dc.extraction))
                        continue
            conflicts.append(conflict)
            ctx.add_conflict(ConflictRecord(kind, plan, prefix=conflict, extraction=dc.extraction))
        return ctx.finish(SolveStatus.TIMEOUT, "no plan within the time limit")


def _pose_pattern(checker: PrefixChecker, prefix: Seq):
    """The trace (partial states, stutter-invariant or not) that generates the infeasible
    Pose-NLP of the last keyframe of ``prefix``; None when it is anchored to the initial state."""
    g = checker._graph(prefix)
    pose = pose_nlp(g, len(prefix))
    factors = pose.factors
    # collisions tie every object's facts at that step into the pattern; without them the
    # pattern is general ("W holds the ball while it lies at ball_init"): use the first
    # infeasible connected component of the collision-free Pose-NLP if there is one (a few
    # more, smaller, solves)
    free = [f for f in factors if not g.origin(f).is_collision]
    if len(free) < len(factors):
        for comp in pose.subgraph(free).components():
            checker.pose_calls += 1
            if not checker._solve(comp).feasible:
                factors = comp.factors
                break
    trace = g.trace(factors)
    if trace.anchored or not trace.partial_states:
        return None
    return trace


def find_conflict(plan: Seq, checker: PrefixChecker, dc: DiverseOptions) -> int:
    """FIND-CONFLICT: the length of the infeasible prefix of ``plan`` to add, once
    ``checker`` has found π infeasible (π|_u is cached infeasible)."""
    l, u = checker.interval(plan)
    assert u is not None
    if dc.extraction in ("lazy", "lazy_pose"):
        return u
    while l < u:
        if dc.extraction == "eager":
            m = (l + u) // 2
        else:
            C = list(checker.cache)
            scale = dc.meta_reward_scale if dc.meta_reward_scale is not None else max(1, len(C))
            pf = feasibility_rates(((len(p), ok) for p, ok in checker.cache.items()),
                                   dc.meta_prior)
            dec = solve_range_mdp(l, u, lambda k: scale * reward_estimate(plan[:k], C), pf,
                                  dc.meta_check_cost)
            if dec.check is None:
                return u
            m = dec.check
        checker.check(plan, m)
        l, u = checker.interval(plan)
    return u


def _reject_reason(task, plan: Seq, conflicts, found_set) -> str:
    v = validate_plan(task, plan)
    if not v.valid:
        return v.reason
    if starts_with_any(plan, conflicts):
        return "it starts with a forbidden prefix"
    if plan in found_set:
        return "it was found before"
    return ""


