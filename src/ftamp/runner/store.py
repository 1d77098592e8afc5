"""Append-only JSON-lines result store.

One record (a JSON object with a string ``"key"``) per line. Each record is written as one line
with a single ``os.write`` on a file descriptor opened with ``O_APPEND``, then flushed to disk with
``os.fsync`` before :meth:`ResultStore.append` returns. A crash can therefore leave at most a torn
*last* line (bytes after the last newline, or a last line that does not parse); opening the store
ignores it, logs a warning and truncates the file back to the end of the last complete record.
A line that does not parse anywhere *else* is not a torn append but corruption and raises
:class:`~ftamp.errors.InputError`.

The store has a single writer: opening it takes an exclusive, non-blocking ``flock`` on the file
(released by the kernel when the process dies, even by SIGKILL), so a second process that opens
the same store for writing gets an :class:`~ftamp.errors.InputError` instead of interleaving
records. A key already in the store is never written again (:meth:`ResultStore.append` returns
``False``).

Floats that are not finite (``nan``, ``inf``) are written as Python's ``json`` does
(``NaN``, ``Infinity``), which is not strict JSON but reads back with :func:`json.loads`.
"""

from __future__ import annotations

import fcntl
import json
import logging
import os
from pathlib import Path
from typing import Any, Iterator, Mapping

from ftamp.errors import InputError

logger = logging.getLogger(__name__)


def encode_record(record: Mapping[str, Any]) -> bytes:
    """One record as one line of UTF-8 JSON ending in ``\\n`` (JSON never emits a raw newline)."""
    try:
        text = json.dumps(dict(record), ensure_ascii=False, separators=(",", ":"))
    except (TypeError, ValueError) as exc:
        raise InputError(f"record is not JSON-serialisable ({exc})", source=str(record.get("key")),
                         field="record") from None
    return (text + "\n").encode("utf-8")


