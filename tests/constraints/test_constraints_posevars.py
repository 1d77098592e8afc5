"""Constraint factors on pose variables: Jacobians by finite differences and their meaning."""

import math

import numpy as np
import pinocchio as pin
import pytest

from ftamp.constraints import (Body, Collision, Const, JointLimits, Kin, PartialEqual, PlaceOn,
                               PoseDiff, PoseVar, TJoint, TopGrasp, TouchGrasp, TwoFingerGrasp)
from ftamp.errors import InputError
from ftamp.geometry.shapes import Box
from ftamp.nlp import EvalContext, FactoredNLP, Ref, Variable, VarType, check_factor_jacobian, solve


def pose(t, R=None):
    R = np.eye(3) if R is None else R
    return np.concatenate([t, pin.log3(R)])


def rng_pose(rng):
    return np.concatenate([rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.8])


def ev(f, *xs):
    return f.evaluate([np.asarray(x, float) for x in xs], False, EvalContext())[0]


TABLE = Const(np.eye(3), np.array([0.0, 0.0, 0.6]), "table")


@pytest.mark.parametrize("make", [
    lambda: Kin((TABLE, PoseVar("a")), (PoseVar("b"), PoseVar("c"))),
    lambda: PoseDiff((PoseVar("a"),), (TABLE, PoseVar("b"))),
    lambda: TopGrasp("a", [0.06, 0.15, 0.09], axis="y"),
    lambda: TwoFingerGrasp("a", [0.06, 0.15, 0.09], axis="x"),
    lambda: TouchGrasp("a", [0.06, 0.15, 0.09]),
    lambda: TouchGrasp("a", [0.08, 0.08, 0.08], radius=0.04),
    lambda: PlaceOn("a", [0.06, 0.15, 0.09], [1.0, 0.8, 0.05]),
    lambda: TJoint("a", "b", [0.05, 0.13, 0.06], [0.04, 0.12, 0.08], 0.011),
])
def test_pose_factor_jacobians(make):
    f = make()
    rng = np.random.default_rng(3)
    for _ in range(5):
        xs = [rng_pose(rng) for _ in f.keys]
        chk = check_factor_jacobian(f, xs)
        assert chk.ok(1e-5), (f, chk)


def test_collision_jacobian_and_sign():
    a = Body((PoseVar("a"),), Box((0.1, 0.1, 0.1)), "A")
    b = Body((TABLE, PoseVar("b")), Box((0.2, 0.1, 0.05)), "B")
    f = Collision([a], [b], margin=0.01, cull=10.0)
    rng = np.random.default_rng(0)
    for _ in range(5):
        xa = pose(rng.normal(size=3) * 0.2 + [0, 0, 0.6], pin.exp3(rng.normal(size=3)))
        xb = pose(rng.normal(size=3) * 0.2, pin.exp3(rng.normal(size=3)))
        assert check_factor_jacobian(f, [xa, xb], eps=1e-7).ok(1e-4)
    # separated by 0.3 m along x: residual = margin - d < 0; overlapping: > 0
    far = ev(f, pose([0.45, 0, 0.6]), pose([0, 0, 0]))
    assert far[0] == pytest.approx(0.01 - (0.45 - 0.05 - 0.1), abs=1e-6)
    near = ev(f, pose([0.05, 0, 0.6]), pose([0, 0, 0]))
    assert near[0] > 0.01


def test_kin_meaning_pick_from_table():
    # object on the table at relative pose b0; gripper holds it at relative pose b1.
    gripper = Const(pin.exp3(np.array([np.pi, 0, 0])), np.array([0.3, 0.1, 0.75]))
    b0 = pose([0.3, 0.1, 0.1])
    f = Kin((TABLE, PoseVar("b0")), (gripper, PoseVar("b1")))
    T_obj = pin.SE3(np.eye(3), np.array([0.3, 0.1, 0.7]))
    T_g = pin.SE3(gripper.R, gripper.p)
    b1_true = pin.log6(T_g.inverse() * T_obj)
    b1 = np.concatenate([b1_true.linear, b1_true.angular])
    b1 = np.concatenate([(T_g.inverse() * T_obj).translation, pin.log3((T_g.inverse() * T_obj).rotation)])
    assert np.max(np.abs(ev(f, b0, b1))) < 1e-9
    b1_shift = b1.copy()
    b1_shift[0] += 0.02
    assert np.max(np.abs(ev(f, b0, b1_shift))) == pytest.approx(0.02, abs=1e-9)


