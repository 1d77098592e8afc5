"""The frame of one solver run: :class:`RunContext` and the :class:`Solver` base class.

Every solver runs inside a :class:`RunContext`, which holds what a run shares: the common
config and the solver's typed options, the deadline, the counters, the progress callback, the
NLP config trimmed to the time left, the conflicts learned — and builds the one, final
:class:`~ftamp.solution.Solution`. A solver is then the walk of its algorithm::

    class MySolver(Solver):
        name, description = "mine", "..."
        default_options = PlanningOptions()

        def _solve(self, domain, ctx):
            res = plan_once(domain.task, ctx)            # Fast Downward, with the fallback chain
            ...
            r = ctx.solve_nlp(keyframes_nlp(graph))      # counted; NaN raises NumericalTrouble
            ...
            return ctx.finish(SolveStatus.SOLVED, plan=plan, motion=motion)

:meth:`Solver.solve` turns :class:`~ftamp.solvers.base.NumericalTrouble` into status ``error``
(never "infeasible") and :class:`~ftamp.solvers.base.OutOfTime` into ``timeout``.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

from ftamp.nlp import NLPStatus
from ftamp.nlp.solver import ALConfig, AugmentedLagrangian, NLPResult
from ftamp.pntc import Trace
from ftamp.solution import Solution, SolveStatus
from ftamp.solvers.base import Deadline, NumericalTrouble, OutOfTime, Progress, SolverConfig, Stats
from ftamp.solvers.options import PlanningOptions, SolverOptions
from ftamp.solvers.warm_start import WarmStartStats, load_warm_start
from ftamp.symbolic import PlannerStatus

__all__ = ["RunContext", "Solver", "ConflictRecord", "planner_failure"]


@dataclass(frozen=True)
class ConflictRecord:
    """A conflict a solver learned, in one schema for every solver.

    ``kind`` says what refuted it: a relaxation's name (Factored-NLP Planner), ``keyframes`` /
    ``pose`` (the bound that refuted a prefix), ``pose_pattern``, or ``trajectory`` (the
    keyframes were feasible, the motion was not). ``trace`` is the sequence of partial states
    forbidden at any step (``None`` for a pure prefix conflict); ``prefix`` the plan prefix
    forbidden from the initial state (``None`` for a partial-state conflict); ``factors`` the
    names of the infeasible subgraph's factors in the plan's graph, where there is one."""

    kind: str
    plan: tuple[str, ...]
    trace: Trace | None = None
    prefix: tuple[str, ...] | None = None
    n_factors: int | None = None
    extraction: str | None = None
    factors: tuple[str, ...] | None = None

    def to_dict(self) -> dict[str, Any]:
        t = self.trace
        length = len(self.prefix) if self.prefix is not None else (
            len(t.partial_states) if t is not None else 0)
        return {"kind": self.kind, "plan": list(self.plan),
                "prefix": None if self.prefix is None else list(self.prefix), "length": length,
                "offset": None if t is None else t.offset,
                "partial_states": None if t is None else [dict(p) for p in t.partial_states],
                "anchored": None if t is None else bool(t.anchored),
                "repeat": None if t is None else bool(t.repeat),
                "n_factors": self.n_factors, "extraction": self.extraction,
                "factors": None if self.factors is None else list(self.factors)}


def planner_failure(status: PlannerStatus) -> tuple[SolveStatus, str]:
    """(status, message) of a run that ends because the task planner returned no plan."""
    if status is PlannerStatus.UNSOLVABLE:
        return SolveStatus.NO_PLAN, "no plan within limits: the task planner proved the goal unreachable"
    if status is PlannerStatus.TIMEOUT:
        return SolveStatus.TIMEOUT, "task planner: out of time"
    return SolveStatus.ERROR, f"task planner: {status.value}"


class RunContext:
    """One solver run: config, typed options, deadline, counters, progress, conflicts."""

    def __init__(self, config: SolverConfig, options: SolverOptions, *, solver: str,
                 problem: str = "", progress: Progress | None = None):
        self.config = config
        self.options = options
        self.solver = solver
        self.problem = problem
        self.deadline = Deadline(config.time_limit)
        self.stats = Stats()
        self.conflicts: list[ConflictRecord] = []
        self._progress = progress
        self._stat_sources: list[Callable[[], dict]] = []
        #: the run's learned warm start bound to its problem (option ``warm_start``;
        #: :mod:`ftamp.solvers.warm_start`), or None
        self.warm_start = None
        self.warm_stats = WarmStartStats()

    # -- the run's settings -----------------------------------------------------------------
    @property
    def seed(self) -> int:
        return self.config.seed

    def nlp_config(self, restarts: int | None = None) -> ALConfig:
        """The NLP solver's config for a solve started now: the run's restarts (or
        ``restarts``) and workers, its time limit trimmed to the time left (at least 50 ms)."""
        c = self.config
        return replace(c.nlp, restarts=c.restarts if restarts is None else restarts,
                       workers=c.workers,
                       time_limit=max(0.05, min(c.nlp.time_limit, self.deadline.remaining)))

    def solve_nlp(self, nlp, init=None, seed: int | None = None,
                  restarts: int | None = None) -> NLPResult:
        """Solve ``nlp`` with :meth:`nlp_config` (seed: the run's unless given; ``restarts``:
        the run's unless given), count it, and raise :class:`NumericalTrouble` on NaN/inf — a
        modelling error, never a verdict. When ``nlp`` is the graph of the run's warm start,
        the attempts start from its guesses (:meth:`_solve_from`); the warm start decides what
        a given ``init`` (e.g. the graph database's partial solution) does to them."""
        cfg = self.nlp_config(restarts)
        seed = self.seed if seed is None else seed
        starts = None
        if self.warm_start is not None:
            starts = self.warm_start.starts(nlp, cfg.restarts, seed, cfg.time_limit, init)
        if starts:
            res = self._solve_from(nlp, starts, seed, cfg)
        else:
            res = AugmentedLagrangian(cfg).solve(nlp, init=init, seed=seed)
        self.stats.count_nlp(res, len(nlp.variables))
        if res.status is NLPStatus.NUMERICAL_FAILURE:
            raise NumericalTrouble(res.message)
        return res

    def _solve_from(self, nlp, starts, seed: int, cfg: ALConfig) -> NLPResult:
        """One attempt from each of ``starts`` in turn until one is feasible or the run's time
        is up: the best result, with the attempts, evaluations and time of all."""
        t0 = time.perf_counter()
        best: NLPResult | None = None
        evaluations = made = 0
        for i, x0 in enumerate(starts):
            one = replace(cfg, restarts=1,
                          time_limit=max(0.05, min(cfg.time_limit, self.deadline.remaining)))
            res = AugmentedLagrangian(one).solve(nlp, init=x0, seed=seed + i)
            made += 1
            evaluations += res.evaluations
            if best is None or res.feasible or (not best.feasible
                                                and res.max_violation < best.max_violation):
                best = res
            if res.feasible or res.status is NLPStatus.NUMERICAL_FAILURE or self.deadline.expired:
                break
        assert best is not None
        best.attempts, best.evaluations = made, evaluations
        best.time_s = time.perf_counter() - t0
        w = self.warm_stats
        w.matched += 1
        w.starts += made
        w.solved += int(best.feasible)
        return best

    # -- what the run reports ---------------------------------------------------------------
    def report(self, event: str, **kw) -> None:
        """A progress event with the run's counters (the CLI turns these into a status line)."""
        if self._progress is not None:
            self._progress({"event": event, "elapsed": self.deadline.elapsed,
                            "limit": self.config.time_limit, "nlp_count": self.stats.nlp_calls,
                            "plans": self.stats.plans_tried, "conflicts": len(self.conflicts),
                            **kw})

    def add_conflict(self, record: ConflictRecord) -> None:
        self.conflicts.append(record)
        self.stats.conflicts += 1
        self.report("conflict", kind=record.kind, length=record.to_dict()["length"])

    def add_stats(self, source: Callable[[], dict]) -> None:
        """Counters of the solver's own objects (a graph database, a prefix cache), read when
        the Solution is built."""
        self._stat_sources.append(source)

    def stats_dict(self) -> dict:
        d = self.stats.to_dict()
        # asked for (a problem it does not fit reports zeros) or set on the context directly
        if self.warm_start is not None or getattr(self.options, "warm_start", ""):
            d.update(self.warm_stats.to_dict())
        for source in self._stat_sources:
            d.update(source())
        return d

    # -- the result ---------------------------------------------------------------------------
    def finish(self, status: SolveStatus, message: str = "", *, plan: Sequence[str] = (),
               motion: Solution | None = None) -> Solution:
        """The run's Solution, built once: ``motion`` (a validated motion from
        :func:`~ftamp.solvers.trajectory.finish_with_trajectory`) or none, with this run's
        identity, counters, conflicts and time."""
        base = motion if motion is not None else Solution(self.problem, self.solver, self.seed,
                                                           status)
        return dataclasses.replace(
            base, problem=self.problem, solver=self.solver, seed=self.seed,
            status=SolveStatus(status), plan=list(plan) if plan else list(base.plan),
            stats=self.stats_dict(), conflicts=[c.to_dict() for c in self.conflicts],
            time_s=self.deadline.elapsed, message=message)

    def planner_failed(self, status: PlannerStatus) -> Solution:
        """The Solution of a run that ends because the task planner returned no plan."""
        st, msg = planner_failure(status)
        return self.finish(st, msg)


class Solver:
    """Base class of the solvers: ``solve`` frames the run, ``_solve`` is the algorithm.

    Subclasses set ``name``, ``description`` and ``default_options`` (an instance of their
    family's options class, :mod:`ftamp.solvers.options`)."""

    name: str = ""
    description: str = ""
    default_options: SolverOptions = PlanningOptions()

    def options(self, config: SolverConfig | None = None) -> SolverOptions:
        """The typed options of a run with ``config``; raises :class:`~ftamp.errors.InputError`
        naming the key and the solver for an unknown key or a wrong value."""
        return self.default_options.parse((config or SolverConfig()).options, solver=self.name)

    def solve(self, domain, config: SolverConfig | None = None, progress: Progress | None = None,
              *, problem_name: str = "") -> Solution:
        cfg = config or SolverConfig()
        opts = self.options(cfg)
        # a learned warm start is loaded and bound before the run's clock starts (like the
        # problem, it is setup); a file that does not fit is an InputError before anything runs
        model = getattr(opts, "warm_start", "")
        warm = load_warm_start(model).bind(domain) if model else None
        ctx = RunContext(cfg, opts, solver=self.name, problem=problem_name, progress=progress)
        ctx.warm_start = warm
        try:
            return self._solve(domain, ctx)
        except NumericalTrouble as exc:
            return ctx.finish(SolveStatus.ERROR,
                              f"numerical failure in an NLP (a modelling error): {exc}")
        except OutOfTime:
            return ctx.finish(SolveStatus.TIMEOUT, "no plan within the time limit")

    def _solve(self, domain, ctx: RunContext) -> Solution:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"
