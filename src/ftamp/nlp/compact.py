"""The compacted (minimal) form of a factored NLP: fixed variables removed, equal ones merged.

PNTC builds a *non-minimal* graph on purpose (the initial state as Ref-fixed variables, an Equal
factor for every object that does not move). Before a solve, or for learning on the minimal
structure (thesis ch. 6 and 8), variables fixed by a full :class:`Ref` are substituted as
constants and variables tied by :class:`Equal` are merged into one representative.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ftamp.nlp.factor import EvalContext, Equal, Factor, Kind, Ref
from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.values import Values
from ftamp.nlp.variable import Variable

__all__ = ["CompactedNLP", "compact", "BoundFactor"]


class BoundFactor(Factor):
    """A factor with some variables replaced by constants and others renamed (merged).

    Jacobian blocks of original variables that map to the same representative are summed."""

    __slots__ = ("inner", "_plan", "_const", "_nfree", "_src", "_injective")

    def __init__(self, inner: Factor, rep: Mapping[str, str], fixed: Mapping[str, np.ndarray]):
        keys: list[str] = []
        plan: list[int] = []  # for each inner arg: index into new keys, or -1 if constant
        for k in inner.keys:
            if k in fixed:
                plan.append(-1)
                continue
            r = rep.get(k, k)
            if r not in keys:
                keys.append(r)
            plan.append(keys.index(r))
        self.inner = inner
        self._plan = plan
        self._const = {i: np.asarray(fixed[k], dtype=float) for i, k in enumerate(inner.keys) if k in fixed}
        self._nfree = len(keys)
        #: per new key, the inner arguments it feeds; injective: one each (no sums needed)
        self._src = [[i for i, p in enumerate(plan) if p == j] for j in range(len(keys))]
        self._injective = all(len(s) == 1 for s in self._src)
        super().__init__(keys, inner.kind, inner.dim, name=inner.name,
                         n_eq=inner.n_eq if inner.kind is Kind.MIXED else None)

    @property
    def ftype(self) -> str:  # type: ignore[override]
        return self.inner.ftype

    def label(self) -> tuple:
        return self.inner.label()

    def _args(self, xs):
        return [self._const[i] if p < 0 else xs[p] for i, p in enumerate(self._plan)]

    def _map(self, xs, r, Js, jac):
        if not jac:
            return r, None
        if self._injective:
            return r, [Js[s[0]] for s in self._src]
        out = []
        for s in self._src:
            J = Js[s[0]]
            for i in s[1:]:
                J = J + Js[i]
            out.append(J)
        return r, out

    def evaluate(self, xs, jac, ctx):
        r, Js = self.inner.evaluate(self._args(xs), jac, ctx)
        return self._map(xs, r, Js, jac)

    @staticmethod
    def evaluate_many(factors, xs_list, jac, ctx):
        """Batched evaluation, regrouped by the wrapped factors' types (keeps e.g. the
        vectorised collision evaluation working on the compacted graph)."""
        out = [None] * len(factors)
        groups: dict[type, list[int]] = {}
        for i, f in enumerate(factors):
            groups.setdefault(type(f.inner), []).append(i)
        for cls, idx in groups.items():
            args = [factors[i]._args(xs_list[i]) for i in idx]
            if hasattr(cls, "evaluate_many") and len(idx) > 1:
                res = cls.evaluate_many([factors[i].inner for i in idx], args, jac, ctx)
            else:
                res = [factors[i].inner.evaluate(a, jac, ctx) for i, a in zip(idx, args)]
            for i, (r, Js) in zip(idx, res):
                out[i] = factors[i]._map(xs_list[i], r, Js, jac)
        return out

    def jacobian_columns(self):
        jc = self.inner.jacobian_columns()
        if jc is None:
            return None
        cols: list = [set() for _ in range(self._nfree)]
        dense = [False] * self._nfree
        for i, p in enumerate(self._plan):
            if p < 0:
                continue
            if jc[i] is None:
                dense[p] = True
            else:
                cols[p].update(jc[i])
        return tuple(None if dense[j] else sorted(cols[j]) for j in range(self._nfree))


@dataclass
class CompactedNLP:
    """``nlp``: the minimal graph; ``fixed``: substituted constants; ``rep``: original key →
    representative key; ``constant_violation``: violation of factors that lost every variable
    (e.g. two fixed values tied by an Equal) — positive means the original is infeasible."""

    #: the graph that was compacted
    original: FactoredNLP
    #: the minimal graph
    nlp: FactoredNLP
    #: values of the variables substituted as constants
    fixed: Values
    #: original key → representative key (merged variables)
    rep: dict[str, str]
    #: the largest violation of factors that lost every variable (> tol: infeasible)
    constant_violation: float
    #: per original factor: its index in ``nlp``, or −1 (merged away, a full Ref, or constant)
    index: tuple[int, ...] = ()
    #: per original factor that lost every variable: (violation, cost) at the fixed values
    constants: dict[int, tuple[float, float]] | None = None

    def violations(self, values: Mapping[str, np.ndarray], compact_violations) -> tuple[np.ndarray, float]:
        """Per original factor, its violation at ``self.expand(values)``, and the total cost
        there, given ``values`` of the compacted graph and its factors' violations at them (a
        factor and its compacted form see the same arguments: the same numbers). Evaluated
        here: the factors merged away (Equal), the full Refs and the cost factors, all cheap;
        the others' violations are taken over — no evaluation of the whole original graph."""
        full = None
        out = np.zeros(len(self.index))
        consts = self.constants or {}
        ctx = EvalContext(False)
        for i, (f, j) in enumerate(zip(self.original.factors, self.index)):
            if j >= 0:
                out[i] = compact_violations[j]
            elif i in consts:
                out[i] = consts[i][0]
            else:
                if full is None:
                    full = self.expand(values)
                r, _ = f.evaluate([full[k] for k in f.keys], False, ctx)
                out[i] = f.violation(np.asarray(r))
        cost = sum(c for _, c in consts.values())
        for f in self.nlp.factors:
            if f.kind is Kind.COST:
                r, _ = f.evaluate([values[k] for k in f.keys], False, ctx)
                r = np.asarray(r, dtype=float)
                cost += float(r @ r)
        return out, float(cost)

    def expand(self, values: Mapping[str, np.ndarray]) -> Values:
        """Values of every variable of the original graph from values of the compacted one."""
        out = Values()
        for v in self.original.variables:
            k = v.key
            if k in self.fixed:
                out[k] = self.fixed[k]
            else:
                out[k] = values[self.rep.get(k, k)]
        return out


