"""Typed options of the solvers: one frozen dataclass per solver family.

A solver's options are its switches beyond the common :class:`~ftamp.solvers.SolverConfig`
(time limit, seed, trajectories, restarts, NLP settings). Each family declares its fields with
their types and defaults; a variant (``fnpp_tr``, ``diverse_n4_meta`` …) is a set of defaults of
its family's dataclass. Options given by name (``SolverConfig.options``, ``--option KEY=VALUE``)
are applied over those defaults by :meth:`SolverOptions.parse`, which refuses an unknown key or
a value of the wrong type with an :class:`~ftamp.errors.InputError` naming the key and the
solver, before anything is solved.

Families::

    TrajectoryOptions            trajectory_attempts
      OneWayOptions              + k, topk_planner
      PlanningOptions            + the Fast Downward fields (planner_search, planner_fallback, …)
        ConflictOptions          + the extraction switches, conflict compilation, soft conflicts
          FNPPOptions            + gnn_model
        DiverseOptions           + n_plans, extraction, the Pose bound, metareasoning, patterns
        MBTSOptions              + max_depth
        MetaOptions              + policy, max_depth, max_level (``ftamp.solvers.meta``)
          MetaConflictsOptions   + ConflictOptions' fields, conflicts, reuse, release rounds
                                   (``ftamp.solvers.meta_conflicts``)
"""

from __future__ import annotations

import dataclasses
import inspect
import re
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from ftamp.errors import InputError
from ftamp.pntc.relax import RELAXATION_ORDER, Relaxation
from ftamp.symbolic.downward import SEARCH_CONFIGS

__all__ = ["describe_options", "SolverOptions", "TrajectoryOptions", "PlanningOptions",
           "ConflictOptions", "FNPPOptions",
           "DiverseOptions", "MBTSOptions", "OneWayOptions", "ExtractionConfig",
           "DIVERSE_EXTRACTIONS", "TOPK_PLANNERS"]

DIVERSE_EXTRACTIONS = ("lazy", "lazy_pose", "eager", "meta")
TOPK_PLANNERS = ("forbiditerative", "symk")


def _is_search(value: str) -> bool:
    """A key of :data:`SEARCH_CONFIGS` or a raw Fast Downward search string."""
    return value.strip() in SEARCH_CONFIGS or "(" in value


@dataclass(frozen=True)
class SolverOptions:
    """Base of every family. ``solver`` (not a field) names the solver in error messages."""

    #: fields that only code may set (not from ``--option``), e.g. a relaxation order
    internal: ClassVar[frozenset[str]] = frozenset()

    def __post_init__(self) -> None:
        hints = typing.get_type_hints(type(self))
        for f in dataclasses.fields(self):
            if f.name in self.internal:
                continue
            value = getattr(self, f.name)
            if not _type_ok(value, hints[f.name]):
                raise InputError(f"option {f.name} of {type(self).__name__} must be "
                                 f"{_type_name(hints[f.name])}", field=f"options.{f.name}",
                                 value=value, has_value=True)
        self.check()

    def check(self) -> None:
        """Value checks beyond the type (ranges, names); raise :class:`InputError`."""

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls) if f.name not in cls.internal]

    def parse(self, options: "Mapping[str, Any] | SolverOptions | None", *,
              solver: str) -> "SolverOptions":
        """These options with ``options`` applied over them: a mapping of field names (values
        as given in Python, or as parsed from ``--option KEY=VALUE``: ``"none"`` is None for a
        field that may be None, an int is a float where a float is asked for), or an instance
        of this family (returned as it is)."""
        if options is None:
            return self
        if isinstance(options, SolverOptions):
            if not isinstance(options, type(self)):
                raise InputError(f"solver {solver} takes {type(self).__name__}, not "
                                 f"{type(options).__name__}", field="options",
                                 value=type(options).__name__)
            return options
        if not isinstance(options, Mapping):
            raise InputError(f"options of solver {solver} must be a mapping of names to values",
                             field="options", value=type(options).__name__)
        known = self.names()
        hints = typing.get_type_hints(type(self))
        changes = {}
        for key, value in options.items():
            if key not in known:
                raise InputError(f"unknown option for solver {solver} (its options: "
                                 f"{', '.join(known)})", field=f"options.{key}", value=value,
                                 has_value=True)
            changes[key] = _coerce(value, hints[key])
        try:
            return dataclasses.replace(self, **changes)
        except InputError as exc:
            raise InputError(f"{exc.message} (solver {solver})", source=exc.source,
                             field=exc.field, value=exc.value, has_value=exc.has_value) from None


