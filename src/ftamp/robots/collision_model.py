"""Primitive collision bodies attached to robot frames, for the optimiser.

The optimiser never sees the URDF meshes (≈6.5 µs per mesh–box query even in C++); it sees a small
set of primitive shapes rigidly attached to link frames, each of which *contains* its link's
collision mesh (conservative: a distance computed on the approximation is never larger than the
true one). The Panda uses one body per link (11 bodies incl. hand and fingers): a capsule per
arm link, fitted to the mesh vertices (see :func:`fit_capsule`) — capsules follow a link's
elongated shape with ≈1.5–2 cm of bloat, where a similar count of spheres would be far looser —
and a box each for the hand and the fingers, the bounding box of the link's collision geometry
in the link frame (see :func:`fit_box`): these are block-shaped, and they are what meets the
object held and the table under it; any capsule containing a finger reaches ≥ 4 mm further
beyond its tip, the hand's reached 1.5 cm further towards the fingers.

Self-collision pair rule (:func:`self_collision_pairs`): two bodies are checked unless
(a) they hang on the same pinocchio joint or on joints at tree distance 1 (adjacent links: they
always touch at the shared joint), or (b) their joints are at tree distance 2 and the two bodies
already overlap at the reference configuration (such pairs are in permanent contact by design
of the approximation, e.g. the large base capsule and link 2).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ftamp.errors import InvalidValueError
from ftamp.geometry.distance import signed_distance
from ftamp.geometry.shapes import Box, Capsule, Cylinder, Shape, Sphere

__all__ = ["CollisionBody", "box_between", "capsule_between", "fit_box", "fit_capsule",
           "fit_rounded_box", "rounded_box_excess", "segment_distances", "self_collision_pairs",
           "urdf_collision_bodies"]


@dataclass(frozen=True)
class CollisionBody:
    """A primitive ``shape`` at ``local_pose`` (4×4, in ``frame``'s coordinates) on a robot frame.

    ``name`` is unique within a robot; ``link`` is the URDF link whose mesh it approximates
    (equal to ``frame`` for the Panda).
    """

    name: str
    frame: str
    local_pose: np.ndarray = field(compare=False)
    shape: Shape
    link: str = ""

    def __repr__(self) -> str:
        t = np.round(self.local_pose[:3, 3], 4).tolist()
        return f"CollisionBody({self.name!r}, frame={self.frame!r}, t={t}, shape={self.shape!r})"


def capsule_between(a, b, radius: float) -> tuple[np.ndarray, Capsule]:
    """Local pose (4×4, z axis from a to b, origin at the midpoint) and capsule of segment a–b."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    axis = b - a
    length = float(np.linalg.norm(axis))
    T = np.eye(4)
    T[:3, 3] = 0.5 * (a + b)
    if length > 1e-12:
        z = axis / length
        # rotation taking e_z to z (Rodrigues about e_z × z)
        T[:3, :3] = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), z).matrix()
    return T, Capsule(length, radius)


def box_between(lo, hi, rounding: float = 0.0) -> tuple[np.ndarray, Box]:
    """Local pose (4×4, axes of the frame, origin at the centre) and box of the axis-aligned box
    with corners ``lo`` and ``hi`` (in the frame's coordinates), its edges rounded by
    ``rounding``."""
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    T = np.eye(4)
    T[:3, 3] = 0.5 * (lo + hi)
    return T, Box(tuple((hi - lo).tolist()), rounding=rounding)


def rounded_box_excess(points, lo, hi, rounding: float) -> np.ndarray:
    """Per point, its signed distance to the surface of the box with corners ``lo``, ``hi`` and
    edges rounded by ``rounding`` (≤ 0: inside), all in the box's frame."""
    P = np.asarray(points, dtype=float)
    clo = np.asarray(lo, dtype=float) + rounding
    chi = np.asarray(hi, dtype=float) - rounding
    out = np.maximum(np.maximum(clo - P, P - chi), 0.0)
    inside = np.max(np.maximum(clo - P, P - chi), axis=1)      # ≤ 0 within the core
    return np.where(np.any(out > 0.0, axis=1), np.linalg.norm(out, axis=1), inside) - rounding


