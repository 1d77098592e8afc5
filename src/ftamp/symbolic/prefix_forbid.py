"""Forbid plan *prefixes* (and whole plans) by one compilation over a prefix tree.

Thesis ch. 4, "Forbidding Plans by Prefixes", Definition "Let Π be a planning task…": given a
set of infeasible prefixes (operator-name sequences), the compiled task Π⁻_T has exactly the
plans of Π that start with none of them. Found plans can be forbidden in the same compilation as
*whole plans* (the FORBID(Π, LP ∪ MC) step of the thesis' pseudocode), so that a diverse planner
does not return them again while their extensions stay allowed.

Prefix tree ``T = (N, E)``: node 0 is the empty prefix (the root, ``s_0`` in the thesis); every
other node is a non-empty prefix; an edge ``(s, t, a)`` appends operator ``a`` to ``s``.
A prefix that extends (or equals) another given prefix is *dominated* and dropped; so is a plan
that starts with a given prefix. *Dead* nodes (set ``D``) are the non-dominated prefixes — always
leaves. *Plan* nodes (set ``P``) are the non-dominated whole plans to forbid.

New variables: ``<p>v`` (the ternary v̄, values ``0`` left the tree, ``1`` following it, ``2``
dead end) and one binary ``<p>n<i>`` (v̄_s) per node ``i``; ``<p>`` is the first free ``pfx<n>_``.
Operators, for each original operator ``a`` (names -- the mapping back is
:attr:`PrefixForbidding.original`, or :func:`original_name`):

* ``"<a> [e]"``  a^e (a not on any edge):  pre(a) ∪ {v̄=1},  eff(a) ∪ {v̄:=0};
* ``"<a> [1]"``  a^1 (every a):            pre(a) ∪ {v̄=0},  eff(a);
* ``"<a> [2]"``  a^2 (a on some edge):     pre(a) ∪ {v̄=1} ∪ {v̄_s=0 | (s,t,a) ∈ E}, eff(a) ∪ {v̄:=0};
* ``"<a> [3:<j>]"`` a^3 of edge ``j = (s, t, a)``: pre(a) ∪ {v̄=1, v̄_s=1} and
  eff(a) ∪ {v̄_s:=0, v̄_t:=1} if ``t`` is not dead, else only {v̄:=2} (the dead end);
* init: s_0 ∪ {v̄=1, v̄_root=1, v̄_s=0 otherwise}.

Goal, and the one deviation from the thesis (``exact=True``, the default). The thesis' goal
g ∪ {v̄=0} forbids, besides the prefixes, every plan that *ends on the tree* — the empty plan
and every proper prefix of a forbidden prefix (a plan ⟨a, b⟩ reaching the goal is lost when
⟨a, b, c⟩ is infeasible). ``exact=True`` keeps exactly the plans that start with none of the
prefixes: the goal is g ∪ {v̄_t=0 | t ∈ D ∪ P}, the dead-end operator also sets v̄_t:=1 of its
dead leaf ``t``, and a^e / a^2 reset v̄_p:=0 of the plan nodes ``p`` (so a plan that leaves the
tree after passing a plan node is not mistaken for that plan). ``exact=False`` is the thesis'
definition verbatim (plan nodes need nothing extra there: a plan ending on the tree is not a
plan of Π⁻_T anyway).

With neither prefixes nor plans the input task is returned unchanged (identity mapping).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from ftamp.errors import InputError, UnknownNameError
from ftamp.symbolic.sas import Effect, Operator, SASTask, Variable

__all__ = ["PrefixTree", "PrefixForbidding", "prefix_tree", "non_dominated", "starts_with",
           "starts_with_any", "forbid_prefixes", "original_name"]

Seq = tuple[str, ...]


def starts_with(plan: Sequence[str], prefix: Sequence[str]) -> bool:
    """True when ``prefix`` is a prefix of ``plan`` (equal counts)."""
    return len(prefix) <= len(plan) and tuple(plan[:len(prefix)]) == tuple(prefix)


def starts_with_any(plan: Sequence[str], prefixes: Iterable[Sequence[str]]) -> bool:
    return any(starts_with(plan, p) for p in prefixes)


def non_dominated(prefixes: Iterable[Sequence[str]]) -> list[Seq]:
    """The prefixes that extend no other given prefix (duplicates once), in input order."""
    uniq: list[Seq] = []
    seen = set()
    for p in prefixes:
        t = tuple(p)
        if t not in seen:
            seen.add(t)
            uniq.append(t)
    return [p for p in uniq if not any(q != p and starts_with(p, q) for q in uniq)]


@dataclass(frozen=True)
class PrefixTree:
    """Nodes (``nodes[i]`` the prefix of node ``i``; 0 is the root ``()``), edges
    ``(s, t, operator name)``, dead leaves (forbidden prefixes) and plan nodes (forbidden
    plans)."""

    nodes: tuple[Seq, ...]
    edges: tuple[tuple[int, int, str], ...]
    dead: frozenset[int]
    plan_nodes: frozenset[int]

    def __repr__(self) -> str:
        return (f"PrefixTree({len(self.nodes)} nodes, {len(self.edges)} edges, "
                f"{len(self.dead)} dead, {len(self.plan_nodes)} plans)")


def prefix_tree(prefixes: Iterable[Sequence[str]], plans: Iterable[Sequence[str]] = ()) -> PrefixTree:
    """The tree of the non-dominated ``prefixes`` and of the ``plans`` that start with none of
    them."""
    dead_seqs = non_dominated(prefixes)
    plan_seqs: list[Seq] = []
    for p in plans:
        t = tuple(p)
        if t not in plan_seqs and not starts_with_any(t, dead_seqs):
            plan_seqs.append(t)
    index: dict[Seq, int] = {(): 0}
    nodes: list[Seq] = [()]
    edges: list[tuple[int, int, str]] = []
    for seq in dead_seqs + plan_seqs:
        for k in range(1, len(seq) + 1):
            pre = seq[:k]
            if pre not in index:
                index[pre] = len(nodes)
                nodes.append(pre)
                edges.append((index[seq[:k - 1]], index[pre], seq[k - 1]))
    return PrefixTree(tuple(nodes), tuple(edges), frozenset(index[s] for s in dead_seqs),
                      frozenset(index[s] for s in plan_seqs))


def original_name(compiled: str) -> str:
    """The original operator name of a compiled one (``"pick A [3:7]"`` -> ``"pick A"``)."""
    if compiled.endswith("]") and " [" in compiled:
        return compiled[:compiled.rindex(" [")]
    return compiled


@dataclass(frozen=True)
class PrefixForbidding:
    """The compiled task, the map compiled operator name -> original name, and the tree."""

    task: SASTask
    original: Mapping[str, str]
    tree: PrefixTree
    exact: bool = True

    def to_original(self, plan: Sequence[str]) -> Seq:
        """A plan of the compiled task as original operator names."""
        try:
            return tuple(self.original[n] for n in plan)
        except KeyError as exc:
            raise UnknownNameError("not an operator of the compiled task", field="plan",
                                   value=exc.args[0]) from None

    def __repr__(self) -> str:
        return f"PrefixForbidding({self.task!r}, {self.tree!r}, exact={self.exact})"


def _free_prefix(task: SASTask) -> str:
    names = {v.name for v in task.variables}
    n = 0
    while any(name.startswith(f"pfx{n}_") for name in names):
        n += 1
    return f"pfx{n}_"


def forbid_prefixes(task: SASTask, prefixes: Iterable[Sequence[str]],
                    plans: Iterable[Sequence[str]] = (), *, exact: bool = True,
                    var_prefix: str | None = None) -> PrefixForbidding:
    """Π⁻_T: the plans of ``task`` that start with none of ``prefixes`` and (``exact``) are none
    of ``plans``; see the module docstring for the construction, names and the ``exact`` flag.

    Raises ``UnknownNameError`` for an operator name the task does not have.
    """
    prefixes = [tuple(p) for p in prefixes]
    plans = [tuple(p) for p in plans]
    for where, seqs in (("prefixes", prefixes), ("plans", plans)):
        for i, seq in enumerate(seqs):
            for name in seq:
                if not task.has_operator(name):
                    raise UnknownNameError("unknown operator in a sequence to forbid",
                                           source=f"SASTask {task.name!r}", field=f"{where}[{i}]",
                                           value=name)
    if not prefixes and not plans:
        return PrefixForbidding(task, {o.name: o.name for o in task.operators},
                                prefix_tree([]), exact)
    tree = prefix_tree(prefixes, plans)
    pre_name = var_prefix if var_prefix is not None else _free_prefix(task)
    if any(v.name.startswith(pre_name) for v in task.variables):
        raise InputError("variable name prefix already in use", source=f"SASTask {task.name!r}",
                         field="var_prefix", value=pre_name)
    n0 = len(task.variables)
    vbar = n0
    node_var = [n0 + 1 + i for i in range(len(tree.nodes))]
    new_vars = (Variable(f"{pre_name}v", ("0", "1", "2")),) + tuple(
        Variable(f"{pre_name}n{i}", ("0", "1")) for i in range(len(tree.nodes)))
    by_op: dict[str, list[int]] = {}
    for j, (_, _, a) in enumerate(tree.edges):
        by_op.setdefault(a, []).append(j)
    plan_vars = sorted(node_var[p] for p in tree.plan_nodes) if exact else []
    ops: list[Operator] = []
    original: dict[str, str] = {}

    def add(name: str, base: Operator, pre, effects) -> None:
        ops.append(Operator(name, tuple(base.pre) + tuple(pre), tuple(effects), base.cost))
        original[name] = base.name

    for a in task.operators:
        edges = by_op.get(a.name, [])
        if not edges:  # a^e
            add(f"{a.name} [e]", a, [(vbar, 1)],
                list(a.effects) + [Effect(vbar, 0)] + [Effect(v, 0) for v in plan_vars])
        add(f"{a.name} [1]", a, [(vbar, 0)], a.effects)  # a^1
        if edges:  # a^2
            sources = sorted({node_var[tree.edges[j][0]] for j in edges})
            resets = [Effect(v, 0) for v in plan_vars if v not in sources]
            add(f"{a.name} [2]", a, [(vbar, 1)] + [(v, 0) for v in sources],
                list(a.effects) + [Effect(vbar, 0)] + resets)
        for j in edges:  # a^3
            s, t, _ = tree.edges[j]
            if t in tree.dead:
                eff = [Effect(vbar, 2)] + ([Effect(node_var[t], 1)] if exact else [])
            else:
                eff = list(a.effects) + [Effect(node_var[s], 0), Effect(node_var[t], 1)]
            add(f"{a.name} [3:{j}]", a, [(vbar, 1), (node_var[s], 1)], eff)

    root_dead = 0 in tree.dead
    init = tuple(task.init) + (2 if root_dead else 1,) + (1,) + (0,) * (len(tree.nodes) - 1)
    if exact:
        goal = tuple(task.goal) + tuple((node_var[t], 0) for t in sorted(tree.dead | tree.plan_nodes))
    else:
        goal = tuple(task.goal) + ((vbar, 0),)
    compiled = SASTask.derived(task.variables + new_vars, tuple(ops), init, goal, task.name)
    return PrefixForbidding(compiled, original, tree, exact)
