"""The validator's own geometric predicates, on hand-made poses, and robot–robot meshes."""

import numpy as np
import pinocchio as pin
import pytest

import ftamp.benchmarks
from ftamp.geometry.shapes import Box, Sphere
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem
from ftamp.solution import Solution, SolveStatus, matrix_to_pose7
from ftamp.validate import validate_solution
from ftamp.validate.geometry_checks import (RobotMeshes, check_grasp, check_placement, inv,
                                            shape_distance, shape_sdf)

KW = dict(opening=0.08, axis_angle=0.05, inside_margin=0.005, center=0.01, touch=3e-3)
BLOCK = Box((0.06, 0.15, 0.09))


def _T(R=np.eye(3), t=(0, 0, 0)):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T


# gripper from above: z down, fingers (y) along the block's x (6 cm)
TOP = _T(np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1.0]]), (0, 0, 0.02))


def test_top_grasp_accepted_and_its_failures():
    assert check_grasp(("top",), BLOCK, np.eye(4), TOP, **KW)[0].ok
    assert check_grasp(("two_finger",), BLOCK, np.eye(4), TOP, **KW)[0].ok
    # fingers across the 15 cm side: too wide
    turned = TOP @ _T(pin.utils.rotate("z", np.pi / 2))
    r, m = check_grasp(("top", "two_finger"), BLOCK, np.eye(4), turned, **KW)
    assert not r.ok and m is None and "wider" in r.reason
    # tool point above the block
    high = TOP.copy()
    high[2, 3] = 0.06
    assert not check_grasp(("top",), BLOCK, np.eye(4), high, **KW)[0].ok
    # off centre between the fingers
    off = TOP.copy()
    off[0, 3] = 0.02
    assert not check_grasp(("top",), BLOCK, np.eye(4), off, **KW)[0].ok


def test_side_grasp_is_two_finger_not_top():
    # approach along +y (horizontal), fingers along the block's x
    side = _T(np.array([[0, 1, 0], [0, 0, 1], [1, 0, 0.0]]), (0, -0.03, 0))
    assert check_grasp(("two_finger",), BLOCK, np.eye(4), side, **KW)[0].ok
    r, _ = check_grasp(("top",), BLOCK, np.eye(4), side, **KW)
    assert not r.ok and "approach" in r.reason
    r, m = check_grasp(("top", "two_finger"), BLOCK, np.eye(4), side, **KW)
    assert r.ok and m == "two_finger"


def test_touch_grasp_on_a_sphere():
    ball = Sphere(0.03)
    G = _T(t=(0.0, 0.0, 0.03))
    assert check_grasp(("touch",), ball, np.eye(4), G, **KW)[0].ok
    G[2, 3] = 0.04
    assert not check_grasp(("touch",), ball, np.eye(4), G, **KW)[0].ok


def test_world_pose_invariance_of_the_grasp():
    W = _T(pin.utils.rotate("z", 0.7) @ pin.utils.rotate("x", 0.3), (0.4, -0.2, 0.9))
    assert check_grasp(("top",), BLOCK, W, W @ TOP, **KW)[0].ok


def test_placement():
    table, Ts = (1.0, 1.0, 0.1), _T(t=(0, 0, 0.55))
    on = _T(pin.utils.rotate("z", 0.4), (0.1, 0.2, 0.6 + 0.045))
    assert check_placement(BLOCK, on, table, Ts, angle=0.02, height=2e-3, com=1e-3).ok
    up = on.copy()
    up[2, 3] += 0.01
    r = check_placement(BLOCK, up, table, Ts, angle=0.02, height=2e-3, com=1e-3)
    assert not r.ok and r.magnitude == pytest.approx(0.008)
    out = on.copy()
    out[0, 3] = 0.6
    assert not check_placement(BLOCK, out, table, Ts, angle=0.02, height=2e-3, com=1e-3).ok


