"""Executors and :func:`run_jobs`: run jobs, write each record as it finishes, resume.

Every job runs in a **fresh worker process** (``python -m ftamp.runner._worker``) started as the
leader of a new session, so it is its own process group. On timeout the launcher kills that whole
group with SIGKILL (the job, and any children it started that did not move to a session of their
own) and reaps the worker: no orphans. When a job ends normally, whatever it left running in its
group is killed too. If the launcher itself dies, the worker notices (its parent pid changes) and
kills its own group within about 0.2 s (and removes the job's temporary folder; folders that a
killed launcher leaves behind otherwise are swept by the next run, see
:func:`sweep_stale_job_dirs`). The launcher detects the exit with ``waitid(WNOWAIT)``
before it reaps, so the group id cannot have been reused when it is killed. A run that is
aborted (an exception in ``on_result``, Ctrl-C, the CLI's SIGTERM handler) first sends SIGTERM to
the groups of its running jobs, so that each job unwinds and cleans up (a planner's process group
and scratch folder, forked NLP workers), and SIGKILLs what is left after :data:`ABORT_GRACE_S`.

Two executors share that launcher, so they produce the same records (apart from the timing fields,
:data:`ftamp.runner.jobs.TIMING_FIELDS`):

:class:`LocalPool`
    embedded, no service: up to ``workers`` worker processes at a time, polled by the calling
    thread. It is a small pool of our own rather than ``concurrent.futures.ProcessPoolExecutor``
    because a pool worker cannot be killed on timeout without breaking the pool, and because a
    fresh interpreter per job (spawn semantics) keeps jobs from leaking state into each other.
    The price, the start-up of an interpreter per job (a fraction of a second), is negligible
    against benchmark jobs of 100-600 s.
:class:`RayExecutor`
    one Ray remote task per job (``num_cpus=cpus_per_job``, no retries); the task runs the same
    launcher on the Ray node, so the timeout and the process-group kill happen there.

:func:`run_jobs` is the single writer: only the calling (parent) process appends to the
:class:`~ftamp.runner.store.ResultStore`, one record as soon as its job finishes, and it skips the
jobs whose key is already in the store, which makes an interrupted run resumable.
"""

from __future__ import annotations

import abc
import logging
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import traceback
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

from ftamp.errors import InputError
from ftamp.parallel import sweep_dead_owner_dirs
from ftamp.runner.jobs import (STATUS_ERROR, STATUS_OK, STATUS_TIMEOUT, STATUSES, Job,
                               make_record, utc_now_iso)
from ftamp.runner.store import ResultStore

logger = logging.getLogger(__name__)

#: ``progress(done, total, record)``: ``done`` counts the jobs of this call that have a record in
#: the store (the ones skipped on resume included), ``total`` is ``len(jobs)``.
ProgressCallback = Callable[[int, int, dict], None]

_OUTPUT_TAIL_CHARS = 4000

#: seconds an aborted run gives its running jobs between SIGTERM and SIGKILL
ABORT_GRACE_S = 3.0


# ------------------------------------------------------------------------------------------------
# The launcher: one job, one worker process group
# ------------------------------------------------------------------------------------------------

def _safe_name(key: str) -> str:
    return re.sub(r"[^A-Za-z0-9._=-]+", "_", key).strip("_")[:150] or "job"


def _check_options(timeout_s: float | None, pythonpath: Sequence[str],
                   env: Mapping[str, str] | None, poll_interval_s: float) -> None:
    if timeout_s is not None and (isinstance(timeout_s, bool) or not isinstance(
            timeout_s, (int, float)) or not timeout_s > 0):
        raise InputError("timeout_s must be a positive number or None", field="timeout_s",
                         value=timeout_s, has_value=True)
    if isinstance(pythonpath, (str, bytes)) or not all(isinstance(p, (str, os.PathLike))
                                                       for p in pythonpath):
        raise InputError("pythonpath must be a sequence of folder paths", field="pythonpath",
                         value=pythonpath, has_value=True)
    if env is not None and not all(isinstance(k, str) and isinstance(v, str)
                                   for k, v in env.items()):
        raise InputError("env must map strings to strings", field="env", value=env,
                         has_value=True)
    if not (isinstance(poll_interval_s, (int, float)) and poll_interval_s > 0):
        raise InputError("poll_interval_s must be positive", field="poll_interval_s",
                         value=poll_interval_s, has_value=True)