def test_top_grasp_meaning():
    size = np.array([0.06, 0.15, 0.09])
    g = TopGrasp("b", size, axis="y", depth=0.02)
    # gripper above the block pointing down (gripper z = -object z), fingers (gripper y) along
    # object x: object rotation in the gripper frame swaps x/y and flips z.
    R_go = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    # gripper origin in object frame: (0, 0.03, h/2 - depth) -> t = -R p
    p = np.array([0.0, 0.03, size[2] / 2 - 0.02])
    b = np.concatenate([-R_go @ p, pin.log3(R_go)])
    assert g.violation(ev(g, b)) < 1e-9
    p_bad = p + [0.0, 0.10, 0.0]  # slid beyond the block end
    b_bad = np.concatenate([-R_go @ p_bad, pin.log3(R_go)])
    assert g.violation(ev(g, b_bad)) > 0.02
    # wrong orientation: gripper pointing up
    b_up = np.concatenate([-p, np.zeros(3)])
    assert g.violation(ev(g, b_up)) > 1.0
    # a block too wide for the gripper cannot be top-grasped across x
    wide = TopGrasp("b", [0.12, 0.15, 0.09], axis="y")
    assert wide.violation(ev(wide, b)) >= 0.04 - 1e-9


def test_two_finger_and_touch_meaning():
    size = np.array([0.06, 0.15, 0.09])
    g = TwoFingerGrasp("b", size, axis="x")
    # gripper y along object x: object rotated by -90° about gripper z
    R_go = pin.exp3(np.array([0.0, 0.0, -np.pi / 2]))
    p = np.array([0.0, 0.02, 0.01])
    b = np.concatenate([-R_go @ p, pin.log3(R_go)])
    assert g.violation(ev(g, b)) < 1e-9
    b_out = np.concatenate([-R_go @ (p + [0.0, 0.2, 0.0]), pin.log3(R_go)])
    assert g.violation(ev(g, b_out)) > 0.1
    t = TouchGrasp("b", size)
    on_face = np.concatenate([-np.array([0.03, 0.0, 0.0]), np.zeros(3)])
    assert t.violation(ev(t, on_face)) < 1e-12
    inside = np.concatenate([-np.array([0.0, 0.0, 0.0]), np.zeros(3)])
    assert t.violation(ev(t, inside)) == pytest.approx(0.03)
    # a ball: the tool point on the sphere, not on its bounding box (whose corner is 29 mm out)
    s = TouchGrasp("b", [0.08, 0.08, 0.08], radius=0.04)
    d = np.array([1.0, 1.0, 1.0]) / np.sqrt(3)
    on_sphere = np.concatenate([-0.04 * d, np.zeros(3)])
    assert s.violation(ev(s, on_sphere)) < 1e-12
    box_corner = np.concatenate([-np.array([0.04, 0.04, 0.04]), np.zeros(3)])
    assert s.violation(ev(s, box_corner)) == pytest.approx(0.04 * (np.sqrt(3) - 1))


def test_place_on_meaning():
    f = PlaceOn("b", [0.06, 0.15, 0.09], [1.0, 0.8, 0.05])
    ok = pose([0.2, -0.1, 0.025 + 0.045], pin.exp3(np.array([0, 0, 1.0])))
    assert f.violation(ev(f, ok)) < 1e-12
    floating = ok.copy()
    floating[2] += 0.05
    assert f.violation(ev(f, floating)) == pytest.approx(0.05)
    tilted = pose([0.2, -0.1, 0.07], pin.exp3(np.array([0.3, 0, 0])))
    assert f.violation(ev(f, tilted)) > 0.2
    off_table = pose([0.7, 0.0, 0.07])
    assert f.violation(ev(f, off_table)) == pytest.approx(0.2)


def _planar(x: float, y: float, yaw: float, z: float = 0.05) -> np.ndarray:
    return np.array([x, y, z, 0.0, 0.0, yaw])


BAR, STEM = (0.05, 0.13, 0.06), (0.04, 0.12, 0.08)


