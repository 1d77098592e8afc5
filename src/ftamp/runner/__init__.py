"""Execution layer: run benchmark and dataset jobs, store each result durably, resume.

* :class:`Job` -- ``key`` (unique), ``fn`` (``"module:function"``), JSON ``kwargs``, optional
  ``timeout_s``; results are JSON records (see :mod:`ftamp.runner.jobs`).
* :class:`ResultStore` -- append-only JSON-lines file, fsync'ed per record, torn last line
  dropped on open, single writer, no duplicate keys.
* :func:`run_jobs` with an :class:`Executor`: :class:`LocalPool` (embedded subprocess pool) or
  :class:`RayExecutor` (Ray remote tasks, ``import ray`` only when used);
  :func:`find_ray_cluster` tells before a run whether the cluster it names is there.

Example::

    from ftamp.runner import Job, LocalPool, run_jobs
    jobs = [Job(f"lab_1/fnpp/seed={s}", "mypkg.bench:run_one", {"seed": s}) for s in range(10)]
    summary = run_jobs(jobs, "results/lab_1.jsonl", LocalPool(workers=4, timeout_s=600))
"""

from ftamp.runner.executors import (Executor, LocalPool, ProgressCallback, RayExecutor,
                                    RunSummary, find_ray_cluster, run_job_in_subprocess,
                                    run_jobs, sweep_stale_job_dirs)
from ftamp.runner.jobs import (RECORD_FIELDS, STATUS_ERROR, STATUS_OK, STATUS_TIMEOUT, STATUSES,
                               TIMING_FIELDS, Job, make_record, resolve_fn, strip_timing)
from ftamp.runner.store import ResultStore, read_records

__all__ = [
    "Executor", "Job", "LocalPool", "ProgressCallback", "RECORD_FIELDS", "RayExecutor",
    "ResultStore", "RunSummary", "STATUSES", "STATUS_ERROR", "STATUS_OK", "STATUS_TIMEOUT",
    "TIMING_FIELDS", "make_record", "read_records", "resolve_fn", "run_job_in_subprocess",
    "run_jobs", "strip_timing", "sweep_stale_job_dirs", "find_ray_cluster",
]
