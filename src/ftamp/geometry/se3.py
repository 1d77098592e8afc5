"""SE(3) helpers for the 6-vector pose parameterisation used as optimisation variable.

A pose variable is ``x = [t (3), ω (3)]`` with ``R = exp3(ω)`` (ω a rotation vector, axis·angle).
The vector is Euclidean, minimal and smooth except at ``|ω| = 2kπ``; solvers call
:func:`wrap_rotvec` after each step to bring ``|ω| ≤ π`` back (same rotation).

Jacobian conventions
--------------------
* Rotation part: ``R(ω + δ) ≈ R(ω) · Exp(Jr(ω) δ)`` with ``Jr = pin.Jexp3(ω)``
  (:func:`rotvec_right_jacobian`). A derivative w.r.t. a *body-frame* rotation ``J_local``
  becomes ``J_local · Jr(ω)`` w.r.t. the stored ω; a derivative w.r.t. a *world-frame* rotation
  ``J_world`` becomes ``J_world · R · Jr(ω)``.
* "Twist" everywhere in ``ftamp.geometry`` means a world-aligned twist at the body origin,
  ``(v, w)`` linear first, the same convention as pinocchio's ``LOCAL_WORLD_ALIGNED`` frame
  Jacobians: a point ``p`` of the body moves with ``ṗ = v + w × (p - t)``.
  :func:`pose_vec_twist_jacobian` maps ``δx`` to that twist, so
  ``∂f/∂x = ∂f/∂twist · pose_vec_twist_jacobian(x)``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ftamp.errors import InvalidValueError

__all__ = [
    "as_se3",
    "compose",
    "inverse",
    "point_jacobian",
    "pose_vec_from_matrix",
    "pose_vec_from_rt",
    "pose_vec_from_se3",
    "pose_vec_to_matrix",
    "pose_vec_to_rt",
    "pose_vec_to_se3",
    "pose_vec_twist_jacobian",
    "relative_pose_error",
    "rotvec_right_jacobian",
    "skew",
    "transform_point",
    "wrap_rotvec",
]


def _vec6(x) -> np.ndarray:
    x = np.asarray(x, dtype=float).reshape(-1)
    if x.shape != (6,):
        raise InvalidValueError("pose vector must have 6 entries [t, rotvec]", field="pose",
                                value=x.shape)
    return x


def skew(v) -> np.ndarray:
    """The 3×3 cross-product matrix ``[v]×`` with ``[v]× u = v × u``."""
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def wrap_rotvec(w) -> np.ndarray:
    """Return an equivalent rotation vector with norm ≤ π (same rotation ``exp3``)."""
    w = np.asarray(w, dtype=float).reshape(3)
    th = float(np.linalg.norm(w))
    if th <= np.pi:
        return w.copy()
    axis = w / th
    th_w = np.mod(th + np.pi, 2.0 * np.pi) - np.pi  # in [-π, π)
    return axis * th_w


def rotvec_right_jacobian(w) -> np.ndarray:
    """Right Jacobian ``Jr(ω)`` of exp3: ``exp3(ω + δ) ≈ exp3(ω) · exp3(Jr(ω) δ)`` (= ``pin.Jexp3``)."""
    return np.asarray(pin.Jexp3(np.asarray(w, dtype=float).reshape(3)))


def pose_vec_to_rt(x) -> tuple[np.ndarray, np.ndarray]:
    """``(R, t)`` of a pose vector."""
    x = _vec6(x)
    return np.asarray(pin.exp3(x[3:])), x[:3].copy()


def pose_vec_to_matrix(x) -> np.ndarray:
    """4×4 homogeneous matrix of a pose vector."""
    R, t = pose_vec_to_rt(x)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T


def pose_vec_to_se3(x) -> pin.SE3:
    """``pin.SE3`` of a pose vector."""
    R, t = pose_vec_to_rt(x)
    return pin.SE3(R, t)


def pose_vec_from_rt(R, t) -> np.ndarray:
    """Pose vector of ``(R, t)``; the rotation vector has norm ≤ π."""
    R = np.asarray(R, dtype=float).reshape(3, 3)
    return np.concatenate([np.asarray(t, dtype=float).reshape(3), np.asarray(pin.log3(R))])


def pose_vec_from_matrix(T) -> np.ndarray:
    """Pose vector of a 4×4 homogeneous matrix."""
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise InvalidValueError("homogeneous matrix must be 4x4", field="pose", value=T.shape)
    return pose_vec_from_rt(T[:3, :3], T[:3, 3])


def pose_vec_from_se3(M: pin.SE3) -> np.ndarray:
    """Pose vector of a ``pin.SE3``."""
    return pose_vec_from_rt(M.rotation, M.translation)


def as_se3(pose) -> pin.SE3:
    """Accept a ``pin.SE3``, a 4×4 matrix, an ``(R, t)`` tuple or a 6-vector; return ``pin.SE3``."""
    if isinstance(pose, pin.SE3):
        return pose
    if isinstance(pose, tuple) and len(pose) == 2:
        return pin.SE3(np.asarray(pose[0], dtype=float), np.asarray(pose[1], dtype=float))
    a = np.asarray(pose, dtype=float)
    if a.shape == (4, 4):
        return pin.SE3(a[:3, :3].copy(), a[:3, 3].copy())
    if a.shape == (6,):
        return pose_vec_to_se3(a)
    raise InvalidValueError("pose must be pin.SE3, 4x4 matrix, (R, t) or 6-vector",
                            field="pose", value=a.shape)


def compose(x_a, x_b) -> np.ndarray:
    """Pose vector of ``T(x_a) · T(x_b)``."""
    Ra, ta = pose_vec_to_rt(x_a)
    Rb, tb = pose_vec_to_rt(x_b)
    return pose_vec_from_rt(Ra @ Rb, Ra @ tb + ta)


def inverse(x) -> np.ndarray:
    """Pose vector of ``T(x)^-1``."""
    R, t = pose_vec_to_rt(x)
    return pose_vec_from_rt(R.T, -R.T @ t)


def transform_point(x, p_local) -> np.ndarray:
    """World point ``R(ω) p_local + t``."""
    R, t = pose_vec_to_rt(x)
    return R @ np.asarray(p_local, dtype=float).reshape(3) + t


def pose_vec_twist_jacobian(x) -> np.ndarray:
    """6×6 map from ``δx`` to the world-aligned twist ``(v, w)`` at the body origin.

    ``v = δt`` and ``w = R(ω) Jr(ω) δω``.
    """
    x = _vec6(x)
    R = np.asarray(pin.exp3(x[3:]))
    J = np.eye(6)
    J[3:, 3:] = R @ rotvec_right_jacobian(x[3:])
    return J


def point_jacobian(x, p_local) -> np.ndarray:
    """3×6 Jacobian of ``p = R(ω) p_local + t`` w.r.t. the pose vector ``x``.

    ``∂p/∂t = I`` and ``∂p/∂ω = -R [p_local]× Jr(ω)``.
    """
    x = _vec6(x)
    R = np.asarray(pin.exp3(x[3:]))
    J = np.empty((3, 6))
    J[:, :3] = np.eye(3)
    J[:, 3:] = -R @ skew(np.asarray(p_local, dtype=float).reshape(3)) @ rotvec_right_jacobian(x[3:])
    return J


def _body_jacobian(x) -> np.ndarray:
    """6×6 map from δx to the body-frame twist ξ with ``T(x+δx) ≈ T(x) Exp6(ξ)``."""
    R = np.asarray(pin.exp3(x[3:]))
    J = np.zeros((6, 6))
    J[:3, :3] = R.T
    J[3:, 3:] = rotvec_right_jacobian(x[3:])
    return J


def relative_pose_error(x_a, x_b, rel_target=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Error ``e = log6(T_rel^-1 · T_a^-1 · T_b)`` (linear first) and its Jacobians.

    ``e = 0`` exactly when the pose of B relative to A equals ``rel_target`` (identity when None,
    any pose accepted by :func:`as_se3` otherwise). Returns ``(e (6,), de/dx_a (6×6), de/dx_b (6×6))``
    w.r.t. the pose vectors.
    """
    x_a = _vec6(x_a)
    x_b = _vec6(x_b)
    Ta = pose_vec_to_se3(x_a)
    Tb = pose_vec_to_se3(x_b)
    rel = Ta.inverse() * Tb
    E = rel if rel_target is None else as_se3(rel_target).inverse() * rel
    e = np.asarray(pin.log6(E).vector)
    Jl = np.asarray(pin.Jlog6(E))
    # T_b <- T_b Exp(ξ_b): E <- E Exp(ξ_b).  T_a <- T_a Exp(ξ_a): E <- E Exp(-Ad(rel^-1) ξ_a).
    J_b = Jl @ _body_jacobian(x_b)
    J_a = -Jl @ np.asarray(rel.inverse().action) @ _body_jacobian(x_a)
    return e, J_a, J_b