class ResultStore:
    """Append-only JSON-lines store of job records, keyed by ``record["key"]``.

    ``ResultStore(path)`` creates the file (and its parent folders) if needed, reads the records
    already there (dropping a torn last line, see the module docstring) and locks the file for
    writing. Use it as a context manager or call :meth:`close`.

    Parameters
    ----------
    path:
        the ``.jsonl`` file.
    fsync:
        ``os.fsync`` after every record (default). Turning it off keeps the single-write append
        but lets the OS decide when the data reaches the disk.
    """

    def __init__(self, path: str | os.PathLike[str], *, fsync: bool = True):
        self._path = Path(path)
        self._fsync = bool(fsync)
        self._records: dict[str, dict] = {}
        self._fd: int | None = None
        if self._path.exists() and not self._path.is_file():
            raise InputError("the result store path exists and is not a file",
                             source=str(self._path))
        self._path.parent.mkdir(parents=True, exist_ok=True)
        created = not self._path.exists()
        fd = os.open(self._path, os.O_RDWR | os.O_CREAT | os.O_APPEND, 0o644)
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise InputError("the result store is open for writing in another process "
                                 "(single writer)", source=str(self._path)) from None
            if created:
                self._fsync_dir()
            self._load(fd)
        except BaseException:
            os.close(fd)
            raise
        self._fd = fd

    # -- reading -------------------------------------------------------------------------------

    def _load(self, fd: int) -> None:
        with open(fd, "rb", closefd=False) as f:
            f.seek(0)
            data = f.read()
        good_end = 0  # byte offset just past the last complete, valid record
        pos = 0
        lineno = 0
        n = len(data)
        while pos < n:
            nl = data.find(b"\n", pos)
            lineno += 1
            if nl < 0:  # bytes after the last newline: a torn append
                self._truncate_torn(fd, good_end, n, lineno, "no trailing newline")
                return
            line = data[pos:nl]
            is_last = nl + 1 >= n
            try:
                record = json.loads(line.decode("utf-8"))
                if not isinstance(record, dict) or not isinstance(record.get("key"), str):
                    raise ValueError("not a JSON object with a string 'key'")
            except ValueError as exc:  # JSONDecodeError and UnicodeDecodeError are ValueErrors
                if is_last:
                    self._truncate_torn(fd, good_end, n, lineno, str(exc))
                    return
                raise InputError(f"corrupt record on line {lineno} (not the last line, so not a "
                                 f"torn append): {exc}", source=str(self._path),
                                 field=f"line {lineno}") from None
            key = record["key"]
            if key in self._records:
                logger.warning("%s: line %d repeats key %r; keeping the first record",
                               self._path, lineno, key)
            else:
                self._records[key] = record
            pos = nl + 1
            good_end = pos

    def _truncate_torn(self, fd: int, good_end: int, size: int, lineno: int, why: str) -> None:
        logger.warning("%s: dropping torn last line %d (%d bytes, %s); truncating to %d bytes",
                       self._path, lineno, size - good_end, why, good_end)
        os.ftruncate(fd, good_end)
        os.fsync(fd)

    def _fsync_dir(self) -> None:
        try:
            dfd = os.open(self._path.parent, os.O_RDONLY)
        except OSError:
            return
        try:
            os.fsync(dfd)
        except OSError:
            pass
        finally:
            os.close(dfd)

    @property
    def path(self) -> Path:
        """The JSON-lines file."""
        return self._path

    def done_keys(self) -> frozenset[str]:
        """The keys that have a record."""
        return frozenset(self._records)

    def records(self) -> list[dict]:
        """All records, in the order they were written (copies; changing them changes nothing)."""
        return [json.loads(json.dumps(r)) for r in self._records.values()]

    def get(self, key: str) -> dict | None:
        """The record of ``key`` (a copy), or ``None``."""
        r = self._records.get(key)
        return None if r is None else json.loads(json.dumps(r))

    def __contains__(self, key: object) -> bool:
        return key in self._records

    def __len__(self) -> int:
        return len(self._records)

    def __iter__(self) -> Iterator[dict]:
        return iter(self.records())

    # -- writing -------------------------------------------------------------------------------

    def append(self, record: Mapping[str, Any]) -> bool:
        """Write ``record`` as one line, durably; ``False`` (nothing written) if its key is there.

        Raises :class:`~ftamp.errors.InputError` if the store is closed, the record has no string
        ``"key"`` or is not JSON-serialisable.
        """
        if self._fd is None:
            raise InputError("the result store is closed", source=str(self._path))
        if not isinstance(record, Mapping) or not isinstance(record.get("key"), str) \
                or not record.get("key"):
            raise InputError("a record must be a dict with a non-empty string 'key'",
                             source=str(self._path), field="key",
                             value=getattr(record, "get", lambda _k: record)("key"),
                             has_value=True)
        key = record["key"]
        if key in self._records:
            logger.debug("%s: key %r already stored; skipping", self._path, key)
            return False
        line = encode_record(record)
        written = os.write(self._fd, line)  # one write; O_APPEND puts it at the end
        while written < len(line):  # a short write on a regular file is rare (disk full, signal)
            written += os.write(self._fd, line[written:])
        if self._fsync:
            os.fsync(self._fd)
        self._records[key] = json.loads(line)
        return True

    def close(self) -> None:
        """Release the lock and close the file (idempotent)."""
        if self._fd is not None:
            fd, self._fd = self._fd, None
            try:
                fcntl.flock(fd, fcntl.LOCK_UN)
            finally:
                os.close(fd)

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._fd is None

    def __enter__(self) -> "ResultStore":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    def __repr__(self) -> str:
        state = "closed" if self._fd is None else "open"
        return f"ResultStore({str(self._path)!r}, records={len(self._records)}, {state})"


def read_records(path: str | os.PathLike[str]) -> list[dict]:
    """Read the records of a store file without locking or modifying it.

    A torn last line is skipped (not truncated); a corrupt line elsewhere raises
    :class:`~ftamp.errors.InputError`. Meant for analysis while a run is writing the file.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError("no such result store file", source=str(p))
    data = p.read_bytes()
    lines = data.split(b"\n")
    out: list[dict] = []
    seen: set[str] = set()
    complete = lines[:-1]  # the piece after the last newline is empty or torn
    for i, line in enumerate(complete, start=1):
        try:
            record = json.loads(line.decode("utf-8"))
            if not isinstance(record, dict) or not isinstance(record.get("key"), str):
                raise ValueError("not a JSON object with a string 'key'")
        except ValueError as exc:
            if i == len(complete):
                break
            raise InputError(f"corrupt record on line {i}: {exc}", source=str(p),
                             field=f"line {i}") from None
        if record["key"] not in seen:
            seen.add(record["key"])
            out.append(record)
    return out
