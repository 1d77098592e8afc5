"""Signed distances between shapes, with gradients w.r.t. rigid-body twists.

Conventions (verified by finite differences in ``tests/geometry/test_distance.py``):

* ``d > 0`` separated, ``d < 0`` penetrating (``-d`` is the penetration depth).
* ``normal`` is the unit vector from A to B: ``p_b - p_a = d · normal`` (also when penetrating,
  where ``p_a`` is the deepest point of A's surface inside B and vice versa). Moving B along
  ``normal`` increases ``d``.
* Gradients are w.r.t. the world-aligned twist ``(v, w)`` of each body at its origin ``c``
  (pinocchio's ``LOCAL_WORLD_ALIGNED`` convention): ``∂d/∂(v_b, w_b) = (n, (p_b - c_b) × n)``,
  ``∂d/∂(v_a, w_a) = (-n, -(p_a - c_a) × n)``. Chain with a frame Jacobian (6×nq) or with
  :func:`ftamp.geometry.se3.pose_vec_twist_jacobian` for a pose variable.

Two back ends: :func:`signed_distance` (any two shapes, through coal's GJK/EPA, one pair per call)
and the vectorised numpy fast paths :func:`sphere_box_distances`,
:func:`sphere_sphere_distances` and :func:`capsule_box_distances` for many pairs at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import math

import coal
import numpy as np
import pinocchio as pin

from ftamp.geometry.se3 import as_se3
from ftamp.geometry.shapes import Shape

__all__ = [
    "BatchDistances",
    "Distance",
    "capsule_box_distances",
    "point_box_distance",
    "signed_distance",
    "sphere_bound",
    "sphere_box_distances",
    "sphere_sphere_distances",
]

_REQUEST = coal.DistanceRequest()
_REQUEST.enable_signed_distance = True


def _transform(pose) -> coal.Transform3s:
    if isinstance(pose, np.ndarray) and pose.shape == (4, 4):
        return coal.Transform3s(pose[:3, :3], pose[:3, 3])
    if isinstance(pose, pin.SE3):
        return coal.Transform3s(pose.rotation, pose.translation)
    M = as_se3(pose)
    return coal.Transform3s(M.rotation, M.translation)


@dataclass(frozen=True)
class Distance:
    """Signed distance ``d`` between A and B with world witness points and the A→B unit normal."""

    d: float
    p_a: np.ndarray
    p_b: np.ndarray
    normal: np.ndarray

    def twist_gradients(self, center_a, center_b) -> tuple[np.ndarray, np.ndarray]:
        """``(∂d/∂twist_a, ∂d/∂twist_b)``, each ``(v, w)`` world-aligned at the body origin.

        ``center_a``/``center_b`` are the origins (world) the twists refer to, e.g. the frame
        positions whose ``LOCAL_WORLD_ALIGNED`` Jacobians are chained with these gradients.
        """
        n = self.normal
        ga = np.concatenate([-n, -np.cross(self.p_a - np.asarray(center_a, dtype=float), n)])
        gb = np.concatenate([n, np.cross(self.p_b - np.asarray(center_b, dtype=float), n)])
        return ga, gb

    def __repr__(self) -> str:
        return (f"Distance(d={self.d:.6g}, p_a={np.round(self.p_a, 6).tolist()}, "
                f"p_b={np.round(self.p_b, 6).tolist()}, normal={np.round(self.normal, 6).tolist()})")


def signed_distance(shape_a: Shape, pose_a, shape_b: Shape, pose_b) -> Distance:
    """Signed distance between two shapes at world poses (4×4, ``pin.SE3``, ``(R, t)`` or 6-vector).

    Uses ``coal.distance`` with ``enable_signed_distance=True`` (GJK when separated, EPA when
    penetrating). Witness-point accuracy is that of coal's GJK/EPA tolerance (~1e-6 m).
    """
    res = coal.DistanceResult()
    d = coal.distance(shape_a.to_coal(), _transform(pose_a), shape_b.to_coal(), _transform(pose_b),
                      _REQUEST, res)
    p_a = res.getNearestPoint1()
    p_b = res.getNearestPoint2()
    n = res.normal
    nn2 = n.dot(n)
    if abs(nn2 - 1.0) < 1e-9:  # coal's normal is already unit in all regular cases
        pass
    elif nn2 > 1e-24:
        n = n / math.sqrt(nn2)
    else:  # degenerate (coincident witness points with no normal): pick a direction
        diff = p_b - p_a
        nd = math.sqrt(float(diff @ diff))
        n = diff / nd if nd > 1e-12 else np.array([0.0, 0.0, 1.0])
    return Distance(float(d), p_a, p_b, n)


@dataclass(frozen=True)
class BatchDistances:
    """Signed distances of N pairs (A_i, B_i) with witness points, normals (A→B) and gradients.

    ``grad_a``/``grad_b`` are ``(N, 6)`` gradients w.r.t. the world-aligned twists of A and B at
    their origins (the same convention as :meth:`Distance.twist_gradients`). For a sphere the
    origin is its centre, so the angular part of its gradient is zero and ``grad[:, :3]`` is
    ``∂d/∂centre``.
    """

    d: np.ndarray
    p_a: np.ndarray
    p_b: np.ndarray
    normal: np.ndarray
    grad_a: np.ndarray
    grad_b: np.ndarray

    def __len__(self) -> int:
        return int(self.d.shape[0])

    def __repr__(self) -> str:
        dmin = float(self.d.min()) if len(self) else float("nan")
        return f"BatchDistances(n={len(self)}, min_d={dmin:.6g})"


def _point_box_sdf(p_local: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Signed distance of local points to boxes; returns (d, unit normal local, surface point local)."""
    q = np.clip(p_local, -half, half)
    diff = p_local - q
    dist_out = np.linalg.norm(diff, axis=-1)
    outside = dist_out > 0.0
    n = np.zeros_like(p_local)
    safe = np.where(outside, dist_out, 1.0)[..., None]
    n_out = diff / safe
    # inside: closest face
    depth = half - np.abs(p_local)
    k = np.argmin(depth, axis=-1)
    idx = np.arange(p_local.shape[0])
    sgn = np.where(p_local[idx, k] >= 0.0, 1.0, -1.0)
    n_in = np.zeros_like(p_local)
    n_in[idx, k] = sgn
    q_in = p_local.copy()
    q_in[idx, k] = sgn * half[idx, k]
    d = np.where(outside, dist_out, -depth[idx, k])
    n = np.where(outside[:, None], n_out, n_in)
    surf = np.where(outside[:, None], q, q_in)
    return d, n, surf


