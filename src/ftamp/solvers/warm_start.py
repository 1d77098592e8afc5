"""Learned warm starts of the NLPs a solver solves (option ``warm_start=MODEL`` of every
solver; thesis ch. 8, "Use in the planner").

A warm start is a trained generator of initial guesses for one graph (a model file of
``ftamp train``). :func:`load_warm_start` reads it by name — the module that holds the model
(and imports torch) is imported only when a model is asked for — and
:meth:`~ftamp.solvers.context.Solver.solve` binds it to the run's problem before the run's
clock starts. The protocol, torch-free on this side::

    source = load_warm_start(path)          # .bind(domain) -> bound, or None
    bound.starts(nlp, n, seed, time_limit, init)  # -> n guesses {key: value}, or None

Two kinds, told apart by the file (:func:`warm_start_kind`): a DGCS model of ``ftamp train``
(``.npz``, thesis ch. 8: guesses near the constraint manifold) and a Tree-warm file of MCTS
sampling (``ftamp-mcts-warmstart`` JSON, thesis ch. 6, :mod:`ftamp.sampling.keyframe_sampler`:
valid, diverse keyframe samples of the plans of a family — a keyframe *sampler*).

:meth:`~ftamp.solvers.context.RunContext.solve_nlp` asks the bound warm start before every
NLP it solves: an NLP that matches is solved from the model's guesses, one
attempt each, in turn, until one is feasible (the thesis' *trials*; as many as the run's
restarts); every other NLP is solved from random starts as without the option. The guesses
only start the solver: what it returns is checked as always.
"""

from __future__ import annotations

import importlib
import os

__all__ = ["WARM_STARTS", "load_warm_start", "warm_start_kind", "WarmStartStats"]

#: warm-start kinds by name: ``module:class`` with a ``from_file(path)`` constructor and
#: ``bind(domain) -> bound | None``; imported only when asked for
WARM_STARTS = {"dgcs": "ftamp.learning.dgcs.warmstart:DGCSWarmStart",
               "mcts": "ftamp.sampling.keyframe_sampler:MCTSKeyframeSampler"}

#: warm starts loaded in this process, by (path, file mtime and size): a benchmark process that
#: solves many problems loads torch and the model once
_LOADED: dict[tuple, object] = {}


def warm_start_kind(path: str) -> str:
    """``"mcts"`` for a JSON Tree-warm file (its first non-blank byte is ``{``), else
    ``"dgcs"`` (a model file; its loader names what is wrong with it)."""
    try:
        with open(path, "rb") as f:
            head = f.read(64).lstrip()
    except OSError:
        return "dgcs"
    return "mcts" if head.startswith(b"{") else "dgcs"


def load_warm_start(model: str, kind: str | None = None):
    """The warm start ``kind`` (default: :func:`warm_start_kind` of the file) reading the file
    ``model``, loaded once per process and file version; a missing or unfit file is an
    :class:`~ftamp.errors.InputError` naming it."""
    kind = kind or warm_start_kind(model)
    try:
        st = os.stat(model)
        key = (kind, model, st.st_mtime_ns, st.st_size)
    except OSError:          # the loader names the missing file
        key = (kind, model)
    if key not in _LOADED:
        module, _, cls = WARM_STARTS[kind].partition(":")
        _LOADED[key] = getattr(importlib.import_module(module), cls).from_file(model)
    return _LOADED[key]


class WarmStartStats:
    """What a run's warm start did (reported in the solution's stats)."""

    def __init__(self) -> None:
        #: NLPs that matched the model's graph, solved from its guesses
        self.matched = 0
        #: attempts made from the model's guesses
        self.starts = 0
        #: matched NLPs solved feasible
        self.solved = 0

    def to_dict(self) -> dict:
        return {"warm_matched": self.matched, "warm_starts": self.starts,
                "warm_solved": self.solved}
