"""A finite-domain (SAS+) planning task: variables, operators with conditional effects, plans.

Pure Python, no geometry. A *state* is a tuple of value indices, one per variable. A *fact* is a
pair ``(var, value)`` of indices and a *partial state* a tuple of facts sorted by variable with at
most one fact per variable.

Semantics (the same as Fast Downward's):

* an operator is applicable in ``s`` when every precondition fact holds in ``s``;
* every effect whose conditions all hold in ``s`` (the state *before* the operator) fires;
* two effects that fire at once and set one variable to different values are an error of the task
  (``successor`` raises, ``validate_plan`` reports the step as invalid). Two *unconditional*
  effects of one operator on the same variable are rejected when the task is built.

Operators are identified by their unique ``name``. Operators with identical discrete effects but
different names stay distinct (later layers attach different geometry to them).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Union

from ftamp.errors import InputError, UnknownNameError

Fact = tuple[int, int]
PartialState = tuple[Fact, ...]
State = tuple[int, ...]

__all__ = [
    "Fact", "PartialState", "State", "Variable", "Effect", "Operator", "SASTask", "SASTaskBuilder",
    "PlanValidation", "validate_plan", "holds",
]


def holds(partial: Iterable[Fact], state: Sequence[int]) -> bool:
    """True when every fact of ``partial`` holds in the full ``state``."""
    return all(state[v] == d for v, d in partial)


@dataclass(frozen=True)
class Variable:
    """A finite-domain variable: a name (no whitespace) and the names of its values."""

    name: str
    values: tuple[str, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", tuple(self.values))

    def __repr__(self) -> str:
        return f"Variable({self.name!r}, {list(self.values)!r})"


@dataclass(frozen=True)
class Effect:
    """``var := value`` when every fact of ``conditions`` holds before the operator is applied."""

    var: int
    value: int
    conditions: PartialState = ()

    def __repr__(self) -> str:
        if self.conditions:
            return f"Effect({self.var}:={self.value} if {list(self.conditions)})"
        return f"Effect({self.var}:={self.value})"


@dataclass(frozen=True)
class Operator:
    """A ground operator: unique ``name``, precondition (partial state), effects, integer cost."""

    name: str
    pre: PartialState
    effects: tuple[Effect, ...]
    cost: int = 1

    def __post_init__(self) -> None:
        object.__setattr__(self, "pre", tuple(sorted(tuple(f) for f in self.pre)))
        object.__setattr__(self, "effects", tuple(self.effects))

    @property
    def unconditional(self) -> dict[int, int]:
        """Variables set by unconditional effects, as {var: value}."""
        return {e.var: e.value for e in self.effects if not e.conditions}

    @property
    def has_conditional_effects(self) -> bool:
        return any(e.conditions for e in self.effects)

    def __repr__(self) -> str:
        return f"Operator({self.name!r}, pre={list(self.pre)}, eff={list(self.effects)}, cost={self.cost})"


OpRef = Union[str, int, Operator]


@dataclass(frozen=True)
class PlanValidation:
    """Result of checking a plan against a task.

    ``valid``: applicable step by step and the goal holds at the end. ``failed_step``: index of the
    first step that is unknown, not applicable or has conflicting effects; ``len(plan)`` when all
    steps apply but the goal does not hold; ``None`` when valid. ``states``: the state trace
    ``s_0 .. s_k`` up to the last state reached. ``cost``: summed cost of the applied steps.
    """

    valid: bool
    failed_step: int | None
    reason: str
    states: tuple[State, ...]
    cost: int


@dataclass(frozen=True)
class SASTask:
    """A SAS+ task ``<V, A, s0, g>``; validated on construction (raises ``InputError``)."""

    variables: tuple[Variable, ...]
    operators: tuple[Operator, ...]
    init: State
    goal: PartialState
    name: str = "task"
    _op_index: dict[str, int] = field(init=False, repr=False, compare=False, hash=False)
    _var_index: dict[str, int] = field(init=False, repr=False, compare=False, hash=False)
    _val_index: tuple[dict[str, int], ...] = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        self._index()
        self.validate()

    @classmethod
    def derived(cls, variables, operators, init, goal, name: str = "task") -> "SASTask":
        """A task that a compiler of this package built from a validated task (fact mirrors,
        sequence and prefix forbidding): indexed like any task, not validated again. The
        compilers are property-tested against brute-force plan enumeration and their outputs
        validated in those tests; skipping the check here saves a pass over ~10⁵ facts at every
        planner call of a long run."""
        obj = object.__new__(cls)
        for k, v in (("variables", variables), ("operators", operators), ("init", init),
                     ("goal", goal), ("name", name)):
            object.__setattr__(obj, k, v)
        obj._index()
        return obj

    def _index(self) -> None:
        object.__setattr__(self, "variables", tuple(self.variables))
        object.__setattr__(self, "operators", tuple(self.operators))
        object.__setattr__(self, "init", tuple(int(x) for x in self.init))
        object.__setattr__(self, "goal", tuple(sorted(tuple(f) for f in self.goal)))
        object.__setattr__(self, "_op_index", {op.name: i for i, op in enumerate(self.operators)})
        object.__setattr__(self, "_var_index", {v.name: i for i, v in enumerate(self.variables)})
        object.__setattr__(self, "_val_index",
                           tuple({n: j for j, n in enumerate(v.values)} for v in self.variables))

    # ----------------------------------------------------------------- construction helpers
    @staticmethod
    def builder(name: str = "task") -> "SASTaskBuilder":
        """A builder that takes variable and value *names*; see :class:`SASTaskBuilder`."""
        return SASTaskBuilder(name)

    def __repr__(self) -> str:
        return (f"SASTask({self.name!r}, {len(self.variables)} variables, "
                f"{len(self.operators)} operators, goal={self.describe(self.goal)})")

    # ----------------------------------------------------------------------- validation
    def validate(self) -> None:
        """Check the structure; raise ``InputError`` naming the offending field and value.

        A fast pass (plain loops, no messages) accepts every well-formed task; only when it
        finds something wrong, or a value of an unusual type, does the detailed pass run to
        name the offending field (compiled tasks of the planners hold ~10⁵ facts and are built
        at every planner call)."""
        if self._valid_fast():
            return
        self._validate_detailed()

    def _valid_fast(self) -> bool:
        variables = self.variables
        if not variables or len(self._var_index) != len(variables):
            return False
        sizes = []
        for i, var in enumerate(variables):
            name = var.name
            if type(name) is not str or not name or len(name.split()) != 1 or name.strip() != name:
                return False
            n = len(var.values)
            if n < 1 or len(self._val_index[i]) != n:
                return False
            for val in var.values:
                if type(val) is not str or "\n" in val or "\r" in val:
                    return False
            sizes.append(n)
        nv = len(sizes)
        if len(self.init) != nv or any(not (0 <= d < sizes[v]) for v, d in enumerate(self.init)):
            return False

        def partial_ok(ps) -> bool:
            seen = set()
            for f in ps:
                if type(f) is not tuple or len(f) != 2:
                    return False
                v, d = f
                if (type(v) is not int or type(d) is not int or not 0 <= v < nv
                        or not 0 <= d < sizes[v] or v in seen):
                    return False
                seen.add(v)
            return True

        if not partial_ok(self.goal) or len(self._op_index) != len(self.operators):
            return False
        for op in self.operators:
            name = op.name
            if (type(name) is not str or not name or name != name.strip() or "\n" in name
                    or "\r" in name or name[0] == ";"):
                return False
            c = op.cost
            if type(c) is not int or c < 0:
                return False
            if not partial_ok(op.pre):
                return False
            uncond: dict[int, int] = {}
            for e in op.effects:
                v, d = e.var, e.value
                if type(v) is not int or type(d) is not int or not 0 <= v < nv or not 0 <= d < sizes[v]:
                    return False
                if e.conditions:
                    if not partial_ok(e.conditions):
                        return False
                elif uncond.setdefault(v, d) != d:
                    return False
        return True

    def _validate_detailed(self) -> None:
        src = f"SASTask {self.name!r}"
        if not self.variables:
            raise InputError("a task needs at least one variable", source=src, field="variables")
        if len(self._var_index) != len(self.variables):
            names = [v.name for v in self.variables]
            dup = next(n for n in names if names.count(n) > 1)
            raise InputError("duplicate variable name", source=src, field="variables", value=dup)
        for i, var in enumerate(self.variables):
            if not var.name or any(c.isspace() for c in var.name):
                raise InputError("variable names must be non-empty without whitespace",
                                 source=src, field=f"variables[{i}].name", value=var.name)
            if len(var.values) < 1:
                raise InputError("a variable needs at least one value", source=src,
                                 field=f"variables[{i}].values", value=var.name)
            if len(self._val_index[i]) != len(var.values):
                raise InputError("duplicate value name", source=src,
                                 field=f"variables[{i}].values", value=list(var.values))
            for val in var.values:
                if not isinstance(val, str) or "\n" in val or "\r" in val:
                    raise InputError("value names must be strings without line breaks",
                                     source=src, field=f"variables[{var.name}].values", value=val)
        if len(self.init) != len(self.variables):
            raise InputError(f"initial state has {len(self.init)} entries for "
                             f"{len(self.variables)} variables", source=src, field="init",
                             value=self.init)
        for v, d in enumerate(self.init):
            self._check_fact((v, d), src, "init")
        self._check_partial(self.goal, src, "goal")
        if len(self._op_index) != len(self.operators):
            names = [o.name for o in self.operators]
            dup = next(n for n in names if names.count(n) > 1)
            raise InputError("duplicate operator name", source=src, field="operators", value=dup)
        for op in self.operators:
            f = f"operators[{op.name!r}]"
            if (not isinstance(op.name, str) or not op.name or op.name != op.name.strip()
                    or "\n" in op.name or "\r" in op.name or op.name.startswith(";")):
                raise InputError("operator names must be non-empty, single-line, without "
                                 "surrounding whitespace and not start with ';'",
                                 source=src, field=f, value=op.name)
            if not isinstance(op.cost, int) or isinstance(op.cost, bool) or op.cost < 0:
                raise InputError("operator cost must be a non-negative int", source=src,
                                 field=f + ".cost", value=op.cost)
            self._check_partial(op.pre, src, f + ".pre")
            seen_uncond: dict[int, int] = {}
            for k, e in enumerate(op.effects):
                self._check_fact((e.var, e.value), src, f"{f}.effects[{k}]")
                self._check_partial(e.conditions, src, f"{f}.effects[{k}].conditions")
                if not e.conditions:
                    if e.var in seen_uncond and seen_uncond[e.var] != e.value:
                        raise InputError("two unconditional effects set one variable to "
                                         "different values", source=src, field=f"{f}.effects",
                                         value=self.variables[e.var].name)
                    seen_uncond[e.var] = e.value

    def _check_fact(self, fact: Fact, src: str, fld: str) -> None:
        if not (isinstance(fact, tuple) and len(fact) == 2):
            raise InputError("a fact is a pair (var, value)", source=src, field=fld, value=fact)
        v, d = fact
        if not (isinstance(v, int) and 0 <= v < len(self.variables)):
            raise InputError("variable index out of range", source=src, field=fld, value=v)
        if not (isinstance(d, int) and 0 <= d < len(self.variables[v].values)):
            raise InputError(f"value index out of range for variable "
                             f"{self.variables[v].name!r}", source=src, field=fld, value=d)

    def _check_partial(self, partial: PartialState, src: str, fld: str) -> None:
        seen = set()
        for fact in partial:
            self._check_fact(fact, src, fld)
            if fact[0] in seen:
                raise InputError("a partial state has at most one fact per variable",
                                 source=src, field=fld, value=self.variables[fact[0]].name)
            seen.add(fact[0])

    # -------------------------------------------------------------------- name look-ups
    def var_index(self, name: str) -> int:
        try:
            return self._var_index[name]
        except KeyError:
            raise UnknownNameError("unknown variable", source=f"SASTask {self.name!r}",
                                   field="variables", value=name) from None

    def fact(self, var: str, value: str) -> Fact:
        """The fact ``var = value`` from names."""
        v = self.var_index(var)
        try:
            return (v, self._val_index[v][value])
        except KeyError:
            raise UnknownNameError(f"unknown value of variable {var!r} (values: "
                                   f"{list(self.variables[v].values)})",
                                   source=f"SASTask {self.name!r}", field=var, value=value) from None

    def partial_state(self, assignment: Mapping[str, str]) -> PartialState:
        """A partial state from ``{variable name: value name}``."""
        return tuple(sorted(self.fact(k, val) for k, val in assignment.items()))

    def operator(self, ref: OpRef) -> Operator:
        """Look an operator up by name or index (or pass an Operator through)."""
        if isinstance(ref, Operator):
            return ref
        if isinstance(ref, int):
            return self.operators[ref]
        try:
            return self.operators[self._op_index[ref]]
        except KeyError:
            raise UnknownNameError("unknown operator", source=f"SASTask {self.name!r}",
                                   field="operators", value=ref) from None

    def has_operator(self, name: str) -> bool:
        return name in self._op_index

    def describe(self, partial: Iterable[Fact]) -> dict[str, str]:
        """A partial (or full, as facts) state as {variable name: value name}."""
        return {self.variables[v].name: self.variables[v].values[d] for v, d in partial}

    def state_names(self, state: Sequence[int]) -> dict[str, str]:
        """A full state as {variable name: value name}."""
        return {var.name: var.values[d] for var, d in zip(self.variables, state)}

    @property
    def has_conditional_effects(self) -> bool:
        return any(op.has_conditional_effects for op in self.operators)

    # ---------------------------------------------------------------------- semantics
    def applicable(self, state: Sequence[int], op: OpRef) -> bool:
        """True when every precondition of ``op`` holds in ``state``."""
        o = self.operator(op)
        return all(state[v] == d for v, d in o.pre)

    def is_goal(self, state: Sequence[int]) -> bool:
        return all(state[v] == d for v, d in self.goal)

    def _apply(self, state: Sequence[int], o: Operator) -> tuple[State | None, str]:
        new = list(state)
        written: dict[int, int] = {}
        for e in o.effects:
            if all(state[v] == d for v, d in e.conditions):
                prev = written.get(e.var)
                if prev is not None and prev != e.value:
                    return None, (f"operator {o.name!r} has conflicting effects on variable "
                                  f"{self.variables[e.var].name!r}")
                written[e.var] = e.value
                new[e.var] = e.value
        return tuple(new), ""

    def successor(self, state: Sequence[int], op: OpRef) -> State:
        """The state after applying ``op``; raises ``InputError`` if it is not applicable."""
        o = self.operator(op)
        if not all(state[v] == d for v, d in o.pre):
            raise InputError("operator not applicable", source=f"SASTask {self.name!r}",
                             field="operators", value=o.name)
        new, why = self._apply(state, o)
        if new is None:
            raise InputError(why, source=f"SASTask {self.name!r}", field="operators", value=o.name)
        return new

    def applicable_operators(self, state: Sequence[int]) -> list[Operator]:
        return [o for o in self.operators if all(state[v] == d for v, d in o.pre)]

    def relaxed_goal_reachable(self) -> bool:
        """Whether the goal is reachable in the delete relaxation (every fact reached stays
        reached; a conditional effect fires once its conditions are reached). False proves
        that the task has no plan — in milliseconds, where a search must exhaust the states."""
        reached = {(v, d) for v, d in enumerate(self.init)}
        pending = list(self.operators)
        grew = True
        while grew:
            grew = False
            rest = []
            for op in pending:
                if not all(f in reached for f in op.pre):
                    rest.append(op)
                    continue
                fired_all = True
                for e in op.effects:
                    if (e.var, e.value) in reached:
                        continue
                    if all(tuple(c) in reached for c in e.conditions):
                        reached.add((e.var, e.value))
                        grew = True
                    else:
                        fired_all = False
                if not fired_all:
                    rest.append(op)   # a conditional effect may fire later
            pending = rest
        return all(tuple(g) in reached for g in self.goal)

    def plan_cost(self, plan: Sequence[OpRef]) -> int:
        return sum(self.operator(p).cost for p in plan)


def validate_plan(task: SASTask, plan: Sequence[OpRef]) -> PlanValidation:
    """Simulate ``plan`` (operator names, indices or Operators) from the initial state."""
    state = task.init
    states = [state]
    cost = 0
    for i, ref in enumerate(plan):
        if isinstance(ref, str) and not task.has_operator(ref):
            return PlanValidation(False, i, f"step {i}: unknown operator {ref!r}", tuple(states), cost)
        o = task.operator(ref)
        missing = [(v, d) for v, d in o.pre if state[v] != d]
        if missing:
            return PlanValidation(False, i, f"step {i}: operator {o.name!r} not applicable, "
                                  f"precondition {task.describe(missing)} fails in "
                                  f"{task.describe((v, state[v]) for v, _ in missing)}",
                                  tuple(states), cost)
        new, why = task._apply(state, o)
        if new is None:
            return PlanValidation(False, i, f"step {i}: {why}", tuple(states), cost)
        state = new
        states.append(state)
        cost += o.cost
    if not task.is_goal(state):
        unmet = [(v, d) for v, d in task.goal if state[v] != d]
        return PlanValidation(False, len(plan), f"goal {task.describe(unmet)} does not hold at "
                              f"the end", tuple(states), cost)
    return PlanValidation(True, None, "", tuple(states), cost)


class SASTaskBuilder:
    """Build a :class:`SASTask` from names.

    >>> b = SASTask.builder("demo")
    >>> b.add_variable("robot_Q", ["free", "full"])
    0
    >>> b.set_init({"robot_Q": "free"}); b.set_goal({"robot_Q": "full"})
    >>> b.add_operator("grab", pre={"robot_Q": "free"}, eff={"robot_Q": "full"})
    >>> b.build().operators[0].name
    'grab'
    """

    def __init__(self, name: str = "task"):
        self.name = name
        self._vars: list[Variable] = []
        self._var_index: dict[str, int] = {}
        self._init: dict[str, str] = {}
        self._goal: dict[str, str] = {}
        self._ops: list[Operator] = []

    def add_variable(self, name: str, values: Sequence[str]) -> int:
        """Add a variable with its value names; returns its index."""
        if name in self._var_index:
            raise InputError("duplicate variable name", source=f"builder {self.name!r}",
                             field="variables", value=name)
        self._var_index[name] = len(self._vars)
        self._vars.append(Variable(name, tuple(values)))
        return len(self._vars) - 1

    def _fact(self, var: str, value: str, where: str) -> Fact:
        if var not in self._var_index:
            raise UnknownNameError("unknown variable", source=f"builder {self.name!r}",
                                   field=where, value=var)
        v = self._var_index[var]
        try:
            return (v, self._vars[v].values.index(value))
        except ValueError:
            raise UnknownNameError(f"unknown value of variable {var!r} (values: "
                                   f"{list(self._vars[v].values)})", source=f"builder {self.name!r}",
                                   field=where, value=value) from None

    def _partial(self, mapping: Mapping[str, str] | None, where: str) -> PartialState:
        return tuple(sorted(self._fact(k, v, where) for k, v in (mapping or {}).items()))

    def set_init(self, assignment: Mapping[str, str]) -> None:
        """Set (or update) initial values by name; every variable needs one before ``build``."""
        for k, v in assignment.items():
            self._fact(k, v, "init")
        self._init.update(assignment)

    def set_goal(self, assignment: Mapping[str, str]) -> None:
        """Set the goal partial state by name (replaces a previous goal)."""
        self._partial(assignment, "goal")
        self._goal = dict(assignment)

    def add_operator(self, name: str, pre: Mapping[str, str] | None = None,
                     eff: Mapping[str, str] | None = None,
                     cond_eff: Iterable[tuple[Mapping[str, str], Mapping[str, str]]] = (),
                     cost: int = 1) -> None:
        """Add an operator: preconditions, unconditional effects and ``[(cond, eff), ...]``."""
        where = f"operators[{name!r}]"
        effects = [Effect(v, d) for v, d in self._partial(eff, where + ".eff")]
        for cond, ce in cond_eff:
            c = self._partial(cond, where + ".cond_eff")
            effects.extend(Effect(v, d, c) for v, d in self._partial(ce, where + ".cond_eff"))
        self._ops.append(Operator(name, self._partial(pre, where + ".pre"), tuple(effects), cost))

    def build(self) -> SASTask:
        missing = [v.name for v in self._vars if v.name not in self._init]
        if missing:
            raise InputError("initial state misses variables", source=f"builder {self.name!r}",
                             field="init", value=missing)
        init = tuple(self._fact(v.name, self._init[v.name], "init")[1] for v in self._vars)
        return SASTask(tuple(self._vars), tuple(self._ops), init,
                       self._partial(self._goal, "goal"), self.name)


def eliminate_redundant_actions(task: SASTask, plan: Sequence[OpRef]) -> list[str]:
    """Greedy action elimination (Nakhost & Müller, ICAPS 2010): drop step i and every later step
    that is then no longer applicable; keep the shorter plan if it still reaches the goal, and
    repeat from the same index. Returns operator names; the result is a valid plan of ``task``
    and a subsequence of ``plan`` (which must itself be valid).

    Greedy searches (``lama-first``) return plans with detours — an object put down and taken up
    again — whose geometry is only more NLPs to solve; on a reformulated task the shortened plan
    is still a plan of that task, so it avoids every forbidden conflict.
    """
    ops = [task.operator(p) for p in plan]
    v = validate_plan(task, ops)
    if not v.valid:
        raise InputError(f"not a valid plan: {v.reason}", source=f"SASTask {task.name!r}",
                         field="plan", value=[o.name for o in ops])
    states = list(v.states)
    i = 0
    while i < len(ops):
        state, kept = states[i], []
        for o in ops[i + 1:]:
            if all(state[var] == d for var, d in o.pre):
                new, _ = task._apply(state, o)
                if new is not None:
                    state = new
                    kept.append(o)
        if task.is_goal(state):
            ops = ops[:i] + kept
            states = list(validate_plan(task, ops).states)
        else:
            i += 1
    return [o.name for o in ops]
