"""Constraint factors that involve robot kinematics (Panda from URDF)."""

import numpy as np
import pinocchio as pin
import pytest

from ftamp.constraints import Body, Collision, Const, Kin, PoseVar, RobotFrame, TopGrasp, evaluate_chain
from ftamp.geometry.shapes import Box
from ftamp.nlp import EvalContext, FactoredNLP, Ref, Variable, VarType, check_factor_jacobian, solve
from ftamp.robots import panda


@pytest.fixture(scope="module")
def robot():
    return panda("Q", pin.SE3(pin.exp3(np.array([0, 0, np.pi / 2])), np.array([-0.4, -0.3, 0.6])))


def robot_bodies(robot, key, skip=()):
    return [Body((RobotFrame(robot, key, f"collision/{b.name}"),), b.shape, b.name)
            for b in robot.collision_bodies if b.name not in skip]


def test_chain_of_held_object_matches_fk(robot):
    q = robot.home + 0.1
    b = np.array([0.0, 0.0, 0.05, 0.1, 0.2, 0.3])
    ce = evaluate_chain((RobotFrame(robot, "q", "panda_hand_tcp"), PoseVar("b")), {"q": q, "b": b},
                        True, EvalContext(True))
    T = robot.frame_pose(q, "panda_hand_tcp") * pin.SE3(pin.exp3(b[3:]), b[:3])
    np.testing.assert_allclose(ce.p, T.translation, atol=1e-12)
    np.testing.assert_allclose(ce.R, T.rotation, atol=1e-12)


def test_chain_set_shares_prefixes_with_the_same_numbers(robot):
    """ChainSet evaluates each distinct prefix once (equal constants and the same variables are
    the same element) and returns exactly evaluate_chain's numbers, chain by chain; shared
    prefixes are not modified by their continuations."""
    from ftamp.constraints.chain import ChainSet

    T = Const(np.eye(3), np.array([0.1, 0.0, 0.6]), "table")
    T2 = Const(np.eye(3), np.array([0.1, 0.0, 0.6]), "same table")
    tcp = RobotFrame(robot, "q", "panda_hand_tcp")
    wp = RobotFrame(robot, "traj", "panda_hand_tcp", waypoint=2)
    off = Const(pin.exp3(np.array([0.0, 0.3, 0.0])), np.array([0.0, 0.0, 0.02]), "offset")
    chains = [
        (T, PoseVar("a")),
        (T2, PoseVar("a"), PoseVar("b")),            # shares (T, a) by value
        (T, PoseVar("a"), PoseVar("b"), PoseVar("c")),
        (T, PoseVar("a"), PoseVar("d")),             # a branch after (T, a)
        (tcp, PoseVar("b")),
        (tcp, PoseVar("b"), off),
        (tcp,),
        (wp, PoseVar("c")),
        (PoseVar("a"),),
        (T, PoseVar("a")),                           # a duplicate
        (off,),
    ]
    rng = np.random.default_rng(5)
    vals = {k: np.concatenate([rng.normal(size=3) * 0.2, rng.normal(size=3)]) for k in "abcd"}
    vals["q"] = robot.home + 0.1
    vals["traj"] = np.tile(robot.home, 4) + rng.normal(size=4 * robot.nq) * 0.1
    cs = ChainSet(chains)
    assert len(cs.nodes) < sum(len(c) for c in chains)
    for jac in (False, True):
        got = cs.evaluate(vals, jac, EvalContext(jac))
        again = cs.evaluate(vals, jac, EvalContext(jac))
        for c, g, g2 in zip(chains, got, again):
            ref = evaluate_chain(c, vals, jac, EvalContext(jac))
            for e in (g, g2):
                np.testing.assert_array_equal(e.R, ref.R)
                np.testing.assert_array_equal(e.p, ref.p)
                assert set(e.J) == set(ref.J) == (set() if not jac else
                                                  {x.key for x in c if hasattr(x, "key")})
                for k in ref.J:
                    np.testing.assert_array_equal(e.J[k], ref.J[k])


