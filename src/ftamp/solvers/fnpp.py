"""The Factored-NLP Planner (thesis ch. 5): plan → factored NLP → conflict → reformulate.

Loop: Fast Downward finds a plan of the (reformulated) SAS+ task; PNTC builds its factored NLP;
a small infeasible subgraph is extracted (:mod:`ftamp.solvers.conflicts`) and traced back to a
sequence of partial states, which :func:`~ftamp.symbolic.forbid_sequence` compiles into the
task so that no plan containing it at *any* time index remains. When the keyframes are feasible
the trajectories are optimised; if they fail, the whole state sequence is forbidden.

Variants (configuration, not code): ``fnpp_t`` (time search only), ``fnpp_tr`` (+ relaxations),
``fnpp_trn`` (+ convergence-point heuristic), ``fnpp_trng`` (+ graph database; the default).

Soft conflicts (``options={"soft_conflicts": n}``; beyond the thesis): before a conflict is
forbidden, its subgraph is solved again from up to ``n`` other seeds; a solution certifies it
feasible (in the oracle and the graph database, whose refutations inside it are retracted) and
the extraction runs again on the same plan, so an unlucky local optimum does not forbid a
feasible plan forever.

Stutter-invariant conflicts (``options={"repeat_conflicts": False}`` switches them off; beyond
the thesis): a conflict made only of keyframe rules is forbidden also with unrelated actions
interleaved (:func:`ftamp.pntc.builder.stutter_invariant`, ``forbid_sequence(repeat=True)``).
"""

from __future__ import annotations

import time
from dataclasses import replace

from ftamp.pntc.builder import build_graph, merge_stutter, stutter_invariant, trace_back
from ftamp.pntc.relax import keyframes_nlp
from ftamp.solution import Solution, SolveStatus
from ftamp.solvers.base import SolverConfig, Stats, planner_failure, run_guarded
from ftamp.solvers.conflicts import ExtractionConfig, Oracle, extract_conflict
from ftamp.solvers.graph_db import GraphDatabase
from ftamp.solvers.registry import register
from ftamp.solvers.single_plan import _nlp_cfg, finish_with_trajectory, plan_once
from ftamp.symbolic import PlannerStatus, forbid_sequence

__all__ = ["FactoredNLPPlanner", "VARIANTS"]

VARIANTS = {
    "fnpp_t": ExtractionConfig(time_search=True, relaxations=False, convergence_heuristic=False,
                               graph_database=False),
    "fnpp_tr": ExtractionConfig(time_search=True, relaxations=True, convergence_heuristic=False,
                                graph_database=False),
    "fnpp_trn": ExtractionConfig(time_search=True, relaxations=True, convergence_heuristic=True,
                                 graph_database=False),
    "fnpp_trng": ExtractionConfig(time_search=True, relaxations=True, convergence_heuristic=True,
                                  graph_database=True),
}


