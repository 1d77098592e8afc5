"""Independent validation of solutions: recomputes every discrete and geometric condition from
a :class:`~ftamp.solution.Solution`'s keyframes and waypoints with fresh forward kinematics and
coal, sharing no code with the solvers' constraint evaluation.

>>> report = validate_solution(domain, solution)   # doctest: +SKIP
>>> report.ok, [str(v) for v in report.violations]  # doctest: +SKIP
"""

from ftamp.validate.validator import (KINDS, ValidationReport, ValidationTolerances, Violation,
                                      validate_solution)

__all__ = ["KINDS", "ValidationReport", "ValidationTolerances", "Violation", "validate_solution"]
