"""The Factored-NLP Planner (thesis ch. 5): plan → factored NLP → conflict → reformulate.

Loop: Fast Downward finds a plan of the (reformulated) SAS+ task; PNTC builds its factored NLP;
a small infeasible subgraph is extracted (:mod:`ftamp.solvers.conflicts`) and traced back to a
sequence of partial states, which :func:`~ftamp.symbolic.forbid_sequence` compiles into the
task so that no plan containing it at *any* time index remains. When the keyframes are feasible
the trajectories are optimised; if they fail, the whole state sequence is forbidden.

Variants (configuration, not code): ``fnpp_t`` (time search only), ``fnpp_tr`` (+ relaxations),
``fnpp_trn`` (+ convergence-point heuristic), ``fnpp_trng`` (+ graph database; the default).

Soft conflicts (option ``soft_conflicts=n``, default 2; beyond the thesis, whose hard
conflicts are ``soft_conflicts=0``): before a conflict is forbidden, its subgraph is solved
again from up to ``n`` other seeds; a solution certifies it feasible (in the oracle and the
graph database, whose refutations inside it are retracted) and the extraction runs again on
the same plan, so an unlucky local optimum does not forbid a feasible plan forever.

Released conflicts (option ``release_rounds=n``, default 3): when the reformulated task has no
plan left, every compiled conflict's subgraph is solved again from a new seed, for up to ``n``
rounds each time it happens (every round of the run has new seeds); those found feasible are
released (certified in the oracle and the graph database) and the task is rebuilt from the
domain's with the others, so "no plan" is the answer only when the conflicts survive those
re-solves too (a trajectory's conflict is never released). The stats count
``conflicts_released``.

Learned conflicts (option ``gnn_model=PATH``, the variant ``fnpp_trng_gnn`` with the packaged
model; thesis ch. 9): a GNN scores the keyframe variables and
:func:`~ftamp.solvers.conflicts.proposal_extract` confirms growing candidate subgraphs with the
oracle and reduces the first infeasible one with the extraction above (GNN+e). The model is
loaded by name (:func:`~ftamp.solvers.conflicts.load_proposer`) only when asked for, so the
other variants never import torch; a candidate the oracle finds feasible is never forbidden.

Stutter-invariant conflicts (option ``repeat_conflicts=false`` switches them off; beyond
the thesis): a conflict made only of keyframe rules is forbidden also with unrelated actions
interleaved (:func:`ftamp.pntc.builder.stutter_invariant`, ``forbid_sequence(repeat=True)``).
"""

from __future__ import annotations

import os

from ftamp.pntc import Trace
from ftamp.pntc.builder import build_graph
from ftamp.pntc.relax import keyframes_nlp
from ftamp.solution import Solution, SolveStatus
from ftamp.solvers.conflicts import Oracle, ProposalStats, extract_conflict, load_proposer, \
    proposal_extract
from ftamp.solvers.base import SolverConfig
from ftamp.solvers.context import ConflictRecord, RunContext, Solver
from ftamp.solvers.graph_db import GraphDatabase
from ftamp.solvers.options import FNPPOptions
from ftamp.solvers.planning import plan_once
from ftamp.solvers.trajectory import finish_with_trajectory
from ftamp.symbolic import PlannerStatus, forbid_sequence, forbid_transition

__all__ = ["FactoredNLPPlanner", "VARIANTS", "soften", "is_large", "release_round"]

#: the thesis' ablation: time search, + relaxations, + convergence heuristic, + graph database
VARIANTS = {
    "fnpp_t": FNPPOptions(relaxations=False, convergence_heuristic=False, graph_database=False),
    "fnpp_tr": FNPPOptions(convergence_heuristic=False, graph_database=False),
    "fnpp_trn": FNPPOptions(graph_database=False),
    "fnpp_trng": FNPPOptions(),
    "fnpp_trng_gnn": FNPPOptions(gnn_model="default"),
}

