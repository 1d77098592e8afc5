"""Writing problems back to the file schema of :mod:`ftamp.scene.loader` (YAML or JSON).

The output reads back to an equal problem: ``load_problem(dump_problem(p, path)) == p``. The
plain dict of the schema comes from :func:`ftamp.scene.problem.problem_to_dict` (re-exported
here; :meth:`Problem.to_dict` is the same), which writes poses in their short forms (``at`` +
``yaw_deg``/``yaw`` for resting objects, ``yaw_deg`` / ``yaw`` for pure yaw rotations) only when
re-reading that form gives the same floats bit for bit, otherwise the quaternion.
"""

from __future__ import annotations

import json
import os

import yaml

from ftamp.errors import ProblemFileError
from ftamp.scene.problem import Problem, pose_to_data, problem_to_dict

__all__ = ["dump_problem", "dumps_problem", "pose_to_data", "problem_to_dict"]


def dumps_problem(problem: Problem, fmt: str = "yaml", base_dir: str | None = None) -> str:
    """The problem file text (``fmt`` 'yaml' or 'json')."""
    d = problem_to_dict(problem, base_dir=base_dir)
    if fmt == "json":
        return json.dumps(d, indent=2) + "\n"
    if fmt != "yaml":
        raise ProblemFileError("unknown format, one of ['yaml', 'json']", field="fmt", value=fmt)
    header = f"# ftamp problem '{problem.name}' (schema: see ftamp.scene.loader)\n"
    return header + yaml.safe_dump(d, sort_keys=False, default_flow_style=None, width=100,
                                   allow_unicode=True)


def dump_problem(problem: Problem, path: str | os.PathLike, fmt: str | None = None) -> str:
    """Write ``problem`` to ``path`` (JSON for a ``.json`` suffix unless ``fmt`` says otherwise);
    returns the path. URDF paths are written relative to the file's folder."""
    target = os.fspath(path)
    if fmt is None:
        fmt = "json" if target.lower().endswith(".json") else "yaml"
    text = dumps_problem(problem, fmt=fmt, base_dir=os.path.dirname(os.path.abspath(target)))
    try:
        with open(target, "w", encoding="utf-8") as fh:
            fh.write(text)
    except OSError as e:
        raise ProblemFileError(f"cannot write the problem file: {e.strerror or e}", source=target) from None
    return target