_FIELD = re.compile(r"^\s+(\w+)\s*:\s*[^=]+=")


def _field_docs(cls) -> dict[str, str]:
    """The ``#:`` comment above each field of ``cls`` and its bases (a subclass that only
    changes a default keeps its base's doc)."""
    docs: dict[str, str] = {}
    for c in reversed(cls.__mro__):
        if not (isinstance(c, type) and issubclass(c, SolverOptions)):
            continue
        pending: list[str] = []
        for line in inspect.getsource(c).splitlines():
            stripped = line.strip()
            if stripped.startswith("#:"):
                pending.append(stripped[2:].strip())
                continue
            m = _FIELD.match(line)
            if m and pending:
                docs[m.group(1)] = " ".join(pending)
            pending = []
    return docs


def describe_options(options: "SolverOptions") -> list[tuple[str, Any, str]]:
    """(name, value, one-line doc) of every option that can be set by name."""
    docs = _field_docs(type(options))
    return [(n, getattr(options, n), docs.get(n, "")) for n in options.names()]


def _args(tp) -> tuple:
    if isinstance(tp, types.UnionType) or typing.get_origin(tp) is typing.Union:
        return typing.get_args(tp)
    return (tp,)


def _type_ok(value, tp) -> bool:
    for t in _args(tp):
        if t is type(None) and value is None:
            return True
        if t is bool and isinstance(value, bool):
            return True
        if t is int and isinstance(value, int) and not isinstance(value, bool):
            return True
        if t is float and isinstance(value, (int, float)) and not isinstance(value, bool):
            return value == value and value not in (float("inf"), float("-inf"))
        if t is str and isinstance(value, str):
            return True
    return False


def _type_name(tp) -> str:
    names = {bool: "true or false", int: "an integer", float: "a number", str: "a string",
             type(None): "none"}
    return " or ".join(names.get(t, str(t)) for t in _args(tp))


def _coerce(value, tp):
    """A value given by name, converted where the conversion is unambiguous."""
    allowed = _args(tp)
    if type(None) in allowed and isinstance(value, str) and value.lower() == "none":
        return None
    if float in allowed and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


@dataclass(frozen=True)
class TrajectoryOptions(SolverOptions):
    #: keyframe solutions (seeds) tried for the trajectories of a feasible plan before the plan
    #: is given up (default 2)
    trajectory_attempts: int = 2
    #: start a phase whose straight line between the keyframes collides from a collision-free
    #: path found by RRT-Connect (:mod:`ftamp.pntc.paths`; default off)
    path_seeds: bool = False
    #: a trained model file (``ftamp train``) whose guesses start the NLPs of its graph, or a
    #: Tree-warm file of MCTS sampling (``ftamp sample --save-warm-start``) whose valid samples
    #: start the keyframe NLPs of its family (:mod:`ftamp.solvers.warm_start`); other NLPs
    #: start at random (default: none)
    warm_start: str = ""

    def check(self) -> None:
        super().check()
        if self.trajectory_attempts < 1:
            raise InputError("trajectory_attempts must be at least 1",
                             field="options.trajectory_attempts", value=self.trajectory_attempts)