DESCRIPTIONS = {
    "fnpp_t": "Factored-NLP Planner: time search for conflicts",
    "fnpp_tr": "Factored-NLP Planner: time search + relaxations",
    "fnpp_trn": "Factored-NLP Planner: + convergence-point heuristic",
    "fnpp_trng": "Factored-NLP Planner: + database of feasible/infeasible subgraphs (default)",
    "fnpp_trng_gnn": "Factored-NLP Planner: fnpp_trng with conflicts proposed by a GNN (ch. 9)",
}


#: conflict proposers loaded in this process, by (model option, file mtime and size): a
#: benchmark process that solves many problems loads torch and the model once
_PROPOSERS: dict[tuple, object] = {}


def _proposer(model: str):
    """The proposer of the option value ``model``, loaded once per process and file version."""
    try:
        st = os.stat(model)
        key = (model, st.st_mtime_ns, st.st_size)
    except OSError:          # ``default``, or a name the loader resolves (or refuses)
        key = (model,)
    if key not in _PROPOSERS:
        _PROPOSERS[key] = load_proposer(model)
    return _PROPOSERS[key]


class FactoredNLPPlanner(Solver):
    def __init__(self, variant: str = "fnpp_trng", options: FNPPOptions | None = None):
        self.name = variant
        self.default_options = options or VARIANTS[variant]
        self.description = DESCRIPTIONS.get(variant, "Factored-NLP Planner")

    def solve(self, domain, config: SolverConfig | None = None, progress=None, *,
              problem_name: str = "") -> Solution:
        """As :meth:`Solver.solve`; a ``gnn_model`` is loaded first, before the run's clock
        starts (like the problem, it is setup), and a model file that does not fit is an
        :class:`~ftamp.errors.InputError` before anything runs."""
        opts = self.options(config or SolverConfig())
        if opts.gnn_model:
            _proposer(opts.gnn_model)
        return super().solve(domain, config, progress, problem_name=problem_name)

    def _solve(self, domain, ctx: RunContext) -> Solution:
        opts: FNPPOptions = ctx.options
        extraction = opts.extraction
        db = GraphDatabase() if extraction.graph_database else None
        if db is not None:
            ctx.add_stats(lambda: {"db_queries": db.queries, "db_hits_feasible": db.hits_feasible,
                                   "db_hits_infeasible": db.hits_infeasible,
                                   "db_matches_aborted": db.aborted})
        oracle = Oracle(ctx, db)
        extract = self._extractor(ctx, oracle)
        task = domain.task
        # the conflicts that operator preconditions can express, compiled that way: the task
        # itself keeps their tracking variables (the plan order A* on FF gives is better
        # there), this one proves unsolvability by relaxed reachability (every pick refuted)
        by_preconditions = task
        seen_soft: dict = {}
        # the conflicts compiled into the task: (trace, subgraph or None for a trajectory's)
        kept: list[tuple[Trace, object]] = []
        rounds = 0

        def release() -> bool:
            """No plan is left: re-solve the compiled conflicts from new seeds, up to
            ``release_rounds`` rounds; True when some were released (the task is rebuilt
            without them)."""
            nonlocal task, by_preconditions, rounds
            for _ in range(opts.release_rounds):
                if ctx.deadline.expired:
                    break
                rounds += 1                     # over the run: every round has new seeds
                released = set(release_round([nlp for _, nlp in kept], oracle, ctx, rounds))
                if released:
                    ctx.stats.conflicts_released += len(released)
                    ctx.report("conflicts_released", count=len(released))
                    kept[:] = [k for i, k in enumerate(kept) if i not in released]
                    task = by_preconditions = domain.task
                    for t, _ in kept:
                        task, by_preconditions = self._forbid(task, by_preconditions, t, opts)
                    return True
            return False

        while not ctx.deadline.expired:
            res = plan_once(task, ctx)
            if res.status is PlannerStatus.UNSOLVABLE:
                if release():
                    continue
                return ctx.finish(SolveStatus.NO_PLAN, "no plan within limits: every task plan "
                                  "is geometrically infeasible (or the goal is unreachable)")
            if res.status is not PlannerStatus.SOLVED:
                return ctx.planner_failed(res.status)
            plan = list(res.plan)
            ctx.stats.plans_tried += 1
            ctx.report("plan", plan=plan)
            states = domain.state_sequence(plan)
            graph = build_graph(domain, states)
            kf = keyframes_nlp(graph)

            def trace(c) -> Trace:
                return graph.trace(c.factors, repeat=opts.repeat_conflicts,
                                   merge=opts.merge_stutter)

            conflict = self._soften(extract(graph, kf), graph, kf, oracle,
                                    lambda c: _seq_key(trace(c).partial_states), seen_soft, ctx,
                                    extract=extract)
            if ctx.deadline.expired:
                break
            if conflict is None:
                # keyframes feasible: solve them as a whole (cached) and optimise trajectories
                res_kf = oracle.result(kf)
                values = res_kf.values if res_kf is not None and res_kf.feasible else None
                if values is None:  # the database said feasible; a solve from scratch failed
                    r = ctx.solve_nlp(kf)
                    values = r.values if r.feasible else None
                if values is not None:
                    motion = finish_with_trajectory(domain, plan, values, ctx)
                    if motion is not None:
                        ctx.report("solved", plan=plan)
                        return ctx.finish(SolveStatus.SOLVED, plan=plan, motion=motion)
                record = ConflictRecord("trajectory", tuple(plan), Trace(
                    0, tuple(dict(s) for s in states), anchored=True, repeat=False),
                    n_factors=len(graph.nlp))
            else:
                record = ConflictRecord(conflict.relaxation, tuple(plan), trace(conflict),
                                        n_factors=len(conflict.factors),
                                        factors=tuple(f.name for f in conflict.factors))
            ctx.add_conflict(record)
            kept.append((record.trace, None if conflict is None
                         else graph.nlp.subgraph(conflict.factors)))
            task, by_preconditions = self._forbid(task, by_preconditions, record.trace, opts)
            if not record.trace.anchored and not by_preconditions.relaxed_goal_reachable() \
                    and not release():
                return ctx.finish(SolveStatus.NO_PLAN, "no plan within limits: every way "
                                  "to the goal needs a step the conflicts refute")
        return ctx.finish(SolveStatus.TIMEOUT, "no plan within the time limit")

    @staticmethod
    def _forbid(task, by_preconditions, t: Trace, opts: FNPPOptions):
        """``task`` and ``by_preconditions`` with the conflict of trace ``t`` compiled in."""
        seq = [dict(p) for p in t.partial_states]
        task = forbid_sequence(task, seq, anchored=t.anchored, repeat=t.repeat,
                               shortcut=opts.conflict_preconditions)
        if not t.anchored:
            by_preconditions = forbid_transition(by_preconditions, seq) or by_preconditions
        return task, by_preconditions

    @staticmethod
    def _extractor(ctx: RunContext, oracle: Oracle):
        """``extract(graph, kf)``: the run's conflict extraction — the expert one, or with
        ``gnn_model`` the learned proposals confirmed by ``oracle`` and reduced by it."""
        cfg = ctx.options.extraction
        if not ctx.options.gnn_model:
            return lambda graph, kf: extract_conflict(graph, oracle, cfg, kf)
        proposer = _proposer(ctx.options.gnn_model)
        counts = ProposalStats()
        calls0, unknown0 = proposer.calls, proposer.unknown_types   # the proposer's are per process
        ctx.add_stats(lambda: {**counts.to_dict(), "gnn_calls": proposer.calls - calls0,
                               "gnn_unknown_types": proposer.unknown_types - unknown0})
        return lambda graph, kf: proposal_extract(graph, oracle, cfg, kf,
                                                  proposer.scores(graph, kf), counts=counts)

    def _soften(self, conflict, graph, kf, oracle, key_of, seen, ctx, extract=None):
        """:func:`soften` with the run's extraction as the default ``extract``."""
        if extract is None:
            extract = self._extractor(ctx, oracle)
        return soften(conflict, graph, kf, oracle, key_of, seen, ctx, extract)


