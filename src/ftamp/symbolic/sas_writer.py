"""Write a :class:`SASTask` in Fast Downward's SAS+ input format (version 3).

Layout (https://www.fast-downward.org/latest/documentation/translator-output-format/):
version 3, metric 1 (operator costs are used), each variable with axiom layer -1 and its value
names written as ``Atom <variable>(<value>)`` (Fast Downward's landmark code extracts a predicate
name from every fact name and refuses other forms), 0 mutex groups, initial state, goal, operators, 0 axioms.

Operators: a precondition on a variable that no effect touches is a *prevail* condition; a
precondition on a variable that an effect sets is written as the ``pre`` value of every effect on
that variable (the translator's own convention); other effects have ``pre = -1``. Each effect line
is ``<n conditions> [<var> <val>]* <var> <pre> <post>``.

The output is deterministic: the same task gives byte-identical text.
"""

from __future__ import annotations

from ftamp.symbolic.sas import SASTask

__all__ = ["to_sas"]


def to_sas(task: SASTask) -> str:
    """The task as Fast Downward SAS+ text (ends with a newline)."""
    out: list[str] = ["begin_version", "3", "end_version", "begin_metric", "1", "end_metric",
                      str(len(task.variables))]
    for var in task.variables:
        out += ["begin_variable", var.name, "-1", str(len(var.values)),
                *(f"Atom {var.name}({val})" for val in var.values), "end_variable"]
    out.append("0")
    out += ["begin_state", *map(str, task.init), "end_state"]
    out += ["begin_goal", str(len(task.goal)), *(f"{v} {d}" for v, d in task.goal), "end_goal"]
    out.append(str(len(task.operators)))
    for op in task.operators:
        pre = dict(op.pre)
        affected = {e.var for e in op.effects}
        prevail = [(v, d) for v, d in op.pre if v not in affected]
        out += ["begin_operator", op.name, str(len(prevail)), *(f"{v} {d}" for v, d in prevail),
                str(len(op.effects))]
        for e in op.effects:
            cond = " ".join(f"{v} {d}" for v, d in e.conditions)
            head = f"{len(e.conditions)} {cond} " if e.conditions else "0 "
            out.append(f"{head}{e.var} {pre.get(e.var, -1)} {e.value}")
        out += [str(op.cost), "end_operator"]
    out.append("0")
    return "\n".join(out) + "\n"
