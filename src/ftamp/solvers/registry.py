"""Solvers by name (the CLI's ``--solver``): one literal table, as small planners keep one.

Adding a solver is one entry here: its name, a one-line description and a factory.
"""

from __future__ import annotations

from collections.abc import Callable

from ftamp.errors import UnknownNameError
from ftamp.solvers import diverse, fnpp
from ftamp.solvers import meta, meta_conflicts
from ftamp.solvers.context import Solver
from ftamp.solvers.mbts import DESCRIPTIONS as MBTS_DESCRIPTIONS
from ftamp.solvers.mbts import MultiBoundTreeSearch
from ftamp.solvers.one_way import OneWayTopK
from ftamp.solvers.single_plan import SinglePlanSolver

__all__ = ["SOLVERS", "PEER_SOLVERS", "get_solver", "solver_names", "peer_available"]

#: name -> (description, factory)
SOLVERS: dict[str, tuple[str, Callable[[], Solver]]] = {
    "fnpp_trng": (fnpp.DESCRIPTIONS["fnpp_trng"], lambda: fnpp.FactoredNLPPlanner("fnpp_trng")),
    "fnpp_trng_gnn": (fnpp.DESCRIPTIONS["fnpp_trng_gnn"],
                      lambda: fnpp.FactoredNLPPlanner("fnpp_trng_gnn")),
    "fnpp_trn": (fnpp.DESCRIPTIONS["fnpp_trn"], lambda: fnpp.FactoredNLPPlanner("fnpp_trn")),
    "fnpp_tr": (fnpp.DESCRIPTIONS["fnpp_tr"], lambda: fnpp.FactoredNLPPlanner("fnpp_tr")),
    "fnpp_t": (fnpp.DESCRIPTIONS["fnpp_t"], lambda: fnpp.FactoredNLPPlanner("fnpp_t")),
    "diverse_n1_eager": (diverse.DESCRIPTIONS["diverse_n1_eager"],
                         lambda: diverse.DiversePlanner("diverse_n1_eager")),
    "diverse_n4_eager": (diverse.DESCRIPTIONS["diverse_n4_eager"],
                         lambda: diverse.DiversePlanner("diverse_n4_eager")),
    "diverse_n4_meta": (diverse.DESCRIPTIONS["diverse_n4_meta"],
                        lambda: diverse.DiversePlanner("diverse_n4_meta")),
    "diverse_n4_lazy_pose": (diverse.DESCRIPTIONS["diverse_n4_lazy_pose"],
                             lambda: diverse.DiversePlanner("diverse_n4_lazy_pose")),
    "diverse_n4_meta_patterns": (diverse.DESCRIPTIONS["diverse_n4_meta_patterns"],
                                 lambda: diverse.DiversePlanner("diverse_n4_meta_patterns")),
    "mbts": ("Multi-Bound Tree Search (= mbts_0, the strongest variant in the thesis)",
             lambda: MultiBoundTreeSearch(0, name="mbts")),
    "mbts_0": (MBTS_DESCRIPTIONS[0], lambda: MultiBoundTreeSearch(0)),
    "mbts_1": (MBTS_DESCRIPTIONS[1], lambda: MultiBoundTreeSearch(1)),
    "mbts_2": (MBTS_DESCRIPTIONS[2], lambda: MultiBoundTreeSearch(2)),
    "meta": (meta.DESCRIPTIONS["meta"], lambda: meta.MetaSolver("meta")),
    "meta_opt": (meta.DESCRIPTIONS["opt"], lambda: meta.MetaSolver("opt")),
    "meta_sampling": (meta.DESCRIPTIONS["sampling"], lambda: meta.MetaSolver("sampling")),
    "meta_conflicts": (meta_conflicts.DESCRIPTION, meta_conflicts.MetaConflictsSolver),
    "one_way": (OneWayTopK.description, OneWayTopK),
    "single_plan": (SinglePlanSolver.description, SinglePlanSolver),
}



def _rai_lgp() -> Solver:
    from ftamp.solvers.peers.rai_lgp import RaiLGP
    return RaiLGP()


#: other systems run on our problems: name -> (description, the package it needs, what
#: installs it, factory); listed and solvable only where that package imports
PEER_SOLVERS: dict[str, tuple[str, str, str, Callable[[], Solver]]] = {
    "rai_lgp": ("peer: rai's LGP solver (robotic) on the exported problem, in a subprocess with "
                "a hard time and memory limit; its motion checked by our validator",
                "robotic", "make peers", _rai_lgp),
}


def peer_available(name: str) -> bool:
    """Whether the package peer solver ``name`` needs is installed (not imported here)."""
    import importlib.util
    return importlib.util.find_spec(PEER_SOLVERS[name][1]) is not None


def solver_names() -> dict[str, str]:
    """{name: one-line description}: our solvers and the peers whose package is installed"""
    names = {k: v[0] for k, v in SOLVERS.items()}
    names.update({k: v[0] for k, v in PEER_SOLVERS.items() if peer_available(k)})
    return names


def get_solver(name: str) -> Solver:
    if name in PEER_SOLVERS:
        desc, package, install, factory = PEER_SOLVERS[name]
        if not peer_available(name):
            raise UnknownNameError(f"peer solver {name} needs the Python package '{package}', "
                                   f"which is not installed (run '{install}')",
                                   field="solver", value=name)
        return factory()
    if name not in SOLVERS:
        known = sorted(solver_names())
        raise UnknownNameError(f"unknown solver (known: {', '.join(known)})",
                               field="solver", value=name)
    return SOLVERS[name][1]()
