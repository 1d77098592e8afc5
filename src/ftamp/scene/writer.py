"""Writing problems back to the file schema of :mod:`ftamp.scene.loader` (YAML or JSON).

The output reads back to an equal problem: ``load_problem(dump_problem(p, path)) == p``. Poses
are written in their short forms (``at`` + ``yaw_deg``/``yaw`` for resting objects, ``yaw_deg`` /
``yaw`` for pure yaw rotations) only when re-reading that form gives the same floats bit for bit;
otherwise the quaternion is written.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any

import yaml

from ftamp.errors import ProblemFileError
from ftamp.scene.problem import ActionSpec, ObjectSpec, Pose, Problem

__all__ = ["dump_problem", "dumps_problem", "pose_to_data", "problem_to_dict"]


def _yaw_entry(pose: Pose) -> dict[str, float] | None:
    """``{'yaw_deg': d}`` or ``{'yaw': θ}`` reproducing ``pose.quat`` exactly, {} for identity,
    None when the rotation is not a pure yaw."""
    if pose.quat == (1.0, 0.0, 0.0, 0.0):
        return {}
    yaw = pose.yaw_only()
    if yaw is None:
        return None
    deg = math.degrees(yaw)
    for k in range(0, 10):
        d = round(deg, k)
        if Pose.from_yaw(pose.xyz, math.radians(d)).quat == pose.quat:
            return {"yaw_deg": float(d)}
    return {"yaw": yaw}


def pose_to_data(pose: Pose) -> dict[str, Any]:
    """A ``<pose>`` mapping of the file schema."""
    out: dict[str, Any] = {"xyz": list(pose.xyz)}
    rot = _yaw_entry(pose)
    out.update(rot if rot is not None else {"quat": list(pose.quat)})
    return out


def _init_pose_to_data(obj: ObjectSpec) -> dict[str, Any]:
    p = obj.init_pose
    rot = _yaw_entry(p)
    if rot is not None and p.xyz[2] == obj.rest_height:
        return {"at": [p.xyz[0], p.xyz[1]], **rot}
    return pose_to_data(p)


def _action_to_data(a: ActionSpec) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in ("robots", "objects", "targets", "tools"):
        v = getattr(a, f)
        if v is not None:
            out[f] = list(v)
    if a.pairs is not None:
        out["pairs"] = {r: list(objs) for r, objs in a.pairs}
    if a.capacity is not None:
        out["capacity"] = {k: n for k, n in a.capacity}
    if a.top_only:
        out["top_only"] = True
    if a.stacks:
        out["stacks"] = True
    return out


def problem_to_dict(problem: Problem, base_dir: str | None = None) -> dict[str, Any]:
    """The problem as a plain dict of the file schema; URDF paths relative to ``base_dir`` when
    given (absolute otherwise)."""
    d: dict[str, Any] = {"format": "ftamp-problem/1", "name": problem.name}
    if problem.description:
        d["description"] = problem.description
    robots = []
    for r in problem.robots:
        rd: dict[str, Any] = {"name": r.name, "kind": r.kind, "base": pose_to_data(r.base)}
        if r.q_init is not None:
            rd["q_init"] = list(r.q_init)
        if r.urdf is not None:
            rd["urdf"] = os.path.relpath(r.urdf, base_dir) if base_dir else r.urdf
        if r.gripper_frame is not None:
            rd["gripper_frame"] = r.gripper_frame
        if r.base_limits is not None:
            rd["base_limits"] = [list(b) for b in r.base_limits]
        robots.append(rd)
    d["robots"] = robots
    if problem.surfaces:
        d["surfaces"] = []
        for s in problem.surfaces:
            sd = {"name": s.name, "size": list(s.size), "pose": pose_to_data(s.pose),
                  "placeable": s.placeable}
            if s.color is not None:
                sd["color"] = list(s.color)
            d["surfaces"].append(sd)
    if problem.obstacles:
        d["obstacles"] = []
        for o in problem.obstacles:
            od = {"name": o.name, "size": list(o.size), "pose": pose_to_data(o.pose)}
            if o.color is not None:
                od["color"] = list(o.color)
            d["obstacles"].append(od)
    objects = []
    for o in problem.objects:
        od = {"name": o.name, "kind": o.kind,
              "size": o.size[0] if o.kind == "ball" else list(o.size),
              "init_parent": o.init_parent, "init_pose": _init_pose_to_data(o)}
        if o.color is not None:
            od["color"] = list(o.color)
        objects.append(od)
    d["objects"] = objects
    goal: dict[str, Any] = {}
    if problem.goal.parents:
        goal["parents"] = dict(problem.goal.parents)
    if problem.goal.robots:
        goal["robots"] = dict(problem.goal.robots)
    d["goal"] = goal
    d["actions"] = {a.name: _action_to_data(a) for a in problem.actions}
    st = problem.settings
    d["settings"] = {"collision_margin": st.collision_margin,
                     "waypoints_per_phase": st.waypoints_per_phase}
    if st.grasps:
        d["settings"]["grasps"] = {k: list(v) for k, v in st.grasps}
    return d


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
