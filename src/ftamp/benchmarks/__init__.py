"""Benchmark problems shipped as data files (``problems/*.yaml``) and their registry."""

from __future__ import annotations

from pathlib import Path

from ftamp.errors import UnknownNameError

__all__ = ["PROBLEM_DIR", "problem_path", "builtin_problems"]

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