#: a conflict of this many factors (or of half the keyframe NLP's) is *large*: the extraction
#: could not narrow it down to the few factors of a real conflict (3–10 on the Field problems'
#: reach and grasp conflicts), and a feasible NLP of that size fails all its starts now and
#: then (field_5 seed 9: windows of 136 and 168 factors that 3 of 4 other seeds solve)
LARGE_CONFLICT = 50


def is_large(conflict, kf) -> bool:
    """Whether ``conflict`` holds at least :data:`LARGE_CONFLICT` factors or half of the
    factors of the keyframe NLP ``kf`` (``soft_large_conflicts``)."""
    n = len(conflict.factors)
    return n >= LARGE_CONFLICT or 2 * n >= len(kf)


def soften(conflict, graph, kf, oracle, key_of, seen, ctx, extract):
    """Soft conflicts: before a conflict is forbidden, its subgraph is solved again from up to
    ``soft_conflicts`` other seeds — ``max(soft_conflicts, soft_large_conflicts)`` for a
    conflict that :func:`is_large` (the run's options, ``ctx.options``) — over the whole run,
    per partial-state sequence. A solution certifies the subgraph feasible in the
    oracle and the database (its refutations are dropped there) and the extraction runs again
    on the same plan; the conflict it returns then, or None, is the answer.
    ``key_of(conflict)``: what the retries are counted by (its partial-state sequence);
    ``extract(graph, kf)``: the run's extraction; ``seen``: the retries so far. The run's
    stats count the retries (``soft_retries``) and the conflicts released
    (``soft_released``)."""
    soft, large = ctx.options.soft_conflicts, ctx.options.soft_large_conflicts
    while conflict is not None and not ctx.deadline.expired:
        limit = max(soft, large) if large and is_large(conflict, kf) else soft
        if limit == 0:
            return conflict
        key = key_of(conflict)
        sub = graph.nlp.subgraph(conflict.factors)
        found = None
        while found is None and seen.get(key, 0) < limit and not ctx.deadline.expired:
            seen[key] = seen.get(key, 0) + 1
            ctx.stats.soft_retries += 1
            retry = Oracle(ctx, seed=ctx.seed + 1000 * seen[key])
            if retry.feasible(sub):
                found = retry.last
        if found is None:
            return conflict
        oracle.certify(sub, found)
        ctx.stats.soft_released += 1
        ctx.report("soft_conflict_released", window=conflict.window)
        conflict = extract(graph, kf)
    return conflict


#: the seed of round r's re-solve of compiled conflict i: run seed + _RELEASE_STRIDE · r + i
_RELEASE_STRIDE = 15_485_863


def release_round(nlps, oracle, ctx, round_: int) -> list[int]:
    """One release round (option ``release_rounds``): each compiled conflict's subgraph in
    ``nlps`` (None: not releasable) solved again from a new seed of round ``round_``; the
    indices of those found feasible, each certified in ``oracle`` (and its database). Stops
    early, with what it found, when the run's deadline passes."""
    released = []
    for i, nlp in enumerate(nlps):
        if ctx.deadline.expired:
            break
        if nlp is None:
            continue
        retry = Oracle(ctx, seed=ctx.seed + _RELEASE_STRIDE * round_ + i)
        if retry.feasible(nlp):
            oracle.certify(nlp, retry.last)
            released.append(i)
    return released


def _seq_key(seq):
    return tuple(tuple(sorted(p.items())) for p in seq)