def _outside_norm(q: np.ndarray) -> np.ndarray:
    """‖max(q, 0)‖ over the last axis, q = |p| − h: the distance outside a box."""
    m = np.maximum(q, 0.0)
    return np.sqrt(np.einsum("...i,...i->...", m, m))


def point_box_distance(p_local: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Distance from points (…×3, in the box frame) to a box of half extents ``half``
    (broadcasts), 0 inside: minus a body's bounding radius, a lower bound of its distance."""
    return _outside_norm(np.abs(p_local) - half)


def sphere_bound(c: np.ndarray, r, R: np.ndarray, t: np.ndarray, half: np.ndarray, is_box,
                 rad) -> np.ndarray:
    """Lower bounds of the distance between spheres (centres ``c`` …×3, radii ``r``) and shapes at
    world rotations ``R`` (…×3×3) and origins ``t``: a box (``is_box``, half extents ``half``) by
    the centre's distance to it, any other shape by its bounding sphere (radius ``rad``). All
    arguments broadcast; valid where positive (it proves pairs apart)."""
    d = c - t
    boxed = point_box_distance(np.einsum("...ji,...j->...i", R, d), half)
    spheres = np.sqrt(np.einsum("...i,...i->...", d, d)) - rad
    return np.where(is_box, boxed, spheres) - r


def _point_box_sdf_value(p_local: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Signed distance only (cheap): |max(|p|-h, 0)| + min(max_k(|p_k|-h_k), 0)."""
    q = np.abs(p_local) - half
    return _outside_norm(q) + np.minimum(q.max(axis=-1), 0.0)


def _bcast(a, shape) -> np.ndarray:
    return np.broadcast_to(np.asarray(a, dtype=float), shape)


def sphere_box_distances(box_R, box_t, box_half, centers, radii) -> BatchDistances:
    """Signed distances of N (box A, sphere B) pairs, vectorised.

    ``box_R (N,3,3)``, ``box_t (N,3)``, ``box_half (N,3)`` half extents, ``centers (N,3)``,
    ``radii (N,)``; every argument broadcasts (e.g. one box against many spheres). Exact for
    boxes (not rounded). Inside the box the nearest face gives the normal (the signed distance is
    the exact negative penetration depth of the sphere).
    """
    centers = np.atleast_2d(np.asarray(centers, dtype=float))
    N = max(centers.shape[0], np.atleast_2d(np.asarray(box_t, dtype=float)).shape[0])
    c = _bcast(centers, (N, 3))
    R = _bcast(box_R, (N, 3, 3))
    t = _bcast(box_t, (N, 3))
    h = _bcast(box_half, (N, 3))
    r = _bcast(radii, (N,))
    rel = c - t
    p_local = np.einsum("nji,nj->ni", R, rel)
    d_box, n_local, surf_local = _point_box_sdf(p_local, h)
    n = np.einsum("nij,nj->ni", R, n_local)
    p_a = np.einsum("nij,nj->ni", R, surf_local) + t
    p_b = c - r[:, None] * n
    grad_b = np.concatenate([n, np.zeros_like(n)], axis=1)
    grad_a = np.concatenate([-n, -np.cross(rel, n)], axis=1)
    return BatchDistances(d_box - r, p_a, p_b, n, grad_a, grad_b)


def sphere_sphere_distances(centers_a, radii_a, centers_b, radii_b) -> BatchDistances:
    """Signed distances of N (sphere A, sphere B) pairs, vectorised (exact)."""
    ca = np.atleast_2d(np.asarray(centers_a, dtype=float))
    cb = np.atleast_2d(np.asarray(centers_b, dtype=float))
    N = max(ca.shape[0], cb.shape[0])
    ca = _bcast(ca, (N, 3))
    cb = _bcast(cb, (N, 3))
    ra = _bcast(radii_a, (N,))
    rb = _bcast(radii_b, (N,))
    diff = cb - ca
    dist = np.linalg.norm(diff, axis=1)
    n = np.where((dist > 1e-12)[:, None], diff / np.where(dist > 1e-12, dist, 1.0)[:, None],
                 np.array([0.0, 0.0, 1.0]))
    z = np.zeros_like(n)
    return BatchDistances(dist - ra - rb, ca + ra[:, None] * n, cb - rb[:, None] * n, n,
                          np.concatenate([-n, z], axis=1), np.concatenate([n, z], axis=1))


_GOLDEN = 0.5 * (np.sqrt(5.0) - 1.0)


def capsule_box_distances(box_R, box_t, box_half, cap_R, cap_t, cap_length, cap_radius,
                          iterations: int = 20) -> BatchDistances:
    """Distances of N (box A, capsule B) pairs, vectorised (capsule axis = local z of ``cap_R``).

    ``d = min_s sdf_box(c + s·a) - r`` over the capsule segment ``s ∈ [-L/2, L/2]``. The box's
    signed distance function is convex, so a golden-section search (``iterations`` steps, default 20,
    interval shrinks by 0.618 each) finds the minimiser. When separated or touching this is
    the exact capsule–box distance; when penetrating it is the depth of the deepest segment point
    plus the radius, which is ≤ the true penetration depth (still negative iff they overlap
    beyond the tolerance), so the sign is always right. Gradients follow from the envelope
    theorem at the minimiser.
    """
    cap_t = np.atleast_2d(np.asarray(cap_t, dtype=float))
    box_t = np.atleast_2d(np.asarray(box_t, dtype=float))
    N = max(cap_t.shape[0], box_t.shape[0])
    R = _bcast(box_R, (N, 3, 3))
    t = _bcast(box_t, (N, 3))
    h = _bcast(box_half, (N, 3))
    Rc = _bcast(cap_R, (N, 3, 3))
    c = _bcast(cap_t, (N, 3))
    L = _bcast(cap_length, (N,))
    r = _bcast(cap_radius, (N,))
    # everything in box coordinates
    c_loc = np.einsum("nji,nj->ni", R, c - t)
    a_loc = np.einsum("nji,nj->ni", R, Rc[:, :, 2])
    lo = -0.5 * L
    hi = 0.5 * L

    def f(s):
        return _point_box_sdf_value(c_loc + s[:, None] * a_loc, h)

    x1 = hi - _GOLDEN * (hi - lo)
    x2 = lo + _GOLDEN * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(iterations):
        left = f1 < f2  # the minimiser lies in [lo, x2]
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        nx1 = np.where(left, hi - _GOLDEN * (hi - lo), x2)
        nx2 = np.where(left, x1, lo + _GOLDEN * (hi - lo))
        fn = f(np.where(left, nx1, nx2))  # one new evaluation per pair and step
        f1, f2 = np.where(left, fn, f2), np.where(left, f1, fn)
        x1, x2 = nx1, nx2
    s = 0.5 * (lo + hi)
    # compare with the end points (the minimiser may sit at an end where the function is flat)
    cand = np.stack([s, -0.5 * L, 0.5 * L], axis=1)
    vals = np.stack([f(cand[:, i]) for i in range(3)], axis=1)
    s = cand[np.arange(N), np.argmin(vals, axis=1)]
    p_loc = c_loc + s[:, None] * a_loc
    d_box, n_loc, surf_loc = _point_box_sdf(p_loc, h)
    n = np.einsum("nij,nj->ni", R, n_loc)
    p_a = np.einsum("nij,nj->ni", R, surf_loc) + t
    p_seg = c + s[:, None] * Rc[:, :, 2]
    p_b = p_seg - r[:, None] * n
    grad_a = np.concatenate([-n, -np.cross(p_seg - t, n)], axis=1)
    grad_b = np.concatenate([n, np.cross(p_seg - c, n)], axis=1)
    return BatchDistances(d_box - r, p_a, p_b, n, grad_a, grad_b)
