"""Independent pieces of work in forked worker processes.

A factored NLP whose graph splits into connected components is solved component by component
(F(G) = ∧_j F(G_j)); the trajectory NLP of a plan with its keyframes fixed is one component per
phase, each taking seconds; the validator checks the phases of a motion one by one.
:func:`fork_map` runs such pieces on several cores. It depends on the standard library alone,
so both the solvers and the independent validator use it without sharing any other code.

Why ``fork`` and not pickling: factors hold pinocchio models and coal geometries, which do not
pickle. The workers are forked *after* the work list is set, so they inherit it; only the
results travel back (plain values: status, arrays). Results are put back in input order and
every piece keeps its own seed, so the outcome does not depend on the number of workers.

Where ``fork`` is unavailable (not Linux/macOS) or inside a worker of this pool, the pieces run
one by one in the calling process. Forking a process whose other threads may hold a lock (a Ray
worker, say) is unsafe in general; ``ftamp bench --ray`` therefore refuses ``--nlp-workers`` > 1.
The planners' own processes run only small helper threads (``ftamp solve``'s progress line,
the local pool's parent watch); workers write through fresh stdio objects so that a lock on
stdout/stderr held by such a thread at the fork cannot block them, and a speculative child that
does not answer in time is killed (:func:`fork_speculate`'s ``wait_s``).

Workers never outlive the process that forked them. On Linux each one asks the kernel for a
SIGKILL when its parent dies (``prctl(PR_SET_PDEATHSIG)``), so a parent killed with SIGKILL (or
by the default action of SIGTERM) takes its workers along at once; elsewhere a watch thread in
the worker exits when its parent pid changes. When the caller leaves :func:`fork_map` or
:func:`fork_speculate` with an exception (one of the pieces raised, Ctrl-C, the CLI's SIGTERM
handler) the workers still computing are killed and reaped, not waited for. Workers ignore
SIGINT and take SIGTERM's default action: an interrupt is the parent's to handle.
"""

from __future__ import annotations

import ctypes
import logging
import multiprocessing as mp
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any

log = logging.getLogger(__name__)

__all__ = ["pid_alive", "sweep_dead_owner_dirs", "fork_map", "fork_speculate", "fork_available", "die_with_parent",
           "forget_pools", "set_parent_death_signal"]

_JOB: Callable[[int], Any] | None = None
_IN_WORKER = False


def fork_available() -> bool:
    return "fork" in mp.get_all_start_methods() and not _IN_WORKER


_PR_SET_PDEATHSIG = 1   # <linux/prctl.h>


def _load_prctl():
    """libc's ``prctl`` (Linux), looked up once in the parent (not between fork and exec)."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        fn = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    fn.restype = ctypes.c_int
    return fn


_PRCTL = _load_prctl()


def set_parent_death_signal(sig: int = signal.SIGKILL) -> bool:
    """Ask the kernel to send ``sig`` to this process when its parent dies (Linux
    ``PR_SET_PDEATHSIG``; strictly: when the parent *thread* that forked it exits). Safe to call
    between fork and exec. Returns whether it is in force."""
    if _PRCTL is None:
        return False
    return _PRCTL(_PR_SET_PDEATHSIG, ctypes.c_ulong(int(sig)), ctypes.c_ulong(0),
                  ctypes.c_ulong(0), ctypes.c_ulong(0)) == 0


def _watch_parent(parent_pid: int) -> None:
    while os.getppid() == parent_pid:
        time.sleep(0.5)
    os._exit(1)


def die_with_parent(parent_pid: int | None) -> None:
    """Make this (forked) process exit when ``parent_pid`` dies: the kernel's parent-death
    signal where there is one, else a daemon thread that polls the parent pid. If the parent is
    already gone (it died between the fork and this call), exit now."""
    if not set_parent_death_signal(signal.SIGKILL) and parent_pid is not None:
        threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True,
                         name="ftamp-parent-watch").start()
    if parent_pid is not None and os.getppid() != parent_pid:
        os._exit(1)


def _init_worker(parent_pid: int | None = None) -> None:
    global _IN_WORKER
    _IN_WORKER = True
    die_with_parent(parent_pid)
    # the parent's handlers were inherited at the fork (the CLI's SIGTERM handler raises in the
    # main thread): a worker just dies on SIGTERM and leaves Ctrl-C to its parent, which kills it
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # another thread of the parent (the CLI's status line) may have held the lock of
    # sys.stdout / sys.stderr at the fork: write through fresh objects (a warning printed by a
    # worker would otherwise wait for that lock forever)
    for name, fd in (("stdout", 1), ("stderr", 2)):
        try:
            setattr(sys, name, open(os.dup(fd), "w", buffering=1))
        except OSError:
            setattr(sys, name, open(os.devnull, "w"))


def _run(i: int):
    assert _JOB is not None
    return _JOB(i)


def _stop_pool(ex: ProcessPoolExecutor) -> None:
    """Kill the pool's workers (SIGKILL) and reap them, without waiting for their pieces."""
    procs = list((getattr(ex, "_processes", None) or {}).values())
    for p in procs:
        try:
            p.kill()
        except (OSError, ValueError, AttributeError):
            pass
    ex.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        try:
            p.join(5.0)
        except (OSError, ValueError, AssertionError):
            pass