class FactoredNLPPlanner:
    def __init__(self, variant: str = "fnpp_trng", extraction: ExtractionConfig | None = None):
        self.name = variant
        self.extraction = extraction or VARIANTS[variant]
        self.description = DESCRIPTIONS.get(variant, "Factored-NLP Planner")

    def solve(self, domain, config: SolverConfig | None = None, progress=None, *,
              problem_name: str = "") -> Solution:
        return run_guarded(self, domain, config, progress, problem_name)

    def _solve(self, domain, cfg, dl, stats, progress, problem_name) -> Solution:
        db = GraphDatabase() if self.extraction.graph_database else None
        oracle = Oracle(_nlp_cfg(cfg, dl), cfg.restarts, cfg.seed, stats, dl, db)
        task = domain.task
        conflicts: list[dict] = []
        #: forbid stutter-invariant conflicts with interleaved unrelated actions too
        repeat_ok = bool(cfg.options.get("repeat_conflicts", True))
        #: ... and with the runs of a repeated partial state held once (merge_stutter)
        merge_runs = bool(cfg.options.get("merge_stutter", True))
        # short conflicts as operator preconditions (forbid_sequence's shortcut): off by
        # default here. Same plan sets, but a better-informed FF lets A* return longer plans
        # first: on the 15 Lab/Field/Work problems 360 s instead of 311 s (lab_2 solved with
        # 4 actions instead of 3), on blocks_split_2 17 s instead of 72 s (docs/benchmarks.md)
        preconditions = bool(cfg.options.get("conflict_preconditions", False))
        soft = int(cfg.options.get("soft_conflicts", 0))
        seen_soft: dict = {}

        def trace(graph, conflict):
            """(offset, partial-state sequence, anchored, repeat) of a conflict."""
            offset, seq, anchored = trace_back(graph, conflict.factors)
            repeat = repeat_ok and stutter_invariant(graph, conflict.factors)
            if repeat and merge_runs:
                seq = merge_stutter(graph, conflict.factors, offset, seq)
            return offset, seq, anchored, repeat

        def report(event: str, **kw):
            if progress is not None:
                progress({"event": event, "elapsed": dl.elapsed, "limit": cfg.time_limit,
                          "nlp_count": stats.nlp_calls, "plans": stats.plans_tried,
                          "conflicts": len(conflicts), **kw})

        def done(status: str, message: str, plan=()):
            return Solution(problem_name, self.name, cfg.seed, status, plan=list(plan),
                            stats=_stats(stats, db), conflicts=conflicts, time_s=dl.elapsed,
                            message=message)

        while not dl.expired:
            res = plan_once(task, cfg, dl, stats)
            if res.status is PlannerStatus.UNSOLVABLE:
                return done(SolveStatus.NO_PLAN, "no plan within limits: every task plan is "
                            "geometrically infeasible (or the goal is unreachable)")
            if res.status is not PlannerStatus.SOLVED:
                return done(*planner_failure(res.status))
            plan = list(res.plan)
            stats.plans_tried += 1
            report("plan", plan=plan)
            states = domain.state_sequence(plan)
            graph = build_graph(domain, states)
            kf = keyframes_nlp(graph)
            conflict = extract_conflict(graph, oracle, self.extraction, kf)
            if soft:
                conflict = self._soften(conflict, graph, kf, oracle,
                                        lambda c: _seq_key(trace(graph, c)[1]), seen_soft, soft,
                                        cfg.seed, stats, dl, report)
            if dl.expired:
                break
            if conflict is None:
                # keyframes feasible: solve them as a whole (cached) and optimise trajectories
                res_kf = oracle.result(kf)
                values = res_kf.values if res_kf is not None and res_kf.feasible else None
                if values is None:  # the database said feasible; a solve from scratch failed
                    values = _solve_values(kf, cfg, dl, stats)
                if values is not None:
                    sol = finish_with_trajectory(domain, plan, values, cfg, dl, stats,
                                                 problem=problem_name, solver=self.name)
                    if sol is not None:
                        sol.stats = _stats(stats, db)
                        sol.conflicts = conflicts
                        sol.time_s = dl.elapsed
                        report("solved", plan=plan)
                        return sol
                seq = [dict(s) for s in states]
                offset, kind, anchored, repeat = 0, "trajectory", True, False
            else:
                offset, seq, anchored, repeat = trace(graph, conflict)
                kind = conflict.relaxation
            stats.conflicts += 1
            conflicts.append({"offset": offset, "partial_states": seq, "kind": kind,
                              "anchored": bool(anchored), "repeat": bool(repeat),
                              "n_factors": len(conflict.factors) if conflict else len(graph.nlp),
                              "plan": plan})
            report("conflict", kind=kind, length=len(seq))
            task = forbid_sequence(task, seq, anchored=bool(anchored), repeat=bool(repeat),
                                   shortcut=preconditions)
        return done(SolveStatus.TIMEOUT, "no plan within the time limit")

    def _soften(self, conflict, graph, kf, oracle, key_of, seen, soft, seed, stats, dl, report):
        """Soft conflicts: before a conflict is forbidden, its subgraph is solved again from up to
        ``soft`` other seeds (over the whole run, per partial-state sequence). A solution
        certifies the subgraph feasible in the oracle and the database (its refutations are
        dropped there) and the extraction runs again on the same plan; the conflict it returns
        then, or None, is the answer. ``key_of(conflict)``: the partial-state sequence the
        retries are counted by; ``report``: the progress callback."""
        while conflict is not None and not dl.expired:
            key = key_of(conflict)
            sub = graph.nlp.subgraph(conflict.factors)
            found = None
            while found is None and seen.get(key, 0) < soft and not dl.expired:
                seen[key] = seen.get(key, 0) + 1
                retry = Oracle(oracle.cfg, oracle.restarts, seed + 1000 * seen[key], stats, dl)
                if retry.feasible(sub):
                    found = retry.last
            if found is None:
                return conflict
            oracle.certify(sub, found)
            report("soft_conflict_released", window=conflict.window)
            conflict = extract_conflict(graph, oracle, self.extraction, kf)
        return conflict


def _seq_key(seq):
    return tuple(tuple(sorted(p.items())) for p in seq)


def _solve_values(nlp, cfg, dl, stats):
    from ftamp.nlp.solver import AugmentedLagrangian

    r = AugmentedLagrangian(replace(_nlp_cfg(cfg, dl), restarts=cfg.restarts)).solve(nlp, seed=cfg.seed)
    stats.count_nlp(r, len(nlp.variables))
    return r.values if r.feasible else None


def _stats(stats: Stats, db: GraphDatabase | None) -> dict:
    d = stats.to_dict()
    if db is not None:
        d.update(db_queries=db.queries, db_hits_feasible=db.hits_feasible,
                 db_hits_infeasible=db.hits_infeasible, db_matches_aborted=db.aborted)
    return d


DESCRIPTIONS = {
    "fnpp_t": "Factored-NLP Planner: time search for conflicts",
    "fnpp_tr": "Factored-NLP Planner: time search + relaxations",
    "fnpp_trn": "Factored-NLP Planner: + convergence-point heuristic",
    "fnpp_trng": "Factored-NLP Planner: + database of feasible/infeasible subgraphs (default)",
}

for _name in VARIANTS:
    register(_name, DESCRIPTIONS[_name], lambda _n=_name: FactoredNLPPlanner(_n))
