"""Fast Downward adapter: run the search binary of ``up-fast-downward`` on a :class:`SASTask`.

The SAS+ text goes to the binary's stdin (no translator, no driver: ~7 ms per call on small
tasks); the plan comes back through ``--internal-plan-file``. Every returned plan is validated
against the task; a plan that fails validation is never returned as a plan (status ``CRASH``,
the plan is listed in ``rejected``).

The binary runs in a scratch folder ``ftamp_fd_<pid>_*`` of the temporary folder, removed when the
call ends, also when it is interrupted (Ctrl-C, the CLI's SIGTERM handler: the planner's process
group is killed first, see :mod:`ftamp.symbolic._process`).

Exit codes follow Fast Downward's ``driver/returncodes.py``
(https://www.fast-downward.org/latest/documentation/exit-codes/).
"""

from __future__ import annotations

import enum
import importlib.util
import logging
from dataclasses import dataclass, field
from pathlib import Path

from ftamp.errors import PlannerError
from ftamp.symbolic._process import run_process, scratch_dir, tail
from ftamp.symbolic.sas import SASTask, validate_plan
from ftamp.symbolic.sas_writer import to_sas

log = logging.getLogger(__name__)

__all__ = [
    "PlannerStatus", "RejectedPlan", "PlanResult", "FastDownwardConfig", "SEARCH_CONFIGS",
    "LAMA_FIRST", "find_downward_binary", "run_fast_downward", "status_from_exit_code",
    "parse_plan_text",
]

#: LAMA's first iteration, as in the ``lama-first`` alias of up-fast-downward 1.0.0's driver
#: (lm_rhw landmarks: unlike hm landmarks they support conditional effects).
LAMA_FIRST = ("let(hlm, eval_modify_costs(landmark_sum(lm_factory=lm_reasonable_orders_hps("
              "lm_rhw()),pref=false),cost_type=one),let(hff, eval_modify_costs(ff(),cost_type=one),"
              "lazy_greedy([hff,hlm],preferred=[hff,hlm],cost_type=one,reopen_closed=false)))")

#: Named search configurations; ``FastDownwardConfig.search`` takes a key or a raw config.
SEARCH_CONFIGS: dict[str, str] = {
    "lama-first": LAMA_FIRST,
    "gbfs-ff": "eager_greedy([ff()])",
    "lazy-gbfs-ff": "let(h, ff(), lazy_greedy([h], preferred=[h]))",
    "astar-blind": "astar(blind())",
    "astar-hmax": "astar(hmax())",
    #: optimal where no conditional effects (lmcut does not support them)
    "astar-lmcut": "astar(lmcut())",
    #: weighted A* on FF (supports conditional effects): shorter plans than greedy search on
    #: reformulated tasks, at a few times its cost
    "wastar-ff": "let(h, ff(), eager_wastar([h], preferred=[h], w=3))",
    #: the same weight, lazy: successors are evaluated only when expanded and preferred
    #: operators go first. On the repeatedly forbidden blocks_split_4 tasks (2 488 operators), the
    #: 2nd–4th plans of an iteration: 2–6 s and 22 actions eager, 3–6 ms and 16 actions lazy
    "lazy-wastar-ff": "let(h, ff(), lazy_wastar([h], preferred=[h], w=3))",
    #: A* order on FF (inadmissible, supports conditional effects): near-shortest plans; on
    #: reformulated tasks the planner meets the geometrically feasible plan after far fewer
    #: detours than with w=3 (field_2: 15 plans instead of 66)
    "astar-ff": "let(h, ff(), eager_wastar([h], preferred=[h], w=1))",
    #: the A* order on FF in one queue, ties broken by lower h, closed states never reopened:
    #: the plan lengths of astar-ff with 3–8× fewer expansions on lab_5's reformulated tasks
    #: (plans of 12–17 actions: 12 356 states expanded against 44 598 for the 17-action one);
    #: astar-ff's eager_wastar alternates with a preferred-operators-only queue and reopens
    "astar-ff-h": "let(h, ff(), eager(tiebreaking([sum([g(), h]), h]), reopen_closed=false))",
    #: the A* order, lazy (successors evaluated when expanded, preferred operators first)
    "lazy-astar-ff": "let(h, ff(), lazy_wastar([h], preferred=[h], w=1))",
    #: between the two: the first stage of the planners' fallback chain (remove_transfer:
    #: 19 actions against 24 with w=3; docs/benchmarks.md §3)
    "lazy-wastar2-ff": "let(h, ff(), lazy_wastar([h], preferred=[h], w=2))",
}


