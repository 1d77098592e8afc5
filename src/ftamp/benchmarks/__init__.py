"""Benchmark problems shipped as data files (``problems/*.yaml``) and their registry."""

from __future__ import annotations

from pathlib import Path

from ftamp.errors import UnknownNameError

__all__ = ["PROBLEM_DIR", "problem_path", "builtin_problems", "named_problem", "problem_names"]

PROBLEM_DIR = Path(__file__).parent / "problems"


def builtin_problems() -> list[str]:
    """Names of the built-in problems (file stems)."""
    return sorted(p.stem for p in PROBLEM_DIR.glob("*.yaml"))


def problem_path(name: str) -> Path:
    """Path of a built-in problem; raises UnknownNameError (with the known names) otherwise."""
    p = PROBLEM_DIR / f"{name}.yaml"
    if not p.is_file():
        raise UnknownNameError(f"no built-in problem of this name (known: {', '.join(builtin_problems())})",
                               field="problem", value=name)
    return p


def problem_names() -> list[str]:
    """Every name :func:`named_problem` knows: the built-in files, then the generated
    scalability families (``tower_4`` .. ``tower_32``, ``cluttered_1`` .. ``cluttered_6``)."""
    from ftamp.benchmarks.generators import scalability_names

    files = builtin_problems()
    return files + [n for n in scalability_names() if n not in files]


def named_problem(name: str):
    """The problem of a name: a built-in file, else a member of a generated scalability family;
    raises UnknownNameError (with the known names) otherwise."""
    from ftamp.benchmarks.generators import scalability_names, scalability_problem
    from ftamp.scene import load_problem

    if (PROBLEM_DIR / f"{name}.yaml").is_file():
        return load_problem(PROBLEM_DIR / f"{name}.yaml")
    if name in scalability_names():
        return scalability_problem(name)
    raise UnknownNameError("no built-in problem of this name (known: "
                           f"{', '.join(problem_names())})", field="problem", value=name)
