"""Shared helpers of the "trustworthy results" tests (imported by the test files): domains and
solver runs cached per session, child-process scans and small problem files."""

from __future__ import annotations

import os
import time
from pathlib import Path

import ftamp.benchmarks
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem
from ftamp.solvers import SolverConfig, get_solver

_DOMAINS: dict = {}
_RUNS: dict = {}


def domain(name_or_path):
    """The PNTC domain of a built-in problem (cached) or of a problem file (not cached)."""
    if isinstance(name_or_path, Path):
        return domain_from_problem(load_problem(name_or_path))
    if name_or_path not in _DOMAINS:
        _DOMAINS[name_or_path] = domain_from_problem(
            load_problem(ftamp.benchmarks.problem_path(name_or_path)))
    return _DOMAINS[name_or_path]


def run(solver: str, problem: str, *, cached: bool = True, **cfg):
    """(solution, wall seconds) of ``solver`` on a built-in problem; keyframes only unless
    ``trajectory=True`` is given. ``cached=False`` always solves anew (determinism tests)."""
    cfg.setdefault("trajectory", False)
    key = (solver, problem, tuple(sorted(cfg.items())))
    if cached and key in _RUNS:
        return _RUNS[key]
    dom = domain(problem)
    t0 = time.perf_counter()
    sol = get_solver(solver).solve(dom, SolverConfig(**cfg), problem_name=problem)
    out = (sol, time.perf_counter() - t0)
    if cached:
        _RUNS[key] = out
    return out


def _ppid(pid: str) -> int | None:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    # the command name is in parentheses and may contain spaces: split after the last ')'
    return int(stat.rsplit(")", 1)[1].split()[1])


def descendants(root: int | None = None) -> list[int]:
    """Live (non-zombie-reaped) descendants of ``root`` (default: this process), from /proc."""
    root = os.getpid() if root is None else root
    children: dict[int, list[int]] = {}
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            pp = _ppid(pid)
            if pp is not None:
                children.setdefault(pp, []).append(int(pid))
    out, todo = [], [root]
    while todo:
        p = todo.pop()
        for c in children.get(p, []):
            out.append(c)
            todo.append(c)
    return out


def processes_with(marker: str) -> list[int]:
    """Pids of every process (anywhere, orphans included) whose command line has ``marker``."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(
                errors="replace")
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if marker in cmd and state != "Z":
            found.append(int(pid))
    return found


def wait_gone(pids_fn, timeout: float = 3.0) -> list[int]:
    """Poll ``pids_fn()`` until it is empty (a SIGKILLed process needs a moment to vanish)."""
    t_end = time.monotonic() + timeout
    left = pids_fn()
    while left and time.monotonic() < t_end:
        time.sleep(0.05)
        left = pids_fn()
    return left


def live_children() -> list[int]:
    """Descendants of this process that are not zombies."""
    out = []
    for pid in descendants():
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            out.append(pid)
    return out


PICK_PLACE = ftamp.benchmarks.problem_path("pick_place")


def two_block_text(goal: str, name: str = "two_blocks") -> str:
    """pick_place.yaml with a second block A on the table and the given ``goal:`` body."""
    text = PICK_PLACE.read_text()
    assert "objects:\n  - name: B" in text and "  parents: {B: red_table}\n" in text
    text = text.replace("objects:\n  - name: B", "objects:\n  - name: A\n    kind: block\n"
                        "    size: [0.06, 0.15, 0.09]\n    init_parent: table\n"
                        "    init_pose: {at: [-0.5, 0.1]}\n  - name: B")
    text = text.replace("grasps: {B: [top, two_finger]}", "grasps: {B: [top, two_finger], A: [top]}")
    text = text.replace("name: pick_place", f"name: {name}")
    goal_block = text[text.index("goal:\n"):text.index("\n\n", text.index("goal:\n"))]
    return text.replace(goal_block, "goal:\n" + goal)
