"""Helpers for the runner tests: the folder of the test job module and /proc process checks."""

from __future__ import annotations

import os
import signal
from pathlib import Path

HERE = Path(__file__).resolve().parent


def pid_alive(pid: int) -> bool:
    """Whether ``pid`` is a running (non-zombie) process, read from /proc."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            stat = f.read()
    except (FileNotFoundError, ProcessLookupError):
        return False
    state = stat.rsplit(")", 1)[1].split()[0]
    return state not in ("Z", "X")


def live_children(pid: int) -> list[int]:
    """Non-zombie processes whose parent is ``pid`` (scanning /proc)."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[1]) == pid and fields[0] not in ("Z", "X"):
            out.append(int(entry))
    return out


def kill_leftovers(pid_dir: Path) -> None:
    """SIGKILL the processes a test job recorded in ``pid_dir`` that are still running (so a
    failing test does not leave them behind)."""
    for f in pid_dir.glob("*.pid"):
        pid = int(f.read_text())
        if pid_alive(pid):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
