"""Assignment states, transitions and their pruning (thesis ch. 6, "Sequential Sampling in
Factored-NLPs as a Markov Decision Process" and "Pruning the Sampling Tree").

An *assignment state* ``w`` is the set of variables of a (compacted) factored NLP that already
have values; a *transition* ``w → w'`` (``w ⊂ w'``) assigns the new variables ``w' \\ w``
conditioned on the fixed ones, on the subproblem of the factors whose variables all lie in
``w'``. With ``N`` variables there are ``3^N − 2^N`` transitions. States are bit masks here
(bit ``i`` = variable ``i`` of :attr:`AssignmentStructure.keys`).

The structure only needs, per variable, its degrees of freedom and, per factor, its variables
and its number of equality rows. The numbers this module takes from a :class:`FactoredNLP`:

* degrees of freedom of a variable = its size: a robot configuration ``robot_conf`` its ``nq``
  (7 for a Panda, 10 for the mobile Panda), an object pose ``object_pose`` and a relative pose
  ``relative_pose`` 6 (position + rotation vector: our object poses are full SE(3) poses, also
  where the chapter's ``p`` is an absolute *position*), anything else its size;
* equality rows of a factor = :attr:`Factor.n_eq`: ``Kin`` 6, ``TwoFingerGrasp`` 3, ``TopGrasp``
  6, ``TouchGrasp`` 1, ``Pose`` (``PlaceOn``) 3, a partial ``Ref`` its fixed entries,
  ``Collision`` and the other inequalities 0.

Three pruning rules (:class:`PruningRules`), each a reason in :class:`PruneReason`:

* **zero probability of success** — the new equality rows (rows of the factors inside ``w'``
  that touch a new variable) are not *structurally independent* in the new degrees of freedom:
  for some subset ``S`` of the new variables, the rows of the factors whose new variables all lie
  in ``S`` outnumber the degrees of freedom of ``S`` (Hall's condition for a matching of every
  row to its own degree of freedom; ``S`` = all new variables is the chapter's "more new
  equality constraints than new degrees of freedom"). Example: with the pick configuration
  ``q_1`` fixed, a grasp ``t`` has its 6 Kin rows and its Grasp rows on its own 6 DOF,
  whatever else is sampled with it;
* **equivalence under conditional independence** — the new variables fall apart into groups
  that no factor of the subproblem connects (paths through assigned variables are cut): the
  joint operation is then the same as assigning the groups one after the other, which other
  transitions already do. ``independence="graph"`` uses the chapter's literal wording instead
  (cut only where every path in the whole graph contains an assigned variable);
* **dead ends** — a transition that lies on no path from ``∅`` to the full assignment (its
  target cannot reach it, or its source cannot be reached) never contributes to a full sample.

With the thesis' dimensions these three rules reproduce its table exactly
(``tests/sampling/test_pruning.py``).
"""

from __future__ import annotations

import enum
import hashlib
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

from ftamp.errors import InputError
from ftamp.nlp.graph import FactoredNLP

__all__ = ["VariableSpec", "FactorSpec", "PruningRules", "PruneReason", "AssignmentStructure",
           "TransitionGraph", "MAX_VARIABLES"]

#: the most variables a structure enumerates (3^14 − 2^14 ≈ 4.8 M transitions)
MAX_VARIABLES = 14


@dataclass(frozen=True)
class VariableSpec:
    """A variable as the assignment structure sees it: key, semantic type, degrees of freedom."""

    key: str
    kind: str
    dof: int


@dataclass(frozen=True)
class FactorSpec:
    """A factor as the assignment structure sees it: type, variables, equality rows."""

    ftype: str
    keys: tuple[str, ...]
    n_eq: int
    name: str = ""


class PruneReason(enum.Enum):
    ZERO_PROBABILITY = "zero_probability"   #: new equality rows not independent in the new DOF
    INDEPENDENT = "independent"             #: the new variables are conditionally independent
    DEAD_END = "dead_end"                   #: on no path from the empty to the full assignment