class PlannerStatus(enum.Enum):
    """Outcome of a planner call."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"       # proven (11) or search space exhausted incompletely (12, 13)
    TIMEOUT = "timeout"
    OUT_OF_MEMORY = "out_of_memory"
    CRASH = "crash"                 # critical/input/unsupported errors, signals, invalid plans


_EXIT = {
    0: PlannerStatus.SOLVED, 1: PlannerStatus.SOLVED, 2: PlannerStatus.SOLVED,
    3: PlannerStatus.SOLVED,
    10: PlannerStatus.UNSOLVABLE, 11: PlannerStatus.UNSOLVABLE, 12: PlannerStatus.UNSOLVABLE,
    13: PlannerStatus.UNSOLVABLE,
    20: PlannerStatus.OUT_OF_MEMORY, 22: PlannerStatus.OUT_OF_MEMORY,
    21: PlannerStatus.TIMEOUT, 23: PlannerStatus.TIMEOUT, 24: PlannerStatus.TIMEOUT,
}


def status_from_exit_code(code: int | None, timed_out: bool = False) -> PlannerStatus:
    """Map a Fast Downward exit code (negative: killed by that signal) to a status."""
    if timed_out:
        return PlannerStatus.TIMEOUT
    if code is None:
        return PlannerStatus.CRASH
    if code in _EXIT:
        return _EXIT[code]
    if code in (-9, -24, 128 + 24):  # SIGKILL (e.g. by an outer limit), SIGXCPU
        return PlannerStatus.TIMEOUT
    return PlannerStatus.CRASH  # 30-39 (critical, input, unsupported), other signals


@dataclass(frozen=True)
class RejectedPlan:
    """A plan a planner returned that failed validation against the SAS+ task."""

    plan: tuple[str, ...]
    reason: str


@dataclass(frozen=True)
class PlanResult:
    """Result of one Fast Downward call. ``plan`` is ``None`` unless ``status`` is SOLVED."""

    status: PlannerStatus
    plan: tuple[str, ...] | None
    cost: int | None
    time_s: float
    exit_code: int | None
    stderr_tail: str = field(default="", repr=False)
    stdout_tail: str = field(default="", repr=False)
    rejected: tuple[RejectedPlan, ...] = ()
    message: str = ""
    #: CPU seconds of the search process (``time_s`` is wall-clock)
    cpu_s: float = 0.0

    def __repr__(self) -> str:
        return (f"PlanResult({self.status.name}, len={None if self.plan is None else len(self.plan)}"
                f", cost={self.cost}, time_s={self.time_s:.4f}, exit_code={self.exit_code})")


@dataclass(frozen=True)
class FastDownwardConfig:
    """How to call Fast Downward. ``search``: a key of :data:`SEARCH_CONFIGS` or a raw
    ``--search`` string; ``time_limit_s``: wall-clock limit; ``cpu_limit_s``: CPU-time limit of
    the search (None: none), the one to use for a budget whose expiry changes the answer (a
    fallback stage), so that the answer does not depend on the machine's load; ``binary``:
    override the search binary path."""

    search: str = "lama-first"
    time_limit_s: float = 60.0
    memory_limit_mb: int | None = 4096
    binary: str | None = None
    cpu_limit_s: float | None = None

    @property
    def search_string(self) -> str:
        return SEARCH_CONFIGS.get(self.search, self.search)


def package_binary(package: str, *parts: str) -> Path:
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        raise PlannerError(f"python package {package!r} is not installed")
    path = Path(list(spec.submodule_search_locations)[0]).joinpath(*parts)
    if not path.is_file():
        raise PlannerError(f"planner binary not found at {path}")
    return path


def find_downward_binary() -> Path:
    """The search binary shipped in up-fast-downward; raises ``PlannerError`` if absent."""
    return package_binary("up_fast_downward", "downward", "builds", "release", "bin", "downward")


def parse_plan_text(text: str) -> tuple[str, ...]:
    """Operator names of a Fast Downward plan file: one ``(name)`` a line, ``;`` comments."""
    steps = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith(";"):
            continue
        if not (line.startswith("(") and line.endswith(")")):
            raise PlannerError(f"unreadable plan line {line!r}")
        steps.append(line[1:-1].strip())
    return tuple(steps)


def numbered_plan_files(folder: Path, prefix: str) -> list[Path]:
    """``prefix`` itself and ``prefix.1, prefix.2, ...`` in numeric order."""
    files = []
    if (folder / prefix).is_file():
        files.append(folder / prefix)
    numbered = []
    for p in folder.glob(prefix + ".*"):
        suffix = p.name[len(prefix) + 1:]
        if suffix.isdigit():
            numbered.append((int(suffix), p))
    return files + [p for _, p in sorted(numbered)]


def run_fast_downward(task: SASTask, config: FastDownwardConfig | None = None, *,
                      sas_text: str | None = None) -> PlanResult:
    """Search a plan for ``task``. Failure (unsolvable, timeout, crash) is a status, not an
    exception; ``PlannerError`` only when the binary cannot be found or started."""
    cfg = config or FastDownwardConfig()
    binary = Path(cfg.binary) if cfg.binary else find_downward_binary()
    text = sas_text if sas_text is not None else to_sas(task)
    with scratch_dir("ftamp_fd_") as tmp:
        plan_file = Path(tmp) / "sas_plan"
        cmd = [str(binary), "--search", cfg.search_string, "--internal-plan-file", str(plan_file)]
        try:
            out = run_process(cmd, stdin_text=text, cwd=tmp, timeout_s=cfg.time_limit_s,
                              memory_limit_mb=cfg.memory_limit_mb, cpu_limit_s=cfg.cpu_limit_s)
        except OSError as exc:
            raise PlannerError(f"cannot run Fast Downward binary {binary}: {exc}") from exc
        status = status_from_exit_code(out.returncode, out.timed_out)
        files = numbered_plan_files(Path(tmp), "sas_plan")
        plan_texts = [f.read_text() for f in files]
    common = dict(time_s=out.time_s, cpu_s=out.cpu_s, exit_code=out.returncode,
                  stderr_tail=tail(out.stderr), stdout_tail=tail(out.stdout))
    if status is not PlannerStatus.SOLVED:
        log.debug("fast downward: %s (exit %s)", status.name, out.returncode)
        return PlanResult(status, None, None, message=f"exit code {out.returncode}", **common)
    if not plan_texts:
        return PlanResult(PlannerStatus.CRASH, None, None,
                          message="exit code says solved but no plan file was written", **common)
    # anytime searches write several numbered files; the last one is the best
    try:
        plan = parse_plan_text(plan_texts[-1])
    except PlannerError as exc:
        return PlanResult(PlannerStatus.CRASH, None, None, message=str(exc), **common)
    check = validate_plan(task, plan)
    if not check.valid:
        log.warning("fast downward returned an invalid plan: %s", check.reason)
        return PlanResult(PlannerStatus.CRASH, None, None,
                          rejected=(RejectedPlan(plan, check.reason),),
                          message="the plan returned failed validation: " + check.reason, **common)
    return PlanResult(PlannerStatus.SOLVED, plan, check.cost, **common)
