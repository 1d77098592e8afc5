"""The TAMP meta-solver on the TAMP Computation Tree (thesis ch. 7, Algorithm "TAMP meta-solver").

A best-first search over *computational states* ``N = (s, x, X̃, Φ)`` (thesis §"The TAMP
Computation Tree"), read on the PNTC factored NLP of the node's plan prefix π = a_1..a_K:

* ``s`` — the discrete SAS+ state reached by π (``SASTask.successor`` from ``s_0``);
* ``x`` — the *fixed* continuous states: the keyframe values of steps 0..j (``N.values``,
  ``N.fixed = j``), assigned by the last numeric expansion on the path from the root (step 0,
  the initial state, is fixed from the start: the ``Ref`` factors of step 0 pin it);
* ``X̃`` — the *free* continuous states: the keyframe variables of the steps j+1..K of π;
* ``Φ`` — the factors of π's keyframe graph (``keyframes_nlp(build_graph(domain, π))``) that
  touch a free variable.

Operations (the computation tree's two edges):

* **discrete expansion** with an applicable operator a: the child ``(succ(s, a), x, X̃ ∪ x̃',
  Φ ∪ φ')`` — prefix π + a, the same fixed values. Its cost is zero: no NLP is built.
* **numeric expansion**: the NLP of the free states. Its factors are those of π's keyframe
  graph that touch a free variable (or a variable with no value yet), its variables the keys
  those factors touch; every variable whose value is already fixed is pinned by a ``Ref``
  factor (the NLP solver's compaction substitutes it). It is solved with
  :meth:`~ftamp.solvers.context.RunContext.solve_nlp` from a fresh seed, derived from the
  run's seed and a counter of numeric expansions, so a node tried again gets a new attempt.
  A solution is then checked against *all* factors of π's keyframe graph at the joint values
  (a factor on fixed variables only that appears in the longer prefix counts too); a
  violation there is a FAIL like an infeasible solve. On success the new node
  ``(s, x', ∅, ∅)`` fixes every step of π (g_c = K).

Score (thesis eq. f-score): ``f(N) = [c_TASK(s) + g_TAMP(N) + l(N), −g_c(N)]``, lowest first,
with ``c_TASK(s)`` the length of a Fast Downward plan from ``s`` (the run's planner chain,
:func:`~ftamp.solvers.planning.plan_once`, on the task with ``s`` as initial state; cached per
discrete state — and each state on the plan found is cached with the rest of that plan's
length, which is exact for an optimal planner and saves one call per state; a state with no
plan is dropped, and an unreachable goal ends the run at the first call, on ``s_0``),
``g_TAMP`` the prefix length K, ``l`` the computational level and ``g_c`` the number of fixed
steps j. Remaining ties go to a random number drawn from the run's seed when the entry is
pushed, then to the push order: the search is deterministic for a seed.

The loop is the thesis' Algorithm, with the level rules as written there: a numeric expansion
of N (success or FAIL) increments l(N) and reinserts N; its numeric child inherits the level
N had; discrete children inherit N's current level. Three policies of the one search:

* ``meta`` (Algorithm "TAMP meta-solver"): a node with free states is numerically expanded
  whenever it is chosen; after a *successful* numeric expansion it is also discretely expanded
  (its children keep the free states: joint optimisation of consecutive steps), after a FAIL
  it is not. A node without free states is discretely expanded.
* ``opt`` (optimisation-based): numeric expansion only at nodes that reach the discrete goal —
  all keyframes of a candidate plan jointly; other nodes are discretely expanded.
* ``sampling`` (sampling-based): numeric expansion of every node with free states, and discrete
  expansion only of nodes without them — never two consecutive free states.

Choices where the thesis is silent: a node is discretely expanded at most once (the
pseudocode would add the same children again each time a reinserted node is expanded
successfully); a node whose level would exceed ``max_level`` is not reinserted, and a prefix
of ``max_depth`` actions is not expanded further, so the tree is finite and an exhausted tree
is ``no_plan``; the root (no free states) is discretely expanded.

A node at the discrete goal with every step fixed ends the run through
:func:`~ftamp.solvers.trajectory.finish_with_trajectory` (the keyframes alone when
``config.trajectory`` is off); if its trajectory fails, the node is dropped and the search goes
on. Counters (``stats``): ``numeric_expansions`` (``numeric_inner`` of them at nodes not at the
discrete goal, ``numeric_goal`` at the goal), ``numeric_failures``, ``numeric_time`` (seconds
in numeric expansions: the thesis' compute metric), ``discrete_expansions``, ``nodes``
(created), ``max_level`` (highest level reached), ``task_heuristic_calls``.

The computation tree of the run is recorded beside the counters, as ``stats["tree"]`` (plain
JSON data; :mod:`ftamp.viz.tree` draws it, ``ftamp tree`` writes the drawing)::

    {"format": "ftamp-meta-tree/1", "policy": "meta", "nodes": [node, ...]}

one ``node`` per computational state created and per failed numeric expansion, in the order of
creation (``id`` = its index; the root is node 0). Each node holds ``parent`` (None for the
root), ``edge`` (``root``, ``discrete`` or ``numeric``: the expansion that created it),
``action`` (the operator a discrete expansion applied; None otherwise), ``depth`` (the prefix
length K), ``fixed`` (g_c: the fixed steps), ``free`` (|X̃|), ``level`` (l at creation; for a
numeric child: the level of its parent when it was expanded), ``goal`` (the prefix reaches the
discrete goal), ``kind`` (``fixed``: no free states; ``goal``: no free states at the discrete
goal; ``free``: free states; ``failed``: a numeric expansion that FAILED), ``chosen`` (how often
the search popped it), ``first_chosen`` and ``last_chosen`` (its first and last rank in the pop
order, or None), ``pruned`` (c_TASK
found no plan from its discrete state: never pushed), ``solution`` (the node that ended the run);
a numeric node also holds ``steps`` (the first and last step it assigned) and ``expansion`` (its
rank among the run's numeric expansions, from 1). Counts: nodes of edge ``numeric`` =
``numeric_expansions``, of kind ``failed`` = ``numeric_failures`` (plus one flagged
``interrupted`` if the time limit cut an expansion short), all other nodes = ``nodes`` (a run
that ends at the first c_TASK call has the root alone, and ``nodes`` = 0). The recording only
appends to a list: it changes neither the search nor its result.
"""

