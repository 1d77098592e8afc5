"""Run an external planner process with a wall-clock limit and a memory limit, leaving no orphans.

The child runs in its own process group; on timeout (or any exception in the caller, including
KeyboardInterrupt) the whole group is killed with SIGKILL and reaped. The memory limit is an
``RLIMIT_AS`` set in the child before ``exec``, inherited by its own children.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

TAIL_CHARS = 3000


@dataclass(frozen=True)
class ProcessOutcome:
    """What came back from one external call."""

    returncode: int | None  # None when killed by us on timeout
    timed_out: bool
    stdout: str
    stderr: str
    time_s: float


def _limit_memory(memory_limit_mb: int | None):
    if memory_limit_mb is None:
        return None
    limit = int(memory_limit_mb) * 1024 * 1024

    def _pre() -> None:  # runs in the child between fork and exec
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return _pre


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def run_process(cmd: list[str], *, stdin_text: str | None, cwd: str | Path,
                timeout_s: float, memory_limit_mb: int | None,
                env: dict[str, str] | None = None) -> ProcessOutcome:
    """Run ``cmd`` (no shell) in ``cwd``; returns a :class:`ProcessOutcome`, raises ``OSError``
    only when the program cannot be started."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=str(cwd), stdin=subprocess.PIPE if stdin_text is not None
                            else subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=_limit_memory(memory_limit_mb), env=env)
    timed_out = False
    try:
        try:
            out, err = proc.communicate(stdin_text, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            timed_out = True
            _kill_group(proc)
            out, err = proc.communicate()
        else:
            # The direct child is done; make sure no grandchild of its group survives it.
            _kill_group(proc)
    except BaseException:
        _kill_group(proc)
        proc.wait()
        raise
    elapsed = time.perf_counter() - t0
    return ProcessOutcome(None if timed_out else proc.returncode, timed_out, out or "", err or "",
                          elapsed)


def tail(text: str, n: int = TAIL_CHARS) -> str:
    return text[-n:]