@dataclass(frozen=True)
class PlanningOptions(TrajectoryOptions):
    """The Fast Downward calls of a solver (:func:`ftamp.solvers.planning.plan_once`)."""

    #: the first search of every planner call (default ``astar-ff-h``: A* order on FF, ties
    #: broken by h, near-shortest plans first): a key of ``SEARCH_CONFIGS`` or a raw search string
    planner_search: str = "astar-ff-h"
    #: searches tried in turn when the previous one found no plan in its time, ``"a>b"`` a chain
    #: (default ``lazy-wastar2-ff>lazy-wastar-ff``: lazy weighted A* on FF, w = 2 then w = 3);
    #: None: no fallback
    planner_fallback: str | None = "lazy-wastar2-ff>lazy-wastar-ff"
    #: CPU seconds (whole, rounded up) the first search may take before the fallback starts
    #: (default 2), or ``planner_primary_growth`` times what its last answer took, if more; CPU
    #: time, not wall time, so that the stage that answers, and with it the plan, does not
    #: depend on what else runs on the machine
    planner_primary_limit: float = 2.0
    #: the first search's budget grows to this many times the CPU time of the last call it
    #: answered (default 5; 0: a fixed budget). A* calls on reformulated tasks grow by 2–4× per
    #: plan length (lab_5: 0.7 s for 16 actions, 2.5 s for 17, more when the cores are shared),
    #: and a fallback plan is longer than A*'s; a search that timed out is not given more
    planner_primary_growth: float = 5.0
    #: CPU seconds of each fallback stage but the last (default 4)
    planner_stage_limit: float = 4.0
    #: a stage (but the last) that timed out in this many planner calls in a row is skipped from
    #: then on (the reformulated tasks only grow); 0: never (default 2)
    planner_skip_after: int = 2

    def check(self) -> None:
        super().check()
        if not _is_search(self.planner_search):
            raise InputError(f"unknown Fast Downward search (known: {', '.join(sorted(SEARCH_CONFIGS))})",
                             field="options.planner_search", value=self.planner_search)
        if self.planner_fallback is not None:
            for s in self.planner_fallback.split(">"):
                if not _is_search(s):
                    raise InputError("unknown Fast Downward search (known: "
                                     f"{', '.join(sorted(SEARCH_CONFIGS))})",
                                     field="options.planner_fallback", value=self.planner_fallback)
        for key in ("planner_primary_limit", "planner_stage_limit"):
            if getattr(self, key) <= 0:
                raise InputError(f"{key} must be a positive number of seconds",
                                 field=f"options.{key}", value=getattr(self, key))
        if self.planner_primary_growth < 0:
            raise InputError("planner_primary_growth must be a non-negative number",
                             field="options.planner_primary_growth",
                             value=self.planner_primary_growth)
        if self.planner_skip_after < 0:
            raise InputError("planner_skip_after must be a non-negative integer",
                             field="options.planner_skip_after", value=self.planner_skip_after)


@dataclass(frozen=True)
class ExtractionConfig:
    """How the Factored-NLP Planner extracts a small infeasible subgraph (thesis ch. 5):
    the double binary search on the time index, relaxations loose → tight (in ``order``), the
    convergence-point heuristic, and the database of feasible/infeasible subgraphs."""

    time_search: bool = True
    relaxations: bool = True
    convergence_heuristic: bool = True
    graph_database: bool = True
    order: tuple[Relaxation, ...] = RELAXATION_ORDER
    #: attempts per check inside the time search (0: the run's restarts). A check that fails
    #: them is only a screen; the window the search ends on is confirmed with the run's
    #: restarts, and the search runs again with them if the confirmation finds it feasible
    screen_restarts: int = 1


@dataclass(frozen=True)
class ConflictOptions(PlanningOptions):
    """The switches of the solvers that learn conflicts from infeasible NLPs and compile them
    into the task (the Factored-NLP Planner, ``meta_conflicts``): how a conflict is extracted
    (:class:`ExtractionConfig`) and how it is forbidden."""

    internal: ClassVar[frozenset[str]] = frozenset({"relaxation_order"})

    #: the double binary search on the time index (default on)
    time_search: bool = True
    #: relaxations loose → tight, each split into connected components (default on)
    relaxations: bool = True
    #: the convergence-point heuristic (default on)
    convergence_heuristic: bool = True
    #: the database of feasible/infeasible subgraphs (default on)
    graph_database: bool = True
    #: forbid a stutter-invariant conflict with unrelated actions interleaved too (default on)
    repeat_conflicts: bool = True
    #: ... with each run of a repeated partial state held once (default on)
    merge_stutter: bool = True
    #: compile short conflicts as operator preconditions (the same plan sets; A* on the better
    #: informed FF returns longer plans first, hence off by default)
    conflict_preconditions: bool = False
    #: re-solves of a conflict's subgraph from other seeds before it is forbidden (0: hard
    #: conflicts, the thesis' model; default 2: a conflict that an unlucky local optimum made
    #: up is released before it forbids a feasible plan)
    soft_conflicts: int = 2
    #: re-solves from other seeds of a *large* conflict, one of at least 50 factors or half of
    #: the keyframe NLP's (``fnpp.is_large``), before it is forbidden (default 2; 0: as any
    #: other conflict). The extraction could not narrow such a failure down, which is what a
    #: local optimum of a long plan looks like, and forbidding it forbids much of the plan
    soft_large_conflicts: int = 2
    #: the relaxations in the order they are tried (code only)
    relaxation_order: tuple = RELAXATION_ORDER
    #: attempts per NLP while the time search narrows a window (0: the run's restarts); the
    #: window it returns is always confirmed with the run's restarts (default 1)
    screen_restarts: int = 1
    #: rounds of re-solving the compiled conflicts (one new seed each) when the task has no
    #: plan left: a conflict found feasible is released and the search goes on (default 3;
    #: 0: the first "no plan" is the answer). The planner allows them each time it runs out of
    #: plans, ``meta_conflicts`` once in its run (then its ``fallback``)
    release_rounds: int = 3

    def check(self) -> None:
        super().check()
        for key in ("soft_conflicts", "soft_large_conflicts", "release_rounds"):
            if getattr(self, key) < 0:
                raise InputError(f"{key} must be a non-negative integer",
                                 field=f"options.{key}", value=getattr(self, key))
        if self.screen_restarts < 0:
            raise InputError("screen_restarts must be a non-negative integer",
                             field="options.screen_restarts", value=self.screen_restarts)

    @property
    def extraction(self) -> ExtractionConfig:
        return ExtractionConfig(self.time_search, self.relaxations, self.convergence_heuristic,
                                self.graph_database, tuple(self.relaxation_order),
                                self.screen_restarts)


