"""Top-k (and diverse) plans for a :class:`SASTask`.

Two back ends:

* **SymK** (``up-symk``): its search binary ``up_symk/symk/builds/release/bin/downward`` reads
  the SAS+ text on stdin like Fast Downward's, with
  ``--search "symk_bd(simple=<loopless>,plan_selection=top_k(num_plans=k,dump_plans=false))"
  --internal-plan-file <dir>/sas_plan`` and writes ``sas_plan.1 .. sas_plan.k`` (cheapest first).
  (up-symk's own engine runs the same binary through its driver ``symk/fast-downward.py`` on
  PDDL; going straight to the binary skips the translator.)
* **forbiditerative** (Katz et al.): runs ``python -m forbiditerative.plan`` on the PDDL export
  exactly as ``forbiditerative.planners.plan_topk`` / ``plan_diverse_agl`` do, but in a private
  temporary working directory (it writes a ``found_plans`` folder into the cwd) and under our
  wall-clock and memory limits (``planners.run_planner`` has no timeout of its own).

Every plan is mapped back to operator names and validated against the SAS+ task; invalid plans
go to ``rejected`` with the reason, never to ``plans``.
"""

from __future__ import annotations

import json
import logging
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

from ftamp.errors import InputError, PlannerError
from ftamp.symbolic._process import run_process, scratch_dir, tail
from ftamp.symbolic.downward import (PlannerStatus, RejectedPlan, package_binary,
                                     numbered_plan_files, parse_plan_text, status_from_exit_code)
from ftamp.symbolic.pddl_writer import PDDLExport, to_pddl
from ftamp.symbolic.sas import SASTask, validate_plan
from ftamp.symbolic.sas_writer import to_sas

log = logging.getLogger(__name__)

__all__ = ["TopKResult", "find_symk_binary", "topk_symk", "topk_forbiditerative"]


@dataclass(frozen=True)
class TopKResult:
    """Plans found by a top-k / diverse planner, all validated against the task.

    ``status`` is SOLVED when at least one valid plan came back (even if fewer than ``k``, e.g.
    the task has fewer plans or the time ran out after some); otherwise the planner's status.
    """

    status: PlannerStatus
    plans: tuple[tuple[str, ...], ...]
    costs: tuple[int, ...]
    rejected: tuple[RejectedPlan, ...]
    time_s: float
    exit_code: int | None
    planner: str
    stderr_tail: str = field(default="", repr=False)
    stdout_tail: str = field(default="", repr=False)
    message: str = ""

    def __repr__(self) -> str:
        return (f"TopKResult({self.planner}, {self.status.name}, {len(self.plans)} plans, "
                f"{len(self.rejected)} rejected, time_s={self.time_s:.3f})")


def find_symk_binary() -> Path:
    """The SymK search binary shipped in up-symk; raises ``PlannerError`` if absent."""
    return package_binary("up_symk", "symk", "builds", "release", "bin", "downward")


def _check_k(k: int) -> None:
    if not isinstance(k, int) or isinstance(k, bool) or k < 1:
        raise InputError("number of plans must be a positive int", field="k", value=k)


def _collect(task: SASTask, candidates: list[tuple[str, ...]], k: int, base_status: PlannerStatus,
             planner: str, out, extra_rejected: list[RejectedPlan], message: str = "") -> TopKResult:
    plans, costs, rejected = [], [], list(extra_rejected)
    seen = set()
    for plan in candidates:
        check = validate_plan(task, plan)
        if not check.valid:
            rejected.append(RejectedPlan(plan, check.reason))
        elif plan in seen:
            rejected.append(RejectedPlan(plan, "duplicate of an earlier plan"))
        else:
            seen.add(plan)
            plans.append(plan)
            costs.append(check.cost)
    if rejected:
        log.warning("%s: %d plan(s) rejected by validation", planner, len(rejected))
    if plans:
        status = PlannerStatus.SOLVED
    elif base_status is PlannerStatus.SOLVED:
        status = PlannerStatus.CRASH if rejected else PlannerStatus.UNSOLVABLE
        message = message or ("every returned plan was invalid" if rejected
                              else "planner returned no plan")
    else:
        status = base_status
    return TopKResult(status, tuple(plans[:k]), tuple(costs[:k]), tuple(rejected), out.time_s,
                      out.returncode, planner, tail(out.stderr), tail(out.stdout), message)


