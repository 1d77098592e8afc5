"""The factored NLP to sample from: a compacted keyframe NLP and its assignment structure.

``SamplingProblem.from_plan(domain, plan)`` builds PNTC's graph of the plan, keeps its keyframes
(:func:`ftamp.pntc.relax.keyframes_nlp`: no trajectories) and compacts it
(:func:`ftamp.nlp.compact`: Ref-fixed variables substituted, Equal-tied ones merged), which is
the minimal representation the chapter samples on. :meth:`SamplingProblem.check` evaluates every
factor of the *uncompacted* keyframe NLP at a full sample, independently of the solver that
produced it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ftamp.errors import InputError
from ftamp.nlp.compact import CompactedNLP, compact
from ftamp.nlp.factor import EvalContext, Kind
from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.values import Values
from ftamp.sampling.structure import AssignmentStructure

__all__ = ["SamplingProblem", "SampleCheck", "parse_plan"]


def parse_plan(plan: str | Sequence[str]) -> list[str]:
    """``"pick B Q B_init;place B Q red_table"`` (or a list) → the list of actions."""
    steps = [a.strip() for a in plan.split(";")] if isinstance(plan, str) else [str(a).strip() for a in plan]
    steps = [a for a in steps if a]
    if not steps:
        raise InputError("empty plan", field="plan", value=plan)
    return steps


@dataclass(frozen=True)
class SampleCheck:
    """A full sample evaluated on every factor of the keyframe NLP (and every bound)."""

    #: the largest violation of any factor or variable bound
    max_violation: float
    #: the factor (or ``bounds(key)``) where it is largest
    worst: str
    #: max_violation ≤ the tolerance it was checked against
    ok: bool


class SamplingProblem:
    """``original``: the keyframe NLP; ``compacted``: its compaction; ``nlp``: the minimal graph
    whose variables are assigned; ``structure``: its :class:`AssignmentStructure`."""

    def __init__(self, original: FactoredNLP, name: str = ""):
        self.name = name or original.name
        self.original = original
        self.compacted: CompactedNLP = compact(original)
        self.nlp: FactoredNLP = self.compacted.nlp
        if not self.nlp.variables:
            raise InputError("every variable of this NLP is fixed: nothing to sample",
                             field="nlp", value=self.name)
        self.structure = AssignmentStructure.from_nlp(self.nlp, name=self.name)

    @classmethod
    def from_nlp(cls, nlp: FactoredNLP, name: str = "") -> "SamplingProblem":
        return cls(nlp, name)

    @classmethod
    def from_plan(cls, domain, plan: str | Sequence[str], name: str = "") -> "SamplingProblem":
        """The keyframe NLP of ``plan`` (operator names) in ``domain`` (a :class:`~ftamp.pntc.Domain`)."""
        from ftamp.pntc import build_graph
        from ftamp.pntc.relax import keyframes_nlp

        steps = parse_plan(plan)
        graph = build_graph(domain, steps)
        return cls(keyframes_nlp(graph), name or "; ".join(steps))

    # -- checking ------------------------------------------------------------------------------
    def check(self, values: Mapping[str, np.ndarray], tol: float) -> SampleCheck:
        """Evaluate every factor of the uncompacted keyframe NLP and every variable bound at
        the full sample ``values`` (keys of :attr:`nlp`)."""
        missing = [k for k in self.nlp.keys if k not in values]
        if missing:
            raise InputError("a full sample needs a value for every variable", field="values",
                             value=missing)
        full = self.compacted.expand(values)
        worst, name = 0.0, ""
        for f in self.original.factors:
            if f.kind is Kind.COST:
                continue
            r, _ = f.evaluate([full[k] for k in f.keys], False, EvalContext(False))
            r = np.asarray(r, dtype=float)
            v = f.violation(r) if np.all(np.isfinite(r)) else float("inf")
            if v > worst or not name:
                worst, name = v, f.name
        for var in self.original.variables:
            x = full[var.key]
            v = float(max(np.max(var.lower - x), np.max(x - var.upper), 0.0))
            if v > worst:
                worst, name = v, f"bounds({var.key})"
        return SampleCheck(float(worst), name, bool(worst <= tol))

    def __repr__(self) -> str:
        return f"SamplingProblem({self.name!r}, {self.structure!r})"
