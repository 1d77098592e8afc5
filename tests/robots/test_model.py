import numpy as np
import pinocchio as pin
import pytest

from ftamp.errors import InvalidValueError, RobotModelError
from ftamp.geometry import pose_vec_to_matrix
from ftamp.robots import RobotModel, mobile_panda, panda, panda_package_dir, panda_urdf_path


@pytest.fixture(scope="module")
def arm():
    return panda("arm")


@pytest.fixture(scope="module")
def mobile():
    return mobile_panda("mob", base_pose=pose_vec_to_matrix(np.array([1.0, -0.5, 0.0, 0, 0, 0.7])))


def _dh_tcp(q):
    """Franka's published modified-DH table (independent of the URDF) + hand + TCP offset."""
    table = [(0, 0.333, 0), (0, 0, -np.pi / 2), (0, 0.316, np.pi / 2), (0.0825, 0, np.pi / 2),
             (-0.0825, 0.384, -np.pi / 2), (0, 0, np.pi / 2), (0.088, 0, np.pi / 2)]

    def rx(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])

    def rz(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    def tr(x, y, z):
        T = np.eye(4)
        T[:3, 3] = [x, y, z]
        return T

    T = np.eye(4)
    for (a, d, alpha), th in zip(table, q):
        T = T @ rx(alpha) @ tr(a, 0, 0) @ rz(th) @ tr(0, 0, d)
    T = T @ tr(0, 0, 0.107)  # flange (link8)
    T = T @ rz(-np.pi / 4) @ tr(0, 0, 0.1034)  # hand, then TCP
    return T


def test_panda_structure(arm):
    assert arm.nq == 7
    assert arm.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert arm.gripper_frame == "panda_hand_tcp"
    np.testing.assert_allclose(arm.lower[:2], [-2.8973, -1.7628])
    np.testing.assert_allclose(arm.upper[3], -0.0698)
    assert np.all(arm.home >= arm.lower) and np.all(arm.home <= arm.upper)
    assert "panda_hand_tcp" in arm.frame_names


def test_fk_tcp_matches_dh(arm):
    T0 = arm.fk(np.zeros(7)).frame_matrix("panda_hand_tcp")
    np.testing.assert_allclose(T0[:3, 3], [0.088, 0.0, 0.8226], atol=1e-12)
    np.testing.assert_allclose(T0, _dh_tcp(np.zeros(7)), atol=1e-12)
    rng = np.random.default_rng(0)
    for _ in range(10):
        q = arm.random_configuration(rng)
        np.testing.assert_allclose(arm.frame_pose(q, "panda_hand_tcp").homogeneous, _dh_tcp(q),
                                   atol=1e-12)


def test_base_pose_is_baked_in():
    B = pose_vec_to_matrix(np.array([0.3, -1.0, 0.5, 0.2, -0.4, 1.0]))
    r = panda("b", B)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = r.random_configuration(rng)
        np.testing.assert_allclose(r.fk(q).frame_matrix("panda_hand_tcp"), B @ _dh_tcp(q), atol=1e-12)
        np.testing.assert_allclose(r.fk(q).frame_matrix("panda_link0"), B, atol=1e-12)


def _fd_frame_jacobian(robot, q, frame, eps=1e-6):
    J = np.zeros((6, robot.nq))
    for i in range(robot.nq):
        e = np.zeros(robot.nq)
        e[i] = eps
        Mp, Mm = robot.frame_pose(q + e, frame), robot.frame_pose(q - e, frame)
        J[:3, i] = (Mp.translation - Mm.translation) / (2 * eps)
        J[3:, i] = pin.log3(Mp.rotation @ Mm.rotation.T) / (2 * eps)
    return J


@pytest.mark.parametrize("frame", ["panda_hand_tcp", "panda_link4", "panda_leftfinger"])
def test_frame_jacobian_fd(arm, frame):
    rng = np.random.default_rng(2)
    for _ in range(3):
        q = arm.random_configuration(rng)
        np.testing.assert_allclose(arm.frame_jacobian(q, frame), _fd_frame_jacobian(arm, q, frame),
                                   atol=1e-7)


def test_mobile_panda(mobile):
    assert mobile.nq == 10
    assert mobile.joint_names[:3] == ("base_x", "base_y", "base_theta")
    np.testing.assert_allclose(mobile.lower[:3], [-5, -5, -2 * np.pi])
    B = mobile.base_pose.homogeneous
    q = mobile.home.copy()
    np.testing.assert_allclose(mobile.fk(q).frame_matrix("panda_hand_tcp"), B @ _dh_tcp(q[3:]),
                               atol=1e-12)
    q2 = q.copy()
    q2[:3] = [0.4, 0.2, 0.9]
    base = np.eye(4)
    base[:3, :3] = pin.exp3(np.array([0, 0, 0.9]))
    base[:3, 3] = [0.4, 0.2, 0.0]
    np.testing.assert_allclose(mobile.fk(q2).frame_matrix("panda_hand_tcp"),
                               B @ base @ _dh_tcp(q[3:]), atol=1e-12)
    rng = np.random.default_rng(3)
    q3 = mobile.random_configuration(rng)
    np.testing.assert_allclose(mobile.frame_jacobian(q3, "panda_hand_tcp"),
                               _fd_frame_jacobian(mobile, q3, "panda_hand_tcp"), atol=1e-7)


def test_mobile_limits_arguments():
    m = mobile_panda("m2", x_limits=(-1, 2), y_limits=(0, 3), theta_limits=(-1, 1))
    np.testing.assert_allclose(m.lower[:3], [-1, 0, -1])
    np.testing.assert_allclose(m.upper[:3], [2, 3, 1])
    with pytest.raises(RobotModelError, match="x_limits"):
        mobile_panda("m3", x_limits=(1, -1))


def test_interleaved_caches(arm):
    rng = np.random.default_rng(4)
    qa, qb = arm.random_configuration(rng), arm.random_configuration(rng)
    ka, kb = arm.fk(qa), arm.fk(qb)
    Ja = ka.frame_jacobian("panda_hand_tcp")
    Tb = kb.frame_matrix("panda_hand_tcp")
    Ta = ka.frame_matrix("panda_hand_tcp")
    Jb = kb.frame_jacobian("panda_hand_tcp")
    np.testing.assert_allclose(Ta, _dh_tcp(qa), atol=1e-12)
    np.testing.assert_allclose(Tb, _dh_tcp(qb), atol=1e-12)
    np.testing.assert_allclose(Ja, _fd_frame_jacobian(arm, qa, "panda_hand_tcp"), atol=1e-7)
    np.testing.assert_allclose(Jb, _fd_frame_jacobian(arm, qb, "panda_hand_tcp"), atol=1e-7)
    with pytest.raises(InvalidValueError, match=r"value \(6,\): configuration of robot 'arm' needs 7 entries"):
        arm.fk(np.zeros(6))


def test_generic_from_urdf_unlocked():
    r = RobotModel.from_urdf(panda_urdf_path(), "raw", package_dirs=[panda_package_dir()])
    assert r.nq == 9 and r.collision_bodies == () and r.self_collision_pairs == ()
    np.testing.assert_allclose(r.upper[7:], [0.04, 0.04])


def test_finger_opening():
    closed = panda("c", finger_opening=0.0)
    q = closed.home
    y = closed.fk(q).frame_pose("panda_leftfinger")
    h = closed.fk(q).frame_pose("panda_hand")
    np.testing.assert_allclose((h.inverse() * y).translation, [0, 0, 0.0584], atol=1e-9)
    with pytest.raises(RobotModelError, match="finger_opening"):
        panda("x", finger_opening=0.05)


def test_errors_name_path_and_frame(tmp_path, arm):
    missing = tmp_path / "nope.urdf"
    with pytest.raises(RobotModelError, match="nope.urdf"):
        RobotModel.from_urdf(missing, "x")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot")
    with pytest.raises(RobotModelError, match="bad.urdf"):
        RobotModel.from_urdf(bad, "x")
    with pytest.raises(RobotModelError, match="no_such_frame"):
        arm.frame_pose(arm.home, "no_such_frame")
    with pytest.raises(RobotModelError, match="no_such_joint"):
        RobotModel.from_urdf(panda_urdf_path(), "x", package_dirs=[panda_package_dir()],
                             locked_joints={"no_such_joint": 0.0})
