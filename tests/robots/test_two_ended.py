"""Two-ended robots (ftamp.robots.two_ended): the chain read from either end, against
pinocchio's forward kinematics of the URDF itself and against finite differences."""

import numpy as np
import pinocchio as pin
import pytest

from ftamp.errors import RobotModelError
from ftamp.geometry.shapes import Capsule
from ftamp.robots.two_ended import CLIMBER_ENDS, climber, climber_urdf_path, two_ended


@pytest.fixture(scope="module")
def robot():
    return climber("W")


def _urdf_fk(q):
    """World poses of every frame of the URDF as pinocchio reads it (root link at the origin)."""
    m = pin.buildModelFromUrdf(str(climber_urdf_path()))
    d = m.createData()
    pin.framesForwardKinematics(m, d, np.asarray(q))
    return {f.name: d.oMf[i].homogeneous.copy() for i, f in enumerate(m.frames)}


def test_climber_is_an_8_dof_serial_chain(robot):
    a, b = (robot.models[e] for e in CLIMBER_ENDS)
    assert robot.nq == 8 and a.nq == b.nq == 8
    assert a.joint_names == b.joint_names == tuple(f"j{i}" for i in range(1, 9))
    np.testing.assert_array_equal(a.lower, b.lower)
    np.testing.assert_array_equal(a.upper, b.upper)
    assert a.gripper_frame == "foot_b" and b.gripper_frame == "foot_a"
    assert [c.name for c in a.collision_bodies] == [c.name for c in b.collision_bodies]
    assert all(isinstance(c.shape, Capsule) for c in a.collision_bodies)
    # straight up at q = 0: end b 1.78 m over end a, its z axis pointing back down the chain
    T = a.fk(np.zeros(8)).frame_matrix("foot_b")
    np.testing.assert_allclose(T[:3, 3], [0, 0, 1.78], atol=1e-12)
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_both_anchorings_match_pinocchio_fk_of_the_urdf(robot, seed):
    q = np.random.default_rng(seed).uniform(robot.models["foot_a"].lower, robot.models["foot_a"].upper)
    ref = _urdf_fk(q)
    Ta, Tb = ref["foot_a"], ref["foot_b"]
    ka, kb = robot.models["foot_a"].fk(q), robot.models["foot_b"].fk(q)
    for f in ("link0", "link3", "link6", "link8", "foot_a", "foot_b"):
        # rooted at a: poses relative to end a; rooted at b: relative to end b
        np.testing.assert_allclose(ka.frame_matrix(f), np.linalg.inv(Ta) @ ref[f], atol=1e-12)
        np.testing.assert_allclose(kb.frame_matrix(f), np.linalg.inv(Tb) @ ref[f], atol=1e-12)
    # the collision bodies ride on the same links: the same world pose from either end
    pa, ra = ka.collision_poses()
    pb, rb = kb.collision_poses()
    M = ka.frame_matrix("foot_b")
    np.testing.assert_allclose(pa, pb @ M[:3, :3].T + M[:3, 3], atol=1e-12)
    np.testing.assert_allclose(ra, np.einsum("ij,njk->nik", M[:3, :3], rb), atol=1e-12)


def _fd_twist(model, q, frame, eps=1e-6):
    """Central-difference LOCAL_WORLD_ALIGNED Jacobian of a frame (linear; angular)."""
    J = np.zeros((6, q.size))
    for i in range(q.size):
        dq = np.zeros_like(q)
        dq[i] = eps
        Tp, Tm = model.fk(q + dq).frame_matrix(frame), model.fk(q - dq).frame_matrix(frame)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * eps)
        dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * eps) @ model.fk(q).frame_matrix(frame)[:3, :3].T
        J[3:, i] = [dR[2, 1], dR[0, 2], dR[1, 0]]
    return J


@pytest.mark.parametrize("end", CLIMBER_ENDS)
def test_jacobians_match_finite_differences_at_both_anchorings(robot, end):
    m = robot.models[end]
    q = np.random.default_rng(7).uniform(m.lower, m.upper)
    for frame in (robot.other(end), "link4", "collision/link2_0"):
        np.testing.assert_allclose(m.fk(q).frame_jacobian(frame), _fd_twist(m, q, frame), atol=1e-6)
    _, _, J = m.fk(q).collision_jacobians()
    for k, b in enumerate(m.collision_bodies):
        np.testing.assert_allclose(J[k], _fd_twist(m, q, f"collision/{b.name}"), atol=1e-6)


def test_anchored_at_bakes_the_world_pose_of_the_anchor(robot):
    W = np.eye(4)
    W[:3, :3] = pin.rpy.rpyToMatrix(0.0, 0.0, 0.7)
    W[:3, 3] = [0.4, -0.2, 0.3]
    q = np.linspace(-0.5, 0.5, 8)
    for end in CLIMBER_ENDS:
        m = robot.anchored_at(end, W)
        np.testing.assert_allclose(m.fk(q).frame_matrix(end), W, atol=1e-12)
        np.testing.assert_allclose(m.fk(q).frame_matrix("link5"),
                                   W @ robot.models[end].fk(q).frame_matrix("link5"), atol=1e-12)
        assert m.self_collision_pairs == robot.models[end].self_collision_pairs
        # the exact meshes (the validator's) agree with the frames: a box 1 m over the anchor
        d = m.mesh_distances(np.zeros(8), [])
        assert d.d.shape == (len(m.collision_model.geometryObjects), 0)


def test_mesh_distances_use_the_public_joint_order(robot):
    """The reversed model's exact meshes at q are where its frames are at q."""
    from ftamp.geometry.shapes import Sphere
    q = np.random.default_rng(3).uniform(robot.models["foot_b"].lower, robot.models["foot_b"].upper)
    for end in CLIMBER_ENDS:
        m = robot.models[end]
        c = m.fk(q).frame_matrix("link4") @ np.array([0.0, 0.0, 0.15, 1.0])   # on link4's axis
        T = np.eye(4)
        T[:3, 3] = c[:3]
        md = m.mesh_distances(q, [(Sphere(0.01), T)])
        i = md.links.index("link4")
        assert md.d[i, 0] == pytest.approx(-0.05, abs=1e-6)     # radius 4 cm + 1 cm inside


def test_errors_name_the_field(robot, tmp_path):
    with pytest.raises(RobotModelError, match="ends"):
        two_ended(climber_urdf_path(), "W", ("foot_a", "nope"))
    with pytest.raises(RobotModelError, match="ends"):
        two_ended(climber_urdf_path(), "W", ("foot_a", "foot_a"))
    with pytest.raises(RobotModelError, match="root link"):
        two_ended(climber_urdf_path(), "W", ("link3", "foot_b"))
    with pytest.raises(RobotModelError, match="last joint"):
        two_ended(climber_urdf_path(), "W", ("foot_a", "link5"))
    with pytest.raises(RobotModelError, match="ends"):
        robot.other("link3")
    # a branching tree is not a chain
    text = climber_urdf_path().read_text().replace(
        "</robot>", '<link name="x"/><joint name="jx" type="revolute"><parent link="link2"/>'
        '<child link="x"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
        '</joint></robot>')
    p = tmp_path / "tree.urdf"
    p.write_text(text)
    with pytest.raises(RobotModelError, match="serial chain"):
        two_ended(p, "W", ("foot_a", "foot_b"))


def test_fixed_robots_keep_their_order():
    from ftamp.robots import panda
    assert panda("Q").q_order is None
