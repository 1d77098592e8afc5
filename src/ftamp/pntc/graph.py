"""A PNTC graph: the factored NLP Π generates from a state sequence, with every factor bound to
its provenance, and the questions the planners ask about its subgraphs — which steps a factor
spans, the window of steps first..last, and the sequence of partial states that generates a
subgraph (:meth:`PNTCGraph.trace`)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from ftamp.nlp import Factor, FactoredNLP
from ftamp.pntc.domain import Domain, State
from ftamp.pntc.options import BuildOptions
from ftamp.pntc.provenance import Binding, Provenance, Trace
from ftamp.pntc.rules import STUTTER_SAFE_RULES

__all__ = ["PNTCGraph", "trace_back", "stutter_invariant", "merge_stutter", "STUTTER_SAFE_RULES"]


@dataclass(frozen=True, eq=False)
class PNTCGraph:
    """A PNTC factored NLP with the provenance of each factor (``bindings``: factor object →
    its binding, in the order the factors were emitted)."""

    nlp: FactoredNLP
    bindings: Mapping[Factor, Binding]
    states: list[State]
    options: BuildOptions
    domain: Domain

    @property
    def K(self) -> int:
        return len(self.states) - 1

    def binding(self, f: Factor) -> Binding:
        return self.bindings[f]

    def origin(self, f: Factor) -> Provenance:
        """The provenance of factor ``f`` (of this graph or of any subgraph of it)."""
        return self.bindings[f].provenance

    def factors_by_rule(self, rule: str) -> list[Factor]:
        return [f for f in self.nlp.factors if self.origin(f).rule == rule]

    def span(self, f: Factor) -> tuple[int, int]:
        """(first, last) step that factor ``f`` reads: its facts and the steps of its
        variables."""
        return self.origin(f).span

    def window(self, first: int, last: int, nlp: FactoredNLP | None = None) -> FactoredNLP:
        """The factors of ``nlp`` (a subgraph of this graph; the whole graph by default) whose
        span lies inside steps first..last, and the variables they touch. Anchored factors are
        kept: a window starting at 0 needs them, and one starting later holds none of them
        (they read step 0)."""
        nlp = self.nlp if nlp is None else nlp

        def inside(f):
            lo, hi = self.span(f)
            return first <= lo and hi <= last
        return nlp.subgraph(inside)

    def trace(self, factors: Iterable[Factor], *, repeat: bool = True, merge: bool = True) -> Trace:
        """The sequence of partial states that generates the subgraph of ``factors``.

        ``repeat``: allow a stutter-invariant subgraph to be forbidden with repeats
        (:func:`stutter_invariant`); ``merge``: then hold each run of equal partial states once
        where that is sound (:func:`merge_stutter`). One pass over the factors."""
        scan = _Scan(self, factors)
        offset, seq = scan.sequence()
        rep = repeat and scan.safe
        if rep and merge:
            seq = _merge(seq, offset, scan.links)
        return Trace(offset, tuple(seq), scan.anchored, rep)


class _Scan:
    """One pass over a subgraph's factors: the facts per step, the steps read, whether any
    factor is anchored, whether all are stutter-safe, and the steps each factor that is not a
    stutter tie spans."""

    def __init__(self, graph, factors: Iterable[Factor]):
        self.per_step: dict[int, dict[str, str]] = {}
        self.steps: list[int] = []
        self.anchored = False
        self.safe = True
        self.links: list[set[int]] = []
        for f in factors:
            o = graph.origin(f)
            self.anchored |= o.anchored
            self.safe = self.safe and o.stutter_safe
            read = [o.step, o.last_step]
            for k, facts in o.facts:
                self.per_step.setdefault(k, {}).update(dict(facts))
                read.append(k)
            self.steps.extend(read)
            if not o.stutter_tie:
                self.links.append(set(read))

    def sequence(self) -> tuple[int, list[State]]:
        if not self.steps:
            return 0, []
        lo, hi = min(self.steps), max(self.steps)
        return lo, [self.per_step.get(k, {}) for k in range(lo, hi + 1)]


def _merge(seq: Sequence[State], offset: int, links: list[set[int]]) -> list[State]:
    out = [dict(seq[0])] if seq else []
    for i in range(1, len(seq)):
        k = offset + i
        if seq[i] == seq[i - 1] and not any(k - 1 in s and k in s for s in links):
            continue
        out.append(dict(seq[i]))
    return out


def stutter_invariant(graph: PNTCGraph, factors: Iterable[Factor]) -> bool:
    """True when the subgraph's infeasibility carries over to every state sequence that holds
    each of its partial states for one *or more* consecutive steps (unrelated actions
    interleaved), so the conflict may be forbidden with ``repeat=True``.

    Argument: let p_l hold at steps a..b instead of once. A solution of the longer graph gives
    one of the original by keeping, for step l, the variables of step a (the first of the run):
    ``kin`` at a transition k → k+1 reads the configurations and parent chains of step k+1 (the
    first step of the next run) and the relative poses x_k, x_{k+1}, which ``equal`` ties
    across a run; ``push_direction`` reads the tool at the first push step and the object at
    the first step after it; ``equal`` and ``base_fixed`` are transitive; every other keyframe
    rule is a factor of one step (its facts may cover a run: ``push_support``). Trajectory
    rules (phases between consecutive keyframes) are not, and unknown rules count as unsafe.
    """
    return all(graph.origin(f).stutter_safe for f in factors)


def merge_stutter(graph: PNTCGraph, factors: Iterable[Factor], offset: int,
                  seq: Sequence[State]) -> list[State]:
    """``seq`` (the trace of a stutter-invariant subgraph starting at step ``offset``) with
    each run of equal consecutive partial states held once, where that is sound.

    A conflict found in a plan that interleaves unrelated actions repeats a partial state
    ("M holds B1, parked" while F moves B2); forbidden with ``repeat=True`` it still asks for
    the repeats, i.e. for at least that many steps, so the same conflict is found again in the
    plan that holds the state once. Merging p_j = p_{j+1} is sound when every factor whose
    facts or variables span both steps j and j+1 is ``equal`` or ``base_fixed``: a solution
    of the merged graph gives one of the original by copying step j's variables to step j+1
    (the factors of step j+1 alone are those of step j, generated by the same facts; the ties
    hold between copies; the transition out of j+1 reads copies of step j). So the original's
    infeasibility carries over, and by :func:`stutter_invariant` to any repetition count.
    Call only for stutter-invariant subgraphs (``repeat=True``)."""
    return _merge(seq, offset, _Scan(graph, factors).links)


def trace_back(graph: PNTCGraph, factors: Iterable[Factor]) -> tuple[int, list[State], bool]:
    """The sequence of partial states that generates a subgraph: (offset l_0, [p_0..p_L],
    anchored). p_i collects the facts used at step l_0 + i by the given factors."""
    scan = _Scan(graph, factors)
    offset, seq = scan.sequence()
    return offset, seq, scan.anchored
