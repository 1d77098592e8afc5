"""Geometric predicates of the independent validator, written from scratch on 4×4 matrices.

Nothing here is shared with the solvers' constraint functions (``ftamp.constraints``): grasps
and placements are checked as plain geometric statements on the object's pose in the gripper
or support frame, and distances come from coal on the primitive shapes and on the convex hulls
of the robots' URDF collision meshes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin

from ftamp.geometry.shapes import Box, Capsule, Cylinder, Sphere

__all__ = ["GripperCheck", "PosedMeshes", "RobotMeshes", "check_grasp", "check_placement", "inv", "pose_error",
           "shape_distance", "shape_half_sizes", "shape_sdf"]

_REQ = coal.DistanceRequest()
_REQ.enable_signed_distance = True


def inv(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid 4×4 transform."""
    out = np.eye(4)
    R = T[:3, :3]
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ T[:3, 3]
    return out


def rot_angle(R: np.ndarray) -> float:
    """Angle of a rotation matrix (radians, in [0, π])."""
    c = 0.5 * (float(np.trace(R)) - 1.0)
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def pose_error(A: np.ndarray, B: np.ndarray) -> tuple[float, float]:
    """(translation distance [m], rotation angle [rad]) between two world poses."""
    return float(np.linalg.norm(A[:3, 3] - B[:3, 3])), rot_angle(A[:3, :3].T @ B[:3, :3])


def shape_half_sizes(shape) -> np.ndarray:
    """Half extents of the shape's own bounding box (in its frame; capsules along z)."""
    if isinstance(shape, Box):
        return 0.5 * np.asarray(shape.size, dtype=float)
    if isinstance(shape, Sphere):
        return np.full(3, shape.radius)
    if isinstance(shape, Capsule):
        return np.array([shape.radius, shape.radius, 0.5 * shape.length + shape.radius])
    if isinstance(shape, Cylinder):
        return np.array([shape.radius, shape.radius, 0.5 * shape.length])
    raise TypeError(f"unsupported shape {shape!r}")


def shape_sdf(shape, p: np.ndarray) -> float:
    """Signed distance of a point (shape frame) to the shape's surface (negative inside)."""
    p = np.asarray(p, dtype=float)
    if isinstance(shape, Box):
        q = np.abs(p) - 0.5 * np.asarray(shape.size)
        return float(np.linalg.norm(np.maximum(q, 0.0)) + min(q.max(), 0.0))
    if isinstance(shape, Sphere):
        return float(np.linalg.norm(p) - shape.radius)
    if isinstance(shape, Capsule):
        z = np.clip(p[2], -0.5 * shape.length, 0.5 * shape.length)
        return float(np.linalg.norm(p - np.array([0.0, 0.0, z])) - shape.radius)
    if isinstance(shape, Cylinder):
        d = np.array([np.hypot(p[0], p[1]) - shape.radius, abs(p[2]) - 0.5 * shape.length])
        return float(np.linalg.norm(np.maximum(d, 0.0)) + min(d.max(), 0.0))
    raise TypeError(f"unsupported shape {shape!r}")


@dataclass(frozen=True)
class GripperCheck:
    """Outcome of one grasp or placement test: ``ok``, the worst excess ``magnitude`` over its
    tolerance (0 when ok; metres or radians as named in ``reason``) and a readable ``reason``."""

    ok: bool
    magnitude: float
    reason: str


