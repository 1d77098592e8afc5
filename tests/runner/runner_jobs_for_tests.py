"""Job functions for the runner tests, imported by worker processes by path.

The workers find this module because the tests pass this folder as ``pythonpath`` to the
executors (it is prepended to the workers' PYTHONPATH).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def _write_pid(pid_dir: str | None, name: str, pid: int) -> None:
    if pid_dir:
        path = os.path.join(pid_dir, f"{name}.pid")
        with open(path + ".tmp", "w") as f:
            f.write(str(pid))
        os.replace(path + ".tmp", path)


def square(x: int) -> dict:
    """A quick deterministic job."""
    return {"x": x, "square": x * x}


def sleep_job(i: int, seconds: float, pid_dir: str | None = None) -> dict:
    """Sleep, then return ``i``; writes its pid to ``pid_dir/<i>.pid`` first if given."""
    _write_pid(pid_dir, f"job{i}", os.getpid())
    time.sleep(seconds)
    return {"i": i}


def fail(message: str) -> None:
    """Raise a ValueError carrying ``message``."""
    raise ValueError(message)


def not_json() -> object:
    """Return something that is not JSON-serialisable."""
    return {1, 2, 3}


def crash(code: int) -> None:
    """Die without writing a result."""
    sys.stderr.write("about to crash\n")
    sys.stderr.flush()
    os._exit(code)


def hang_with_child(pid_dir: str) -> None:
    """Start a grandchild process, record both pids, then hang (to be killed by a timeout)."""
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
    _write_pid(pid_dir, "grandchild", child.pid)
    _write_pid(pid_dir, "worker", os.getpid())
    time.sleep(120)
