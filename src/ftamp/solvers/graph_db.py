"""Databases of feasible and infeasible subgraphs (Factored-NLP Planner, "Database of
feasible subgraphs").

Before solving a candidate subgraph, look it up: if it is (isomorphic to) a subgraph of a known
feasible graph it is feasible — and the stored solution, mapped through the isomorphism, is a
warm start; if a known infeasible graph is (isomorphic to) a subgraph of it, it is infeasible.
Matching is labelled subgraph monomorphism (VF2) on variable (semantic type, entity) and factor
labels, with the argument position on every edge, and *without* time indices.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx
from networkx.algorithms import isomorphism as iso

from ftamp.nlp import FactoredNLP, Values

__all__ = ["GraphDatabase", "DBEntry"]


def _node_match(a, b):
    return a["label"] == b["label"]


def _edge_match(a, b):
    return a["arg"] == b["arg"]


class _OutOfBudget(Exception):
    pass


class _BudgetedMatcher(iso.GraphMatcher):
    """VF2 that gives up after ``budget`` feasibility checks or once ``deadline`` has passed
    (checked every 1024): many nodes of one label (a tower's identical blocks over 13
    keyframes, matched without time indices) make the search exponential, and one match must
    not outlive the solver's time limit."""

    def __init__(self, g1, g2, budget: int, deadline=None, **kw):
        super().__init__(g1, g2, **kw)
        self.left = int(budget)
        self.deadline = deadline

    def _tick(self):
        self.left -= 1
        if self.left <= 0 or (self.left & 1023 == 0 and self.deadline is not None
                              and self.deadline.expired):
            raise _OutOfBudget

    def syntactic_feasibility(self, n1, n2):
        self._tick()
        return super().syntactic_feasibility(n1, n2)


@dataclass
class DBEntry:
    graph: nx.Graph
    values: Values | None
    n_factors: int
    signature: frozenset = field(default_factory=frozenset)


def _signature(g: nx.Graph) -> dict:
    out: dict = {}
    for _, d in g.nodes(data=True):
        out[d["label"]] = out.get(d["label"], 0) + 1
    return out


class GraphDatabase:
    """``match_budget``: feasibility checks one subgraph match may spend before it counts as
    "not found" (``aborted`` counts those); a lookup is then answered by solving the NLP.
    20 000: every match of lab_5, work_4 and field_3 (seed 0, 10–28 thousand matches each)
    ends within 55 ms; tower_12 seed 1 spent 396 s in one match, past its 300 s limit, and
    solves in 21 s (keyframes) with this budget, 28 s with 200 000."""

    def __init__(self, max_entries: int = 500, match_budget: int = 20_000):
        self.feasible: list[DBEntry] = []
        self.infeasible: list[DBEntry] = []
        self.max_entries = max_entries
        self.match_budget = int(match_budget)
        self.hits_feasible = 0
        self.hits_infeasible = 0
        self.queries = 0
        self.aborted = 0

    def _contains(self, big: DBEntry | nx.Graph, small: nx.Graph, big_sig: dict, small_sig: dict,
                  deadline=None):
        # cheap necessary condition: label multiset inclusion
        for lab, c in small_sig.items():
            if big_sig.get(lab, 0) < c:
                return None
        gm = _BudgetedMatcher(big, small, self.match_budget, deadline,
                              node_match=_node_match, edge_match=_edge_match)
        try:
            for mapping in gm.subgraph_monomorphisms_iter():
                return mapping  # first one: big node -> small node
        except _OutOfBudget:
            self.aborted += 1
        return None

    def lookup(self, nlp: FactoredNLP, deadline=None) -> tuple[bool | None, Values | None]:
        """(True, warm-start values) if known feasible, (False, None) if known infeasible,
        (None, None) if unknown — also once ``deadline`` (anything with ``.expired``) has
        passed: the entries are matched one subgraph isomorphism at a time, and on a large
        database that work must not outlive the solver's time limit."""
        self.queries += 1

        def expired() -> bool:
            return deadline is not None and deadline.expired

        if expired():
            return None, None
        g = nlp.to_networkx()
        sig = _signature(g)
        for e in self.infeasible:
            if expired():
                return None, None
            if self._contains(g, e.graph, sig, e.signature, deadline) is not None:
                self.hits_infeasible += 1
                return False, None
        for e in self.feasible:
            if expired():
                return None, None
            m = self._contains(e.graph, g, e.signature, sig, deadline)
            if m is not None:
                self.hits_feasible += 1
                vals = None
                if e.values is not None:
                    vals = Values()
                    for big_node, small_node in m.items():
                        if big_node[0] == "v":
                            vals[small_node[1]] = e.values[big_node[1]]
                return True, vals
        return None, None

    def retract_infeasible(self, nlp: FactoredNLP) -> int:
        """Drop the infeasible entries that ``nlp`` contains: ``nlp`` was solved, so every one of
        its subgraphs is feasible, and such an entry was a solver failure, not a conflict (a soft
        conflict's retry found a solution). Returns how many were dropped."""
        g = nlp.to_networkx()
        sig = _signature(g)
        keep = [e for e in self.infeasible if self._contains(g, e.graph, sig, e.signature) is None]
        dropped = len(self.infeasible) - len(keep)
        self.infeasible = keep
        return dropped

    def add(self, nlp: FactoredNLP, feasible: bool, values: Values | None = None) -> None:
        g = nlp.to_networkx()
        entry = DBEntry(g, values.copy() if values is not None else None, len(nlp), _signature(g))
        lst = self.feasible if feasible else self.infeasible
        lst.append(entry)
        # keep the most informative: large feasible graphs, small infeasible ones
        if len(lst) > self.max_entries:
            lst.sort(key=lambda e: e.n_factors, reverse=feasible)
            del lst[self.max_entries:]
