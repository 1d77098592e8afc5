"""Write a :class:`SASTask` as a PDDL domain + problem (for tools that only take PDDL).

Encoding (a choice of this module):

* every SAS+ fact ``(v, d)`` becomes a **nullary predicate** ``(v<v>_<d>-<var>-<value>)``, where
  ``<var>``/``<value>`` are the names lower-cased with every character outside ``[a-z0-9_]``
  replaced by ``_``; the index prefix ``v<v>_<d>`` keeps the map injective whatever the names;
* every operator becomes a parameterless action ``o<i>-<name>`` (``<i>`` its index, same
  sanitising), see :attr:`PDDLExport.action_to_operator` for the way back;
* ``var := d`` adds the predicate of ``(v, d)`` and deletes the predicate of the precondition value
  of ``v`` when the operator (or the effect condition) fixes it, otherwise the predicates of all
  other values of ``v`` (deleting a false atom is harmless; the added atom is never deleted);
* conditional effects become ``(when (and ...) (and ...))`` and the domain declares
  ``:conditional-effects``; costs other than 1 use ``:action-costs`` with ``(total-cost)``.

The initial state lists the true atom of each variable, the goal the goal atoms. SAS+ mutexes
(exactly one value per variable) are preserved by construction of the effects. Deterministic.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ftamp.symbolic.sas import Effect, SASTask

__all__ = ["PDDLExport", "to_pddl", "pddl_action_name", "fact_predicate"]

_BAD = re.compile(r"[^a-z0-9_]")


def _clean(text: str) -> str:
    return _BAD.sub("_", text.lower()) or "_"


def fact_predicate(task: SASTask, var: int, value: int) -> str:
    """The nullary predicate name that encodes the fact ``var = value``."""
    v = task.variables[var]
    return f"v{var}_{value}-{_clean(v.name)}-{_clean(v.values[value])}"


def pddl_action_name(task: SASTask, index: int) -> str:
    """The PDDL action name of operator ``index`` (lower case, unique)."""
    return f"o{index}-{_clean(task.operators[index].name)}"


@dataclass(frozen=True)
class PDDLExport:
    """Domain and problem text plus the map from PDDL action names back to operator names."""

    domain: str
    problem: str
    action_to_operator: dict[str, str] = field(repr=False)

    def operator_name(self, pddl_action: str) -> str | None:
        """Operator name for a PDDL action as planners print it (``(o3-pick)``, any case)."""
        parts = pddl_action.strip().strip("()").split()
        return self.action_to_operator.get(parts[0].lower()) if len(parts) == 1 else None

    def __repr__(self) -> str:
        return f"PDDLExport({len(self.action_to_operator)} actions)"


def _effect_pddl(task: SASTask, e: Effect, pre: dict[int, int]) -> str:
    known = dict(pre)
    known.update(e.conditions)
    parts = [f"({fact_predicate(task, e.var, e.value)})"]
    if e.var in known:
        if known[e.var] != e.value:
            parts.append(f"(not ({fact_predicate(task, e.var, known[e.var])}))")
    else:
        parts += [f"(not ({fact_predicate(task, e.var, d)}))"
                  for d in range(len(task.variables[e.var].values)) if d != e.value]
    return " ".join(parts)


def to_pddl(task: SASTask, domain_name: str | None = None) -> PDDLExport:
    """Export ``task``; returns the texts and the action-name map."""
    name = _clean(domain_name or task.name)
    costs = any(op.cost != 1 for op in task.operators)
    reqs = [":strips"]
    if task.has_conditional_effects:
        reqs.append(":conditional-effects")
    if costs:
        reqs.append(":action-costs")
    preds = [f"({fact_predicate(task, v, d)})"
             for v, var in enumerate(task.variables) for d in range(len(var.values))]
    dom = [f"(define (domain {name})", f"  (:requirements {' '.join(reqs)})",
           "  (:predicates", *(f"    {p}" for p in preds), "  )"]
    if costs:
        dom.append("  (:functions (total-cost) - number)")
    amap: dict[str, str] = {}
    for i, op in enumerate(task.operators):
        aname = pddl_action_name(task, i)
        amap[aname] = op.name
        pre = dict(op.pre)
        pre_s = " ".join(f"({fact_predicate(task, v, d)})" for v, d in op.pre)
        effs = []
        for e in op.effects:
            body = _effect_pddl(task, e, pre)
            if e.conditions:
                cond = " ".join(f"({fact_predicate(task, v, d)})" for v, d in e.conditions)
                effs.append(f"(when (and {cond}) (and {body}))")
            else:
                effs.append(body)
        if costs:
            effs.append(f"(increase (total-cost) {op.cost})")
        dom += [f"  (:action {aname}", "    :parameters ()",
                f"    :precondition (and {pre_s})", f"    :effect (and {' '.join(effs)})", "  )"]
    dom.append(")")
    prob = [f"(define (problem {name}-problem)", f"  (:domain {name})", "  (:init",
            *(f"    ({fact_predicate(task, v, d)})" for v, d in enumerate(task.init))]
    if costs:
        prob.append("    (= (total-cost) 0)")
    prob += ["  )", "  (:goal (and " + " ".join(f"({fact_predicate(task, v, d)})"
                                                for v, d in task.goal) + "))"]
    if costs:
        prob.append("  (:metric minimize (total-cost))")
    prob.append(")")
    return PDDLExport("\n".join(dom) + "\n", "\n".join(prob) + "\n", amap)