from __future__ import annotations

import heapq
import itertools
import time
from dataclasses import asdict, dataclass

import numpy as np

from ftamp.errors import InputError
from ftamp.nlp import FactoredNLP, Values
from ftamp.nlp.assembly import Assembly
from ftamp.nlp.factor import Ref
from ftamp.pntc.builder import build_graph
from ftamp.pntc.relax import keyframes_nlp
from ftamp.solution import Solution, SolveStatus
from ftamp.solvers.base import OutOfTime
from ftamp.solvers.context import RunContext, Solver, planner_failure
from ftamp.solvers.options import PlanningOptions
from ftamp.solvers.planning import plan_once
from ftamp.solvers.trajectory import finish_with_trajectory
from ftamp.symbolic import PlannerStatus, SASTask

__all__ = ["MetaOptions", "MetaSolver", "MetaSearch", "POLICIES", "DESCRIPTIONS"]

POLICIES = ("meta", "opt", "sampling")

DESCRIPTIONS = {
    "meta": "TAMP meta-solver on the TAMP Computation Tree (numeric expansion chosen by the score)",
    "opt": "TAMP Computation Tree, optimisation-based policy (numeric expansion of complete plans)",
    "sampling": "TAMP Computation Tree, sampling-based policy (one free state at a time)",
}

#: the seed of the n-th numeric expansion of a run with seed s: s + _SEED_STRIDE · (n + 1)
_SEED_STRIDE = 104_729


