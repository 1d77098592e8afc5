"""Typed errors of the library.

Misuse and bad input raise one of these; numerical trouble inside a solve is *not* an exception
(it is a status of the solver result). Every error names what was wrong: the file, the field and
the offending value where there is one.
"""

from __future__ import annotations

from typing import Any


class FtampError(Exception):
    """Base class of every error raised on purpose by this library."""


class InputError(FtampError):
    """Bad input: a file, a field or a value that cannot be used.

    ``source`` is the file (or object) the value came from, ``field`` a dotted path inside it and
    ``value`` the offending value. All three are optional but are put in the message when given.
    """

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None,
                 value: Any = None, has_value: bool | None = None):
        self.message = message      #: the message without the source/field/value prefix
        self.source = source
        self.field = field
        self.value = value
        self.has_value = bool(has_value or (has_value is None and value is not None))
        parts = []
        if source is not None:
            parts.append(str(source))
        if field is not None:
            parts.append(f"field '{field}'")
        if has_value or (has_value is None and value is not None):
            parts.append(f"value {value!r}")
        prefix = ": ".join([", ".join(parts)]) if parts else ""
        super().__init__(f"{prefix}: {message}" if prefix else message)


class ProblemFileError(InputError):
    """A problem file that is malformed, has unknown fields, wrong types or bad references."""


class RobotModelError(InputError):
    """A robot description (URDF path, frame name, joint) that cannot be loaded or resolved."""


class UnknownNameError(InputError):
    """A reference to an entity, problem, solver or frame that does not exist."""


class NLPStructureError(FtampError):
    """A factored NLP that is built wrongly: unknown variable keys, Jacobian blocks of the wrong
    shape, duplicate keys, invalid bounds."""


class InvalidValueError(InputError):
    """Initial values that cannot be used (NaN, wrong size, out of bounds when that is an error)."""


class PlannerError(FtampError):
    """An external planner that could not be run at all (binary missing, unreadable output)."""