def topk_symk(task: SASTask, k: int, *, time_limit_s: float = 60.0,
              memory_limit_mb: int | None = 4096, loopless: bool = False,
              search: str | None = None, sas_text: str | None = None,
              binary: str | None = None) -> TopKResult:
    """The ``k`` cheapest plans of ``task`` by SymK (bidirectional symbolic top-k search).

    ``loopless=True`` restricts to plans that never revisit a state. ``search`` overrides the
    whole ``--search`` string; ``binary`` the SymK binary path. SymK needs ~0.5 GB of memory
    per call.
    """
    _check_k(k)
    binary = Path(binary) if binary else find_symk_binary()
    cfg = search or (f"symk_bd(simple={str(loopless).lower()},"
                     f"plan_selection=top_k(num_plans={k},dump_plans=false))")
    text = sas_text if sas_text is not None else to_sas(task)
    with scratch_dir("ftamp_symk_") as tmp:
        cmd = [str(binary), "--search", cfg, "--internal-plan-file", str(Path(tmp) / "sas_plan")]
        try:
            out = run_process(cmd, stdin_text=text, cwd=tmp, timeout_s=time_limit_s,
                              memory_limit_mb=memory_limit_mb)
        except OSError as exc:
            raise PlannerError(f"cannot run SymK binary {binary}: {exc}") from exc
        texts = [p.read_text() for p in numbered_plan_files(Path(tmp), "sas_plan")]
    status = status_from_exit_code(out.returncode, out.timed_out)
    candidates, bad = [], []
    for t in texts:
        try:
            candidates.append(parse_plan_text(t))
        except PlannerError as exc:
            bad.append(RejectedPlan((), str(exc)))
    return _collect(task, candidates, k, status, "symk", out, bad,
                    "" if status is PlannerStatus.SOLVED else f"exit code {out.returncode}")


_FI_PLANNERS = {"topk": "topk", "diverse": "diverse"}


def topk_forbiditerative(task: SASTask, k: int, *, mode: str = "topk",
                         time_limit_s: float = 60.0, memory_limit_mb: int | None = 4096,
                         export: PDDLExport | None = None) -> TopKResult:
    """``k`` plans by forbiditerative on the PDDL export of ``task``.

    ``mode``: ``"topk"`` (top-k, as ``planners.plan_topk``) or ``"diverse"`` (as
    ``planners.plan_diverse_agl``; known to return invalid plans on conditional-effect domains,
    which end up in ``rejected``).

    Caveat: forbiditerative's top-k search (``astar(celmcut, pruning=stubborn_sets_simple)``) is
    incomplete on tasks with conditional effects (stubborn sets are unsound there): it can report
    "no solution" for a solvable task. Such a result has status UNSOLVABLE and says so in
    ``message``; prefer :func:`topk_symk` for conditional-effect tasks.
    """
    _check_k(k)
    if mode not in _FI_PLANNERS:
        raise InputError(f"unknown forbiditerative mode (known: {sorted(_FI_PLANNERS)})",
                         field="mode", value=mode)
    build = package_binary("forbiditerative", "builds", "release", "bin", "downward").parent
    exp = export or to_pddl(task)
    with scratch_dir("ftamp_fi_") as tmp:
        dom, prob, res = Path(tmp, "domain.pddl"), Path(tmp, "problem.pddl"), Path(tmp, "res.json")
        dom.write_text(exp.domain)
        prob.write_text(exp.problem)
        work = Path(tmp, "work")
        work.mkdir()
        # the planner's own limit (whole seconds, >= 1) stays below ours so it can finish cleanly
        inner = max(1, math.floor(time_limit_s * 0.9))
        cmd = [sys.executable, "-B", "-m", "forbiditerative.plan", "--build", str(build),
               "--planner", _FI_PLANNERS[mode], "--domain", str(dom), "--problem", str(prob),
               "--number-of-plans", str(k), "--symmetries", "--use-local-folder",
               "--clean-local-folder", "--plans-as-json", "--suppress-planners-output",
               "--overall-time-limit", str(inner), "--results-file", str(res)]
        try:
            out = run_process(cmd, stdin_text=None, cwd=work, timeout_s=time_limit_s,
                              memory_limit_mb=memory_limit_mb)
        except OSError as exc:
            raise PlannerError(f"cannot run forbiditerative: {exc}") from exc
        raw = res.read_text() if res.is_file() else ""
    candidates, bad = [], []
    if raw.strip():
        try:
            entries = json.loads(raw).get("plans", [])
        except (json.JSONDecodeError, AttributeError) as exc:
            entries = []
            bad.append(RejectedPlan((), f"unreadable results file: {exc}"))
        for entry in entries:
            actions = entry.get("actions", []) if isinstance(entry, dict) else []
            names = [exp.operator_name(a) for a in actions]
            unknown = [a for a, n in zip(actions, names) if n is None]
            if unknown:
                bad.append(RejectedPlan(tuple(a.strip() for a in actions),
                                        f"unknown PDDL action {unknown[0].strip()!r}"))
            else:
                candidates.append(tuple(names))
    if out.timed_out:
        status = PlannerStatus.TIMEOUT
    elif out.returncode == 0 or candidates:
        status = PlannerStatus.SOLVED
    else:
        status = status_from_exit_code(out.returncode)
    message = "" if status is PlannerStatus.SOLVED else f"exit code {out.returncode}"
    if task.has_conditional_effects and not candidates and not out.timed_out:
        message = ("forbiditerative returned no plan, but its pruning is incomplete with "
                   "conditional effects: not a proof of unsolvability")
        log.warning("%s on task %r", message, task.name)
    return _collect(task, candidates, k, status, f"forbiditerative-{mode}", out, bad, message)