def forget_pools() -> None:
    """For the SIGTERM exit path, once every worker is killed: the pools' manager threads are no
    longer woken at interpreter exit. ``concurrent.futures`` writes to each pool's wake-up pipe
    from its exit hook, and a close that SIGTERM interrupted (the CLI raises in the main thread)
    can leave that pipe's descriptor closed or reused: the write then prints "Exception ignored
    ... Bad file descriptor" after a clean exit."""
    cfp = sys.modules.get("concurrent.futures.process")
    wakeups = getattr(cfp, "_threads_wakeups", None)
    if wakeups is None:
        return
    for w in list(wakeups.values()):
        if hasattr(w, "_closed"):
            w._closed = True


def fork_map(fn: Callable[[int], Any], items: Sequence[int], workers: int) -> list:
    """``[fn(i) for i in items]``, computed by up to ``workers`` forked processes (results in
    the order of ``items``; pieces handed out in that order, so put the longest first). ``fn``
    may be a closure; its results must pickle. Exceptions raised by ``fn`` reach the caller (the
    other workers are killed rather than waited for; so they are when the caller is interrupted).
    A worker that dies (killed, crashed) breaks the pool; the pieces are then computed here, one
    by one, rather than waited for forever."""
    global _JOB
    items = list(items)
    n = min(int(workers), len(items), os.cpu_count() or 1)
    if n <= 1 or not fork_available():
        return [fn(i) for i in items]
    _JOB = fn
    broken = None
    try:
        ex = ProcessPoolExecutor(n, mp_context=mp.get_context("fork"), initializer=_init_worker,
                                 initargs=(os.getpid(),))
        try:
            out = list(ex.map(_run, items))
        except BrokenProcessPool as exc:
            _stop_pool(ex)
            broken = exc
        except BaseException:
            _stop_pool(ex)
            raise
        else:
            ex.shutdown(wait=True)
            return out
    finally:
        _JOB = None
    log.warning("worker pool broken (%s); computing the %d pieces here", broken, len(items))
    return [fn(i) for i in items]


def _child(fn, i, conn, parent_pid) -> None:
    _init_worker(parent_pid)
    try:
        out = ("ok", fn(i))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which re-raises
        out = ("error", exc)
    try:
        conn.send(out)
    except Exception as exc:  # an unpicklable result or exception
        conn.send(("error", RuntimeError(f"result of piece {i} could not be sent back: {exc!r}")))
    finally:
        conn.close()


def fork_speculate(fn: Callable[[int], Any], items: Sequence[int],
                   more: Callable[[Any], bool], wait_s: float | None = None) -> list:
    """``fn(items[0])`` here while ``fn(items[1:])`` run speculatively in forked children; the
    results are taken in order and after each ``more(result)`` decides whether the next one is
    wanted. The first result that says no ends it: the children still running are killed (no
    waiting for work that is thrown away) and the results so far are returned. Without fork
    (or inside a worker) the pieces run here, one by one, with the same stopping rule — so the
    results are the same either way. A child that dies is replaced by computing its piece here;
    so is one whose result has not come ``wait_s`` seconds after this process finished its own
    piece (a child stuck on a lock inherited at the fork must not hang the caller).
    """
    items = list(items)
    if not items:
        return []
    if len(items) == 1 or not fork_available():
        out = []
        for i in items:
            out.append(fn(i))
            if not more(out[-1]):
                break
        return out
    ctx = mp.get_context("fork")
    kids = []
    for i in items[1:]:
        recv, send = ctx.Pipe(duplex=False)
        p = ctx.Process(target=_child, args=(fn, i, send, os.getpid()), daemon=True)
        p.start()
        send.close()
        kids.append((i, p, recv))
    out = []
    try:
        out.append(fn(items[0]))
        t_end = None if wait_s is None else time.monotonic() + max(0.0, float(wait_s))
        if more(out[-1]):
            for i, p, recv in kids:
                try:
                    if t_end is not None and not recv.poll(max(0.0, t_end - time.monotonic())):
                        log.warning("speculative worker for piece %s sent nothing in time; "
                                    "computing it here", i)
                        p.kill()
                        raise EOFError
                    status, val = recv.recv()
                except (EOFError, OSError):
                    log.warning("speculative worker for piece %s gave no result; computing it here", i)
                    status, val = "ok", fn(i)
                if status == "error":
                    raise val
                out.append(val)
                if not more(val):
                    break
        return out
    finally:
        for _, p, recv in kids:
            if p.is_alive():
                p.kill()
            p.join()
            recv.close()


def pid_alive(pid: int) -> bool:
    """Whether a process with this id exists (one of another user counts as alive)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def sweep_dead_owner_dirs(prefix: str, sep: str, root: str | None = None) -> int:
    """Remove the folders ``<prefix><pid><sep>…`` in ``root`` (default: the temporary folder)
    whose owning process ``pid`` is no longer running — left behind by a process killed with
    SIGKILL. Returns how many were removed."""
    root = root or tempfile.gettempdir()
    try:
        entries = list(os.scandir(root))
    except OSError:
        return 0
    removed = 0
    for e in entries:
        if not e.name.startswith(prefix):
            continue
        pid, found, rest = e.name[len(prefix):].partition(sep)
        if not found or not rest or not pid.isdigit() or int(pid) == os.getpid() \
                or pid_alive(int(pid)):
            continue
        try:
            if e.is_dir(follow_symlinks=False):
                shutil.rmtree(e.path, ignore_errors=True)
                removed += not os.path.exists(e.path)
        except OSError:
            pass
    return removed
