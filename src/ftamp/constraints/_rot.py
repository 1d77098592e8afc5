"""Small rotation helpers shared by the factor implementations (rotation-vector chart)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rot_and_jr(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """R = exp3(w) and the right Jacobian Jr(w) (R(w+δ) ≈ R Exp(Jr δ))."""
    return pin.exp3(w), pin.Jexp3(w)


def local_in_parent(x: np.ndarray, jac: bool):
    """For a relative pose x = [t, w] of a child in a parent frame, the parent origin expressed
    in the child frame, p = -Rᵀt, with dp/dx (3×6)."""
    t, w = x[:3], x[3:6]
    R = pin.exp3(w)
    p = -R.T @ t
    if not jac:
        return R, p, None
    Jr = pin.Jexp3(w)
    J = np.zeros((3, 6))
    J[:, :3] = -R.T
    J[:, 3:] = -skew(R.T @ t) @ Jr
    return R, p, J


def rotated_axis_inverse(R: np.ndarray, Jr: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """u = Rᵀ v and du/dw = [Rᵀv]× Jr."""
    u = R.T @ v
    return u, skew(u) @ Jr


def rotated_axis(R: np.ndarray, Jr: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """u = R v and du/dw = -R [v]× Jr."""
    return R @ v, -R @ skew(v) @ Jr
