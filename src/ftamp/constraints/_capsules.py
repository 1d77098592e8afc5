"""Narrow-phase distances shared by the per-factor collision evaluation
(:mod:`ftamp.constraints.collision`) and the compiled one (:mod:`ftamp.constraints.collision_batch`):
vectorised exact signed distances between capsules (segment–segment closest points), the box
bounds of the broad phase, and coal's signed distance of one pair of geometries."""

from __future__ import annotations

import math

import coal
import numpy as np

from ftamp.geometry.distance import point_box_distance

_REQUEST = coal.DistanceRequest()
_REQUEST.enable_signed_distance = True


def signed_distance_rt(geo_a, Ra, pa, geo_b, Rb, pb):
    """coal signed distance of two geometries at poses; (d, witness a, witness b, n a→b)."""
    res = coal.DistanceResult()
    d = coal.distance(geo_a, coal.Transform3s(Ra, pa), geo_b, coal.Transform3s(Rb, pb),
                      _REQUEST, res)
    wa = res.getNearestPoint1()
    wb = res.getNearestPoint2()
    n = res.normal
    nn = float(n @ n)
    if abs(nn - 1.0) > 1e-9:
        if nn > 1e-24:
            n = n / math.sqrt(nn)
        else:
            diff = wb - wa
            nd = math.sqrt(float(diff @ diff))
            n = diff / nd if nd > 1e-12 else np.array([0.0, 0.0, 1.0])
    return float(d), wa, wb, n


def signed_distances_rt(geo_a, geo_b, ia, ib, R, P):
    """:func:`signed_distance_rt` of N pairs (geometries ``geo_a[n]``, ``geo_b[n]`` at the poses
    ``R[ia[n]], P[ia[n]]`` and ``R[ib[n]], P[ib[n]]``): the same numbers, with each pose's coal
    transform built once however many pairs share it. Returns d (N,), witnesses (N×3 each)
    and unit normals a→b (N×3)."""
    N = len(ia)
    d = np.empty(N)
    wa, wb, n = np.empty((N, 3)), np.empty((N, 3)), np.empty((N, 3))
    tfs: dict[int, coal.Transform3s] = {}
    res = coal.DistanceResult()
    for r, (ga, gb, i, j) in enumerate(zip(geo_a, geo_b, ia, ib)):
        Ta = tfs.get(i)
        if Ta is None:
            Ta = tfs[i] = coal.Transform3s(R[i], P[i])
        Tb = tfs.get(j)
        if Tb is None:
            Tb = tfs[j] = coal.Transform3s(R[j], P[j])
        res.clear()
        d[r] = coal.distance(ga, Ta, gb, Tb, _REQUEST, res)
        wa[r] = res.getNearestPoint1()
        wb[r] = res.getNearestPoint2()
        n[r] = res.normal
    nn = np.einsum("ij,ij->i", n, n)
    for r in np.flatnonzero(np.abs(nn - 1.0) > 1e-9).tolist():   # as signed_distance_rt
        if nn[r] > 1e-24:
            n[r] = n[r] / math.sqrt(float(nn[r]))
        else:
            diff = wb[r] - wa[r]
            nd = math.sqrt(float(diff @ diff))
            n[r] = diff / nd if nd > 1e-12 else np.array([0.0, 0.0, 1.0])
    return d, wa, wb, n


def segment_closest_points(p1, q1, p2, q2):
    """Closest points of N segment pairs [p1,q1], [p2,q2] (arrays N×3); Ericson, RTCD 5.1.9."""
    d1 = q1 - p1
    d2 = q2 - p2
    r = p1 - p2
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    eps = 1e-12
    denom = a * e - b * b
    s = np.where(denom > eps, np.clip((b * f - c * e) / np.where(denom > eps, denom, 1.0), 0.0, 1.0), 0.0)
    s = np.where(a <= eps, 0.0, s)
    t = np.where(e > eps, (b * s + f) / np.where(e > eps, e, 1.0), 0.0)
    # clamp t and recompute s where needed
    t_lo = t < 0.0
    t_hi = t > 1.0
    s = np.where(t_lo, np.clip(-c / np.where(a > eps, a, 1.0), 0.0, 1.0), s)
    s = np.where(t_hi, np.clip((b - c) / np.where(a > eps, a, 1.0), 0.0, 1.0), s)
    s = np.where(a <= eps, 0.0, s)
    t = np.clip(t, 0.0, 1.0)
    t = np.where(e <= eps, 0.0, t)
    # where the first segment is degenerate, t from the point-segment projection
    t = np.where(a <= eps, np.clip(np.where(e > eps, f / np.where(e > eps, e, 1.0), 0.0), 0.0, 1.0), t)
    c1 = p1 + d1 * s[:, None]
    c2 = p2 + d2 * t[:, None]
    return c1, c2


def capsule_pairs(PA, RA, LA, rA, PB, RB, LB, rB):
    """Signed distances of N capsule pairs (centres P, rotations R (N×3×3), lengths L, radii r;
    axis = local z). Returns d, witness points on each surface, and the unit normal A→B."""
    za = RA[:, :, 2] * (0.5 * LA)[:, None]
    zb = RB[:, :, 2] * (0.5 * LB)[:, None]
    c1, c2 = segment_closest_points(PA - za, PA + za, PB - zb, PB + zb)
    diff = c2 - c1
    dist = np.sqrt(np.einsum("ij,ij->i", diff, diff))
    n = np.where(dist[:, None] > 1e-12, diff / np.maximum(dist, 1e-12)[:, None], np.array([0.0, 0.0, 1.0]))
    d = dist - rA - rB
    return d, c1 + n * rA[:, None], c2 - n * rB[:, None], n


def box_bounds(PA, RA, hA, boxA, rA, PB, RB, hB, boxB, rB):
    """Lower bounds of the distance of N body pairs where at least one body is a box: the
    distance from the other body's frame origin to the box, minus that body's bounding radius
    (every point of a body lies within its bounding sphere). ``h``: half extents (N×3, box
    frame = body frame), ``box``: whether that side is a box (where both are, the larger bound;
    −inf where neither is). Valid where positive, i.e. where it can prove a pair apart."""
    bound = np.full(len(PA), -np.inf)
    for P0, R0, h0, box0, P1, r1 in ((PA, RA, hA, boxA, PB, rB), (PB, RB, hB, boxB, PA, rA)):
        if not np.any(box0):
            continue
        q = np.einsum("nji,nj->ni", R0, P1 - P0)     # the other origin in the box frame
        bound = np.maximum(bound, np.where(box0, point_box_distance(q, h0) - r1, -np.inf))
    return bound
