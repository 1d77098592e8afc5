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
The planners' own processes (``ftamp solve``, the local benchmark pool) run no such threads.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any

log = logging.getLogger(__name__)

__all__ = ["fork_map", "fork_available"]

_JOB: Callable[[int], Any] | None = None
_IN_WORKER = False


def fork_available() -> bool:
    return "fork" in mp.get_all_start_methods() and not _IN_WORKER


def _init_worker() -> None:
    global _IN_WORKER
    _IN_WORKER = True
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


def fork_map(fn: Callable[[int], Any], items: Sequence[int], workers: int) -> list:
    """``[fn(i) for i in items]``, computed by up to ``workers`` forked processes (results in
    the order of ``items``; pieces handed out in that order, so put the longest first). ``fn``
    may be a closure; its results must pickle. Exceptions raised by ``fn`` reach the caller.
    A worker that dies (killed, crashed) breaks the pool; the pieces are then computed here, one
    by one, rather than waited for forever."""
    global _JOB
    items = list(items)
    n = min(int(workers), len(items), os.cpu_count() or 1)
    if n <= 1 or not fork_available():
        return [fn(i) for i in items]
    _JOB = fn
    try:
        with ProcessPoolExecutor(n, mp_context=mp.get_context("fork"),
                                 initializer=_init_worker) as ex:
            return list(ex.map(_run, items))
    except BrokenProcessPool as exc:
        log.warning("worker pool broken (%s); computing the %d pieces here", exc, len(items))
        return [fn(i) for i in items]
    finally:
        _JOB = None