def fit_box(points, margin: float = 1e-4, step: float = 1e-4) -> tuple[np.ndarray, np.ndarray]:
    """Corners ``(lo, hi)`` of an axis-aligned box containing every point: the points' bounding
    box grown by ``margin`` and rounded outwards to multiples of ``step`` (conservative by
    construction). Used offline to produce the Panda finger constants in
    :mod:`ftamp.robots.panda`."""
    P = np.asarray(points, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3 or P.shape[0] < 1:
        raise InvalidValueError("need an (N, 3) array of points, N >= 1", field="points",
                                value=P.shape)
    lo = P.min(axis=0) - margin
    hi = P.max(axis=0) + margin
    if step > 0:
        lo = np.floor(lo / step + 1e-9) * step
        hi = np.ceil(hi / step - 1e-9) * step
    return lo, hi


def fit_rounded_box(points, rounding: float, margin: float = 1e-4, step: float = 1e-4
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Corners ``(lo, hi)`` of the smallest box with edges rounded by ``rounding`` that contains
    every point by at least ``margin``: the points' bounding box (:func:`fit_box`) grown on every
    side by the least multiple of ``step`` that brings the points near its corners inside the
    rounding (at most ``rounding·(1 − 1/√3)``, where a point sits in a corner). Used offline
    for the Panda finger constants in :mod:`ftamp.robots.panda`."""
    lo, hi = fit_box(points, margin=margin, step=step)
    P = np.asarray(points, dtype=float)
    grow = 0.0
    while np.max(rounded_box_excess(P, lo - grow, hi + grow, rounding)) > -margin + 1e-12:
        grow += step
    return lo - grow, hi + grow


def segment_distances(points, a, b) -> np.ndarray:
    """Euclidean distances of points (N,3) to the segment a–b."""
    P = np.asarray(points, dtype=float)
    a = np.asarray(a, dtype=float)
    ab = np.asarray(b, dtype=float) - a
    L2 = float(ab @ ab)
    s = np.clip(((P - a) @ ab) / max(L2, 1e-18), 0.0, 1.0)
    return np.linalg.norm(P - (a + s[:, None] * ab), axis=1)


def fit_capsule(points, margin: float = 5e-4) -> tuple[np.ndarray, np.ndarray, float]:
    """Capsule ``(a, b, r)`` containing every point, with small volume (Nelder–Mead on a, b).

    ``r`` is the exact maximal point-to-segment distance plus ``margin``, so the result is
    conservative by construction whatever the optimiser reached. Used offline to produce the
    Panda constants in :mod:`ftamp.robots.panda`.
    """
    from scipy.optimize import minimize

    P = np.asarray(points, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3 or P.shape[0] < 2:
        raise InvalidValueError("need an (N, 3) array of points, N >= 2", field="points",
                                value=P.shape)
    c = P.mean(axis=0)
    _, _, Vt = np.linalg.svd(P - c)
    ax = Vt[0]
    proj = (P - c) @ ax

    def vol(x):
        r = segment_distances(P, x[:3], x[3:]).max()
        return np.pi * r * r * np.linalg.norm(x[3:] - x[:3]) + 4.0 / 3.0 * np.pi * r ** 3

    best = None
    for x0 in (np.concatenate([c + 0.7 * proj.min() * ax, c + 0.7 * proj.max() * ax]),
               np.concatenate([c, c])):
        res = minimize(vol, x0, method="Nelder-Mead",
                       options={"maxiter": 20000, "xatol": 1e-7, "fatol": 1e-12})
        if best is None or res.fun < best.fun:
            best = res
    a, b = best.x[:3], best.x[3:]
    return a, b, float(segment_distances(P, a, b).max() + margin)


def self_collision_pairs(bodies, body_joints, parents, world_poses) -> list[tuple[int, int]]:
    """Index pairs ``(i, j)``, ``i < j``, of bodies to check for self-collision (rule above).

    ``body_joints[i]`` is the pinocchio joint id of body i, ``parents`` the model's joint parent
    array, ``world_poses[i]`` the 4×4 world pose of body i at the reference configuration.
    """

    def chain(j):
        out = [j]
        while j != 0:
            j = parents[j]
            out.append(j)
        return out

    def tree_distance(j1, j2):
        c1, c2 = chain(j1), chain(j2)
        common = next(j for j in c1 if j in c2)
        return c1.index(common) + c2.index(common)

    pairs = []
    for i in range(len(bodies)):
        for j in range(i + 1, len(bodies)):
            dist = tree_distance(body_joints[i], body_joints[j])
            if dist <= 1:
                continue
            if dist == 2:
                d = signed_distance(bodies[i].shape, world_poses[i], bodies[j].shape,
                                    world_poses[j]).d
                if d < 0.0:
                    continue
            pairs.append((i, j))
    return pairs


def _origin(el) -> np.ndarray:
    """4×4 pose of a URDF ``<origin xyz rpy>`` element (identity when absent)."""
    T = np.eye(4)
    if el is None:
        return T
    xyz = [float(v) for v in el.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in el.get("rpy", "0 0 0").split()]
    T[:3, :3] = pin.rpy.rpyToMatrix(*rpy)
    T[:3, 3] = xyz
    return T


def urdf_collision_bodies(path) -> list[CollisionBody]:
    """The primitive ``<collision>`` geometries of a URDF (box, sphere, cylinder) as collision
    bodies on their links' frames, one per element (``<link>`` or ``<link>_<i>`` for a link
    with several). Meshes are skipped: a mesh needs fitted primitives, as the Panda's have
    (:func:`ftamp.robots.panda.panda_collision_bodies`)."""
    root = ET.parse(str(path)).getroot()
    out: list[CollisionBody] = []
    for link in root.findall("link"):
        name = link.get("name", "")
        elems = link.findall("collision")
        for i, col in enumerate(elems):
            geo = col.find("geometry")
            if geo is None:
                continue
            shape: Shape | None = None
            if geo.find("box") is not None:
                shape = Box(tuple(float(v) for v in geo.find("box").get("size", "").split()))
            elif geo.find("sphere") is not None:
                shape = Sphere(float(geo.find("sphere").get("radius")))
            elif geo.find("cylinder") is not None:
                c = geo.find("cylinder")
                shape = Cylinder(float(c.get("length")), float(c.get("radius")))
            if shape is None:
                continue
            body = name if len(elems) == 1 else f"{name}_{i}"
            out.append(CollisionBody(name=body, frame=name, local_pose=_origin(col.find("origin")),
                                     shape=shape, link=name))
    return out
