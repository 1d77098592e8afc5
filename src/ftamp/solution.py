"""Solutions as data and files.

A :class:`Solution` is what every solver returns and what the CLI writes (``solution.json``):
the discrete plan and its states, and the motion in a solver-independent form — robot joint
vectors and *world* poses of the objects at every keyframe, and robot waypoints of every
phase. The independent validator, the viewer and the pictures read only this.
"""

from __future__ import annotations

import enum
import hashlib
import json
import os
import platform
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ftamp.errors import InputError

__all__ = ["Solution", "SolveStatus", "solution_from_values", "versions", "FORMAT"]

FORMAT = "ftamp-solution/1"


class SolveStatus(enum.StrEnum):
    """How a solve ended (a string enum: it compares and serialises as its value)."""

    SOLVED = "solved"
    NO_PLAN = "no_plan"            #: the search space was exhausted (unsolvable)
    TIMEOUT = "timeout"            #: no plan within the time limit
    ERROR = "error"                #: numerical failure or a planner error (no verdict)


def versions() -> dict[str, str]:
    import importlib.metadata as md

    out = {"python": platform.python_version()}
    for pkg in ("ftamp", "numpy", "scipy", "pin", "coal", "up-fast-downward"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    return out


@dataclass(frozen=True)
class Solution:
    """What a solver returns; built once, by the solver's run context. Use
    :func:`dataclasses.replace` for a changed copy."""

    problem: str
    solver: str
    seed: int
    status: SolveStatus
    plan: list[str] = field(default_factory=list)
    states: list[dict[str, str]] = field(default_factory=list)
    #: keyframes[k] = {"robots": {R: q}, "objects": {X: [x, y, z, qw, qx, qy, qz]}}
    keyframes: list[dict[str, dict[str, list[float]]]] = field(default_factory=list)
    #: trajectories[k-1][R] = waypoints (W × nq) of the phase from keyframe k-1 to k
    trajectories: list[dict[str, list[list[float]]]] = field(default_factory=list)
    stats: dict[str, Any] = field(default_factory=dict)
    conflicts: list[dict[str, Any]] = field(default_factory=list)
    problem_file: str | None = None       #: the problem file solved (absolute path)
    problem_sha256: str | None = None     #: its SHA-256, compared whenever a problem file is given
    #: the problem as loaded (ftamp-problem/1 data): the solution file is self-contained
    problem_data: dict[str, Any] | None = None
    time_s: float = 0.0
    message: str = ""
    versions: dict[str, str] = field(default_factory=versions)
    format: str = FORMAT

    @property
    def solved(self) -> bool:
        return self.status == SolveStatus.SOLVED

    @property
    def plan_length(self) -> int:
        return len(self.plan)

    # -- accessors --------------------------------------------------------------------------------
    def robot_q(self, k: int, robot: str) -> np.ndarray:
        return np.asarray(self.keyframes[k]["robots"][robot], dtype=float)

    def object_pose(self, k: int, obj: str) -> np.ndarray:
        """World 4×4 of object ``obj`` at keyframe ``k``."""
        return pose7_to_matrix(self.keyframes[k]["objects"][obj])

    # -- files --------------------------------------------------------------------------------------
    def __post_init__(self) -> None:
        if not isinstance(self.status, SolveStatus):
            try:
                object.__setattr__(self, "status", SolveStatus(self.status))
            except ValueError:
                raise InputError(f"unknown status (known: {', '.join(s.value for s in SolveStatus)})",
                                 field="status", value=self.status) from None

    def to_dict(self) -> dict:
        d = asdict(self)
        d["status"] = self.status.value
        return d

    def save(self, path: str | os.PathLike) -> Path:
        """Write atomically (temporary file + rename): a reader never sees half a file."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".solution-", suffix=".json")
        try:
            with os.fdopen(fd, "w") as f:
                json.dump(self.to_dict(), f, indent=1, allow_nan=False)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Solution":
        """Read a solution file. Anything that is not one — a folder, an unreadable or binary
        file, other JSON — raises :class:`InputError` naming the file (never its contents)."""
        path = Path(path)
        if path.is_dir():
            raise InputError("a folder, not a solution file", source=str(path))
        try:
            if path.stat().st_size > MAX_FILE_BYTES:
                raise InputError(f"larger than {MAX_FILE_BYTES // 2**20} MiB: not a solution file",
                                 source=str(path))
            d = json.loads(path.read_bytes().decode("utf-8"))
        except FileNotFoundError:
            raise InputError("solution file not found", source=str(path)) from None
        except UnicodeDecodeError:
            raise InputError("not a text file (not UTF-8)", source=str(path)) from None
        except OSError as e:
            raise InputError(f"cannot read the file: {e.strerror}", source=str(path)) from None
        except json.JSONDecodeError as e:
            raise InputError(f"not valid JSON: {e.msg} (line {e.lineno})", source=str(path)) from None
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            got = d.get("format") if isinstance(d, dict) else type(d).__name__
            raise InputError(f"not an {FORMAT} file", source=str(path), field="format",
                             value=_short(got))
        unknown = sorted(set(d) - set(cls.__dataclass_fields__))
        if unknown:
            raise InputError("unknown fields", source=str(path), field=_short(unknown[0]),
                             value=_short(unknown))
        for req in ("problem", "solver", "seed", "status"):
            if req not in d:
                raise InputError("missing field", source=str(path), field=req)
        try:
            return cls(**d)
        except InputError as exc:
            raise InputError(exc.message, source=str(path), field=exc.field, value=exc.value,
                             has_value=exc.has_value) from None
        except (TypeError, ValueError) as exc:
            raise InputError(f"malformed solution: {_short(str(exc))}", source=str(path)) from None


#: the largest solution file read (a solution of a long plan with trajectories is a few MB)
MAX_FILE_BYTES = 256 * 2**20


def _short(value, n: int = 80):
    """A value for an error message, cut to ``n`` characters of its repr."""
    r = repr(value)
    return value if len(r) <= n else r[: n - 1] + "…"


def pose7_to_matrix(p) -> np.ndarray:
    p = np.asarray(p, dtype=float)
    T = np.eye(4)
    T[:3, 3] = p[:3]
    T[:3, :3] = pin.Quaternion(p[3], p[4], p[5], p[6]).normalized().toRotationMatrix()
    return T


def matrix_to_pose7(T: np.ndarray) -> list[float]:
    q = pin.Quaternion(np.asarray(T[:3, :3]))
    q.normalize()
    return [float(T[0, 3]), float(T[1, 3]), float(T[2, 3]), float(q.w), float(q.x), float(q.y), float(q.z)]


def file_sha256(path) -> str | None:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def solution_from_values(graph, values, *, problem: str, solver: str, seed: int,
                         trajectory_values=None, **kw) -> Solution:
    """Build a :class:`Solution` from a solved PNTC graph: robot configurations and the world
    poses of the objects at every keyframe (relative poses composed along each step's
    kinematic tree), and robot waypoints when ``trajectory_values`` are given."""
    from ftamp.pntc.builder import object_world_poses

    dom = graph.domain
    w = dom.world
    kfs = []
    for k in range(len(graph.states)):
        robots = {r: np.asarray(values[f"{r}_{k}"]).tolist() for r in w.robots}
        poses = object_world_poses(dom, graph.states, values, k)
        kfs.append({"robots": robots, "objects": {x: matrix_to_pose7(T) for x, T in poses.items()}})
    trajs = []
    if trajectory_values is not None:
        for k in range(1, len(graph.states)):
            W = graph.options.waypoints_of(k)
            trajs.append({r: [np.asarray(trajectory_values[f"tau_{r}_{k}_{i}"]).tolist() for i in range(W)]
                          for r in w.robots})
    return Solution(problem=problem, solver=solver, seed=seed, status=SolveStatus.SOLVED,
                    plan=list(kw.pop("plan", [])), states=[dict(s) for s in graph.states],
                    keyframes=kfs, trajectories=trajs, **kw)
