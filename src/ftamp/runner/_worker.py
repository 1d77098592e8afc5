"""Entry point of a job's worker process: ``python -m ftamp.runner._worker JOB OUT PARENT_PID``.

Reads the job (JSON, :meth:`ftamp.runner.jobs.Job.to_dict`) from the file ``JOB``, imports and
calls its function, and writes ``{"status": "ok", "result": ...}`` or
``{"status": "error", "error": "<traceback>"}`` to ``OUT`` (written to a temporary name, then
renamed, so the launcher sees a whole file or none).

The worker is started as the leader of a new session / process group by its launcher, which kills
that whole group on timeout. A daemon thread watches the parent: if the launcher dies (e.g. it was
SIGKILLed), the worker removes the job's temporary folder and kills its own process group, so no job outlives the run
that started it.

SIGTERM (what an aborted run sends to the group before SIGKILL) raises in the worker's main
thread, so the job unwinds like on Ctrl-C: its planner process group is killed and its scratch
folders removed before the worker exits.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import sys
import threading
import time
import traceback

_WATCH_PERIOD_S = 0.2


def _watch_parent(parent_pid: int, job_dir: str) -> None:
    while True:
        if os.getppid() != parent_pid:
            try:
                # The launcher is gone and cannot clean up the job's temporary folder: do it here.
                if os.path.basename(job_dir).startswith("ftamp-job-"):
                    shutil.rmtree(job_dir, ignore_errors=True)
                os.killpg(os.getpgid(0), signal.SIGKILL)
            finally:
                os._exit(137)
        time.sleep(_WATCH_PERIOD_S)


def _write_atomic(path: str, payload: dict) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(json.dumps(payload, ensure_ascii=False))
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class Terminated(BaseException):
    """SIGTERM, raised in the worker's main thread (no ``Exception``: nothing swallows it)."""


def _on_sigterm(signum, frame) -> None:
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # one is enough; the clean-up runs undisturbed
    raise Terminated("the job was stopped (SIGTERM)")


def main(argv: list[str]) -> int:
    job_path, out_path, parent_pid = argv[0], argv[1], int(argv[2])
    signal.signal(signal.SIGTERM, _on_sigterm)
    job_dir = os.path.dirname(os.path.abspath(job_path))
    threading.Thread(target=_watch_parent, args=(parent_pid, job_dir), daemon=True,
                     name="ftamp-parent-watch").start()
    try:
        from ftamp.runner.jobs import Job, resolve_fn

        with open(job_path, encoding="utf-8") as f:
            job = Job.from_dict(json.load(f))
        fn = resolve_fn(job.fn)
        result = fn(**job.kwargs)
        try:
            json.dumps(result)
        except (TypeError, ValueError) as exc:
            payload = {"status": "error",
                       "error": f"{job.fn} returned a value that is not JSON-serialisable "
                                f"({type(result).__name__}): {exc}"}
        else:
            payload = {"status": "ok", "result": result}
    except BaseException:  # noqa: BLE001 - SystemExit/KeyboardInterrupt in a job are errors too
        payload = {"status": "error", "error": traceback.format_exc()}
    _write_atomic(out_path, payload)
    return 0


if __name__ == "__main__":
    sys.stdout.flush()
    code = main(sys.argv[1:])
    sys.stdout.flush()
    sys.stderr.flush()
    # Skip interpreter teardown: non-daemon threads a job left behind must not keep us alive.
    os._exit(code)
