"""Forbid a sequence of partial states in every plan (the conflict reformulation).

Given a task with states ``s_0 .. s_K`` along a plan, the plan *contains* ``<p_0 .. p_L>`` when
there is an offset ``j`` (``0 <= j <= K - L``) with ``p_l ⊆ s_{j+l}`` for every ``l``.
:func:`forbid_sequence` returns a task whose plans, projected on operator names, are exactly the
plans of the input task that do not contain the sequence, for any ``L`` (the reformulation of the
thesis' ch. 5, the Factored-NLP Planner, given formally in appendix B of the chapter's paper:
Ortiz-Haro, Karpas, Katz, Toussaint, "A Conflict-Driven Interface Between Symbolic Planning and
Nonlinear Constraint Solving", IEEE RA-L 7(4), 2022).

Construction. New binary variables ``b_0 .. b_L`` (values ``"0"``, ``"1"``) track the matched
prefix: after step ``t``, ``b_l = 1`` iff ``p_{l-i} ⊆ s_{t-i}`` for ``i = 0..l``. Hence, for each
operator ``a`` with successor ``s'``:

* ``b_0 := [p_0 ⊆ s']``;
* ``b_l := b_{l-1} ∧ [p_l ⊆ s']`` for ``1 <= l < L``;
* ``b_L := b_L ∨ (b_{L-1} ∧ [p_L ⊆ s'])`` -- sticky: once the whole sequence was seen the
  state is a dead end, since the goal asks for ``b_L = 0``;
* ``s0' = s0 ∪ {b_0 = [p_0 ⊆ s0], b_l = 0 for l >= 1}``.

``[p_l ⊆ s']`` is turned into conditions on the state *before* ``a``: a fact of ``p_l`` that an
unconditional effect of ``a`` sets is true or false outright (the appendix's rule "if eff(a)
assigns a variable of p_l a different value, the condition is false"), one fixed by a
precondition likewise, and the remaining facts ``C`` must hold in ``s``. The value 1 is set under
``b_{l-1} = 1 ∧ C``; the value 0 under ``b_{l-1} = 0`` or under ``v = d'`` for each ``(v, d) ∈ C``
and ``d' != d`` -- so the effects that fire together always agree (no conflicting effects). When
``a`` has *conditional* effects on a variable of ``p_l``, the relevant variables (those of
``p_l`` and of the conditions of those effects) are enumerated instead, which is exact for any
operator. Apply the function again on its output to forbid more sequences.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Union

from ftamp.errors import InputError
from ftamp.symbolic.sas import Effect, Fact, Operator, PartialState, SASTask, Variable, holds

__all__ = ["forbid_sequence", "forbid_transition", "contains_sequence", "forbid_variable_prefix",
           "with_fact_mirrors"]

#: name prefix of the binary variables that mirror one fact ``v = d`` of a multi-valued variable
MIRROR_PREFIX = "is["


def _mirror_name(task: SASTask, v: int, d: int) -> str:
    return f"{MIRROR_PREFIX}{task.variables[v].name}={task.variables[v].values[d]}]"


def with_fact_mirrors(task: SASTask, facts) -> tuple[SASTask, dict]:
    """The task with a binary variable ``is[<var>=<value>]`` mirroring each fact of ``facts``
    whose variable has more than two values (reused when the task already has it), and the map
    ``(v, d) → mirror index``. Every effect on ``v`` also writes the mirror (same conditions),
    so the mirror equals ``[v = d]`` in every reachable state: a compiled conflict then needs
    one effect for "v ≠ d" instead of one per other value, which keeps tasks with many
    conflicts small (plans, names and costs are unchanged)."""
    names = {var.name: i for i, var in enumerate(task.variables)}
    helpers: dict = {}
    new: list[tuple[int, int]] = []
    for v, d in sorted(set(facts)):
        if len(task.variables[v].values) <= 2 or task.variables[v].name.startswith(MIRROR_PREFIX):
            continue
        name = _mirror_name(task, v, d)
        if name in names:
            helpers[(v, d)] = names[name]
        else:
            new.append((v, d))
    if not new:
        return task, helpers
    n0 = len(task.variables)
    for i, (v, d) in enumerate(new):
        helpers[(v, d)] = n0 + i
    by_var: dict[int, list[tuple[int, int]]] = {}
    for i, (v, d) in enumerate(new):
        by_var.setdefault(v, []).append((n0 + i, d))
    ops = []
    for op in task.operators:
        extra = [Effect(h, int(e.value == d), e.conditions)
                 for e in op.effects if e.var in by_var for h, d in by_var[e.var]]
        ops.append(op if not extra else Operator(op.name, op.pre, op.effects + tuple(extra), op.cost))
    variables = task.variables + tuple(Variable(_mirror_name(task, v, d), ("0", "1")) for v, d in new)
    init = task.init + tuple(int(task.init[v] == d) for v, d in new)
    return SASTask.derived(variables, tuple(ops), init, task.goal, task.name), helpers

PartialSpec = Union[Mapping[str, str], Sequence[Fact]]


def _as_partial(task: SASTask, p: PartialSpec, l: int) -> PartialState:
    if isinstance(p, Mapping):
        return task.partial_state(p)
    facts = tuple(sorted(tuple(f) for f in p))
    task._check_partial(facts, f"SASTask {task.name!r}", f"sequence[{l}]")
    return facts


def contains_sequence(states: Sequence[Sequence[int]], sequence: Sequence[PartialState], *,
                      repeat: bool = False, anchored: bool = False) -> bool:
    """True when some offset ``j`` has ``sequence[l] ⊆ states[j + l]`` for every ``l``
    (``anchored``: only ``j = 0``). ``repeat``: each ``p_l`` may hold for one *or more*
    consecutive states, i.e. the states contain a contiguous run matching ``p_0+ p_1+ .. p_L+``."""
    n = len(sequence)
    if not repeat:
        offsets = [0] if anchored else range(len(states) - n + 1)
        return any(all(holds(sequence[l], states[j + l]) for l in range(n)) for j in offsets)
    # b[l]: a run matching p_0+ .. p_l+ ends at the current state
    b = [False] * n
    for t, s in enumerate(states):
        prev = b
        b = [holds(sequence[l], s) and ((l == 0 and (t == 0 or not anchored)) or
                                        (l > 0 and prev[l - 1]) or prev[l])
             for l in range(n)]
        if b[-1]:
            return True
    return False


def forbid_variable_prefix(task: SASTask) -> str:
    """The first unused ``forbid<n>_`` prefix for the new variables."""
    names = {v.name for v in task.variables}
    n = 0
    while any(name.startswith(f"forbid{n}_") for name in names):
        n += 1
    return f"forbid{n}_"


def _condition_dnf(task: SASTask, op: Operator, p: PartialState, helpers: Mapping | None = None
                   ) -> tuple[list[PartialState], list[PartialState]]:
    """Conditions on the state before ``op`` under which ``p ⊆ s'`` (true list) and under which
    not (false list), each a list of conjunctions; the two sets of states are disjoint.
    ``helpers[(v, d)]``: a binary variable that mirrors ``v = d``; "v ≠ d" is then one
    condition on it instead of one per other value of ``v``."""
    pre = dict(op.pre)
    pvars = {v for v, _ in p}
    cond_on_p = [e for e in op.effects if e.var in pvars and e.conditions]
    if not cond_on_p:
        uncond = op.unconditional
        residual = []
        for v, d in p:
            if v in uncond:
                if uncond[v] != d:
                    return [], [()]
            elif v in pre:
                if pre[v] != d:
                    return [], [()]
            else:
                residual.append((v, d))
        if not residual:
            return [()], []
        false = []
        for v, d in residual:
            h = helpers.get((v, d)) if helpers else None
            if h is not None:
                false.append(((h, 0),))
            else:
                false.extend(((v, d2),) for d2 in range(len(task.variables[v].values)) if d2 != d)
        return [tuple(residual)], false
    # general case: enumerate the variables the outcome depends on
    effects_on_p = [e for e in op.effects if e.var in pvars]
    relevant = sorted((pvars | {v for e in effects_on_p for v, _ in e.conditions}) - set(pre))
    true, false = [], []
    for values in itertools.product(*(range(len(task.variables[v].values)) for v in relevant)):
        s = dict(pre)
        s.update(zip(relevant, values))
        new = {v: s[v] for v in pvars}
        conflict = False
        written: dict[int, int] = {}
        for e in effects_on_p:
            if all(s[v] == d for v, d in e.conditions):
                if written.get(e.var, e.value) != e.value:
                    conflict = True
                written[e.var] = e.value
                new[e.var] = e.value
        conj = tuple(zip(relevant, values))
        if not conflict and all(new[v] == d for v, d in p):
            true.append(conj)
        else:  # a conflicting transition is invalid in both tasks; call it "no match"
            false.append(conj)
    return true, false


#: name of the binary variable (always 0) that operators forbidden outright require to be 1
NEVER_VAR = "forbid_never"


def _transition_shortcut(task: SASTask, seq: list[PartialState]) -> SASTask | None:
    """``⟨p_0⟩`` or ``⟨p_0, p_1⟩`` (not anchored) as preconditions instead of tracking variables,
    or None when that is not possible.

    A plan contains ``⟨p_0, p_1⟩`` — with or without ``repeat`` — iff one of its steps goes from
    a state ``s ⊇ p_0`` to a successor ``s' ⊇ p_1`` (for ``⟨p_0⟩``: reaches ``s' ⊇ p_0``, or
    ``s_0 ⊇ p_0``). Whether operator ``a`` makes such a step is a conjunction ``C`` of facts on
    ``s``: ``p_0``, plus the facts of the last partial state that ``a`` leaves untouched (a fact
    ``a`` sets to another value, or a precondition that contradicts ``C``, rules the step out).
    ``C`` empty: ``a`` is forbidden outright (it requires ``forbid_never = 1``, which no operator
    sets); ``C`` one fact ``v = d``: ``a`` gets the precondition ``v ≠ d`` (the other value of a
    binary ``v``, else ``is[v=d] = 0`` on a fact mirror). Otherwise — ``C`` with two or more
    facts, an initial state that matches ``⟨p_0⟩``, conditional effects on a variable of the
    sequence — None, and the caller compiles the tracking variables. The delete-relaxation
    heuristics see preconditions but not a goal on a tracking variable (FF ignores that reaching
    ``b_L = 1`` loses the goal ``b_L = 0``): pose conflicts of the Blocks problems,
    e.g. ``⟨{parent_L1: L1_init}, {parent_L1: W}⟩`` (W cannot reach L1), are all of this form."""
    if len(seq) > 2 or (len(seq) == 1 and holds(seq[0], task.init)):
        return None
    first, last = (seq[0], seq[-1]) if len(seq) == 2 else ((), seq[0])
    last_vars = {v for v, _ in last}
    plan: list = []          # per operator: None (keep), "dead", or the fact (v, d) to exclude
    mirrored: set = set()
    for op in task.operators:
        if any(e.conditions and e.var in last_vars for e in op.effects):
            return None
        # without conditional effects on its variables: p_last ⊆ s' ⇔ s ⊇ true[0] (or never)
        true, _ = _condition_dnf(task, op, last)
        action: object = None
        if true:
            need: dict[int, int] = dict(first)
            pre = dict(op.pre)
            if (all(need.setdefault(v, d) == d for v, d in true[0])
                    and all(pre.get(v, d) == d for v, d in need.items())):
                rest = [(v, d) for v, d in need.items() if v not in pre]
                if len(rest) > 1:
                    return None
                action = rest[0] if rest else "dead"
                if rest and len(task.variables[rest[0][0]].values) > 2:
                    mirrored.add(rest[0])
        plan.append(action)
    if all(a is None for a in plan):
        return task  # no operator can make the step: no plan contains the sequence
    base, helpers = with_fact_mirrors(task, mirrored) if mirrored else (task, {})
    variables, init = base.variables, base.init
    never = next((i for i, v in enumerate(variables) if v.name == NEVER_VAR), None)
    ops = []
    for op, action in zip(base.operators, plan):
        if action is None:
            ops.append(op)
            continue
        pre = dict(op.pre)
        if action != "dead":
            v, d = action
            x, val = (helpers[(v, d)], 0) if (v, d) in helpers else (v, 1 - d)
            if pre.get(x, val) == val:
                if x not in pre:
                    pre[x] = val
                    ops.append(Operator(op.name, tuple(pre.items()), op.effects, op.cost))
                else:
                    ops.append(op)  # "v ≠ d" is required already
                continue
            # the operator requires v = d through a mirror precondition: the step always matches
        if never is None:
            never = len(variables)
            variables = variables + (Variable(NEVER_VAR, ("0", "1")),)
            init = init + (0,)
        pre[never] = 1
        ops.append(Operator(op.name, tuple(pre.items()), op.effects, op.cost))
    return SASTask.derived(variables, tuple(ops), init, base.goal, base.name)


def forbid_transition(task: SASTask, sequence: Sequence[PartialSpec]) -> SASTask | None:
    """``sequence`` (one or two partial states, not anchored; with or without ``repeat`` alike)
    forbidden by operator preconditions alone, or None when it cannot be
    (:func:`_transition_shortcut`): a task whose plans are exactly those of
    ``forbid_sequence(task, sequence)`` and whose conflicts the delete relaxation sees."""
    seq = [_as_partial(task, p, l) for l, p in enumerate(sequence)]
    return _transition_shortcut(task, seq) if seq else None


def forbid_sequence(task: SASTask, sequence: Sequence[PartialSpec], *,
                    prefix: str | None = None, anchored: bool = False,
                    repeat: bool = False, shortcut: bool = True) -> SASTask:
    """A task whose plans are the plans of ``task`` that never pass through ``sequence``.

    ``anchored``: forbid the sequence only at the start of a plan (p_l ⊆ s_l for l = 0..L):
    a conflict that depends on the initial state itself (e.g. the fixed initial configuration).

    ``repeat``: forbid every contiguous run ``p_0+ p_1+ .. p_L+`` (each partial state held for
    one or more consecutive steps), i.e. the sequence also when unrelated actions are interleaved
    without changing the facts of the conflict. Sound for a conflict exactly when a repeated
    step adds only a copy of the step's own factors tied to it by transitive equalities (the
    keyframe rules of PNTC; see :func:`ftamp.pntc.builder.stutter_invariant`). The binary
    variables get a self-loop: ``b_l := [p_l ⊆ s'] ∧ (b_{l-1} ∨ b_l)``.

    ``sequence``: partial states ``p_0 .. p_L`` (at least one), each as ``{var: value}`` names or
    a sequence of ``(var, value)`` index facts. ``prefix``: name prefix of the new variables
    ``<prefix>b0 .. <prefix>b<L>`` (default: the first free ``forbid<n>_``). Operator names,
    order and costs are kept.

    ``shortcut``: a sequence of one or two partial states (not anchored) becomes preconditions
    where it can (:func:`_transition_shortcut`); False always compiles tracking variables.
    """
    if len(sequence) == 0:
        raise InputError("the sequence to forbid needs at least one partial state",
                         source=f"SASTask {task.name!r}", field="sequence", value=list(sequence))
    seq = [_as_partial(task, p, l) for l, p in enumerate(sequence)]
    L = len(seq) - 1
    if shortcut and not anchored:
        short = _transition_shortcut(task, seq)
        if short is not None:
            return short
    pre_name = prefix if prefix is not None else forbid_variable_prefix(task)
    task, helpers = with_fact_mirrors(task, {f for p in seq for f in p})
    n0 = len(task.variables)
    b = [n0 + l for l in range(L + 1)]
    new_vars = tuple(Variable(f"{pre_name}b{l}", ("0", "1")) for l in range(L + 1))
    ops = []
    for op in task.operators:
        effects = list(op.effects)
        for l, p in enumerate(seq):
            if anchored and l == 0:
                if L == 0:
                    continue  # L = 0: b_0 is decided by the initial state alone (sticky)
                if not repeat:
                    effects.append(Effect(b[0], 0, ()))  # the match can only start at s_0
                    continue
                # p_0+ from s_0: b_0 stays 1 while p_0 holds, and never becomes 1 again
                true, false = _condition_dnf(task, op, p, helpers)
                for c in true:
                    effects.append(Effect(b[0], 1, tuple(sorted(c + ((b[0], 1),)))))
                effects.extend(Effect(b[0], 0, c) for c in false)
                continue
            true, false = _condition_dnf(task, op, p, helpers)
            loop = repeat and 0 < l < L
            prev = ((b[l - 1], 1),) if l > 0 else ()
            for c in true:
                effects.append(Effect(b[l], 1, tuple(sorted(c + prev))))
                if loop:
                    effects.append(Effect(b[l], 1, tuple(sorted(c + ((b[l], 1),)))))
            if l == L:
                continue  # b_L is sticky
            if loop:
                effects.append(Effect(b[l], 0, ((b[l - 1], 0), (b[l], 0))))
            elif l > 0:
                effects.append(Effect(b[l], 0, ((b[l - 1], 0),)))
            effects.extend(Effect(b[l], 0, c) for c in false)
        ops.append(Operator(op.name, op.pre, tuple(effects), op.cost))
    init = task.init + (int(holds(seq[0], task.init)),) + (0,) * L
    goal = task.goal + ((b[L], 0),)
    return SASTask.derived(task.variables + new_vars, tuple(ops), init, goal, task.name)
