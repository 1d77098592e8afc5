"""A task-planner subprocess that crashes or hangs is survived: the solver returns a Solution
with a non-solved status (not an exception) and no process of the planner is left anywhere.

The Fast Downward binary (single_plan, fnpp) is replaced by a shell script through
``ftamp.symbolic.downward.find_downward_binary``; forbiditerative (one_way) runs as
``sys.executable -m forbiditerative.plan``, so ``sys.executable`` is replaced for it.
"""

from __future__ import annotations

import os
import random
import sys
import time

import pytest

import ftamp.symbolic.downward as downward
from ftamp.solution import SolveStatus
from ftamp.solvers import SolverConfig, get_solver
from trust_helpers import domain, live_children, processes_with, wait_gone

LIMIT = 2.0
MARGIN = 8.0


def _marker() -> str:
    # a number no other process has on its command line: "sleep 3612.483920"
    return f"36{random.randrange(10, 99)}.{os.getpid()}{random.randrange(1000, 9999)}"


def _script(tmp_path, kind: str, marker: str):
    body = {
        # killed by SIGSEGV (returncode -11), after starting a detached grandchild
        "segv": f"sleep {marker} </dev/null >/dev/null 2>&1 &\nkill -SEGV $$\n",
        # the shell-style "crashed" exit status
        "exit139": "exit 139\n",
        # never answers; its grandchild neither (both must be killed with the group)
        "hang": f"sleep {marker} </dev/null >/dev/null 2>&1 &\nexec sleep {marker}\n",
        # garbage on stdout and a plan file that is not a plan, exit code "solved"
        "garbage": 'echo "this is not fast downward"\nfor a in "$@"; do last="$a"; done\n'
                   'echo "(fly to the moon)" > "$last"\nexit 0\n',
    }[kind]
    p = tmp_path / f"fake_{kind}.sh"
    p.write_text("#!/bin/sh\n" + body)
    p.chmod(0o755)
    return p


def _solve(solver: str):
    d = domain("pick_place")   # loaded (and cached) outside the timed call: the first load
    t0 = time.perf_counter()   # of the robot models under load can take a second or more
    sol = get_solver(solver).solve(d, SolverConfig(time_limit=LIMIT, trajectory=False),
                                   problem_name="pick_place")
    return sol, time.perf_counter() - t0


def _assert_clean(before, marker):
    assert not wait_gone(lambda: processes_with(marker)), "planner processes survived"
    assert not wait_gone(lambda: [p for p in live_children() if p not in before])


@pytest.mark.parametrize("kind", ["segv", "exit139", "hang", "garbage"])
@pytest.mark.parametrize("solver", ["single_plan", "fnpp_trng"])
def test_fast_downward_failure_is_survived(tmp_path, monkeypatch, solver, kind):
    marker = _marker()
    script = _script(tmp_path, kind, marker)
    monkeypatch.setattr(downward, "find_downward_binary", lambda: script)
    before = set(live_children())
    sol, wall = _solve(solver)
    assert not sol.solved and sol.status in (SolveStatus.TIMEOUT, SolveStatus.ERROR), sol.status
    assert not sol.plan and not sol.keyframes
    assert sol.stats["planner_calls"] == 1 and sol.stats["nlp_calls"] == 0
    assert wall < LIMIT + MARGIN
    if kind != "hang":
        assert wall < LIMIT       # a crash is noticed at once, not after the limit
    _assert_clean(before, marker)


@pytest.mark.parametrize("solver", ["single_plan", "fnpp_trng"])
def test_fast_downward_crash_is_an_error_not_a_timeout(tmp_path, monkeypatch, solver):
    script = _script(tmp_path, "segv", _marker())
    monkeypatch.setattr(downward, "find_downward_binary", lambda: script)
    sol, _ = _solve(solver)
    assert sol.status == SolveStatus.ERROR and "crash" in sol.message


@pytest.mark.parametrize("kind", ["segv", "hang"])
def test_forbiditerative_failure_is_survived(tmp_path, monkeypatch, kind):
    marker = _marker()
    script = _script(tmp_path, kind, marker)
    monkeypatch.setattr(sys, "executable", str(script))
    before = set(live_children())
    sol, wall = _solve("one_way")
    monkeypatch.undo()
    assert not sol.solved and not sol.plan and not sol.keyframes
    assert sol.stats["planner_calls"] >= 1 and sol.stats["nlp_calls"] == 0
    assert wall < LIMIT + MARGIN
    _assert_clean(before, marker)
    if kind == "hang":
        assert sol.status == SolveStatus.TIMEOUT


def test_forbiditerative_crash_is_not_reported_as_unsolvable(tmp_path, monkeypatch):
    script = _script(tmp_path, "segv", _marker())
    monkeypatch.setattr(sys, "executable", str(script))
    sol, _ = _solve("one_way")
    monkeypatch.undo()
    assert sol.status != SolveStatus.NO_PLAN, sol.message
