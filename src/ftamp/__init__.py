"""ftamp -- Factored Task and Motion Planning.

A TAMP problem is a symbolic planning task (SAS+) whose every candidate plan maps, through the
rules of PNTC, to a factored nonlinear program; the solvers walk between the two levels.
"""

__version__ = "0.1.0"