@dataclass(frozen=True)
class FNPPOptions(ConflictOptions):
    """The Factored-NLP Planner. Its variants differ in the four extraction switches."""

    #: a conflict model file (``default``: the one shipped with ftamp) whose GNN proposes the
    #: conflicts, each confirmed by the solver (thesis ch. 9; empty: none, the default)
    gnn_model: str = ""


@dataclass(frozen=True)
class DiverseOptions(PlanningOptions):
    """Diverse Planning for LGP (thesis ch. 4). The variants' searches: eager weighted A* on FF
    (the thesis' planner), lazy for the pattern variant; a single lazy weighted A* fallback that
    is never skipped."""

    #: N of the pseudocode: plans found per iteration by repeated forbidding (default 1)
    n_plans: int = 1
    #: conflict extraction: lazy, lazy_pose, eager (binary search) or meta (default eager)
    extraction: str = "eager"
    #: check Pose-NLPs before Keyframes-NLPs; None: for every extraction but ``lazy`` (default)
    pose_bound: bool | None = None
    #: among plans of equal novelty: ``cost`` takes the cheapest, then the seed decides;
    #: ``random``: the seed decides every tie (default cost)
    tie_break: str = "cost"
    #: metareasoning: cost of one feasibility check, in checks (default 1)
    meta_check_cost: float = 1.0
    #: metareasoning: reward scale of a conflict; None: the number of cached prefixes (default)
    meta_reward_scale: float | None = None
    #: metareasoning: prior feasibility rate of a prefix length without data (default 0.5)
    meta_prior: float = 0.5
    #: forbid a prefix refuted by its last Pose-NLP as a partial-state pattern at any step
    #: (beyond the thesis; default off)
    pose_patterns: bool = False
    planner_search: str = "wastar-ff"
    planner_fallback: str | None = "lazy-wastar-ff"
    planner_skip_after: int = 0

    def check(self) -> None:
        super().check()
        if self.extraction not in DIVERSE_EXTRACTIONS:
            raise InputError(f"unknown conflict extraction (known: {', '.join(DIVERSE_EXTRACTIONS)})",
                             field="options.extraction", value=self.extraction)
        if self.tie_break not in ("cost", "random"):
            raise InputError("tie_break must be 'cost' or 'random'", field="options.tie_break",
                             value=self.tie_break)
        if self.n_plans < 1:
            raise InputError("n_plans must be a positive integer", field="options.n_plans",
                             value=self.n_plans)
        if not 0.0 <= self.meta_prior <= 1.0:
            raise InputError("meta_prior must lie in [0, 1]", field="options.meta_prior",
                             value=self.meta_prior)

    @property
    def uses_pose(self) -> bool:
        return self.extraction != "lazy" if self.pose_bound is None else bool(self.pose_bound)


@dataclass(frozen=True)
class MBTSOptions(PlanningOptions):
    #: the deepest branch of the tree, in actions (default 40)
    max_depth: int = 40

    def check(self) -> None:
        super().check()
        if self.max_depth < 1:
            raise InputError("max_depth must be a positive integer", field="options.max_depth",
                             value=self.max_depth)


@dataclass(frozen=True)
class OneWayOptions(TrajectoryOptions):
    #: plans asked of the first top-k call; doubled when they are used up (default 20)
    k: int = 20
    #: the top-k planner: forbiditerative (Katz et al.) or symk (default forbiditerative)
    topk_planner: str = "forbiditerative"

    def check(self) -> None:
        super().check()
        if self.k < 1:
            raise InputError("k must be a positive integer", field="options.k", value=self.k)
        if self.topk_planner not in TOPK_PLANNERS:
            raise InputError(f"unknown top-k planner (known: {', '.join(TOPK_PLANNERS)})",
                             field="options.topk_planner", value=self.topk_planner)
