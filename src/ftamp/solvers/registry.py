"""Solvers by name (the CLI's ``--solver``)."""

from __future__ import annotations

from ftamp.errors import UnknownNameError

__all__ = ["get_solver", "solver_names", "register"]

_FACTORIES: dict[str, tuple[str, object]] = {}
_LOADED = False


def register(name: str, description: str, factory) -> None:
    _FACTORIES[name] = (description, factory)


def _load_builtin() -> None:
    global _LOADED
    if _LOADED:
        return
    _LOADED = True
    from ftamp.solvers.single_plan import SinglePlanSolver

    register("single_plan", SinglePlanSolver.description, SinglePlanSolver)
    from ftamp.solvers import diverse, fnpp, mbts, one_way  # noqa: F401  (they register themselves)


def solver_names() -> dict[str, str]:
    """{name: one-line description}"""
    _load_builtin()
    return {k: v[0] for k, v in _FACTORIES.items()}


def get_solver(name: str):
    _load_builtin()
    if name not in _FACTORIES:
        raise UnknownNameError(f"unknown solver (known: {', '.join(sorted(_FACTORIES))})",
                               field="solver", value=name)
    return _FACTORIES[name][1]()