@dataclass(frozen=True)
class PruningRules:
    """Which pruning rules apply (all on by default; all off = the complete transitions)."""

    #: prune transitions whose new equality rows exceed the new DOF on some subset (True)
    zero_probability: bool = True
    #: ``"subproblem"``: the new variables must be connected by the factors inside ``w'``
    #: through new variables; ``"graph"``: by any path of unassigned variables; ``"none"``
    independence: str = "subproblem"
    #: keep only transitions on a path from the empty to the full assignment (True)
    dead_ends: bool = True

    def __post_init__(self) -> None:
        if self.independence not in ("subproblem", "graph", "none"):
            raise InputError("independence must be 'subproblem', 'graph' or 'none'",
                             field="independence", value=self.independence)

    @classmethod
    def none(cls) -> "PruningRules":
        return cls(zero_probability=False, independence="none", dead_ends=False)


@dataclass(frozen=True)
class TransitionGraph:
    """The transitions left after pruning: ``successors[w]`` lists the targets ``w'`` of
    ``w`` (masks, in increasing order); ``pruned`` counts the transitions each rule removed
    (a transition counts under the first rule that removes it, in the order of
    :class:`PruneReason`)."""

    structure: "AssignmentStructure"
    rules: PruningRules
    successors: Mapping[int, tuple[int, ...]]
    pruned: Mapping[PruneReason, int]
    complete: int

    @property
    def n_transitions(self) -> int:
        return sum(len(v) for v in self.successors.values())

    @property
    def states(self) -> tuple[int, ...]:
        """Every state on some kept transition (sorted)."""
        out = set(self.successors)
        for v in self.successors.values():
            out.update(v)
        return tuple(sorted(out))

    def transitions(self) -> list[tuple[int, int]]:
        return [(w, t) for w in sorted(self.successors) for t in self.successors[w]]

    def __contains__(self, edge: tuple[int, int]) -> bool:
        w, t = edge
        return t in self.successors.get(w, ())

    def describe(self, edge: tuple[int, int]) -> str:
        w, t = edge
        s = self.structure
        return f"{s.describe(w)} -> {s.describe(t & ~w)}"


def _popcount(m: int) -> int:
    return bin(m).count("1")


