"""The solver protocol: a frozen config dataclass and ``solve(problem, config, progress)``.

Every solver takes a loaded :class:`~ftamp.scene.Problem` (or an already built
:class:`~ftamp.pntc.Domain`), honours ``config.time_limit`` and ``config.seed``, reports progress
through a callback (never prints) and returns a :class:`~ftamp.solution.Solution` whose status
says what happened — "no plan within limits" is a result, not an exception.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

from ftamp.nlp.solver import ALConfig

__all__ = ["SolverConfig", "Progress", "Stats", "Deadline", "NumericalTrouble", "planner_failure",
           "run_guarded", "planner_failure_solution"]


class NumericalTrouble(Exception):
    """Raised inside a solver when an NLP reports NaN/inf: a modelling bug, never evidence of
    geometric infeasibility. Solvers turn it into a Solution with status ``error``."""


def planner_failure(status) -> tuple[str, str]:
    """(SolveStatus, message) for a task-planner result that is not a plan."""
    from ftamp.solution import SolveStatus
    from ftamp.symbolic import PlannerStatus

    if status is PlannerStatus.UNSOLVABLE:
        return SolveStatus.NO_PLAN, "no plan within limits: the task planner proved the goal unreachable"
    if status is PlannerStatus.TIMEOUT:
        return SolveStatus.TIMEOUT, "task planner: out of time"
    return SolveStatus.ERROR, f"task planner: {status.value}"

Progress = Callable[[dict], None]


@dataclass(frozen=True)
class SolverConfig:
    time_limit: float = 100.0
    seed: int = 0
    trajectory: bool = True          #: optimise trajectories once the keyframes are feasible
    waypoints: int = 20
    restarts: int = 3                #: random restarts per NLP before it counts as infeasible
    planner_search: str = "astar-ff"    #: A* order on FF: near-shortest plans first
    #: if a ``planner_search`` call finds no plan within ``planner_primary_limit`` seconds, the
    #: same task goes to this (faster, greedier) search with the time left; None: no fallback.
    #: A* on FF must exhaust a plateau of length N before it returns a plan of length N + 1: on
    #: blocks_split_3 one such call took 45 s, the next one timed out. Lazy weighted A* on FF after
    #: 2 s (before: lama-first after 10 s): on the 15 Lab/Work/Field problems no call reaches
    #: 2 s (the same NLP counts, seed 0), on blocks_split_3 66 → 34 s (docs/benchmarks.md §3b)
    #: A chain "a>b": lazy weighted A* on FF with w = 2 for at most ``planner_stage_limit``
    #: seconds, then w = 3 (before: w = 3 alone; remove_transfer 24 → 19 actions, and with
    #: ``planner_skip_after`` 253 → 170 s over five runs of it and the cluttered tables,
    #: docs/benchmarks.md §3)
    planner_fallback: str | None = "lazy-wastar2-ff>lazy-wastar-ff"
    planner_primary_limit: float = 2.0
    #: the time of each fallback stage but the last when ``planner_fallback`` is a chain "a>b"
    planner_stage_limit: float = 4.0
    #: a planner stage (the primary search or a fallback but the last) that timed out in this
    #: many planner calls of a run in a row is skipped from then on (the reformulated tasks only
    #: grow: once A* on FF times out on cluttered_4 it times out in every later call); 0: never
    planner_skip_after: int = 2
    #: inner solves stop at a 1e-3 relative gain (ALConfig: 1e-6): 2.5× faster with the same
    #: verdicts on 317 recorded planner NLPs (bench/planner_nlp_replay.py); restarts keep robustness
    nlp: ALConfig = field(default_factory=lambda: ALConfig(time_limit=30.0, inner_rtol=1e-3))
    #: processes for the independent components of one NLP (``ALConfig.workers``: the phases of
    #: a trajectory with its keyframes fixed); results do not depend on it
    workers: int = 1
    options: dict[str, Any] = field(default_factory=dict)   #: solver-specific switches

    def __post_init__(self) -> None:
        from ftamp.errors import InputError

        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InputError("the seed must be a non-negative integer", field="seed", value=self.seed)
        if not (isinstance(self.time_limit, (int, float)) and self.time_limit > 0
                and self.time_limit == self.time_limit):
            raise InputError("the time limit must be a positive number of seconds",
                             field="time_limit", value=self.time_limit)
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1:
            raise InputError("workers must be a positive integer", field="workers",
                             value=self.workers)
        if (isinstance(self.planner_skip_after, bool) or not isinstance(self.planner_skip_after, int)
                or self.planner_skip_after < 0):
            raise InputError("planner_skip_after must be a non-negative integer",
                             field="planner_skip_after", value=self.planner_skip_after)
        for key in ("planner_primary_limit", "planner_stage_limit"):
            value = getattr(self, key)
            if isinstance(value, bool) or not (isinstance(value, (int, float)) and value > 0):
                raise InputError(f"{key} must be a positive number of seconds", field=key,
                                 value=value)


class Deadline:
    def __init__(self, seconds: float):
        self.t0 = time.perf_counter()
        self.seconds = float(seconds)

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    @property
    def remaining(self) -> float:
        return max(0.0, self.seconds - self.elapsed)

    @property
    def expired(self) -> bool:
        return self.elapsed >= self.seconds


@dataclass
class Stats:
    """Counters every solver keeps (written into the solution file)."""

    planner_calls: int = 0
    planner_time: float = 0.0
    nlp_calls: int = 0
    nlp_feasible: int = 0
    nlp_infeasible: int = 0
    nlp_time: float = 0.0
    nlp_by_size: dict[str, int] = field(default_factory=dict)
    extraction_time: float = 0.0
    conflicts: int = 0
    plans_tried: int = 0
    trajectory_rejected: int = 0          #: optimised trajectories the validator refused
    trajectory_validation_time: float = 0.0
    planner_fallbacks: int = 0            #: planner calls answered by ``planner_fallback``
    #: per planner stage (search): its timeouts in the run's last planner calls, in a row
    planner_stage_timeouts: dict[str, int] = field(default_factory=dict)

    def count_nlp(self, result, n_vars: int) -> None:
        self.nlp_calls += 1
        self.nlp_time += result.time_s
        if result.feasible:
            self.nlp_feasible += 1
        else:
            self.nlp_infeasible += 1
        bucket = f"{10 * (n_vars // 10)}-{10 * (n_vars // 10) + 9}"
        self.nlp_by_size[bucket] = self.nlp_by_size.get(bucket, 0) + 1

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def planner_options(cfg: SolverConfig) -> SolverConfig:
    """``cfg`` with the planner fields that ``cfg.options`` names (``planner_search``,
    ``planner_fallback``, ``planner_primary_limit``, ``planner_stage_limit``,
    ``planner_skip_after``) applied and checked; a search must be a key of ``SEARCH_CONFIGS`` or
    a raw Fast Downward search string (one with parentheses)."""
    from ftamp.errors import InputError
    from ftamp.symbolic.downward import SEARCH_CONFIGS

    changes: dict[str, Any] = {}
    for key in ("planner_search", "planner_fallback"):
        if key not in cfg.options:
            continue
        value = cfg.options[key]
        if key == "planner_fallback" and (value is None or str(value).lower() == "none"):
            changes[key] = None
            continue
        value = str(value)
        for search in (value.split(">") if key == "planner_fallback" else [value]):
            if search.strip() not in SEARCH_CONFIGS and "(" not in search:
                raise InputError("unknown Fast Downward search (known: "
                                 f"{', '.join(sorted(SEARCH_CONFIGS))})",
                                 field=f"options.{key}", value=value)
        changes[key] = value
    for key in ("planner_primary_limit", "planner_stage_limit", "planner_skip_after"):
        if key in cfg.options:
            changes[key] = cfg.options[key]
    return replace(cfg, **changes) if changes else cfg


def run_guarded(solver, domain, config: "SolverConfig | None", progress, problem_name: str):
    """The common frame of a solver's ``solve``: config defaults, the deadline and the counters,
    then ``solver._solve(domain, cfg, deadline, stats, progress, problem_name)``; numerical
    trouble in an NLP becomes a Solution with status ``error`` (never "infeasible").
    ``options`` may set the planner fields (:func:`planner_options`; ``planner_fallback="none"``:
    no fallback)."""
    from ftamp.solution import Solution, SolveStatus

    cfg = planner_options(config or SolverConfig())
    dl = Deadline(cfg.time_limit)
    stats = Stats()
    try:
        return solver._solve(domain, cfg, dl, stats, progress, problem_name)
    except NumericalTrouble as e:
        return Solution(problem_name, solver.name, cfg.seed, SolveStatus.ERROR, stats=stats.to_dict(),
                        time_s=dl.elapsed, message=f"numerical failure in an NLP (a modelling error): {e}")


def planner_failure_solution(solver, problem_name: str, cfg: "SolverConfig", stats: "Stats",
                             deadline: "Deadline", planner_status):
    """The Solution of a run that ends because the task planner returned no plan."""
    from ftamp.solution import Solution

    status, msg = planner_failure(planner_status)
    return Solution(problem_name, solver.name, cfg.seed, status, stats=stats.to_dict(),
                    time_s=deadline.elapsed, message=msg)