def test_t_joint_is_zero_on_a_t_and_names_what_is_off():
    f = TJoint("a", "b", BAR, STEM, 0.011)
    assert np.isclose(f.distance, 0.025 + 0.011 + 0.06) and np.isclose(f.slide, 0.045)

    def res(a, b):
        return f.evaluate([a, b], False, EvalContext(False))[0]

    for yaw in (0.0, 0.7, -2.5):
        c, s = math.cos(yaw), math.sin(yaw)
        a = _planar(0.1, -0.05, yaw)
        # the stem's centre on the bar's +x side, turned a quarter (either way: a box is symmetric)
        for turn in (math.pi / 2, -math.pi / 2):
            for slide in (0.0, 0.03):
                b = _planar(0.1 + c * f.distance - s * slide, -0.05 + s * f.distance + c * slide,
                          yaw + turn)
                r = res(a, b)
                assert np.allclose(r[:2], 0, atol=1e-12) and np.all(r[2:] <= 1e-12)
        # parallel instead of perpendicular, too far, slid off the side face, on the -x side
        b0 = [0.1 + c * f.distance, -0.05 + s * f.distance]
        assert abs(res(a, _planar(*b0, yaw))[0]) > 0.99
        assert np.isclose(res(a, _planar(b0[0] + 0.02 * c, b0[1] + 0.02 * s, yaw + 1.5708))[1], 0.02)
        assert res(a, _planar(b0[0] - 0.06 * s, b0[1] + 0.06 * c, yaw + 1.5708))[2] > 0.01
        assert res(a, _planar(0.1 - c * f.distance, -0.05 - s * f.distance, yaw + 1.5708))[1] < -0.1


def test_t_joint_refuses_bad_sizes_naming_the_field():
    with pytest.raises(InputError, match="positive") as exc:
        TJoint("a", "b", (0.05, 0.0, 0.06), STEM, 0.01)
    assert exc.value.field == "bar_size" and "0.0" in str(exc.value)
    with pytest.raises(InputError, match="gap") as exc:
        TJoint("a", "b", BAR, STEM, -0.01)
    assert exc.value.field == "gap" and "-0.01" in str(exc.value)


def test_limits_and_partial_equal():
    jl = JointLimits("q", [-1, -1], [1, 2])
    assert jl.violation(ev(jl, [0.5, 1.5])) == 0.0
    assert jl.violation(ev(jl, [1.5, 0.0])) == pytest.approx(0.5)
    pe = PartialEqual("a", "b", 4, [0, 1])
    assert pe.violation(ev(pe, [1, 2, 3, 4], [1, 2, 0, 0])) == 0.0
    assert pe.violation(ev(pe, [1, 2, 3, 4], [1, 3, 3, 4])) == 1.0
    assert check_factor_jacobian(jl, [np.array([0.1, 0.2])]).ok()


def test_solve_place_then_pick_chain():
    """A small keyframe NLP on pose variables only: the object moves from its initial pose to a
    gripper pose and is placed elsewhere; the solution satisfies every factor."""
    size = [0.06, 0.15, 0.09]
    nlp = FactoredNLP()
    for k in ("b0", "b1", "b2", "g1", "g2"):
        nlp.add_variable(Variable(k, 6, VarType.OBJECT_POSE, init_scale=0.5, rotvec_slices=((3, 6),)))
    nlp.add_factor(Ref("b0", pose([0.1, 0.2, 0.025 + 0.045])))
    nlp.add_factor(Kin((TABLE, PoseVar("b0")), (PoseVar("g1"), PoseVar("b1"))))
    nlp.add_factor(TopGrasp("b1", size, axis="y"))
    nlp.add_factor(Kin((PoseVar("g2"), PoseVar("b1")), (TABLE, PoseVar("b2"))))
    nlp.add_factor(PlaceOn("b2", size, [1.0, 0.8, 0.05]))
    nlp.add_factor(Ref("g2", pose([-0.2, 0.0, 0.6 + 0.025 + 0.045 + 0.025], pin.exp3(np.array([np.pi, 0, 0])))))
    r = solve(nlp, seed=0, restarts=3)
    assert r.feasible, r
    assert r.values["b2"][2] == pytest.approx(0.07, abs=1e-3)
