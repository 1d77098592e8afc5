"""The job model of the runner: what to run (:class:`Job`) and what comes back (a record).

A *job* names a function by import path (``"package.module:function"``) and the keyword arguments
to call it with; its ``key`` is unique within a run and is what the result store uses to tell
done work from pending work (e.g. ``"lab_1/fnpp_trng/seed=3"``).

A *record* is a plain JSON-serialisable dict, one per job, with the fields

``key``, ``fn``, ``kwargs``
    copied from the job;
``status``
    one of :data:`STATUSES`: ``"ok"`` (the function returned), ``"error"`` (it raised, returned
    something that is not JSON-serialisable, could not be imported, or its worker process died) or
    ``"timeout"`` (the wall-clock limit was hit and the worker's process group was killed);
``result``
    the function's return value for ``"ok"``, else ``None``;
``error``
    the traceback text (or a description of the failure) for ``"error"`` / ``"timeout"``, else
    ``None``;
``timeout_s``
    the wall-clock limit that applied, or ``None``;
``started_at``, ``finished_at``, ``wall_s``
    timing (:data:`TIMING_FIELDS`): ISO-8601 UTC time stamps and the elapsed wall-clock seconds,
    measured by the process that launched the job's worker (so they include the start-up of a
    fresh Python interpreter).

Records are the same, apart from the timing fields, whichever executor produced them.
"""

from __future__ import annotations

import datetime as _dt
import importlib
import json
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from ftamp.errors import InputError

STATUS_OK = "ok"
STATUS_ERROR = "error"
STATUS_TIMEOUT = "timeout"
#: Every status a record can have.
STATUSES = (STATUS_OK, STATUS_ERROR, STATUS_TIMEOUT)

#: The fields of a record that depend on when and how fast it ran.
TIMING_FIELDS = ("started_at", "finished_at", "wall_s")

#: The fields every record has, in the order they are written.
RECORD_FIELDS = ("key", "fn", "kwargs", "status", "result", "error", "timeout_s") + TIMING_FIELDS


def _check_fn_path(fn: Any) -> None:
    if not isinstance(fn, str) or fn.count(":") != 1:
        raise InputError("a job's fn must be an import path 'module:function'", field="fn",
                         value=fn, has_value=True)
    module, _, name = fn.partition(":")
    if not module or not name or not all(p.isidentifier() for p in module.split(".")) \
            or not all(p.isidentifier() for p in name.split(".")):
        raise InputError("a job's fn must be an import path 'module:function'", field="fn",
                         value=fn, has_value=True)


@dataclass(frozen=True)
class Job:
    """One unit of work: call ``fn`` (``"module:function"``) with ``kwargs`` in a worker process.

    ``kwargs`` must be JSON-serialisable; it is stored as its JSON round trip (tuples become
    lists), which is exactly what the worker receives and what the record repeats. ``timeout_s``,
    when given, overrides the executor's default wall-clock limit for this job.

    Raises :class:`~ftamp.errors.InputError` for an empty key, a malformed ``fn``, kwargs that are
    not a JSON object with string keys, or a non-positive timeout.
    """

    key: str
    fn: str
    kwargs: dict = field(default_factory=dict)
    timeout_s: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.key, str) or not self.key:
            raise InputError("a job's key must be a non-empty string", field="key",
                             value=self.key, has_value=True)
        _check_fn_path(self.fn)
        if not isinstance(self.kwargs, Mapping) or not all(isinstance(k, str) for k in self.kwargs):
            raise InputError("a job's kwargs must be a dict with string keys",
                             source=self.key, field="kwargs", value=self.kwargs, has_value=True)
        try:
            frozen = json.loads(json.dumps(dict(self.kwargs)))
        except (TypeError, ValueError) as exc:
            raise InputError(f"a job's kwargs must be JSON-serialisable ({exc})",
                             source=self.key, field="kwargs", value=self.kwargs,
                             has_value=True) from None
        object.__setattr__(self, "kwargs", frozen)
        if self.timeout_s is not None:
            if isinstance(self.timeout_s, bool) or not isinstance(self.timeout_s, (int, float)) \
                    or not math.isfinite(self.timeout_s) or self.timeout_s <= 0:
                raise InputError("a job's timeout_s must be a positive number or None",
                                 source=self.key, field="timeout_s", value=self.timeout_s,
                                 has_value=True)
            object.__setattr__(self, "timeout_s", float(self.timeout_s))

    def __hash__(self) -> int:  # kwargs is a dict: hash its canonical JSON instead
        return hash((self.key, self.fn, json.dumps(self.kwargs, sort_keys=True), self.timeout_s))

    def to_dict(self) -> dict:
        """The job as a JSON-serialisable dict (what is sent to a worker)."""
        return {"key": self.key, "fn": self.fn, "kwargs": self.kwargs, "timeout_s": self.timeout_s}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Job":
        """Inverse of :meth:`to_dict`."""
        return cls(key=data["key"], fn=data["fn"], kwargs=data.get("kwargs", {}),
                   timeout_s=data.get("timeout_s"))

    def __repr__(self) -> str:
        t = "" if self.timeout_s is None else f", timeout_s={self.timeout_s:g}"
        return f"Job(key={self.key!r}, fn={self.fn!r}, kwargs={self.kwargs!r}{t})"


def resolve_fn(path: str) -> Callable[..., Any]:
    """Import ``"module:function"`` (the function part may be dotted, ``"mod:Class.method"``).

    Raises :class:`~ftamp.errors.UnknownNameError` if the module or attribute does not exist.
    """
    from ftamp.errors import UnknownNameError

    _check_fn_path(path)
    module_name, _, attr_path = path.partition(":")
    try:
        obj: Any = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        raise UnknownNameError(f"cannot import module '{module_name}' ({exc})", field="fn",
                               value=path, has_value=True) from exc
    for part in attr_path.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise UnknownNameError(f"module '{module_name}' has no attribute '{attr_path}'",
                                   field="fn", value=path, has_value=True) from None
    if not callable(obj):
        raise UnknownNameError(f"'{path}' is not callable", field="fn", value=path,
                               has_value=True)
    return obj


def utc_now_iso() -> str:
    """The current time as an ISO-8601 UTC string with microseconds."""
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="microseconds")


def make_record(job: Job, *, status: str, result: Any = None, error: str | None = None,
                timeout_s: float | None = None, started_at: str, finished_at: str,
                wall_s: float) -> dict:
    """Build a record (see the module docstring) for ``job``."""
    if status not in STATUSES:
        raise InputError(f"status must be one of {STATUSES}", field="status", value=status)
    return {
        "key": job.key,
        "fn": job.fn,
        "kwargs": job.kwargs,
        "status": status,
        "result": result,
        "error": error,
        "timeout_s": timeout_s,
        "started_at": started_at,
        "finished_at": finished_at,
        "wall_s": float(wall_s),
    }


def strip_timing(record: Mapping[str, Any]) -> dict:
    """A copy of ``record`` without :data:`TIMING_FIELDS` (to compare records across runs)."""
    return {k: v for k, v in record.items() if k not in TIMING_FIELDS}
