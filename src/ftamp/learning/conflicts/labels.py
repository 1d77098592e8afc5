"""Labels of a keyframe NLP: up to ``max_conflicts`` minimal infeasible subgraphs, found with the
planner's own extraction (thesis ch. 9, "Data Generation": "we adapt the conflict extraction
algorithm ... to find up to 10 minimal infeasible subgraphs"). torch-free.

Enumeration: a hitting-set tree over factors (Reiter). Its root is the whole keyframe NLP; a node
is the NLP with a set ``removed`` of factors taken out. At a node, a conflict already found that
shares no factor with ``removed`` is reused; else the node's NLP is checked, and if infeasible a
small infeasible subgraph is extracted (:func:`~ftamp.solvers.conflicts.extract_conflict`:
time search, relaxations, convergence heuristic) and made minimal
(:func:`~ftamp.solvers.conflicts.deletion_filter`). The node's children remove one more factor
each, one per factor of its conflict. Breadth first, so that the conflicts found within the NLP
budget are the ones that the fewest removals uncover.

Every conflict is then **checked minimal** by a second oracle with another seed: each subgraph
obtained by dropping one of its factors must be feasible (within the solver's restarts); a
conflict that fails the check is not used (counted in ``not_minimal``).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

from ftamp.nlp import FactoredNLP
from ftamp.pntc.builder import PNTCGraph
from ftamp.solvers.base import SolverConfig
from ftamp.solvers.conflicts import Oracle, deletion_filter, extract_conflict
from ftamp.solvers.context import RunContext
from ftamp.solvers.options import ExtractionConfig, FNPPOptions

__all__ = ["ConflictLabels", "minimal_conflicts", "label_context", "is_minimal"]


@dataclass
class ConflictLabels:
    """The minimal infeasible subgraphs of one keyframe NLP (as lists of its factors)."""

    conflicts: list[list] = field(default_factory=list)
    #: conflicts the deletion filter returned that the second oracle did not confirm minimal
    not_minimal: int = 0
    #: NLP solves spent (both oracles)
    nlp_calls: int = 0
    #: whether the whole keyframe NLP was found feasible
    feasible: bool = False
    #: the search stopped at the budget before the tree was exhausted
    truncated: bool = False

    def variables(self) -> set[str]:
        """Keys of the variables in some conflict (label: infeasible)."""
        return {k for c in self.conflicts for f in c for k in f.keys}


def label_context(seed: int, time_limit: float = 120.0, restarts: int = 3) -> RunContext:
    """A solver run context for labelling (no planner: the oracles only use its NLP config,
    counters and deadline)."""
    return RunContext(SolverConfig(time_limit=time_limit, seed=seed, restarts=restarts),
                      FNPPOptions(), solver="labels")


def is_minimal(factors: list, nlp: FactoredNLP, oracle: Oracle) -> bool:
    """Every subgraph of ``factors`` with one factor dropped is feasible for ``oracle``."""
    for i in range(len(factors)):
        rest = factors[:i] + factors[i + 1:]
        if rest and not oracle.feasible(nlp.subgraph(rest)):
            return False
    return True


def minimal_conflicts(graph: PNTCGraph, kf: FactoredNLP, ctx: RunContext, *,
                      max_conflicts: int = 10, nlp_budget: int = 400) -> ConflictLabels:
    """Up to ``max_conflicts`` minimal infeasible subgraphs of ``kf`` (the keyframe NLP of
    ``graph``), spending at most about ``nlp_budget`` NLP solves (see the module docstring)."""
    cfg = ExtractionConfig(graph_database=False)
    oracle = Oracle(ctx)
    check = Oracle(ctx, seed=ctx.seed + 7919)
    out = ConflictLabels()
    found: list[list] = []
    seen_sets: set[frozenset] = set()
    queue: deque[frozenset] = deque([frozenset()])
    visited: set[frozenset] = set()
    while queue and len(out.conflicts) < max_conflicts:
        if ctx.stats.nlp_calls >= nlp_budget or ctx.deadline.expired:
            out.truncated = True
            break
        removed = queue.popleft()
        if removed in visited:
            continue
        visited.add(removed)
        conflict = next((c for c in found if not any(id(f) in removed for f in c)), None)
        if conflict is None:
            h = kf.subgraph(lambda f: id(f) not in removed) if removed else kf
            c = extract_conflict(graph, oracle, cfg, h)
            if c is None:
                if not removed:
                    out.feasible = True
                continue
            conflict = list(deletion_filter(kf.subgraph(c.factors), oracle).factors)
            key = frozenset(id(f) for f in conflict)
            found.append(conflict)
            if key not in seen_sets:
                seen_sets.add(key)
                if is_minimal(conflict, kf, check):
                    out.conflicts.append(conflict)
                else:
                    out.not_minimal += 1
        for f in conflict:
            queue.append(removed | {id(f)})
    out.nlp_calls = ctx.stats.nlp_calls
    return out
