"""The Panda's hand box and rounded finger boxes: fitted to the URDF collision geometry,
containing it, and tight where it meets a table (the tool point's clearance)."""

import coal
import numpy as np
import pytest

from ftamp.geometry import Box, Capsule
from ftamp.robots import panda
from ftamp.robots.collision_model import fit_box, fit_rounded_box, rounded_box_excess
from ftamp.robots.panda import FINGER_ROUNDING, PANDA_BOXES

BOXED = ("panda_hand", "panda_leftfinger", "panda_rightfinger")


@pytest.fixture(scope="module")
def arm():
    return panda("a")


def _link_points(robot, link):
    """Every vertex of the link's URDF collision geometry (mesh vertices, box corners), in the
    link frame."""
    fr = robot.model.frames[robot.model.getFrameId(link)]
    out = []
    for go in robot.collision_model.geometryObjects:
        if robot.model.frames[go.parentFrame].name != link:
            continue
        g = go.geometry
        if isinstance(g, coal.BVHModelBase):
            V = np.array(g.vertices())
        else:
            h = np.asarray(g.halfSide)
            V = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * h
        M = fr.placement.inverse() * go.placement
        out.append(V @ np.asarray(M.rotation).T + np.asarray(M.translation))
    assert out, link
    return np.vstack(out)


def _outside(body, P):
    """Largest signed excess of the points (link frame) over the body (≤ 0: all inside)."""
    T = body.local_pose
    Q = (P - T[:3, 3]) @ T[:3, :3]             # points in the body frame
    if isinstance(body.shape, Box):
        h = body.shape.half_extents
        return float(np.max(rounded_box_excess(Q, -h, h, body.shape.rounding)))
    cap = body.shape
    z = np.clip(Q[:, 2], -0.5 * cap.length, 0.5 * cap.length)
    return float(np.max(np.linalg.norm(Q - np.c_[0 * z, 0 * z, z], axis=1) - cap.radius))


def test_hand_and_fingers_are_boxes_fitted_to_the_urdf_geometry(arm):
    bodies = {b.name: b for b in arm.collision_bodies}
    assert len(arm.collision_bodies) == 11
    assert [link for link, _, _, _ in PANDA_BOXES] == list(BOXED)
    for link, lo, hi, rounding in PANDA_BOXES:
        b = bodies[link]
        assert isinstance(b.shape, Box) and b.frame == link
        assert b.shape.rounding == rounding == (0.0 if link == "panda_hand" else FINGER_ROUNDING)
        P = _link_points(arm, link)
        # the constants are what the fit gives today (the URDF did not change under them)
        flo, fhi = fit_box(P) if rounding == 0.0 else fit_rounded_box(P, rounding)
        np.testing.assert_allclose(lo, flo, atol=1e-9)
        np.testing.assert_allclose(hi, fhi, atol=1e-9)
        # every vertex inside, by at least the 0.1 mm margin, and the fit is the smallest such
        # one: 0.1 mm less on every side leaves a vertex outside the margin
        assert _outside(b, P) <= -1e-4 + 1e-9, link
        if rounding:
            assert np.max(rounded_box_excess(P, np.asarray(lo) + 1e-4, np.asarray(hi) - 1e-4,
                                             rounding)) > -1e-4
        # tight: no face beyond the geometry it bounds by more than 0.25 mm plus what the
        # rounding needs (at most rounding·(1 − 1/√3), where a vertex sits in a corner)
        slack = 2.5e-4 + rounding * (1.0 - 1.0 / np.sqrt(3.0))
        np.testing.assert_array_less(P.min(axis=0) - np.asarray(lo), slack)
        np.testing.assert_array_less(np.asarray(hi) - P.max(axis=0), slack)


def test_a_rounded_box_is_its_core_with_a_swept_sphere_in_coal():
    """Distances to a rounded box: the core box's minus the rounding in front of a face, and a
    sphere about the core's corner beyond a corner (where the sharp box reaches further)."""
    from ftamp.geometry.distance import signed_distance

    box = Box((0.04, 0.06, 0.08), rounding=0.01)
    sharp = Box((0.04, 0.06, 0.08))
    probe = Box((0.01, 0.01, 0.01))
    face = np.eye(4)
    face[:3, 3] = [0.2, 0.0, 0.0]
    assert signed_distance(box, np.eye(4), probe, face).d == pytest.approx(0.2 - 0.02 - 0.005)
    corner = np.eye(4)
    corner[:3, 3] = [0.2, 0.2, 0.2]
    d_round = signed_distance(box, np.eye(4), Box((1e-4,) * 3), corner).d
    core_corner = np.array([0.01, 0.02, 0.03])
    assert d_round == pytest.approx(np.linalg.norm(corner[:3, 3] - core_corner) - 0.01 - 5e-5 * np.sqrt(3),
                                    abs=1e-6)
    assert signed_distance(sharp, np.eye(4), Box((1e-4,) * 3), corner).d < d_round
    with pytest.raises(Exception, match="rounding"):
        Box((0.04, 0.06, 0.08), rounding=0.02)


def test_every_body_contains_its_link_geometry(arm):
    """Capsules and boxes alike: the largest excess of any vertex of the link's URDF collision
    geometry over its body is ≤ 0."""
    for b in arm.collision_bodies:
        assert _outside(b, _link_points(arm, b.link)) <= 0.0, b.name


def test_tool_point_clearance(arm):
    """The fingertips end 12.8 mm beyond the tool point (the capsules: 16.9 mm) and the palm
    starts 3.7 cm before it (the capsule: 2.2 cm), so a 4 cm cube can be held 1.5 cm below
    its top with the fingertips and the palm 1 cm clear of the table and the cube."""
    q = arm.home
    kin = arm.fk(q)
    tcp = kin.frame_pose(arm.gripper_frame)
    R, t = np.asarray(tcp.rotation), np.asarray(tcp.translation)
    pos, rot = kin.collision_poses()
    for i, b in enumerate(arm.collision_bodies):
        if b.name not in BOXED:
            continue
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        W = (corners * b.shape.half_extents) @ rot[i].T + pos[i]
        along = (W - t) @ R[:, 2]                  # along the approach axis from the tool point
        if b.name == "panda_hand":
            assert -0.0375 < along.max() < -0.036
        else:
            assert 0.0127 < along.max() < 0.0129
            assert 0.025 - along.max() > 0.01      # the 4 cm cube's grasp: 1.5 cm below its top


def test_self_collision_pairs_keep_the_hand_and_fingers_apart_from_the_arm(arm):
    names = {(arm.collision_bodies[i].name, arm.collision_bodies[j].name)
             for i, j in arm.self_collision_pairs}
    assert ("panda_link2", "panda_hand") in names
    assert ("panda_link2", "panda_leftfinger") in names
    assert ("panda_hand", "panda_leftfinger") not in names   # same (locked) joint
    assert all(isinstance(b.shape, Capsule) for b in arm.collision_bodies if b.name not in BOXED)