def check_grasp(models, shape, shape_pose: np.ndarray, gripper_pose: np.ndarray, *,
                opening: float, axis_angle: float, inside_margin: float, center: float,
                touch: float, length_tol: float = 1e-3) -> tuple[GripperCheck, str | None]:
    """Is the object (``shape`` at world ``shape_pose``) grasped by a gripper at ``gripper_pose``
    according to one of ``models`` (``top``, ``two_finger``, ``touch``)?

    Gripper convention: z = approach, the fingers close along y, the origin is the tool point.
    Everything is expressed in the shape frame: ``p`` the tool point, ``gy``/``gz`` gripper axes.

    * two_finger: ``gy`` parallel (either sign, within ``axis_angle``) to a shape axis ``a`` with
      full size ≤ ``opening``; the tool point inside the box shrunk by ``inside_margin`` along the
      two other axes and within ``center`` of the middle along ``a``.
    * top: two_finger with ``a`` ∈ {x, y} and the approach pointing down the shape's z
      (``gz`` = −z within ``axis_angle``): the tool point inside the box from above.
    * touch: the tool point on the shape's surface, |sdf| ≤ ``touch``.

    Returns the best check (ok if any model passes) and the model that passed (or None).
    """
    M = inv(shape_pose) @ gripper_pose
    p, gy, gz = M[:3, 3], M[:3, 1], M[:3, 2]
    half = shape_half_sizes(shape)
    results: list[tuple[GripperCheck, str]] = []
    for model in models:
        if model == "touch":
            d = abs(shape_sdf(shape, p))
            ex = d - touch
            results.append((GripperCheck(ex <= 0, max(ex, 0.0),
                                         f"touch: tool point {d * 1e3:.1f} mm from the surface"), model))
            continue
        if model not in ("two_finger", "top"):
            results.append((GripperCheck(False, np.inf, f"unknown grasp model {model!r}"), model))
            continue
        cand = (0, 1) if model == "top" else (0, 1, 2)
        a = max(cand, key=lambda i: abs(gy[i]))
        excess = {}
        ang = float(np.arccos(np.clip(abs(gy[a]), -1.0, 1.0)))
        excess["fingers off axis [rad]"] = ang - axis_angle
        excess["object wider than the opening [m]"] = 2 * half[a] - opening - length_tol
        excess["tool point off centre between the fingers [m]"] = abs(p[a]) - center
        for b in range(3):
            if b != a:
                excess[f"tool point outside the object along {'xyz'[b]} [m]"] = (
                    abs(p[b]) - max(half[b] - inside_margin, 0.0) - length_tol)
        if model == "top":
            approach = float(np.arccos(np.clip(-gz[2], -1.0, 1.0)))
            excess["approach not from the top [rad]"] = approach - axis_angle
        worst_name, worst = max(excess.items(), key=lambda kv: kv[1])
        ok = worst <= 0
        reason = (f"{model}: fingers along object {'xyz'[a]} (size {2 * half[a] * 1e3:.1f} mm), "
                  f"tool point {np.round(p * 1e3, 1).tolist()} mm in the object frame"
                  + ("" if ok else f"; worst: {worst_name} exceeded by {worst:.4g}"))
        results.append((GripperCheck(ok, max(worst, 0.0), reason), model))
    if not results:
        return GripperCheck(False, np.inf, "the object has no grasp model"), None
    for r, m in results:
        if r.ok:
            return r, m
    best = min(results, key=lambda rm: rm[0].magnitude)
    return GripperCheck(False, best[0].magnitude,
                        " | ".join(r.reason for r, _ in results)), None


def check_placement(shape, shape_pose: np.ndarray, support_size, support_pose: np.ndarray, *,
                    angle: float, height: float, com: float,
                    upright_pose: np.ndarray | None = None) -> GripperCheck:
    """Stable placement of ``shape`` (world ``shape_pose``) on the top face of a support box
    (``support_size`` full sides, world ``support_pose`` of its centre).

    Upright: the z of ``upright_pose`` (the object's frame; default: the shape's) within
    ``angle`` of the support's z — a stick's capsule has its axis as z, its object frame lies
    flat. Resting: the lowest point of the shape (from its extent along the support z) within
    ``height`` of the top face. Centre of mass (the shape's centre) over the top face, ``com``
    of tolerance."""
    M = inv(support_pose) @ shape_pose
    hs = 0.5 * np.asarray(support_size, dtype=float)
    U = M if upright_pose is None else inv(support_pose) @ upright_pose
    tilt = float(np.arccos(np.clip(U[2, 2], -1.0, 1.0)))
    ext = float(shape.local_aabb_half(M[:3, :3])[2])
    gap = float(M[2, 3] - ext - hs[2])
    out_xy = max(abs(M[0, 3]) - hs[0], abs(M[1, 3]) - hs[1])
    excess = {"tilted [rad]": tilt - angle, "height above the top face [m]": abs(gap) - height,
              "centre of mass outside the top face [m]": out_xy - com}
    worst_name, worst = max(excess.items(), key=lambda kv: kv[1])
    ok = worst <= 0
    reason = (f"tilt {np.degrees(tilt):.2f} deg, gap {gap * 1e3:+.1f} mm, centre "
              f"{np.round(M[:2, 3] * 1e3, 1).tolist()} mm of a top face ±{np.round(hs[:2] * 1e3, 1).tolist()} mm"
              + ("" if ok else f"; worst: {worst_name} exceeded by {worst:.4g}"))
    return GripperCheck(ok, max(worst, 0.0), reason)


