"""The solver protocol: a frozen config dataclass and ``solve(problem, config, progress)``.

Every solver takes a loaded :class:`~ftamp.scene.Problem` (or an already built
:class:`~ftamp.pntc.Domain`), honours ``config.time_limit`` and ``config.seed``, reports progress
through a callback (never prints) and returns a :class:`~ftamp.solution.Solution` whose status
says what happened — "no plan within limits" is a result, not an exception.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ftamp.nlp.solver import ALConfig

__all__ = ["SolverConfig", "Progress", "Stats", "Deadline"]

Progress = Callable[[dict], None]


@dataclass(frozen=True)
class SolverConfig:
    time_limit: float = 100.0
    seed: int = 0
    trajectory: bool = True          #: optimise trajectories once the keyframes are feasible
    waypoints: int = 20
    restarts: int = 3                #: random restarts per NLP before it counts as infeasible
    planner_search: str = "lama-first"
    nlp: ALConfig = field(default_factory=lambda: ALConfig(time_limit=30.0))
    options: dict[str, Any] = field(default_factory=dict)   #: solver-specific switches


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
