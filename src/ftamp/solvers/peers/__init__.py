"""Peer TAMP solvers: other systems run on our problems, their answers checked by our validator.

Only the modules here import a peer's package, and lazily (the registry lists a peer only
where its package is installed: :func:`ftamp.solvers.registry.peer_available`):
:mod:`~ftamp.solvers.peers.rai_export` (our problem as rai's ``.g`` / ``.lgp`` / FOL files;
plain text, no import of rai), :mod:`~ftamp.solvers.peers.rai_lgp` (the ``rai_lgp`` solver) and
:mod:`~ftamp.solvers.peers._rai_worker` (the subprocess that imports ``robotic``).
"""