_JOB_DIR_PREFIX = "ftamp-job-"


def _job_dir_prefix() -> str:
    return f"{_JOB_DIR_PREFIX}{os.getpid()}-"



def sweep_stale_job_dirs(tmp_dir: str | None = None) -> int:
    """Remove the temporary job folders (``ftamp-job-<launcher pid>-*``) whose launcher is dead.

    A launcher killed by SIGKILL between creating a job's folder and starting its worker, or
    between the worker's exit and its own clean-up, cannot remove the folder (in every other
    case the orphaned worker removes it). Executors call this when they start. Returns how many
    folders were removed.
    """
    root = tmp_dir or tempfile.gettempdir()
    removed = sweep_dead_owner_dirs(_JOB_DIR_PREFIX, "-", root)
    if removed:
        logger.info("removed %d stale job folder(s) from %s", removed, root)
    return removed


class _JobProcess:
    """One job in one worker process (group): start, poll (non-blocking), kill."""

    def __init__(self, job: Job, *, timeout_s: float | None, pythonpath: Sequence[str] = (),
                 env: Mapping[str, str] | None = None, log_dir: str | os.PathLike[str] | None = None):
        self.job = job
        self.timeout_s = job.timeout_s if job.timeout_s is not None else (
            None if timeout_s is None else float(timeout_s))
        self._pythonpath = [os.fspath(p) for p in pythonpath]
        self._env = dict(env or {})
        self._log_dir = None if log_dir is None else Path(log_dir)
        self._dir: str | None = None
        self._proc: subprocess.Popen | None = None
        self._t0 = 0.0
        self._started_at = ""
        self._log_path: Path | None = None

    def __repr__(self) -> str:
        pid = None if self._proc is None else self._proc.pid
        return f"_JobProcess({self.job.key!r}, pid={pid}, timeout_s={self.timeout_s})"

    def start(self) -> dict | None:
        """Launch the worker; a record (status error) if it could not be launched, else None."""
        import json

        self._started_at = utc_now_iso()
        self._t0 = time.monotonic()
        try:
            self._dir = tempfile.mkdtemp(prefix=_job_dir_prefix())
            job_path = os.path.join(self._dir, "job.json")
            with open(job_path, "w", encoding="utf-8") as f:
                json.dump(self.job.to_dict(), f)
            if self._log_dir is not None:
                self._log_dir.mkdir(parents=True, exist_ok=True)
                self._log_path = self._log_dir / f"{_safe_name(self.job.key)}.log"
            else:
                self._log_path = Path(self._dir) / "output.log"
            env = os.environ.copy()
            env.update(self._env)
            if self._pythonpath:
                parts = self._pythonpath + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])
                env["PYTHONPATH"] = os.pathsep.join(parts)
            with open(self._log_path, "wb") as log:
                self._proc = subprocess.Popen(
                    [sys.executable, "-m", "ftamp.runner._worker", job_path,
                     os.path.join(self._dir, "result.json"), str(os.getpid())],
                    stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                    start_new_session=True, close_fds=True, env=env, cwd=os.getcwd())
        except OSError:
            rec = self._record(STATUS_ERROR, error="could not launch the worker process:\n"
                               + traceback.format_exc())
            self.cleanup()
            return rec
        logger.debug("started %r", self)
        return None

    def _record(self, status: str, *, result: Any = None, error: str | None = None) -> dict:
        return make_record(self.job, status=status, result=result, error=error,
                           timeout_s=self.timeout_s, started_at=self._started_at,
                           finished_at=utc_now_iso(), wall_s=time.monotonic() - self._t0)

    def _exited(self) -> bool:
        """Whether the worker exited, without reaping it (so its pid / group id stay reserved)."""
        assert self._proc is not None
        if self._proc.returncode is not None:
            return True
        try:
            info = os.waitid(os.P_PID, self._proc.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT)
        except ChildProcessError:  # already reaped elsewhere
            return True
        return info is not None and info.si_pid != 0

    def _kill_group(self) -> None:
        assert self._proc is not None
        if self._proc.returncode is not None:
            return  # reaped: its group id may belong to someone else by now
        try:
            os.killpg(self._proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass

    def poll(self) -> dict | None:
        """The record if the job is over (finished, failed or timed out), else ``None``."""
        assert self._proc is not None
        if not self._exited():
            if self.timeout_s is not None and time.monotonic() - self._t0 > self.timeout_s:
                self._kill_group()
                self._proc.wait()
                rec = self._record(STATUS_TIMEOUT, error=(
                    f"timed out after {self.timeout_s:g} s; the worker's process group was "
                    f"killed (SIGKILL)"))
                self.cleanup()
                return rec
            return None
        self._kill_group()  # leftovers of the job in its group; the worker itself is a zombie
        rc = self._proc.wait()
        rec = self._finished_record(rc)
        self.cleanup()
        return rec

    def _finished_record(self, rc: int) -> dict:
        import json

        assert self._dir is not None
        out = os.path.join(self._dir, "result.json")
        if os.path.exists(out):
            try:
                with open(out, encoding="utf-8") as f:
                    payload = json.load(f)
                if payload.get("status") == STATUS_OK:
                    return self._record(STATUS_OK, result=payload.get("result"))
                return self._record(STATUS_ERROR, error=str(payload.get("error")))
            except (OSError, ValueError) as exc:
                return self._record(STATUS_ERROR, error=f"unreadable worker result: {exc}")
        how = (f"killed by signal {signal.Signals(-rc).name}" if rc < 0 and -rc in
               signal.valid_signals() else f"exited with code {rc}")
        tail = self._output_tail()
        return self._record(STATUS_ERROR, error=f"worker process {how} without a result"
                            + (f"\n--- output tail ---\n{tail}" if tail else ""))

    def _output_tail(self) -> str:
        try:
            with open(self._log_path, "rb") as f:  # type: ignore[arg-type]
                f.seek(0, os.SEEK_END)
                size = f.tell()
                f.seek(max(0, size - _OUTPUT_TAIL_CHARS))
                return f.read().decode("utf-8", errors="replace")
        except (OSError, TypeError):
            return ""

    def terminate(self) -> None:
        """Send SIGTERM to the job's process group (the worker unwinds and cleans up)."""
        if self._proc is None or self._proc.returncode is not None:
            return
        try:
            os.killpg(self._proc.pid, signal.SIGTERM)
        except (ProcessLookupError, PermissionError):
            pass

    def kill(self) -> None:
        """Kill the job's process group and reap the worker (for aborting a run)."""
        if self._proc is not None and self._proc.returncode is None:
            self._kill_group()
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:  # pragma: no cover - SIGKILL does not block
                logger.warning("worker %d did not die after SIGKILL", self._proc.pid)
        self.cleanup()

    def cleanup(self) -> None:
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None


def run_job_in_subprocess(job: Job, *, timeout_s: float | None = None,
                          pythonpath: Sequence[str] = (), env: Mapping[str, str] | None = None,
                          log_dir: str | os.PathLike[str] | None = None,
                          poll_interval_s: float = 0.02) -> dict:
    """Run one job in a fresh worker process group and return its record (blocking).

    ``timeout_s`` applies when the job has none of its own; ``pythonpath`` is prepended to the
    worker's ``PYTHONPATH``; ``env`` is added to its environment; ``log_dir``, if given, keeps the
    worker's stdout/stderr in ``<log_dir>/<key>.log`` (otherwise they are discarded after the job).
    This is what a :class:`RayExecutor` task runs on its node.
    """
    _check_options(timeout_s, pythonpath, env, poll_interval_s)
    proc = _JobProcess(job, timeout_s=timeout_s, pythonpath=pythonpath, env=env, log_dir=log_dir)
    rec = proc.start()
    if rec is not None:
        return rec
    try:
        while True:
            rec = proc.poll()
            if rec is not None:
                return rec
            time.sleep(poll_interval_s)
    finally:
        _abort([proc])


def _run_job_dict(job: dict, timeout_s: float | None, pythonpath: list[str],
                  env: dict[str, str] | None, log_dir: str | None) -> dict:
    """The body of a Ray task (module level so that Ray pickles it by reference)."""
    sweep_stale_job_dirs()
    return run_job_in_subprocess(Job.from_dict(job), timeout_s=timeout_s, pythonpath=pythonpath,
                                 env=env, log_dir=log_dir)


# ------------------------------------------------------------------------------------------------
# Executors
# ------------------------------------------------------------------------------------------------

class Executor(abc.ABC):
    """Runs jobs and hands each record back, in the calling thread, as soon as it is known."""

    @abc.abstractmethod
    def execute(self, jobs: Sequence[Job], on_result: Callable[[dict], None]) -> None:
        """Run every job of ``jobs`` and call ``on_result(record)`` once per job, in the calling
        thread. If ``on_result`` raises (or the call is interrupted), the jobs still running are
        killed and the exception propagates."""


class LocalPool(Executor):
    """Run jobs on this machine, at most ``workers`` at a time, each in a fresh worker process.

    Parameters
    ----------
    workers:
        how many jobs run at once (default ``os.cpu_count()``).
    timeout_s:
        default wall-clock limit per job (``Job.timeout_s`` overrides it); ``None``: no limit.
    pythonpath:
        folders prepended to the workers' ``PYTHONPATH`` (where the job modules live if they are
        not installed).
    env:
        extra environment variables for the workers (e.g. ``{"OMP_NUM_THREADS": "1"}``).
    log_dir:
        keep each worker's stdout/stderr in ``<log_dir>/<key>.log``; ``None`` discards them.
    poll_interval_s:
        how often the pool looks at its workers when none has finished.
    """

    def __init__(self, workers: int | None = None, *, timeout_s: float | None = None,
                 pythonpath: Sequence[str | os.PathLike[str]] = (),
                 env: Mapping[str, str] | None = None,
                 log_dir: str | os.PathLike[str] | None = None, poll_interval_s: float = 0.02):
        workers = (os.cpu_count() or 1) if workers is None else workers
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise InputError("workers must be a positive integer", field="workers",
                             value=workers, has_value=True)
        _check_options(timeout_s, pythonpath, env, poll_interval_s)
        self.workers = workers
        self.timeout_s = None if timeout_s is None else float(timeout_s)
        self.pythonpath = tuple(os.fspath(p) for p in pythonpath)
        self.env = dict(env) if env else None
        self.log_dir = None if log_dir is None else os.fspath(log_dir)
        self.poll_interval_s = float(poll_interval_s)

    def __repr__(self) -> str:
        return f"LocalPool(workers={self.workers}, timeout_s={self.timeout_s})"

    def execute(self, jobs: Sequence[Job], on_result: Callable[[dict], None]) -> None:
        sweep_stale_job_dirs()
        queue = deque(jobs)
        running: list[_JobProcess] = []
        try:
            while queue or running:
                finished: list[dict] = []
                while queue and len(running) < self.workers:
                    proc = _JobProcess(queue.popleft(), timeout_s=self.timeout_s,
                                       pythonpath=self.pythonpath, env=self.env,
                                       log_dir=self.log_dir)
                    rec = proc.start()
                    if rec is None:
                        running.append(proc)
                    else:
                        finished.append(rec)
                still: list[_JobProcess] = []
                for proc in running:
                    rec = proc.poll()
                    (still.append(proc) if rec is None else finished.append(rec))
                running = still
                for rec in finished:
                    on_result(rec)
                if not finished:
                    time.sleep(self.poll_interval_s)
        finally:
            _abort(running)


def _abort(procs: Sequence[_JobProcess], grace_s: float = ABORT_GRACE_S) -> None:
    """Stop running jobs: SIGTERM to every group, up to ``grace_s`` for the workers to exit,
    then SIGKILL to the groups (what is left of them) and reap."""
    for proc in procs:
        proc.terminate()
    deadline = time.monotonic() + grace_s
    while time.monotonic() < deadline and not all(
            p._proc is None or p._exited() for p in procs):
        time.sleep(0.02)
    for proc in procs:
        proc.kill()


def _import_ray() -> Any:
    try:
        import ray  # noqa: PLC0415 - optional, heavy dependency
    except ImportError as exc:
        raise ImportError("RayExecutor needs ray: pip install 'ftamp[ray]' (ray==2.61.0)") from exc
    return ray


def _split_host_port(address: str) -> tuple[str, int] | None:
    rest = address.split("://", 1)[-1].rstrip("/")
    host, sep, port = rest.rpartition(":")
    if not sep or not host or not port.isdigit():
        return None
    return host.strip("[]"), int(port)


def find_ray_cluster(address: str = "auto", *, timeout_s: float = 2.0,
                     hint: str = "start one with `ray start --head`") -> str:
    """The address of the running Ray cluster that ``address`` names, found without starting or
    joining one (so a missing cluster is a clear error, not a traceback from ``ray.init``).

    ``"auto"`` is resolved as ``ray.init(address="auto")`` does (``RAY_ADDRESS``, the cluster of
    the last ``ray start`` on this machine, a GCS process running here); then ``host:port`` (or
    ``ray://host:port``) must accept a TCP connection within ``timeout_s``. Raises
    :class:`~ftamp.errors.InputError` ``"no Ray cluster at ADDRESS; <hint>"`` otherwise.
    """
    if not isinstance(address, str) or not address:
        raise InputError("address must be 'auto' or a cluster address", field="address",
                         value=address, has_value=True)
    resolved = address
    if address == "auto":
        _import_ray()
        try:
            from ray._private.services import get_ray_address_from_environment
        except ImportError:  # pragma: no cover - another ray version: ray.init will tell
            return address
        try:
            resolved = get_ray_address_from_environment("auto", None)
        except ConnectionError:
            raise InputError(f"no Ray cluster at auto (RAY_ADDRESS is not set and no cluster "
                             f"runs on this machine); {hint}", field="address",
                             value=address) from None
        if not resolved or resolved == "auto":  # pragma: no cover - defensive
            raise InputError(f"no Ray cluster at auto; {hint}", field="address", value=address)
    hp = _split_host_port(resolved)
    if hp is None:
        raise InputError("a Ray cluster address must be 'auto', 'host:port' or "
                         "'ray://host:port'", field="address", value=address)
    try:
        with socket.create_connection(hp, timeout=timeout_s):
            pass
    except OSError as exc:
        where = resolved if resolved == address else f"{resolved} (found for {address})"
        raise InputError(f"no Ray cluster at {where} ({exc.strerror or exc}); {hint}",
                         field="address", value=address) from None
    return resolved


class RayExecutor(Executor):
    """Run each job as a Ray remote task (``import ray`` happens in :meth:`execute`).

    Parameters
    ----------
    address:
        ``"auto"`` (default) or ``"host:port"`` / ``"ray://..."`` to connect to a running cluster;
        ``None`` to start a private local instance bound to 127.0.0.1 (no dashboard,
        ``num_cpus`` CPUs) that is shut down again when :meth:`execute` returns. If Ray is already
        initialised in this process, that connection is used and left open.
    num_cpus:
        CPUs of the local instance (``address=None`` only).
    cpus_per_job:
        the ``num_cpus`` resource each task asks for.
    timeout_s, pythonpath, env, log_dir:
        as for :class:`LocalPool`; they apply on the Ray node running the task (``ftamp`` and the
        job modules must be importable there, ``log_dir`` is a path on that node).
    max_in_flight:
        at most this many tasks submitted at a time (``None``: all at once; Ray queues them).
    init_kwargs:
        extra keyword arguments for ``ray.init``.
    """

    def __init__(self, address: str | None = "auto", *, num_cpus: int = 2,
                 cpus_per_job: float = 1, timeout_s: float | None = None,
                 pythonpath: Sequence[str | os.PathLike[str]] = (),
                 env: Mapping[str, str] | None = None,
                 log_dir: str | os.PathLike[str] | None = None, max_in_flight: int | None = None,
                 init_kwargs: Mapping[str, Any] | None = None):
        if address is not None and (not isinstance(address, str) or not address):
            raise InputError("address must be 'auto', a cluster address or None",
                             field="address", value=address, has_value=True)
        if isinstance(num_cpus, bool) or not isinstance(num_cpus, int) or num_cpus < 1:
            raise InputError("num_cpus must be a positive integer", field="num_cpus",
                             value=num_cpus, has_value=True)
        if not isinstance(cpus_per_job, (int, float)) or not cpus_per_job > 0:
            raise InputError("cpus_per_job must be positive", field="cpus_per_job",
                             value=cpus_per_job, has_value=True)
        if max_in_flight is not None and (not isinstance(max_in_flight, int)
                                          or max_in_flight < 1):
            raise InputError("max_in_flight must be a positive integer or None",
                             field="max_in_flight", value=max_in_flight, has_value=True)
        _check_options(timeout_s, pythonpath, env, 1.0)
        self.address = address
        self.num_cpus = num_cpus
        self.cpus_per_job = cpus_per_job
        self.timeout_s = None if timeout_s is None else float(timeout_s)
        self.pythonpath = [os.path.abspath(os.fspath(p)) for p in pythonpath]
        self.env = dict(env) if env else None
        self.log_dir = None if log_dir is None else os.fspath(log_dir)
        self.max_in_flight = max_in_flight
        self.init_kwargs = dict(init_kwargs or {})

    def __repr__(self) -> str:
        return (f"RayExecutor(address={self.address!r}, cpus_per_job={self.cpus_per_job}, "
                f"timeout_s={self.timeout_s})")

    def _init(self, ray: Any) -> bool:
        """Connect or start Ray; True if this call started it (and must shut it down)."""
        if ray.is_initialized():
            return False
        kwargs = dict(self.init_kwargs)
        if self.address is None:
            kwargs.setdefault("_node_ip_address", "127.0.0.1")
            kwargs.setdefault("include_dashboard", False)
            kwargs.setdefault("num_cpus", self.num_cpus)
            ray.init(**kwargs)
        else:
            try:
                ray.init(address=self.address, **kwargs)
            except ConnectionError as exc:
                raise InputError(f"no Ray cluster at {self.address} ({exc}); start one with "
                                 f"`ray start --head`", field="address",
                                 value=self.address) from None
        return True

    def execute(self, jobs: Sequence[Job], on_result: Callable[[dict], None]) -> None:
        ray = _import_ray()
        started = self._init(ray)
        pending: dict[Any, tuple[Job, str, float]] = {}
        try:
            task = ray.remote(num_cpus=self.cpus_per_job, max_retries=0)(_run_job_dict)
            queue = deque(jobs)
            limit = self.max_in_flight or len(queue) or 1

            def submit() -> None:
                while queue and len(pending) < limit:
                    job = queue.popleft()
                    ref = task.remote(job.to_dict(), self.timeout_s, self.pythonpath, self.env,
                                      self.log_dir)
                    pending[ref] = (job, utc_now_iso(), time.monotonic())

            submit()
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                for ref in ready:
                    job, started_at, t0 = pending.pop(ref)
                    try:
                        rec = ray.get(ref)
                    except Exception:  # the task itself failed (worker crash, node lost)
                        eff = job.timeout_s if job.timeout_s is not None else self.timeout_s
                        rec = make_record(job, status=STATUS_ERROR,
                                          error="ray task failed:\n" + traceback.format_exc(),
                                          timeout_s=eff, started_at=started_at,
                                          finished_at=utc_now_iso(),
                                          wall_s=time.monotonic() - t0)
                    on_result(rec)
                submit()
        finally:
            for ref in pending:
                try:
                    ray.cancel(ref, force=True)
                except Exception:  # pragma: no cover - best effort on abort
                    logger.warning("could not cancel ray task %s", ref)
            if started:
                ray.shutdown()


# ------------------------------------------------------------------------------------------------
# run_jobs
# ------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class RunSummary:
    """What one :func:`run_jobs` call did: ``skipped`` jobs were already in the store, ``ran``
    were executed now, of which ``ok`` / ``error`` / ``timeout`` by status."""

    total: int
    skipped: int
    ran: int
    ok: int
    error: int
    timeout: int
    wall_s: float

    def __repr__(self) -> str:
        return (f"RunSummary(total={self.total}, skipped={self.skipped}, ran={self.ran}, "
                f"ok={self.ok}, error={self.error}, timeout={self.timeout}, "
                f"wall_s={self.wall_s:.2f})")


def run_jobs(jobs: Iterable[Job], store: ResultStore | str | os.PathLike[str],
             executor: Executor | None = None,
             progress: ProgressCallback | None = None) -> RunSummary:
    """Run the jobs that have no record in ``store`` yet and append each record as it finishes.

    ``store`` is a :class:`ResultStore` or a path (opened and closed here). ``executor`` defaults
    to ``LocalPool()``. ``progress(done, total, record)`` is called after each record is written.
    Only this (calling) process writes to the store. Job keys must be unique
    (:class:`~ftamp.errors.InputError` otherwise). Interrupting the call (an exception from
    ``progress``, KeyboardInterrupt) kills the running jobs; the records written so far stay and a
    later call resumes with the rest.
    """
    t0 = time.monotonic()
    job_list = list(jobs)
    seen: set[str] = set()
    for i, job in enumerate(job_list):
        if not isinstance(job, Job):
            raise InputError("jobs must be ftamp.runner.Job instances", field=f"jobs[{i}]",
                             value=job, has_value=True)
        if job.key in seen:
            raise InputError("duplicate job key", field=f"jobs[{i}].key", value=job.key)
        seen.add(job.key)
    if executor is None:
        executor = LocalPool()
    if not isinstance(executor, Executor):
        raise InputError("executor must be an ftamp.runner.Executor", field="executor",
                         value=executor, has_value=True)
    own_store = not isinstance(store, ResultStore)
    st = ResultStore(store) if own_store else store
    try:
        done_keys = st.done_keys()
        todo = [j for j in job_list if j.key not in done_keys]
        total = len(job_list)
        counts = {s: 0 for s in STATUSES}
        state = {"done": total - len(todo)}
        todo_keys = {j.key for j in todo}
        logger.info("run_jobs: %d jobs, %d already stored, %d to run on %r", total,
                    state["done"], len(todo), executor)

        def on_result(record: dict) -> None:
            if record.get("key") not in todo_keys:
                raise InputError("executor returned a record for a job it was not given",
                                 field="key", value=record.get("key"))
            todo_keys.discard(record["key"])
            st.append(record)
            counts[record["status"]] += 1
            state["done"] += 1
            if progress is not None:
                progress(state["done"], total, record)

        executor.execute(todo, on_result)
        if todo_keys:
            raise InputError(f"executor returned no record for {len(todo_keys)} job(s)",
                             field="key", value=sorted(todo_keys)[0])
        return RunSummary(total=total, skipped=total - len(todo), ran=len(todo),
                          ok=counts[STATUS_OK], error=counts[STATUS_ERROR],
                          timeout=counts[STATUS_TIMEOUT], wall_s=time.monotonic() - t0)
    finally:
        if own_store:
            st.close()