def test_placement_of_a_stick_is_judged_by_its_object_frame():
    """A stick's capsule has its axis as z (horizontal when the stick lies flat): the tilt is
    measured on the object frame, the resting height on the capsule."""
    from ftamp.geometry.shapes import Capsule

    stick = Capsule(0.5, 0.02)
    off = _T(pin.utils.rotate("y", np.pi / 2))          # capsule axis along the object's x
    table, Ts = (1.0, 1.0, 0.1), _T(t=(0, 0, 0.55))
    flat = _T(pin.utils.rotate("z", 0.3), (0.1, 0.0, 0.6 + 0.02))
    kw = dict(angle=0.02, height=2e-3, com=1e-3)
    assert check_placement(stick, flat @ off, table, Ts, upright_pose=flat, **kw).ok
    assert not check_placement(stick, flat @ off, table, Ts, **kw).ok    # capsule frame: 90 deg
    stood = _T(pin.utils.rotate("y", np.pi / 2), (0.1, 0.0, 0.6 + 0.27))  # on its end
    assert not check_placement(stick, stood @ off, table, Ts, upright_pose=stood, **kw).ok


def test_sdf_and_distance():
    assert shape_sdf(BLOCK, [0, 0, 0.045]) == pytest.approx(0.0)
    assert shape_sdf(BLOCK, [0, 0, 0]) == pytest.approx(-0.03)
    assert shape_distance(BLOCK, np.eye(4), BLOCK, _T(t=(0.1, 0, 0))) == pytest.approx(0.04, abs=1e-6)
    assert shape_distance(BLOCK, np.eye(4), BLOCK, _T(t=(0.05, 0, 0))) < 0
    T = _T(pin.utils.rotate("y", 0.3), (1, 2, 3))
    assert np.allclose(inv(T) @ T, np.eye(4))


# -- two robots ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def two_domain():
    return domain_from_problem(load_problem(ftamp.benchmarks.problem_path("two_robot_stack")))


def _one_keyframe(dom, qs):
    w = dom.world
    return Solution(problem="two_robot_stack", solver="hand", seed=0, status=SolveStatus.SOLVED,
                    plan=[], states=[dom.state_dict(dom.task.init)],
                    keyframes=[{"robots": {r: list(map(float, q)) for r, q in qs.items()},
                                "objects": {x: matrix_to_pose7(o.init_pose) for x, o in w.objects.items()}}])


def test_robot_robot_collision(two_domain):
    w = two_domain.world
    home = {r: e.q_init for r, e in w.robots.items()}
    r0 = validate_solution(two_domain, _one_keyframe(two_domain, home))
    assert not r0.of_kind("collision") and r0.of_kind("goal")      # empty plan: goal not reached
    reach = np.array([0.0, 1.2, 0.0, -0.3, 0.0, 1.5, 0.78])
    qs = {"Q": reach.copy(), "W": reach.copy()}
    qs["Q"][0], qs["W"][0] = -np.pi / 2, np.pi / 2                  # both stretch to the middle
    r = validate_solution(two_domain, _one_keyframe(two_domain, qs))
    v = [c for c in r.of_kind("collision") if set(c.entities) == {"Q", "W"}]
    assert v and v[0].step == 0, str(r)


def test_robot_meshes_match_mesh_distances(two_domain):
    e = two_domain.world.robots["Q"]
    m = RobotMeshes(e.model)
    md = e.model.mesh_distances(e.q_init, [(BLOCK, _T(t=(0.0, 0.1, 0.9)))])
    # same geometries, same order
    assert m.links == md.links
    posed = m.transforms(e.q_init)
    assert len(posed.tfs) == md.d.shape[0] == len(posed.centres)
    # the bounding spheres' centres are where the geometries are
    c, r = e.model.mesh_bounding_spheres()
    for g, (T, C) in enumerate(zip(posed.tfs, posed.centres)):
        np.testing.assert_allclose(np.asarray(T.getRotation()) @ c[g] + np.asarray(T.getTranslation()),
                                   C, atol=1e-12)
