import numpy as np
import pinocchio as pin
import pytest

from ftamp.errors import InvalidValueError
from ftamp.geometry import se3


def _rand_pose(rng, big=False):
    w = rng.normal(size=3)
    w *= (rng.uniform(0.1, 3.0) if not big else rng.uniform(3.5, 9.0)) / np.linalg.norm(w)
    return np.concatenate([rng.normal(size=3), w])


def _fd(f, x, eps=1e-6):
    f0 = np.asarray(f(x))
    J = np.zeros((f0.size, x.size))
    for i in range(x.size):
        d = np.zeros_like(x)
        d[i] = eps
        J[:, i] = (np.asarray(f(x + d)).ravel() - np.asarray(f(x - d)).ravel()) / (2 * eps)
    return J


def test_roundtrips():
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = _rand_pose(rng)
        T = se3.pose_vec_to_matrix(x)
        np.testing.assert_allclose(se3.pose_vec_from_matrix(T), x, atol=1e-10)
        np.testing.assert_allclose(se3.pose_vec_from_se3(se3.pose_vec_to_se3(x)), x, atol=1e-10)
        R, t = se3.pose_vec_to_rt(x)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(se3.as_se3(T).homogeneous, T, atol=1e-12)
        np.testing.assert_allclose(se3.as_se3(x).homogeneous, T, atol=1e-12)
        np.testing.assert_allclose(se3.as_se3((R, t)).homogeneous, T, atol=1e-12)


def test_compose_inverse():
    rng = np.random.default_rng(1)
    for _ in range(10):
        a, b = _rand_pose(rng), _rand_pose(rng)
        Tab = se3.pose_vec_to_matrix(a) @ se3.pose_vec_to_matrix(b)
        np.testing.assert_allclose(se3.pose_vec_to_matrix(se3.compose(a, b)), Tab, atol=1e-10)
        np.testing.assert_allclose(se3.pose_vec_to_matrix(se3.compose(a, se3.inverse(a))),
                                   np.eye(4), atol=1e-10)


def test_wrap_rotvec_same_rotation():
    rng = np.random.default_rng(2)
    for _ in range(30):
        w = _rand_pose(rng, big=True)[3:]
        ww = se3.wrap_rotvec(w)
        assert np.linalg.norm(ww) <= np.pi + 1e-12
        np.testing.assert_allclose(pin.exp3(ww), pin.exp3(w), atol=1e-10)
    w = np.array([0.1, 0.2, 0.3])
    np.testing.assert_array_equal(se3.wrap_rotvec(w), w)


def test_right_jacobian_definition():
    rng = np.random.default_rng(3)
    for _ in range(10):
        w = _rand_pose(rng)[3:]
        d = 1e-6 * rng.normal(size=3)
        lhs = pin.exp3(w + d)
        rhs = pin.exp3(w) @ pin.exp3(se3.rotvec_right_jacobian(w) @ d)
        np.testing.assert_allclose(lhs, rhs, atol=1e-11)


def test_point_jacobian_fd():
    rng = np.random.default_rng(4)
    for _ in range(10):
        x = _rand_pose(rng)
        p = rng.normal(size=3)
        J = se3.point_jacobian(x, p)
        np.testing.assert_allclose(J, _fd(lambda y: se3.transform_point(y, p), x), atol=1e-7)


def test_twist_jacobian_fd():
    """A point of the body moves with v + w x (p - t), (v, w) = pose_vec_twist_jacobian(x) dx."""
    rng = np.random.default_rng(5)
    for _ in range(10):
        x = _rand_pose(rng)
        p = rng.normal(size=3)
        Jt = se3.pose_vec_twist_jacobian(x)
        pw = se3.transform_point(x, p)
        r = pw - x[:3]
        Jp = Jt[:3] - se3.skew(r) @ Jt[3:]
        np.testing.assert_allclose(Jp, _fd(lambda y: se3.transform_point(y, p), x), atol=1e-7)


@pytest.mark.parametrize("with_target", [False, True])
def test_relative_pose_error_fd(with_target):
    rng = np.random.default_rng(6)
    for _ in range(10):
        a, b = _rand_pose(rng), _rand_pose(rng)
        target = se3.pose_vec_to_matrix(_rand_pose(rng)) if with_target else None
        if with_target:
            # keep the error small enough to stay away from the log6 cut locus
            b = se3.compose(a, se3.compose(se3.pose_vec_from_matrix(target), 0.3 * _rand_pose(rng)))
        e, Ja, Jb = se3.relative_pose_error(a, b, target)
        np.testing.assert_allclose(Ja, _fd(lambda y: se3.relative_pose_error(y, b, target)[0], a),
                                   atol=1e-6)
        np.testing.assert_allclose(Jb, _fd(lambda y: se3.relative_pose_error(a, y, target)[0], b),
                                   atol=1e-6)
    a = _rand_pose(rng)
    e, _, _ = se3.relative_pose_error(a, a)
    np.testing.assert_allclose(e, 0, atol=1e-12)


def test_bad_shape_raises():
    with pytest.raises(InvalidValueError, match=r"value \(5,\): pose vector must have 6 entries"):
        se3.pose_vec_to_matrix(np.zeros(5))
    with pytest.raises(InvalidValueError, match=r"value \(3, 3\): pose must be pin\.SE3, 4x4 matrix"):
        se3.as_se3(np.zeros((3, 3)))
