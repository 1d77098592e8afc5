"""Independent validation of solutions: recomputes every discrete and geometric condition from
a :class:`~ftamp.solution.Solution`'s keyframes and waypoints with fresh forward kinematics and
coal, sharing no code with the solvers' constraint evaluation.

>>> report = validate_solution(domain, solution)   # doctest: +SKIP
>>> report.ok, [str(v) for v in report.violations]  # doctest: +SKIP

:mod:`ftamp.validate.initial_state` checks a problem's initial state the same way before any
solve (``ftamp check``, :func:`inspect_initial_state`).
"""

from ftamp.validate.initial_state import (Finding, InitialStateError, InitialStateReport,
                                          check_initial_state, inspect_initial_state)
from ftamp.validate.validator import (DEFAULT_MAX_JOINT_STEP, KINDS, ValidationReport,
                                      ValidationTolerances, Violation, stances,
                                      validate_solution)

__all__ = ["DEFAULT_MAX_JOINT_STEP", "KINDS", "Finding", "InitialStateError",
           "InitialStateReport", "ValidationReport", "ValidationTolerances", "Violation",
           "check_initial_state", "inspect_initial_state", "stances", "validate_solution"]