@dataclass(frozen=True)
class MetaOptions(PlanningOptions):
    """The TAMP meta-solver (thesis ch. 7). Its variants differ in the policy."""

    #: which expansions the search may choose: meta (the thesis' meta-solver), opt (numeric
    #: expansion only at the discrete goal) or sampling (no two consecutive free states)
    #: (default meta)
    policy: str = "meta"
    #: the longest plan prefix, in actions, that is expanded further (default 40)
    max_depth: int = 40
    #: the highest computational level of a node: a node whose level would exceed it is not
    #: reinserted (default 20)
    max_level: int = 20

    def check(self) -> None:
        super().check()
        if self.policy not in POLICIES:
            raise InputError(f"unknown policy {self.policy!r} (known: {', '.join(POLICIES)})",
                             field="options.policy", value=self.policy)
        if self.max_depth < 1:
            raise InputError(f"max_depth must be a positive integer, got {self.max_depth}",
                             field="options.max_depth", value=self.max_depth)
        if self.max_level < 0:
            raise InputError(f"max_level must be a non-negative integer, got {self.max_level}",
                             field="options.max_level", value=self.max_level)


@dataclass(eq=False)
class _Node:
    """A computational state: discrete state, prefix, fixed values (steps 0..fixed), level."""

    state: tuple
    plan: tuple
    values: Values
    fixed: int
    level: int = 0
    expanded: bool = False
    tid: int = -1       #: its node in the recorded computation tree
    version: int = 0    #: the reformulation of the task ``state`` belongs to
    tries: int = 0      #: its numeric expansions so far

    @property
    def n_free(self) -> int:
        """|X̃|: the steps of the prefix whose keyframes are not assigned."""
        return len(self.plan) - self.fixed


@dataclass
class _Counters:
    numeric_expansions: int = 0
    numeric_inner: int = 0
    numeric_goal: int = 0
    numeric_failures: int = 0
    numeric_time: float = 0.0
    discrete_expansions: int = 0
    nodes: int = 0
    max_level: int = 0
    task_heuristic_calls: int = 0

    def to_dict(self) -> dict:
        return asdict(self)


TREE_FORMAT = "ftamp-meta-tree/1"


class _Tree:
    """The computation tree as it is created: one JSON-ready dict per node (see the module
    docstring). Appends only; the search never reads it."""

    def __init__(self, policy: str):
        self.policy = policy
        self.nodes: list[dict] = []
        self.pops = 0

    def _add(self, parent: int | None, edge: str, node: _Node, kind: str, goal: bool,
             level: int, **extra) -> dict:
        rec = {"id": len(self.nodes), "parent": parent, "edge": edge,
               "action": node.plan[-1] if edge == "discrete" else None,
               "depth": len(node.plan), "fixed": node.fixed, "free": node.n_free,
               "level": level, "goal": goal, "kind": kind, "chosen": 0, "first_chosen": None,
               "last_chosen": None,
               "pruned": False, "solution": False, **extra}
        self.nodes.append(rec)
        node.tid = rec["id"]
        return rec

    def state(self, parent: _Node | None, node: _Node, goal: bool, edge: str, **extra) -> None:
        """A computational state: the root, a discrete child or a numeric child."""
        kind = "free" if node.n_free else ("goal" if goal and node.plan else "fixed")
        self._add(None if parent is None else parent.tid, edge, node, kind, goal, node.level,
                  **extra)

    def failed(self, parent: _Node, goal: bool, **extra) -> None:
        """A numeric expansion of ``parent`` that FAILED (a dead child)."""
        dead = _Node(parent.state, parent.plan, parent.values, parent.fixed, parent.level)
        self._add(parent.tid, "numeric", dead, "failed", goal, parent.level, **extra)

    def chosen(self, node: _Node) -> None:
        rec = self.nodes[node.tid]
        if rec["first_chosen"] is None:
            rec["first_chosen"] = self.pops
        rec["chosen"] += 1
        rec["last_chosen"] = self.pops
        self.pops += 1

    def to_dict(self) -> dict:
        return {"format": TREE_FORMAT, "policy": self.policy, "nodes": self.nodes}


class _Stop(Exception):
    """The task planner ended the run (timeout or crash on a heuristic call)."""

    def __init__(self, status: PlannerStatus):
        self.status = status


