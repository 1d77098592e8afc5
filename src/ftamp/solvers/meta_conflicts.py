"""The TAMP meta-solver with conflicts inside it (thesis ch. 7, "future work").

The search of :mod:`ftamp.solvers.meta` (policy ``meta``: the same score, levels and
expansions) with the two ingredients the thesis names for larger problems, both taken from the
Factored-NLP Planner (ch. 5):

* **Conflicts.** After a numeric expansion of a node N with prefix π FAILS, the keyframe graph
  of π *without* the fixed values (so that a failure caused by an earlier sample is not taken
  for a property of π) goes to the Factored-NLP Planner's extraction
  (:func:`~ftamp.solvers.conflicts.extract_conflict`: relaxations, time search, convergence
  heuristic, the graph database) and to its soft-conflict check
  (:func:`~ftamp.solvers.fnpp.soften`: the subgraph solved again from ``soft_conflicts`` other
  seeds, a large one from ``soft_large_conflicts``; a solution releases it). An infeasible subgraph that survives is traced back to its sequence of partial
  states (:meth:`~ftamp.pntc.PNTCGraph.trace`) and compiled into the task exactly as the FNPP
  does (:func:`~ftamp.symbolic.forbid_sequence`; ``conflict_preconditions``: a conflict of one
  or two partial states becomes operator preconditions). The search then scores and expands
  with the reformulated task: c_TASK (the Fast Downward call on a discrete state) plans in it,
  and discrete expansion applies its operators — a prefix that contains a conflict either has
  an operator that is no longer applicable, or reaches a state whose tracking variable is set
  (a dead end, :meth:`MetaConflictsSearch.dead`), and is dropped without a planner call. A
  node made before the reformulation is re-read in the new task when it is next popped
  (its prefix replayed from the new initial state) and pushed again with its new score.
  A prefix is checked once (``conflict_after``: after how many FAILs of its nodes); one found
  feasible (no conflict) is not checked again. A conflict is the oracle's verdict (the NLP
  solver with its restarts), not a proof: when the tree runs empty with conflicts compiled,
  each is solved again from one new seed per round (``release_rounds``); one found feasible is
  released (never compiled again), the task is rebuilt from the domain's with the others, and
  every node dropped since the first conflict is pushed again. When no round releases one
  (``fallback``, default on), all are released and the search goes on as ``meta`` (no more
  checks, no refutation from the database trusted; nodes are never given up there: they rise
  in level up to ``max_level``); ``no_plan`` is then a
  tree that runs empty with no conflict compiled.
* **Reuse of numeric expansions.** Every solved expansion NLP (the free states' factors plus
  the ``Ref`` pins of the fixed values) goes into a :class:`~ftamp.solvers.graph_db.GraphDatabase`,
  the one the extraction uses. Before a node's *first* numeric expansion, its NLP is looked up:
  an NLP isomorphic to a subgraph of a solved one (variables and factors matched by type and
  entity without time indices, the pins by their values) takes that solution, mapped through
  the isomorphism, and is checked against every factor of the prefix as any expansion is; one
  that contains a refuted subgraph FAILS without a solve. A node's later expansions always
  solve from a new seed, so that a retried node gets a new sample, as in ``meta``.

Counters beyond ``meta``'s: ``conflict_checks`` (prefixes sent to the extraction),
``prefixes_feasible`` (checked, no conflict), ``conflict_pruned`` (nodes dropped because their
prefix contains a conflict), ``reuse_lookups``, ``reuse_hits`` (expansions answered from the
database), ``reuse_refuted`` (FAILs answered from it), ``task_versions`` (reformulations),
``conflicts_released``, ``fallbacks``, and the database's ``db_*``. The recorded tree (``stats["tree"]``) has, beyond ``meta``'s format,
``conflicts``: per conflict its ``index`` in the solution's conflicts, ``node`` (the FAILED node
whose check found it), ``pops`` (how many nodes had been chosen then), ``nodes`` (how many
tree nodes existed then) and, once released, ``released_pops`` and ``fallback`` (released by
the fallback); a node dropped for a conflict
has ``pruned`` and ``conflict_pruned``, one pushed again after a release ``restored``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from ftamp.errors import InputError
from ftamp.nlp import FactoredNLP, Values
from ftamp.solvers.conflicts import Oracle, extract_conflict
from ftamp.solvers.context import ConflictRecord, RunContext
from ftamp.solvers.fnpp import release_round, soften
from ftamp.solvers.graph_db import GraphDatabase
from ftamp.solvers.meta import MetaOptions, MetaSearch, MetaSolver, _Node
from ftamp.solvers.options import ConflictOptions
from ftamp.symbolic import forbid_sequence


__all__ = ["MetaConflictsOptions", "MetaConflictsSolver", "MetaConflictsSearch", "DESCRIPTION"]

DESCRIPTION = ("TAMP meta-solver with conflicts compiled into the task and numeric expansions "
               "reused across isomorphic sub-NLPs")


@dataclass(frozen=True)
class MetaConflictsOptions(MetaOptions, ConflictOptions):
    """The meta-solver with conflicts and reuse (policy ``meta``); the extraction switches and
    the conflict compilation are :class:`~ftamp.solvers.options.ConflictOptions`' (the FNPP's)."""

    #: extract a conflict from a prefix whose numeric expansion FAILED and compile it into
    #: the task (default on)
    conflicts: bool = True
    #: FAILs of a prefix's nodes before the prefix is checked for a conflict (default 1)
    conflict_after: int = 1
    #: answer a node's first numeric expansion from solved isomorphic sub-NLPs (default on)
    reuse: bool = True
    #: compile a conflict of one or two partial states as operator preconditions, so that
    #: discrete expansion never applies the step (default on)
    conflict_preconditions: bool = True
    #: re-solves of a conflict's subgraph from other seeds before it is compiled (default 2)
    soft_conflicts: int = 2
    #: when no round releases a conflict, release them all and go on as ``meta`` (default on)
    fallback: bool = True

    def check(self) -> None:
        super().check()
        if self.policy != "meta":
            raise InputError(f"meta_conflicts runs the policy 'meta', not {self.policy!r}",
                             field="options.policy", value=self.policy)
        if self.conflict_after < 1:
            raise InputError(f"conflict_after must be a positive integer, got "
                             f"{self.conflict_after}", field="options.conflict_after",
                             value=self.conflict_after)


@dataclass
class _Counts:
    conflict_checks: int = 0
    prefixes_feasible: int = 0
    conflict_pruned: int = 0
    reuse_lookups: int = 0
    reuse_hits: int = 0
    reuse_refuted: int = 0
    task_versions: int = 0
    fallbacks: int = 0

    def to_dict(self) -> dict:
        return asdict(self)


class MetaConflictsSearch(MetaSearch):
    """:class:`~ftamp.solvers.meta.MetaSearch` with conflicts compiled into its task and
    numeric expansions answered from a database of solved sub-NLPs (module docstring)."""

    def __init__(self, domain, ctx: RunContext):
        super().__init__(domain, ctx)
        opts: MetaConflictsOptions = ctx.options
        self.n_vars = len(domain.task.variables)
        self.more = _Counts()
        ctx.add_stats(self.more.to_dict)
        self.db = GraphDatabase() if (opts.graph_database or opts.reuse) else None
        if self.db is not None:
            db = self.db
            ctx.add_stats(lambda: {"db_queries": db.queries, "db_hits_feasible": db.hits_feasible,
                                   "db_hits_infeasible": db.hits_infeasible,
                                   "db_matches_aborted": db.aborted})
        self.oracle = Oracle(ctx, self.db if opts.graph_database else None)
        self.fails: dict[tuple, int] = {}
        self.checked: set[tuple] = set()
        self.seen_soft: dict = {}
        self.learned: list[dict] = []
        self.kept: list[dict] = []          #: the conflicts compiled into the task now
        self.released: set = set()          #: conflicts found feasible: never compiled again
        self.dropped: list[_Node] = []      #: nodes dropped while conflicts were compiled
        self.rounds = 0
        self.as_meta = False                #: after the fallback: no checks, no refutations
        # the tree with the conflicts beside its nodes (a later source overrides "tree")
        ctx.add_stats(lambda: {"tree": {**self.tree.to_dict(), "conflicts": list(self.learned)}})

    # -- conflicts ----------------------------------------------------------------------------
    def dead(self, state) -> bool:
        """A goal fact of a tracking variable (one the compilation added) that is violated: the
        variable is sticky, so the prefix passed a forbidden sequence."""
        return any(v >= self.n_vars and state[v] != d for v, d in self.task.goal)

    def prune(self, node: _Node) -> None:
        rec = self.tree.nodes[node.tid]
        rec["pruned"] = True
        rec["conflict_pruned"] = True
        self.more.conflict_pruned += 1
        self.dropped.append(node)

    def unreachable(self, node: _Node) -> None:
        super().unreachable(node)
        if self.kept:            # no plan because of the conflicts, perhaps: kept for a release
            self.dropped.append(node)

    def exhausted(self) -> bool:
        """The tree ran empty with conflicts compiled: they are the oracle's verdict (the NLP
        solver with its restarts), not a proof. Each kept conflict's subgraph is solved again
        from one new seed per round, for up to ``release_rounds`` rounds, until one is found
        feasible: it is released (never compiled again), the task rebuilt from the domain's
        with the others, and every node dropped since the first conflict pushed again (re-read
        in the rebuilt task). None released: with ``fallback`` all are released and the
        search goes on as ``meta`` (no more checks, no refutation from the database trusted);
        without, it ends (no plan)."""
        opts: MetaConflictsOptions = self.opts
        ctx = self.ctx
        while self.kept and self.rounds < opts.release_rounds and not ctx.deadline.expired:
            self.rounds += 1
            released = release_round([k["nlp"] for k in self.kept], self.oracle, ctx,
                                     self.rounds)
            if ctx.deadline.expired:
                return False
            if released:
                self._release(released)
                return True
        if self.kept and opts.fallback and not ctx.deadline.expired:
            # none could be released: drop them all and go on as ``meta`` does
            self.more.fallbacks += 1
            self.as_meta = True
            self._release(list(range(len(self.kept))), fallback=True)
            return True
        return False

    def _release(self, indices: list[int], fallback: bool = False) -> None:
        """Release the kept conflicts at ``indices``: rebuild the task without them and push
        every node dropped since the first conflict again."""
        for i in sorted(indices, reverse=True):
            kept = self.kept.pop(i)
            self.released.add(kept["key"])
            self.ctx.stats.conflicts_released += 1
            for rec in self.learned:
                if rec["index"] == kept["index"]:
                    rec["released_pops"] = self.tree.pops
                    rec["fallback"] = fallback
        task = self.domain.task
        for kept in self.kept:
            task = self._compile(task, kept)
        self.replace_task(task)
        self.more.task_versions += 1
        dropped, self.dropped = self.dropped, []
        for node in dropped:
            rec = self.tree.nodes[node.tid]
            rec["pruned"] = rec["conflict_pruned"] = False
            rec["restored"] = True
            self.push(node)

    def _compile(self, task, kept: dict):
        return forbid_sequence(task, kept["seq"], anchored=kept["anchored"],
                               repeat=kept["repeat"], shortcut=self.opts.conflict_preconditions)

    def _trace(self, graph, conflict):
        return graph.trace(conflict.factors, repeat=self.opts.repeat_conflicts,
                           merge=self.opts.merge_stutter)

    def on_failure(self, node: _Node) -> None:
        opts: MetaConflictsOptions = self.opts
        plan = node.plan
        if not opts.conflicts or self.as_meta or not plan or plan in self.checked:
            return
        self.fails[plan] = self.fails.get(plan, 0) + 1
        if self.fails[plan] < opts.conflict_after:
            return
        ctx = self.ctx
        graph, kf = self.prefix_graph(plan)
        cfg = opts.extraction
        self.more.conflict_checks += 1

        def extract(g, k):
            return extract_conflict(g, self.oracle, cfg, k)

        conflict = soften(extract(graph, kf), graph, kf, self.oracle,
                          lambda c: _seq_key(self._trace(graph, c).partial_states),
                          self.seen_soft, ctx, extract)
        if ctx.deadline.expired:
            return              # an extraction cut short proves nothing; the loop times out
        self.checked.add(plan)
        if conflict is None:
            self.more.prefixes_feasible += 1
            return
        trace = self._trace(graph, conflict)
        seq = [dict(p) for p in trace.partial_states]
        key = (_seq_key(seq), trace.anchored, trace.repeat)
        if key in self.released:
            return              # found feasible from another seed before: not compiled again
        record = ConflictRecord(conflict.relaxation, plan, trace, n_factors=len(conflict.factors),
                                extraction="meta", factors=tuple(f.name for f in conflict.factors))
        ctx.add_conflict(record)
        self.learned.append({"index": len(ctx.conflicts) - 1, "node": len(self.tree.nodes) - 1,
                             "pops": self.tree.pops, "nodes": len(self.tree.nodes)})
        self.tree.nodes[-1]["conflict"] = len(ctx.conflicts) - 1
        kept = {"index": len(ctx.conflicts) - 1, "seq": seq, "anchored": trace.anchored,
                "repeat": trace.repeat, "key": key, "nlp": graph.nlp.subgraph(conflict.factors)}
        self.kept.append(kept)
        self.replace_task(self._compile(self.task, kept))
        self.more.task_versions += 1

    # -- reuse --------------------------------------------------------------------------------
    def solve_expansion(self, nlp: FactoredNLP, node: _Node, seed: int) -> Values | None:
        db = self.db if self.opts.reuse else None
        if db is not None:
            self.more.reuse_lookups += 1
            known, values = db.lookup(nlp, self.ctx.deadline)
            if known is False and not self.as_meta:
                self.more.reuse_refuted += 1
                return None
            if known and node.tries == 0 and values is not None \
                    and all(k in values for k in nlp.keys):
                self.more.reuse_hits += 1
                return values
        res = self.ctx.solve_nlp(nlp, seed=seed)
        if db is not None and res.feasible:
            db.add(nlp, True, res.values)
        return res.values if res.feasible else None


class MetaConflictsSolver(MetaSolver):
    """``meta_conflicts``: the meta-solver's search with conflicts and reuse."""

    def __init__(self, name: str = "meta_conflicts", options: MetaConflictsOptions | None = None):
        super().__init__("meta", name=name, options=options or MetaConflictsOptions())
        self.description = DESCRIPTION

    def _search(self, domain, ctx: RunContext) -> MetaSearch:
        return MetaConflictsSearch(domain, ctx)


def _seq_key(seq):
    return tuple(tuple(sorted(p.items())) for p in seq)