class AssignmentStructure:
    """The variables to assign and the factors that bind them, as bit masks.

    Build it with :meth:`from_nlp` (a compacted keyframe NLP) or :meth:`from_spec` (a graph
    given by names, e.g. the thesis figures). Immutable."""

    def __init__(self, variables: Sequence[VariableSpec], factors: Sequence[FactorSpec],
                 name: str = ""):
        if not variables:
            raise InputError("an assignment structure needs at least one variable",
                             field="variables", value=0)
        if len(variables) > MAX_VARIABLES:
            raise InputError(f"at most {MAX_VARIABLES} variables can be enumerated "
                             f"(3^N transitions)", field="variables", value=len(variables))
        keys = [v.key for v in variables]
        if len(set(keys)) != len(keys):
            raise InputError("duplicate variable keys", field="variables", value=keys)
        for v in variables:
            if isinstance(v.dof, bool) or not isinstance(v.dof, int) or v.dof < 0:
                raise InputError("degrees of freedom must be a non-negative integer",
                                 field=f"variables.{v.key}.dof", value=v.dof)
        index = {k: i for i, k in enumerate(keys)}
        for f in factors:
            for k in f.keys:
                if k not in index:
                    raise InputError("factor on an unknown variable", field=f"factors.{f.name or f.ftype}",
                                     value=k)
            if f.n_eq < 0:
                raise InputError("equality rows must be non-negative",
                                 field=f"factors.{f.name or f.ftype}.n_eq", value=f.n_eq)
        self.name = name
        self.variables: tuple[VariableSpec, ...] = tuple(variables)
        self.factors: tuple[FactorSpec, ...] = tuple(factors)
        self.keys: tuple[str, ...] = tuple(keys)
        self.index: dict[str, int] = index
        self.n = len(keys)
        self.full = (1 << self.n) - 1
        self.factor_masks: tuple[int, ...] = tuple(self.mask(f.keys) for f in factors)
        # DOF of every subset of variables (2^N entries, N ≤ MAX_VARIABLES)
        table = [0] * (1 << self.n)
        for m in range(1, 1 << self.n):
            low = m & -m
            table[m] = table[m ^ low] + variables[low.bit_length() - 1].dof
        self._dof = table

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def from_nlp(cls, nlp: FactoredNLP, name: str | None = None) -> "AssignmentStructure":
        """Variables (DOF = size) and factors (equality rows = ``n_eq``) of ``nlp``, which
        should be the compacted one (fixed variables removed, equal ones merged).

        A unary equality factor identical to an earlier one — same type, same label (its
        parameters: support, grasp model, …) on the same variable — adds no rows (``n_eq`` 0):
        merging equal variables leaves one copy per keyframe, e.g. an object's placement on
        the floor at every keyframe it rests there, and the same rows twice are not two
        constraints (the thesis' graphs keep one)."""
        vs = [VariableSpec(v.key, v.vtype, int(v.dim)) for v in nlp.variables]
        fs, seen = [], set()
        for f in nlp.factors:
            n_eq = int(f.n_eq)
            if n_eq and len(f.keys) == 1:
                sig = (f.ftype, repr(f.label()), tuple(f.keys))
                if sig in seen:
                    n_eq = 0
                seen.add(sig)
            fs.append(FactorSpec(f.ftype, tuple(f.keys), n_eq, f.name))
        return cls(vs, fs, nlp.name if name is None else name)

    @classmethod
    def from_spec(cls, variables: Iterable[tuple[str, str]], factors: Iterable[tuple[str, Sequence[str]]],
                  dof: Mapping[str, int], eq_rows: Mapping[str, int], name: str = "") -> "AssignmentStructure":
        """A structure from names: ``variables`` as (key, kind), ``factors`` as (type, keys);
        ``dof`` per variable kind and ``eq_rows`` per factor type (types not listed: 0)."""
        vs = []
        for key, kind in variables:
            if kind not in dof:
                raise InputError("no degrees of freedom given for this variable kind",
                                 field=f"dof.{kind}", value=key)
            vs.append(VariableSpec(key, kind, int(dof[kind])))
        fs = [FactorSpec(t, tuple(keys), int(eq_rows.get(t, 0)), f"{t}({','.join(keys)})")
              for t, keys in factors]
        return cls(vs, fs, name)

    # -- masks -------------------------------------------------------------------------------
    def mask(self, keys: Iterable[str]) -> int:
        m = 0
        for k in keys:
            try:
                m |= 1 << self.index[k]
            except KeyError:
                raise InputError("unknown variable", field="keys", value=k) from None
        return m

    def keys_of(self, mask: int) -> tuple[str, ...]:
        return tuple(k for i, k in enumerate(self.keys) if mask >> i & 1)

    def describe(self, mask: int) -> str:
        return "{" + ",".join(self.keys_of(mask)) + "}"

    def dof(self, mask: int) -> int:
        return self._dof[mask]

    @property
    def complete_transitions(self) -> int:
        """3^N − 2^N: the pairs ``w ⊂ w'`` of assignment states."""
        return 3 ** self.n - 2 ** self.n

    def signature(self) -> str:
        """A hash of the structure (variable keys, kinds, DOF; factor types, keys, rows): two
        problem instances of one family share it; any other graph does not."""
        doc = {"variables": [[v.key, v.kind, v.dof] for v in self.variables],
               "factors": sorted([f.ftype, list(f.keys), f.n_eq] for f in self.factors)}
        h = hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()
        return f"sha256:{h[:16]}"

    # -- the rules ---------------------------------------------------------------------------
    def _inside(self, target: int) -> list[tuple[int, int]]:
        """(mask, equality rows) of the equality factors whose variables all lie in target."""
        return [(m, f.n_eq) for m, f in zip(self.factor_masks, self.factors)
                if f.n_eq > 0 and not (m & ~target)]

    def zero_probability(self, source: int, target: int, inside=None) -> bool:
        """True when the new equality rows are not structurally independent in the new DOF
        (Hall: some subset ``S`` of the new variables carries more rows than DOF)."""
        new = target & ~source
        inside = self._inside(target) if inside is None else inside
        rows = [(m & new, r) for m, r in inside if m & new]
        if not rows:
            return False
        dof = self._dof
        if sum(r for _, r in rows) > dof[new]:
            return True
        # only unions of the factors' new parts can violate Hall's condition
        parts = sorted({p for p, _ in rows})
        seen: set[int] = set()
        for pick in range(1, 1 << len(parts)):
            S = 0
            for j, p in enumerate(parts):
                if pick >> j & 1:
                    S |= p
            if S in seen:
                continue
            seen.add(S)
            if sum(r for p, r in rows if not (p & ~S)) > dof[S]:
                return True
        return False

    def independent(self, source: int, target: int, mode: str = "subproblem") -> bool:
        """True when the new variables split into groups no factor connects: through new
        variables and factors inside ``target`` (``"subproblem"``), or through any unassigned
        variable (``"graph"``)."""
        new = target & ~source
        if _popcount(new) <= 1 or mode == "none":
            return False
        if mode == "subproblem":
            allowed = new
            masks = [m for m in self.factor_masks if not (m & ~target)]
        else:
            allowed = self.full & ~source
            masks = list(self.factor_masks)
        seen = new & -new
        while True:
            grow = seen
            for m in masks:
                if m & seen:
                    grow |= m & allowed
            if grow == seen:
                break
            seen = grow
        return bool(new & ~seen)

    def prune_reason(self, source: int, target: int, rules: PruningRules = PruningRules(),
                     inside=None) -> PruneReason | None:
        """Why the local rules remove ``source → target`` (None: kept). Dead ends are a property
        of the whole graph: :meth:`transition_graph`."""
        if source & ~target or source == target:
            raise InputError("a transition must add variables to its source", field="target",
                             value=self.describe(target))
        if rules.zero_probability and self.zero_probability(source, target, inside):
            return PruneReason.ZERO_PROBABILITY
        if rules.independence != "none" and self.independent(source, target, rules.independence):
            return PruneReason.INDEPENDENT
        return None

    def transition_graph(self, rules: PruningRules = PruningRules()) -> TransitionGraph:
        """Every transition that survives ``rules``."""
        kept: dict[int, list[int]] = {}
        pruned = {r: 0 for r in PruneReason}
        count = 0
        for target in range(1, self.full + 1):
            inside = self._inside(target)
            source = (target - 1) & target
            while True:
                count += 1
                reason = self.prune_reason(source, target, rules, inside)
                if reason is None:
                    kept.setdefault(source, []).append(target)
                else:
                    pruned[reason] += 1
                if source == 0:
                    break
                source = (source - 1) & target
        assert count == self.complete_transitions
        if rules.dead_ends:
            kept, removed = self._without_dead_ends(kept)
            pruned[PruneReason.DEAD_END] = removed
        succ = {w: tuple(sorted(ts)) for w, ts in sorted(kept.items()) if ts}
        return TransitionGraph(self, rules, succ, pruned, count)

    def _without_dead_ends(self, kept: dict[int, list[int]]) -> tuple[dict[int, list[int]], int]:
        forward = {0}
        for w in sorted(kept, key=_popcount):
            if w in forward:
                forward.update(kept[w])
        backward = {self.full}
        edges = [(w, t) for w, ts in kept.items() for t in ts]
        for w, t in sorted(edges, key=lambda e: -_popcount(e[1])):
            if t in backward:
                backward.add(w)
        out: dict[int, list[int]] = {}
        removed = 0
        for w, ts in kept.items():
            for t in ts:
                if w in forward and t in backward:
                    out.setdefault(w, []).append(t)
                else:
                    removed += 1
        return out, removed

    def __repr__(self) -> str:
        nm = f" {self.name!r}" if self.name else ""
        return (f"AssignmentStructure{nm}({self.n} variables, {len(self.factors)} factors, "
                f"{self.complete_transitions} transitions)")