class MetaSolver(Solver):
    """One search over the TAMP Computation Tree; ``policy`` picks the expansions allowed."""

    default_options = MetaOptions()

    def __init__(self, policy: str = "meta", name: str | None = None,
                 options: MetaOptions | None = None):
        if policy not in POLICIES:
            raise InputError(f"unknown policy {policy!r} (known: {', '.join(POLICIES)})",
                             field="policy", value=policy)
        self.name = name or ("meta" if policy == "meta" else f"meta_{policy}")
        self.description = DESCRIPTIONS[policy]
        self.default_options = options or MetaOptions(policy=policy)

    def _search(self, domain, ctx: RunContext) -> "MetaSearch":
        """The search of a run (a subclass of :class:`MetaSearch` adds to it)."""
        return MetaSearch(domain, ctx)

    def _solve(self, domain, ctx: RunContext) -> Solution:
        return self._search(domain, ctx).run()


def cache_plan(task, state, plan, cache: dict) -> None:
    """c_TASK of ``state`` and of every state along ``plan`` from it (the rest's length)."""
    n = len(plan)
    cache[state] = n
    s = state
    for i, op in enumerate(plan):
        s = task.successor(s, op)
        cache.setdefault(s, n - i - 1)


def expansion_nlp(kf: FactoredNLP, node: _Node) -> tuple[FactoredNLP, set]:
    """The NLP of the numeric expansion of ``node`` on its prefix's keyframe graph ``kf``, and
    the keys it assigns: the factors touching a variable without a value (a free state), the
    valued variables they touch pinned by ``Ref``."""
    known = node.values
    unknown = {v.key for v in kf.variables
               if v.key not in known or (v.time is not None and v.time > node.fixed)}
    sub = kf.subgraph(lambda f: any(k in unknown for k in f.keys))
    pins = [Ref(k, known[k], name=f"Fixed({k})") for k in sub.keys if k not in unknown]
    return FactoredNLP(sub.variables, list(sub.factors) + pins,
                       f"numeric({len(node.plan)})"), unknown


def complete_values(kf: FactoredNLP, node: _Node, unknown: set, found: Values | None,
                    ctx: RunContext) -> Values | None:
    """The values of every keyframe variable of ``kf``: those of ``node`` with ``found`` (the
    expansion's solution, or None: FAIL) for ``unknown``; None unless every factor of ``kf``
    holds at the joint values."""
    if found is None:
        return None
    values = node.values.copy()
    values.update({k: found[k] for k in unknown})
    missing = [k for k in kf.keys if k not in values]
    if missing:        # a variable no factor touches: not expected from Π, but keep it whole
        return None
    asm = Assembly(kf)
    ev = asm.evaluate(asm.to_vector(values), jac=False)
    if ev.bad_factor >= 0:
        return None
    viol = asm.factor_violations(ev.r)
    tol = 2.0 * ctx.config.nlp.tol
    return values if viol.size == 0 or float(np.max(viol)) <= tol else None


