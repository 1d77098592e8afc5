"""Run an external planner process with a wall-clock limit and a memory limit, leaving no orphans.

The child runs in its own process group; on timeout (or any exception in the caller, including
KeyboardInterrupt and the CLI's SIGTERM handler) the whole group is killed with SIGKILL and
reaped. On Linux the child also asks the kernel for a SIGKILL when the calling process dies
(``PR_SET_PDEATHSIG``, set between fork and exec), so a caller killed with SIGKILL leaves no
planner running either. The memory limit is an ``RLIMIT_AS`` set in the child before ``exec``,
inherited by its own children.

The planners' scratch folders are made by :func:`scratch_dir`: ``<prefix><pid>_<random>`` in the
temporary folder, removed when the call ends (also when it is interrupted). A folder whose
process was killed with SIGKILL cannot be removed by it; the first call of a later process
removes those of dead processes (:func:`sweep_scratch_dirs`).
"""

from __future__ import annotations

import math
import os
import resource
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from ftamp.parallel import set_parent_death_signal, sweep_dead_owner_dirs

TAIL_CHARS = 3000


@dataclass(frozen=True)
class ProcessOutcome:
    """What came back from one external call."""

    returncode: int | None  # None when killed by us on timeout
    timed_out: bool
    stdout: str
    stderr: str
    time_s: float
    #: CPU seconds (user + system) of the children this process reaped during the call: the
    #: program's own, since the call waits for it and nothing else is reaped meanwhile
    cpu_s: float = 0.0


def _child_limits(memory_limit_mb: int | None, cpu_limit_s: float | None = None):
    limit = None if memory_limit_mb is None else int(memory_limit_mb) * 1024 * 1024
    # RLIMIT_CPU counts whole seconds: SIGXCPU at the soft limit, SIGKILL one second later
    cpu = None if cpu_limit_s is None else max(1, math.ceil(cpu_limit_s))
    parent = os.getpid()

    def _pre() -> None:  # runs in the child between fork and exec
        if limit is not None:
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        if cpu is not None:
            resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 1))
        set_parent_death_signal(signal.SIGKILL)
        if os.getppid() != parent:   # the caller died before the line above took effect
            os._exit(1)

    return _pre


_SWEPT: set[str] = set()


def sweep_scratch_dirs(prefix: str, root: str | None = None) -> int:
    """Remove ``<prefix><pid>_*`` folders of processes that are no longer running (left behind
    by a process killed with SIGKILL); returns how many were removed."""
    return sweep_dead_owner_dirs(prefix, "_", root)


def scratch_dir(prefix: str) -> tempfile.TemporaryDirectory:
    """A temporary folder ``<prefix><pid>_<random>`` (a context manager, removed on exit). The
    first call for a prefix in a process sweeps the folders of dead processes."""
    if prefix not in _SWEPT:
        _SWEPT.add(prefix)
        sweep_scratch_dirs(prefix)
    return tempfile.TemporaryDirectory(prefix=f"{prefix}{os.getpid()}_")


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def run_process(cmd: list[str], *, stdin_text: str | None, cwd: str | Path,
                timeout_s: float, memory_limit_mb: int | None,
                env: dict[str, str] | None = None,
                cpu_limit_s: float | None = None) -> ProcessOutcome:
    """Run ``cmd`` (no shell) in ``cwd``; returns a :class:`ProcessOutcome`, raises ``OSError``
    only when the program cannot be started. ``timeout_s`` bounds the wall-clock time (the
    process group is killed); ``cpu_limit_s`` the process' own CPU time (``RLIMIT_CPU``, whole
    seconds rounded up), which does not depend on what else runs on the machine."""
    t0 = time.perf_counter()
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.Popen(cmd, cwd=str(cwd), stdin=subprocess.PIPE if stdin_text is not None
                            else subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=_child_limits(memory_limit_mb, cpu_limit_s), env=env)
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
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (ru1.ru_utime + ru1.ru_stime) - (ru0.ru_utime + ru0.ru_stime)
    return ProcessOutcome(None if timed_out else proc.returncode, timed_out, out or "", err or "",
                          elapsed, cpu)


def tail(text: str, n: int = TAIL_CHARS) -> str:
    return text[-n:]
