"""One given task plan, solved alone — or told why it cannot be ("why can't it do this?").

:class:`GivenPlanSolver` checks that the plan applies to the task (bad input otherwise, naming
the action), solves its keyframes and trajectories, and when the keyframes are infeasible
answers with the minimal infeasible subgraph the Factored-NLP Planner would learn from it: the
planner's extraction (relaxations, time search, convergence heuristic; a conflict confirmed
from ``soft_conflicts`` other seeds, as in the planner), then the deletion filter, so that every
proper subset of the answer is feasible (within the solver's restarts).
:class:`Explanation` puts that subgraph in words: its factors, the entities and steps they
touch, and the sequence of partial states that generates it (the conflict that would be
forbidden at any step).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ftamp.errors import InputError
from ftamp.pntc.builder import build_graph
from ftamp.pntc.relax import keyframes_nlp
from ftamp.solution import Solution, SolveStatus
from ftamp.solvers.conflicts import Oracle, deletion_filter, extract_conflict
from ftamp.solvers.context import ConflictRecord, RunContext, Solver
from ftamp.solvers.fnpp import soften
from ftamp.solvers.graph_db import GraphDatabase
from ftamp.solvers.options import FNPPOptions
from ftamp.solvers.trajectory import finish_with_trajectory
from ftamp.symbolic import validate_plan

__all__ = ["GivenPlanSolver", "Explanation", "check_plan", "explanation_of"]


def check_plan(domain, plan: Sequence[str]) -> tuple[str, ...]:
    """``plan`` as a tuple if it applies to the domain's task and reaches its goal; otherwise an
    :class:`InputError` naming the first action that does not apply (or the unmet goal)."""
    plan = tuple(str(a).strip() for a in plan)
    if not plan:
        raise InputError("the plan is empty", field="plan", value=list(plan))
    v = validate_plan(domain.task, plan)
    if not v.valid:
        step = v.failed_step
        action = plan[step] if isinstance(step, int) and 0 <= step < len(plan) else None
        raise InputError(f"the plan does not apply to the problem: {v.reason}",
                         field="plan" if action is None else f"plan[{step}]",
                         value=action if action is not None else list(plan))
    return plan


@dataclass(frozen=True)
class Explanation:
    """Why a plan is geometrically infeasible: a minimal infeasible subgraph of its keyframe
    NLP. ``factors``: their names; ``entities``: robots and objects they constrain;
    ``steps``: the keyframes they touch; ``partial_states``: the facts that generate them, from
    step ``offset`` on; ``relaxation``: the relaxation in which it was found."""

    plan: tuple[str, ...]
    relaxation: str
    factors: tuple[str, ...]
    entities: tuple[str, ...]
    steps: tuple[int, ...]
    offset: int
    partial_states: tuple[dict[str, str], ...]
    anchored: bool

    def text(self) -> str:
        lines = [f"the plan is geometrically infeasible: a minimal infeasible subgraph of "
                 f"{len(self.factors)} factors (found with relaxation '{self.relaxation}')",
                 f"  entities: {', '.join(self.entities)}",
                 f"  keyframes: {', '.join(map(str, self.steps))}",
                 "  factors: " + ", ".join(self.factors),
                 "  it arises whenever these partial states follow each other"
                 + (" from the initial state" if self.anchored else " (at any step)") + ":"]
        for i, p in enumerate(self.partial_states):
            k = self.offset + i
            act = f" (after '{self.plan[k - 1]}')" if 0 < k <= len(self.plan) else ""
            facts = ", ".join(f"{var} = {val}" for var, val in sorted(p.items())) or "(anything)"
            lines.append(f"    step {k}{act}: {facts}")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"plan": list(self.plan), "relaxation": self.relaxation,
                "factors": list(self.factors), "entities": list(self.entities),
                "steps": list(self.steps), "offset": self.offset,
                "partial_states": [dict(p) for p in self.partial_states],
                "anchored": self.anchored}


def explanation_of(domain, plan: Sequence[str], record: dict) -> Explanation:
    """The :class:`Explanation` of a conflict record (``Solution.conflicts[i]``) of ``plan``."""
    graph = build_graph(domain, list(plan))
    names = set(record["factors"] or ())
    factors = [f for f in graph.nlp.factors if f.name in names]
    keys = {k for f in factors for k in f.keys}
    variables = [graph.nlp.variable(k) for k in sorted(keys)]
    return Explanation(
        plan=tuple(plan), relaxation=record["kind"], factors=tuple(f.name for f in factors),
        entities=tuple(sorted({v.entity for v in variables if v.entity})),
        steps=tuple(sorted({v.time for v in variables if v.time is not None})),
        offset=int(record["offset"]), partial_states=tuple(record["partial_states"]),
        anchored=bool(record["anchored"]))


class GivenPlanSolver(Solver):
    """The given plan alone. Options: those of the Factored-NLP Planner (its extraction and
    its soft conflicts: a conflict is confirmed from ``soft_conflicts`` other seeds before it is
    the answer)."""

    name = "given_plan"
    description = "one given task plan: its motion, or its minimal infeasible subgraph"
    default_options = FNPPOptions()

    def __init__(self, plan: Sequence[str]):
        self.plan = tuple(plan)

    def _solve(self, domain, ctx: RunContext) -> Solution:
        opts: FNPPOptions = ctx.options
        plan = check_plan(domain, self.plan)
        ctx.stats.plans_tried += 1
        ctx.report("plan", plan=list(plan))
        graph = build_graph(domain, list(plan))
        kf = keyframes_nlp(graph)
        oracle = Oracle(ctx, GraphDatabase() if opts.graph_database else None)

        def extract(g, k):
            return extract_conflict(g, oracle, opts.extraction, k)

        # as the Factored-NLP Planner: a conflict is solved again from ``soft_conflicts`` other
        # seeds before it is the answer (a false one is released and the extraction reruns)
        conflict = soften(extract(graph, kf), graph, kf, oracle,
                          lambda c: tuple(sorted(f.name for f in c.factors)), {}, ctx, extract)
        if ctx.deadline.expired:
            return ctx.finish(SolveStatus.TIMEOUT, "no answer within the time limit", plan=plan)
        if conflict is None:
            res = oracle.result(kf)
            if res is not None and res.feasible:
                motion = finish_with_trajectory(domain, list(plan), res.values, ctx)
                if motion is not None:
                    return ctx.finish(SolveStatus.SOLVED, plan=plan, motion=motion)
                status = SolveStatus.TIMEOUT if ctx.deadline.expired else SolveStatus.NO_PLAN
                return ctx.finish(status, "the keyframes are feasible, but no motion between "
                                  "them passed the validator within the limits", plan=plan)
            conflict_factors = list(kf.factors)   # the database said feasible, the solve failed
            relaxation = "none"
        else:
            conflict_factors, relaxation = conflict.factors, conflict.relaxation
        minimal = deletion_filter(kf.subgraph(conflict_factors), oracle)
        trace = graph.trace(minimal.factors, repeat=opts.repeat_conflicts,
                            merge=opts.merge_stutter)
        record = ConflictRecord(relaxation, plan, trace, n_factors=len(minimal),
                                extraction="minimal",
                                factors=tuple(f.name for f in minimal.factors))
        ctx.add_conflict(record)
        why = explanation_of(domain, plan, record.to_dict())
        return ctx.finish(SolveStatus.NO_PLAN, why.text(), plan=plan)
