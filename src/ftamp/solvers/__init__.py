"""TAMP solvers: thin layers that walk between the SAS+ task and the factored NLPs of PNTC."""

from ftamp.solvers.base import Deadline, SolverConfig, Stats
from ftamp.solvers.registry import get_solver, register, solver_names

__all__ = ["Deadline", "SolverConfig", "Stats", "get_solver", "register", "solver_names"]
