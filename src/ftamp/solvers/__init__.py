"""TAMP solvers: thin layers that walk between the SAS+ task and the factored NLPs of PNTC.

Every solver is a :class:`~ftamp.solvers.context.Solver` run inside a
:class:`~ftamp.solvers.context.RunContext`; its options are typed
(:mod:`ftamp.solvers.options`); :data:`~ftamp.solvers.registry.SOLVERS` names them all.
"""

from ftamp.solvers.base import Deadline, SolverConfig, Stats
from ftamp.solvers.context import ConflictRecord, RunContext, Solver
from ftamp.solvers.options import SolverOptions
from ftamp.solvers.registry import SOLVERS, get_solver, solver_names

__all__ = ["Deadline", "SolverConfig", "Stats", "RunContext", "Solver", "ConflictRecord",
           "SolverOptions", "SOLVERS", "get_solver", "solver_names"]
