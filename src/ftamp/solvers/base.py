"""What every solver shares: the common configuration, the deadline, the counters.

A solver takes a built :class:`~ftamp.pntc.Domain`, a :class:`SolverConfig` (time limit, seed,
trajectories, NLP settings, and its own typed options — :mod:`ftamp.solvers.options`) and a
progress callback, and returns a :class:`~ftamp.solution.Solution` whose status says what
happened: "no plan within limits" is a result, not an exception. The run itself is framed by
:class:`~ftamp.solvers.context.RunContext`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ftamp.errors import InputError
from ftamp.nlp.solver import ALConfig
from ftamp.solvers.options import SolverOptions

__all__ = ["SolverConfig", "Progress", "Stats", "Deadline", "NumericalTrouble", "OutOfTime"]

Progress = Callable[[dict], None]


class NumericalTrouble(Exception):
    """Raised inside a solver when an NLP reports NaN/inf: a modelling bug, never evidence of
    geometric infeasibility. The run context turns it into a Solution with status ``error``."""


class OutOfTime(Exception):
    """Raised inside a solver when the time limit cut an answer short (an NLP stopped by the
    deadline is no proof of infeasibility). The run context turns it into status ``timeout``."""


def _default_nlp() -> ALConfig:
    # inner solves stop at a 1e-3 relative gain (ALConfig's default is 1e-6): the same verdicts
    # on recorded planner NLPs at a fraction of the cost (bench/planner_nlp_replay.py)
    return ALConfig(time_limit=30.0, inner_rtol=1e-3)


@dataclass(frozen=True)
class SolverConfig:
    """Settings every solver honours; ``options`` are the solver's own (a mapping of names, as
    ``--option KEY=VALUE`` gives them, or an instance of the solver's options class)."""

    #: seconds for the whole solve (default 100)
    time_limit: float = 100.0
    #: seed of every random choice: the same seed gives the same result (default 0)
    seed: int = 0
    #: optimise trajectories once the keyframes are feasible (default on)
    trajectory: bool = True
    #: waypoints per trajectory phase (default 20)
    waypoints: int = 20
    #: random restarts of an NLP before it counts as infeasible (default 3)
    restarts: int = 3
    #: the NLP solver's settings; its time limit is trimmed to the time left (default: a 30 s
    #: cap per NLP, inner solves to a 1e-3 relative gain)
    nlp: ALConfig = field(default_factory=_default_nlp)
    #: processes for the independent components of one NLP (the phases of a trajectory with
    #: its keyframes fixed); results do not depend on it (default 1)
    workers: int = 1
    #: the solver's own options (default: none, the variant's defaults)
    options: Mapping[str, Any] | SolverOptions = field(default_factory=dict)

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InputError("the seed must be a non-negative integer", field="seed", value=self.seed)
        t = self.time_limit
        if isinstance(t, bool) or not (isinstance(t, (int, float)) and 0 < t < float("inf")):
            raise InputError("the time limit must be a positive, finite number of seconds",
                             field="time_limit", value=t, has_value=True)
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1:
            raise InputError("workers must be a positive integer", field="workers",
                             value=self.workers)
        for key in ("waypoints", "restarts"):
            v = getattr(self, key)
            least = 2 if key == "waypoints" else 1
            if isinstance(v, bool) or not isinstance(v, int) or v < least:
                raise InputError(f"{key} must be an integer of at least {least}", field=key,
                                 value=v, has_value=True)
        if not isinstance(self.options, (Mapping, SolverOptions)):
            raise InputError("options must be a mapping of option names to values",
                             field="options", value=type(self.options).__name__)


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
    nlp_attempts: int = 0                 #: attempts (the given start and restarts) of all NLPs
    nlp_evaluations: int = 0              #: residual evaluations of all NLPs (work, not time)
    nlp_by_size: dict[str, int] = field(default_factory=dict)
    extraction_time: float = 0.0
    extraction_nlp_calls: int = 0         #: NLPs solved inside conflict extractions
    conflicts: int = 0
    soft_retries: int = 0                 #: re-solves of a conflict from other seeds (soft conflicts)
    soft_released: int = 0                #: ... that found it feasible: conflicts not forbidden
    conflicts_released: int = 0           #: compiled conflicts a later re-solve found feasible
    plans_tried: int = 0
    trajectory_rejected: int = 0          #: optimised trajectories the validator refused
    path_seeded: int = 0                  #: phases started from a sampled path (path_seeds)
    path_blocked: int = 0                 #: ... whose straight line was in collision
    path_time: float = 0.0                #: seconds spent looking for those paths
    trajectory_validation_time: float = 0.0
    planner_fallbacks: int = 0            #: planner calls answered by a fallback search
    planner_primary_cpu: float = 0.0      #: CPU seconds of the primary search's last answer
    #: per planner stage (search): its timeouts in the run's last planner calls, in a row
    planner_stage_timeouts: dict[str, int] = field(default_factory=dict)

    def count_nlp(self, result, n_vars: int) -> None:
        self.nlp_calls += 1
        self.nlp_time += result.time_s
        self.nlp_attempts += result.attempts
        self.nlp_evaluations += result.evaluations
        if result.feasible:
            self.nlp_feasible += 1
        else:
            self.nlp_infeasible += 1
        bucket = f"{10 * (n_vars // 10)}-{10 * (n_vars // 10) + 9}"
        self.nlp_by_size[bucket] = self.nlp_by_size.get(bucket, 0) + 1

    def to_dict(self) -> dict:
        return {k: (dict(v) if isinstance(v, dict) else v) for k, v in self.__dict__.items()}