def compact(nlp: FactoredNLP) -> CompactedNLP:
    """Remove Ref-fixed variables (full Ref only) and merge Equal-tied variables."""
    parent = {k: k for k in nlp.keys}

    def find(a: str) -> str:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    order = {k: i for i, k in enumerate(nlp.keys)}
    for f in nlp.factors:
        if isinstance(f, Equal):
            a, b = find(f.keys[0]), find(f.keys[1])
            if a != b:
                if order[a] > order[b]:
                    a, b = b, a
                parent[b] = a
    groups: dict[str, list[str]] = {}
    for k in nlp.keys:
        groups.setdefault(find(k), []).append(k)

    # fixed values: a full Ref on any member fixes its whole group
    ref_value: dict[str, np.ndarray] = {}
    constant_violation = 0.0
    for f in nlp.factors:
        if isinstance(f, Ref) and f.idx is None:
            g = find(f.keys[0])
            if g in ref_value:
                constant_violation = max(constant_violation,
                                         float(np.max(np.abs(ref_value[g] - f.value))))
            else:
                ref_value[g] = f.value
    fixed = Values()
    for g, members in groups.items():
        if g in ref_value:
            for k in members:
                fixed[k] = ref_value[g]
    rep = {k: find(k) for k in nlp.keys if k not in fixed}

    new_vars: list[Variable] = []
    for g, members in groups.items():
        if g in ref_value:
            continue
        v0 = nlp.variable(g)
        lo = np.max([nlp.variable(k).lower for k in members], axis=0)
        hi = np.min([nlp.variable(k).upper for k in members], axis=0)
        if len(members) == 1 or (np.array_equal(lo, v0.lower) and np.array_equal(hi, v0.upper)):
            new_vars.append(v0)
        else:
            new_vars.append(Variable(v0.key, v0.dim, v0.vtype, v0.entity, v0.time, lo, hi,
                                     v0.init_center, v0.init_scale, v0.rotvec_slices, dict(v0.meta)))
    out = FactoredNLP(new_vars, name=nlp.name)
    constants: dict[type, list[tuple[int, Factor]]] = {}
    index: list[int] = []
    for i, f in enumerate(nlp.factors):
        index.append(-1)
        if isinstance(f, Equal) and find(f.keys[0]) == find(f.keys[1]):
            continue  # merged away (or both fixed: checked through ref_value)
        if isinstance(f, Ref) and f.idx is None:
            continue
        if all(k in fixed for k in f.keys):
            constants.setdefault(type(f), []).append((i, f))
            continue
        index[-1] = len(out.factors)
        if any(k in fixed or rep.get(k, k) != k for k in f.keys):
            out.add_factor(BoundFactor(f, rep, fixed))
        else:
            out.add_factor(f)
    const = _constant_factors(constants, fixed)
    constant_violation = max([constant_violation] + [v for v, _ in const.values()])
    return CompactedNLP(nlp, out, fixed, rep, constant_violation, tuple(index), const)


def _constant_factors(constants: dict[type, list[tuple[int, Factor]]],
                      fixed: Values) -> dict[int, tuple[float, float]]:
    """(violation, cost) of each factor that lost every variable, evaluated once at the fixed
    values — per class through ``evaluate_once`` where it has one (e.g. collision factors
    between fixed bodies: one vectorised pass, no compiled batch for a single evaluation)."""
    ctx = EvalContext(False)
    out: dict[int, tuple[float, float]] = {}
    for cls, items in constants.items():
        fs = [f for _, f in items]
        xs_list = [[fixed[k] for k in f.keys] for f in fs]
        once = getattr(cls, "evaluate_once", None)
        if once is not None:
            res = once(fs, xs_list, False, ctx)
        else:
            res = [f.evaluate(xs, False, ctx) for f, xs in zip(fs, xs_list)]
        for (i, f), (r, _) in zip(items, res):
            r = np.asarray(r, dtype=float)
            cost = float(r @ r) if f.kind is Kind.COST else 0.0
            out[i] = (f.violation(r), cost)
    return out