def _tf(T: np.ndarray) -> coal.Transform3s:
    return coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def shape_distance(shape_a, pose_a: np.ndarray, shape_b, pose_b: np.ndarray) -> float:
    """Signed distance (coal) between two primitive shapes at world poses."""
    res = coal.DistanceResult()
    return float(coal.distance(shape_a.to_coal(), _tf(pose_a), shape_b.to_coal(), _tf(pose_b),
                               _REQ, res))


class RobotMeshes:
    """The convex hulls of a robot's URDF collision meshes with their own pinocchio data (used for
    robot–robot distances, which ``RobotModel.mesh_distances`` does not cover)."""

    def __init__(self, robot) -> None:
        self.robot = robot
        self.model = robot.model
        self.gmodel = robot.collision_model
        self.data = self.model.createData()
        self.gdata = pin.GeometryData(self.gmodel)
        geoms = []
        for go in self.gmodel.geometryObjects:
            g = go.geometry
            if isinstance(g, coal.BVHModelBase):
                g = g.clone()
                g.buildConvexRepresentation(False)
                g = g.convex
            geoms.append(g)
        self.geoms = geoms
        self.links = tuple(self.model.frames[go.parentFrame].name for go in self.gmodel.geometryObjects)

    def transforms(self, q, world=None) -> "PosedMeshes":
        """The geometries' coal transforms at ``q`` (the robot's public joint order) and their
        bounding spheres' world centres; ``world``: a 4×4 the model's frame is placed at (a
        two-ended robot's standing end), identity when None."""
        pin.forwardKinematics(self.model, self.data, self.robot.pinocchio_q(q))
        pin.updateGeometryPlacements(self.model, self.data, self.gmodel, self.gdata)
        oMg = self.gdata.oMg
        R = np.array([M.rotation for M in oMg]).reshape(-1, 3, 3)
        t = np.array([M.translation for M in oMg]).reshape(-1, 3)
        if world is not None:
            W = np.asarray(world, dtype=float)
            R = np.einsum("ij,njk->nik", W[:3, :3], R)
            t = t @ W[:3, :3].T + W[:3, 3]
        c, _ = self.robot.mesh_bounding_spheres()
        return PosedMeshes(_Transforms(R, t), np.einsum("gij,gj->gi", R, c) + t)

    def distances_to(self, posed: "PosedMeshes", other: "RobotMeshes", other_posed: "PosedMeshes", *,
                     exact_below: float | None = None) -> np.ndarray:
        """(G_self × G_other) signed distances; with ``exact_below``, a pair whose bounding
        spheres are at least that far apart gets their distance (a lower bound) instead."""
        d = np.empty((len(self.geoms), len(other.geoms)))
        if exact_below is None:
            need = np.ones(d.shape, dtype=bool)
        else:
            r = self.robot.mesh_bounding_spheres()[1]
            s = other.robot.mesh_bounding_spheres()[1]
            lb = (np.linalg.norm(posed.centres[:, None, :] - other_posed.centres[None, :, :], axis=2)
                  - r[:, None] - s[None, :])
            need = ~(lb >= exact_below)
            d[~need] = lb[~need]
        res = coal.DistanceResult()
        tfs, other_tfs = posed.tfs, other_posed.tfs
        for i, j in zip(*(ix.tolist() for ix in np.nonzero(need))):
            res.clear()
            d[i, j] = coal.distance(self.geoms[i], tfs[i], other.geoms[j], other_tfs[j], _REQ, res)
        return d


class _Transforms:
    """coal transforms of posed geometries, built on first use (most pairs are proved apart
    by their bounding spheres and never reach coal)."""

    __slots__ = ("R", "t", "_tf")

    def __init__(self, R: np.ndarray, t: np.ndarray) -> None:
        self.R, self.t = R, t
        self._tf: dict[int, coal.Transform3s] = {}

    def __len__(self) -> int:
        return len(self.t)

    def __getitem__(self, i: int) -> coal.Transform3s:
        T = self._tf.get(i)
        if T is None:
            T = self._tf[i] = coal.Transform3s(self.R[i], self.t[i])
        return T

    def __iter__(self):
        return (self[i] for i in range(len(self)))


class PosedMeshes(NamedTuple):
    """A robot's collision geometries at one configuration: coal transforms, and the world
    centres of their bounding spheres (``RobotModel.mesh_bounding_spheres``)."""

    tfs: _Transforms   #: indexable: the coal transform of geometry i
    centres: np.ndarray
