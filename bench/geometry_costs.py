"""Per-call costs of the geometry and robot layers.

Run: .venv/bin/python bench/geometry_costs.py
Prints microseconds per call (median of several repeats) for coal pair queries (raw coal and the
ftamp wrapper), the numpy batched fast paths per pair, and Panda kinematics / collision-body
evaluation.
"""

from __future__ import annotations

import sys
import time

import coal
import numpy as np
import pinocchio as pin

from ftamp.geometry import (
    Box, Capsule, Sphere, capsule_box_distances, pose_vec_to_matrix, signed_distance,
    sphere_box_distances, sphere_sphere_distances,
)


def _time(fn, n, repeats=5):
    best = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best.append((time.perf_counter() - t0) / n)
    return float(np.median(best)) * 1e6


def _coal_raw(ga, gb, Ta, Tb):
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    res = coal.DistanceResult()
    ta = coal.Transform3s(Ta[:3, :3], Ta[:3, 3])
    tb = coal.Transform3s(Tb[:3, :3], Tb[:3, 3])
    return lambda: coal.distance(ga, ta, gb, tb, req, res)


def main() -> int:
    rng = np.random.default_rng(0)
    TA = pose_vec_to_matrix(np.array([0.0, 0.0, 0.0, 0.1, 0.2, 0.3]))
    TB = pose_vec_to_matrix(np.array([0.5, 0.1, 0.05, -0.3, 0.2, 0.1]))
    box, box2, cap, sph = Box((0.3, 0.2, 0.1)), Box((0.2, 0.2, 0.2)), Capsule(0.3, 0.05), Sphere(0.05)
    rows = []
    for name, (a, b) in {"box-box": (box, box2), "capsule-box": (cap, box),
                         "sphere-box": (sph, box)}.items():
        rows.append((f"coal raw distance {name} (separated)", _time(_coal_raw(a.to_coal(), b.to_coal(), TA, TB), 20000)))
        rows.append((f"ftamp signed_distance {name} (separated)", _time(lambda: signed_distance(a, TA, b, TB), 5000)))
        TBp = TB.copy()
        TBp[:3, 3] = [0.1, 0.02, 0.03]
        rows.append((f"coal raw distance {name} (penetrating)", _time(_coal_raw(a.to_coal(), b.to_coal(), TA, TBp), 20000)))
    for N in (100, 1000, 10000):
        R = np.stack([pin.exp3(w) for w in rng.normal(size=(N, 3))])
        t = rng.normal(size=(N, 3))
        h = rng.uniform(0.05, 0.3, size=(N, 3))
        c = t + rng.normal(scale=0.3, size=(N, 3))
        r = rng.uniform(0.02, 0.1, size=N)
        reps = max(3, 20000 // N)
        rows.append((f"numpy sphere_box_distances per pair (N={N})", _time(lambda: sphere_box_distances(R, t, h, c, r), reps) / N))
        rows.append((f"numpy sphere_sphere_distances per pair (N={N})", _time(lambda: sphere_sphere_distances(t, r, c, r), reps) / N))
        L = rng.uniform(0.1, 0.3, N)
        rows.append((f"numpy capsule_box_distances per pair (N={N})", _time(lambda: capsule_box_distances(R, t, h, R, c, L, r), max(2, reps // 10)) / N))
    try:
        from ftamp.robots import panda
        robot = panda("bench")
        q = robot.neutral()
        rows.append(("panda fk(q) (kinematics cache)", _time(lambda: robot.fk(q), 5000)))
        rows.append(("panda fk(q) + frame_jacobian(tcp)", _time(lambda: robot.fk(q).frame_jacobian("panda_hand_tcp"), 5000)))
        rows.append((f"panda fk + all {len(robot.collision_bodies)} collision body poses+Jacobians",
                     _time(lambda: robot.fk(q).collision_jacobians(), 2000)))
        objs = [(Box((0.1, 0.1, 0.1)), pose_vec_to_matrix(np.array([0.5, 0.0, 0.3, 0, 0, 0])))]
        rows.append(("panda mesh_distances vs 1 box (all link meshes, coal)", _time(lambda: robot.mesh_distances(q, objs), 200)))
    except ImportError as exc:  # robots layer not importable
        rows.append((f"robots skipped: {exc}", float("nan")))
    width = max(len(k) for k, _ in rows)
    print(f"{'query':<{width}}  us/call")
    for k, v in rows:
        print(f"{k:<{width}}  {v:8.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