class MetaSearch:
    """The state of one run of the meta-solver: the task whose c_TASK scores the nodes and whose
    operators expand them, the open list, the tree, the counters. :meth:`run` is the thesis'
    loop; a subclass (``meta_conflicts``) hooks into :meth:`solve_expansion` (how the NLP of a
    numeric expansion is answered), :meth:`on_failure` (after a FAIL) and :meth:`replace_task`
    (a reformulated task: the nodes made before it are re-read in it when they are next met)."""

    def __init__(self, domain, ctx: RunContext):
        self.domain = domain
        self.ctx = ctx
        self.opts: MetaOptions = ctx.options
        self.task: SASTask = domain.task
        self.version = 0            #: how often the task was replaced
        self.counters = _Counters()
        ctx.add_stats(self.counters.to_dict)
        self.tree = _Tree(self.opts.policy)
        ctx.add_stats(lambda: {"tree": self.tree.to_dict()})
        self.h_cache: dict[tuple, int | None] = {}
        self.rng = np.random.default_rng(ctx.seed)
        self.order = itertools.count()
        self.open_list: list = []
        self.graphs: dict[tuple, tuple] = {}

    # -- the task and its heuristic -----------------------------------------------------------
    def c_task(self, state) -> int | None:
        if state not in self.h_cache:
            if self.ctx.deadline.expired:       # a wide expansion: one planner call per child
                raise OutOfTime
            task = self.task
            self.counters.task_heuristic_calls += 1
            sub = SASTask.derived(task.variables, task.operators, state, task.goal,
                                  name=task.name)
            r = plan_once(sub, self.ctx)
            if r.status is PlannerStatus.SOLVED:
                cache_plan(task, state, r.plan, self.h_cache)
            elif r.status is PlannerStatus.UNSOLVABLE:
                self.h_cache[state] = None
            else:
                raise _Stop(r.status)
        return self.h_cache[state]

    def replace_task(self, task: SASTask) -> None:
        """Score and expand with ``task`` from now on (its plans, projected on operator names,
        are plans of the domain's task): c_TASK's cache starts anew, and a node made before is
        re-read in ``task`` (:meth:`refresh`) when it is next pushed or popped."""
        self.task = task
        self.version += 1
        self.h_cache = {}

    def refresh(self, node: _Node) -> bool:
        """``node``'s discrete state in the current task, by replaying its prefix from the
        task's initial state; False when the prefix is no longer a prefix of the task's plans
        (an operator became inapplicable, or a forbidden sequence was passed: a dead end)."""
        if node.version == self.version:
            return True
        task = self.task
        s = task.init
        for name in node.plan:
            if not task.applicable(s, name):
                return False
            s = task.successor(s, name)
        node.state, node.version = s, self.version
        return not self.dead(s)

    def dead(self, state) -> bool:
        """A state from which no plan of the current task exists by construction (the base
        search: never)."""
        return False

    # -- the open list ------------------------------------------------------------------------
    def push(self, node: _Node) -> None:
        if not self.refresh(node):
            self.prune(node)
            return
        h = self.c_task(node.state)
        if h is None:
            self.unreachable(node)
            return
        self.counters.max_level = max(self.counters.max_level, node.level)
        heapq.heappush(self.open_list, (h + len(node.plan) + node.level, -node.fixed,
                                        float(self.rng.random()), next(self.order), node))

    def prune(self, node: _Node) -> None:
        """``node`` contains what the current task forbids (never with the domain's task)."""
        self.tree.nodes[node.tid]["pruned"] = True

    def unreachable(self, node: _Node) -> None:
        """c_TASK found no plan from ``node``'s discrete state: it is never pushed."""
        self.tree.nodes[node.tid]["pruned"] = True

    def exhausted(self) -> bool:
        """The open list ran empty: True if the search goes on (something was pushed again);
        the base search ends (no plan)."""
        return False

    def reinsert(self, node: _Node) -> None:
        node.level += 1
        if node.level <= self.opts.max_level:
            self.push(node)

    def kf_graph(self, plan: tuple) -> FactoredNLP:
        return self.prefix_graph(plan)[1]

    def prefix_graph(self, plan: tuple) -> tuple:
        """(PNTC graph, keyframe graph) of a plan prefix, built once per prefix."""
        g = self.graphs.get(plan)
        if g is None:
            graph = build_graph(self.domain, list(plan))
            g = (graph, keyframes_nlp(graph))
            self.graphs[plan] = g
        return g

    # -- the two expansions -------------------------------------------------------------------
    def solve_expansion(self, nlp: FactoredNLP, node: _Node, seed: int) -> Values | None:
        """The solution of a numeric expansion's NLP, or None (FAIL)."""
        res = self.ctx.solve_nlp(nlp, seed=seed)
        return res.values if res.feasible else None

    def on_failure(self, node: _Node) -> None:
        """After a FAIL of ``node``'s numeric expansion (the base search: nothing)."""

    def numeric(self, node: _Node) -> _Node | None:
        """Numeric_Expansion(N): all free states jointly, or None (FAIL)."""
        ctx, counters, tree, task = self.ctx, self.counters, self.tree, self.task
        t0 = time.perf_counter()
        seed = ctx.seed + _SEED_STRIDE * (counters.numeric_expansions + 1)
        counters.numeric_expansions += 1
        goal = task.is_goal(node.state)
        if goal:
            counters.numeric_goal += 1
        else:
            counters.numeric_inner += 1
        edge = {"steps": [node.fixed + 1, len(node.plan)],
                "expansion": counters.numeric_expansions}
        try:
            kf = self.kf_graph(node.plan)
            nlp, unknown = expansion_nlp(kf, node)
            found = self.solve_expansion(nlp, node, seed)
            node.tries += 1
            values = complete_values(kf, node, unknown, found, ctx)
        except BaseException:
            tree.failed(node, goal, interrupted=True, **edge)
            raise
        finally:
            counters.numeric_time += time.perf_counter() - t0
        ctx.report("nlp", plan=list(node.plan), feasible=values is not None)
        if values is None:
            counters.numeric_failures += 1
            tree.failed(node, goal, **edge)
            return None
        counters.nodes += 1
        child = _Node(node.state, node.plan, values, len(node.plan), node.level,
                      version=node.version)
        tree.state(node, child, goal, "numeric", **edge)
        return child

    def discrete(self, node: _Node) -> None:
        if node.expanded or len(node.plan) >= self.opts.max_depth:
            return
        node.expanded = True
        self.counters.discrete_expansions += 1
        task = self.task
        for op in task.applicable_operators(node.state):
            self.counters.nodes += 1
            child = _Node(task.successor(node.state, op), node.plan + (op.name,),
                          node.values, node.fixed, node.level, version=node.version)
            self.tree.state(node, child, task.is_goal(child.state), "discrete")
            self.push(child)

    # -- the loop -----------------------------------------------------------------------------
    def run(self) -> Solution:
        ctx, opts, tree, task = self.ctx, self.opts, self.tree, self.task
        root = _Node(task.init, (), Values(), 0)
        tree.state(None, root, task.is_goal(task.init), "root")
        # c_TASK(s_0): an unreachable goal ends the run at this one planner call
        res = plan_once(task, ctx)
        if res.status is not PlannerStatus.SOLVED:
            return ctx.planner_failed(res.status)
        cache_plan(task, task.init, res.plan, self.h_cache)
        try:
            self.counters.nodes += 1
            self.push(root)
            while self.open_list or (not ctx.deadline.expired and self.exhausted()):
                if ctx.deadline.expired:
                    return ctx.finish(SolveStatus.TIMEOUT, "no plan within the time limit")
                if not self.open_list:
                    continue         # what exhausted() pushed again was pruned at once
                node = heapq.heappop(self.open_list)[-1]
                if node.version != self.version:
                    # made before the task was reformulated: re-read and re-scored in it
                    self.push(node)
                    continue
                tree.chosen(node)
                goal = self.task.is_goal(node.state)
                if goal and node.n_free == 0 and node.plan:
                    plan = list(node.plan)
                    ctx.stats.plans_tried += 1
                    motion = finish_with_trajectory(self.domain, plan, node.values, ctx)
                    if motion is not None:
                        tree.nodes[node.tid]["solution"] = True
                        ctx.report("solved", plan=plan)
                        return ctx.finish(SolveStatus.SOLVED, plan=plan, motion=motion)
                    continue
                if node.n_free > 0 and (opts.policy != "opt" or goal):
                    child = self.numeric(node)
                    if child is None:
                        self.on_failure(node)
                        self.reinsert(node)
                        continue
                    self.push(child)
                    self.reinsert(node)
                if node.n_free == 0 or opts.policy != "sampling":
                    self.discrete(node)
        except _Stop as stop:
            st, msg = planner_failure(stop.status)
            return ctx.finish(st, msg)
        if ctx.deadline.expired:
            return ctx.finish(SolveStatus.TIMEOUT, "no plan within the time limit")
        return ctx.finish(SolveStatus.NO_PLAN, "computation tree exhausted (depth ≤ "
                          f"{opts.max_depth}, level ≤ {opts.max_level})")
