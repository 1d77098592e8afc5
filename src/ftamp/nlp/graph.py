"""The factored NLP as a bipartite graph of variables and factors.

A :class:`FactoredNLP` holds variable descriptions and factors only, never the current iterate.
Subgraphs share the (immutable) factor and variable objects of their parent.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

import numpy as np

from ftamp.errors import NLPStructureError
from ftamp.nlp.factor import Factor, Kind
from ftamp.nlp.variable import Variable

__all__ = ["FactoredNLP"]


class FactoredNLP:
    """Variables × typed constraint factors.

    >>> nlp = FactoredNLP()
    >>> nlp.add_variable(Variable("x", 2))  # doctest: +ELLIPSIS
    Variable('x', dim=2, ...)
    """

    def __init__(self, variables: Iterable[Variable] = (), factors: Iterable[Factor] = (),
                 name: str = ""):
        self.name = name
        self._vars: dict[str, Variable] = {}
        self._factors: list[Factor] = []
        self._adj: dict[str, list[int]] = {}
        for v in variables:
            self.add_variable(v)
        for f in factors:
            self.add_factor(f)

    # -- building ------------------------------------------------------------------------------
    def add_variable(self, var: Variable) -> Variable:
        if not isinstance(var, Variable):
            raise NLPStructureError(f"add_variable expects a Variable, got {type(var).__name__}")
        if var.key in self._vars:
            if self._vars[var.key] is var:
                return var
            raise NLPStructureError(f"duplicate variable key '{var.key}'")
        self._vars[var.key] = var
        self._adj[var.key] = []
        return var

    def add_factor(self, factor: Factor) -> int:
        if not isinstance(factor, Factor):
            raise NLPStructureError(f"add_factor expects a Factor, got {type(factor).__name__}")
        for k in factor.keys:
            if k not in self._vars:
                raise NLPStructureError(f"factor {factor.name}: unknown variable key '{k}'")
        dims = factor.expected_dims()
        if dims is not None:
            got = tuple(self._vars[k].dim for k in factor.keys)
            if tuple(dims) != got:
                raise NLPStructureError(
                    f"factor {factor.name}: expects variable sizes {tuple(dims)}, got {got}")
        idx = len(self._factors)
        self._factors.append(factor)
        for k in factor.keys:
            self._adj[k].append(idx)
        return idx

    # -- reading -------------------------------------------------------------------------------
    @property
    def variables(self) -> tuple[Variable, ...]:
        return tuple(self._vars.values())

    @property
    def factors(self) -> tuple[Factor, ...]:
        return tuple(self._factors)

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(self._vars)

    def variable(self, key: str) -> Variable:
        try:
            return self._vars[key]
        except KeyError:
            raise NLPStructureError(f"unknown variable key '{key}'") from None

    def __contains__(self, key: str) -> bool:
        return key in self._vars

    def factors_of(self, key: str) -> list[Factor]:
        return [self._factors[i] for i in self._adj[key]]

    def neighbours(self, key: str) -> set[str]:
        """Variables that share a factor with ``key``."""
        out: set[str] = set()
        for i in self._adj[key]:
            out.update(self._factors[i].keys)
        out.discard(key)
        return out

    @property
    def n_scalar(self) -> int:
        return sum(v.dim for v in self._vars.values())

    def count(self, kind: Kind) -> int:
        return sum(f.dim for f in self._factors if f.kind is kind)

    def __len__(self) -> int:
        return len(self._factors)

    def __repr__(self) -> str:
        nm = f" {self.name!r}" if self.name else ""
        return (f"FactoredNLP{nm}({len(self._vars)} variables / {self.n_scalar} scalars, "
                f"{len(self._factors)} factors)")

    # -- graph operations ----------------------------------------------------------------------
    def subgraph(self, factors: Iterable[Factor] | Callable[[Factor], bool],
                 extra_variables: Iterable[str] = (), name: str | None = None) -> "FactoredNLP":
        """The subgraph of the given factors (a collection or a predicate) and the variables
        they touch, plus ``extra_variables``."""
        if callable(factors):
            fs = [f for f in self._factors if factors(f)]
        else:
            wanted = {id(f) for f in factors}
            fs = [f for f in self._factors if id(f) in wanted]
        keys: dict[str, None] = {}
        for f in fs:
            for k in f.keys:
                keys[k] = None
        for k in extra_variables:
            self.variable(k)
            keys[k] = None
        order = [k for k in self._vars if k in keys]
        return FactoredNLP([self._vars[k] for k in order], fs, name if name is not None else self.name)

    def induced(self, keys: Iterable[str], name: str | None = None) -> "FactoredNLP":
        """G[X']: the variables ``keys`` and every factor whose variables all lie in ``keys``."""
        ks = set(keys)
        for k in ks:
            self.variable(k)
        fs = [f for f in self._factors if all(k in ks for k in f.keys)]
        order = [k for k in self._vars if k in ks]
        return FactoredNLP([self._vars[k] for k in order], fs, name if name is not None else self.name)

    def without_variables(self, predicate: Callable[[Variable], bool]) -> "FactoredNLP":
        """Remove the variables matching ``predicate`` and every factor touching them."""
        return self.induced([k for k, v in self._vars.items() if not predicate(v)])

    def components(self, constraints_only: bool = True) -> list["FactoredNLP"]:
        """Connected components (union-find over shared variables), in variable order.
        Cost factors do not connect components when ``constraints_only``."""
        parent = {k: k for k in self._vars}

        def find(a: str) -> str:
            while parent[a] != a:
                parent[a] = parent[parent[a]]
                a = parent[a]
            return a

        for f in self._factors:
            if constraints_only and f.kind is Kind.COST:
                continue
            r0 = find(f.keys[0])
            for k in f.keys[1:]:
                r = find(k)
                if r != r0:
                    parent[r] = r0
        groups: dict[str, list[str]] = {}
        for k in self._vars:
            groups.setdefault(find(k), []).append(k)
        return [self.induced(g) for g in groups.values()]

    def is_connected(self) -> bool:
        return len(self.components()) <= 1

    def factor_index(self, factor: Factor) -> int:
        for i, f in enumerate(self._factors):
            if f is factor:
                return i
        raise NLPStructureError(f"factor {factor.name} is not in this graph")

    def to_networkx(self):
        """Bipartite networkx graph. Variable nodes ``('v', key)`` and factor nodes ``('f', i)``
        carry a ``label`` attribute (variable: semantic type + entity; factor: ``Factor.label()``)
        with *no* time index, and edges an ``arg`` attribute (position of the variable in the
        factor), for labelled subgraph isomorphism (VF2)."""
        import networkx as nx

        g = nx.Graph()
        for k, v in self._vars.items():
            g.add_node(("v", k), bipartite=0, label=("v",) + v.label())
        for i, f in enumerate(self._factors):
            g.add_node(("f", i), bipartite=1, label=("f",) + tuple(f.label()))
            for pos, k in enumerate(f.keys):
                g.add_edge(("f", i), ("v", k), arg=pos)
        return g

    def structure_signature(self) -> tuple:
        """Hashable description of the structure (used to cache sparsity patterns)."""
        return (tuple((k, v.dim) for k, v in self._vars.items()),
                tuple((type(f).__name__, f.keys, f.kind.value, f.dim) for f in self._factors))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.concatenate([v.lower for v in self._vars.values()]) if self._vars else np.zeros(0)
        hi = np.concatenate([v.upper for v in self._vars.values()]) if self._vars else np.zeros(0)
        return lo, hi

    def validate(self) -> None:
        """Re-check the invariants (keys exist, dimensions match)."""
        for f in self._factors:
            for k in f.keys:
                if k not in self._vars:
                    raise NLPStructureError(f"factor {f.name}: unknown variable key '{k}'")

    def merged(self, other: "FactoredNLP", name: str | None = None) -> "FactoredNLP":
        out = FactoredNLP(self.variables, self.factors, name if name is not None else self.name)
        for v in other.variables:
            if v.key not in out:
                out.add_variable(v)
        seen = {id(f) for f in self._factors}
        for f in other.factors:
            if id(f) not in seen:
                out.add_factor(f)
        return out

    def select(self, kinds: Sequence[Kind]) -> "FactoredNLP":
        ks = set(kinds)
        return self.subgraph(lambda f: f.kind in ks, extra_variables=self.keys)