def test_kin_with_robot_jacobian(robot):
    table = Const(np.eye(3), np.array([0.0, 0.0, 0.6]))
    f = Kin((table, PoseVar("b0")), (RobotFrame(robot, "q", "panda_hand_tcp"), PoseVar("b1")))
    rng = np.random.default_rng(0)
    for _ in range(3):
        xs = [np.concatenate([rng.normal(size=3) * 0.2, rng.normal(size=3)]),
              robot.random_configuration(rng),
              np.concatenate([rng.normal(size=3) * 0.1, rng.normal(size=3)])]
        order = {k: x for k, x in zip(("b0", "q", "b1"), xs)}
        chk = check_factor_jacobian(f, [order[k] for k in f.keys])
        assert chk.ok(1e-5), chk


def test_robot_box_collision_jacobian_and_meaning(robot):
    box = Body((Const(np.eye(3), np.array([0.0, 0.0, 0.0])), PoseVar("b")), Box((0.06, 0.15, 0.09)), "B")
    f = Collision(robot_bodies(robot, "q"), [box], margin=0.01, cull=0.05)
    rng = np.random.default_rng(1)
    tcp = robot.frame_pose(robot.home, "panda_hand_tcp").translation
    # a box right at the gripper collides; far away it does not
    inside = np.concatenate([tcp, np.zeros(3)])
    far = np.array([2.0, 2.0, 0.0, 0, 0, 0])
    r_in, _ = f.evaluate([robot.home, inside], False, EvalContext())
    r_far, _ = f.evaluate([robot.home, far], False, EvalContext())
    assert r_in.max() > 0.01 and r_far.max() < 0
    for _ in range(3):
        b = np.concatenate([tcp + rng.normal(size=3) * 0.1, rng.normal(size=3)])
        chk = check_factor_jacobian(f, [robot.home + rng.normal(size=7) * 0.1, b], eps=1e-7)
        assert chk.ok(1e-4), chk


def test_pick_keyframe_solves_and_avoids_collision(robot):
    """Pick a block from the table with a top grasp: Kin + Grasp + robot–table and
    robot–block collisions (the hand may touch the block)."""
    size = (0.06, 0.15, 0.09)
    table_shape = Box((2.3, 1.24, 0.1))
    table = Const(np.eye(3), np.array([0.0, 0.0, 0.55]))
    top = Const(np.eye(3), np.array([0.0, 0.0, 0.6]))
    nlp = FactoredNLP()
    nlp.add_variable(Variable("q1", 7, VarType.ROBOT_CONF, "Q", 1, robot.lower, robot.upper,
                              init_center=robot.home, init_scale=0.5))
    for k, t in (("b0", 0), ("b1", 1)):
        nlp.add_variable(Variable(k, 6, VarType.OBJECT_POSE, "B", t, init_scale=0.5, rotvec_slices=((3, 6),)))
    nlp.add_factor(Ref("b0", [-0.3, 0.1, 0.045, 0, 0, 0.3]))
    nlp.add_factor(Kin((top, PoseVar("b0")), (RobotFrame(robot, "q1", "panda_hand_tcp"), PoseVar("b1"))))
    nlp.add_factor(TopGrasp("b1", size, axis="y"))
    nlp.add_factor(Collision(robot_bodies(robot, "q1", skip={"panda_link0"}),
                             [Body((table,), table_shape, "table")], margin=0.01))
    held = Body((RobotFrame(robot, "q1", "panda_hand_tcp"), PoseVar("b1")), Box(size), "B")
    nlp.add_factor(Collision(robot_bodies(robot, "q1", skip={"panda_hand", "panda_leftfinger",
                                                             "panda_rightfinger"}), [held], margin=0.01))
    r = solve(nlp, seed=0, restarts=5)
    assert r.feasible, r
    tcp = robot.frame_pose(r.values["q1"], "panda_hand_tcp").translation
    assert tcp[2] == pytest.approx(0.6 + 0.09 - 0.02, abs=2e-3)


def test_capsule_fast_path_matches_coal(robot):
    """Self-collision factors use the vectorised capsule path; it agrees with coal."""
    bodies = robot_bodies(robot, "q")
    f = Collision(bodies, bodies, 0.0, pairs=robot.self_collision_pairs, cull=10.0)
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = robot.random_configuration(rng)
        r, _ = f.evaluate([q], False, EvalContext())
        np.testing.assert_allclose(-r, f.distances({"q": q}), atol=1e-6)
        assert check_factor_jacobian(f, [q], eps=1e-7).ok(1e-4)
