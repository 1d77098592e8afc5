"""The initial orientation of a held object relative to the gripper.

A random start samples a held object's rotation around a centre. That centre used to be one
rotation for every grasp model. For blocks grasped across their x axis (the cubes of most
problems, the 0.06 m axis of tower_6's blocks) it sat 90° from both valid two-finger grasps
(object x on gripper +y or −y), so the solver picked a side by chance. The wrong side can be a
local minimum: in tower_6's keyframes, Q's pick of block5 with object x on gripper −y ends at
2.4e-4 (a self-collision, the grasp and a collision fighting), from 4 of 10 random starts.
Now the centre is a valid grasp of the object's model, on the side whose gripper is nearer
the robot's initial gripper orientation.
"""

import numpy as np
import pinocchio as pin
import pytest

from ftamp.benchmarks import problem_path
from ftamp.constraints import TopGrasp
from ftamp.constraints.grasp import TwoFingerGrasp
from ftamp.nlp import ALConfig, AugmentedLagrangian, sample_values
from ftamp.pntc import grasp as B
from ftamp.pntc.builder import build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp
from ftamp.scene import load_problem

#: a geometrically feasible 12-action plan of tower_6 (found by fnpp_trng)
TOWER6_PLAN = ("pick block1 W block1_init", "place block1 W goal_mid", "pick block2 W block2_init",
               "pick block4 Q block4_init", "place block4 Q block1", "place block2 W block4",
               "pick block3 W block3_init", "pick block5 Q block5_init", "place block5 Q block2",
               "pick block6 Q block6_init", "place block3 W block5", "place block6 Q block3")

FLIP = np.diag([-1.0, -1.0, 1.0])  # the gripper turned by π about its approach axis


@pytest.mark.parametrize("model, axis", sorted(B.HELD_ROTVEC))
def test_centres_are_grasps_of_their_model_on_both_sides(model, axis):
    size = (0.06, 0.15, 0.09)
    R = pin.exp3(B.HELD_ROTVEC[(model, axis)])
    for Rc in (R, FLIP @ R):
        x = np.concatenate([np.zeros(3), pin.log3(Rc)])
        if model == "top":
            r, _ = TopGrasp("b", size, axis=axis).evaluate([x], False, None)
            orient = r[:4]          # gripper z = −object z, fingers across the slide axis
        else:
            r, _ = TwoFingerGrasp("b", size, axis=axis).evaluate([x], False, None)
            orient = r[:2]          # gripper y along the closing axis
        np.testing.assert_allclose(orient, 0.0, atol=1e-12)


def _tower():
    dom = domain_from_problem(load_problem(problem_path("tower_6")))
    return dom, keyframes_nlp(build_graph(dom, list(TOWER6_PLAN)))


def test_held_centres_take_the_side_nearer_the_initial_gripper():
    dom, nlp = _tower()
    held = [v for v in nlp.variables if v.meta and v.meta.get("parent") in dom.world.robots]
    assert held
    for v in held:
        ent = dom.world.robots[v.meta["parent"]]
        R_home = ent.model.frame_pose(ent.q_init, ent.gripper_frame).rotation
        R_obj = dom.world.objects[v.entity].init_pose[:3, :3]
        R = pin.exp3(v.init_center[3:])
        near = np.trace(R_home.T @ R_obj @ R.T)
        far = np.trace(R_home.T @ R_obj @ (FLIP @ R).T)
        assert near >= far, v.key


def test_tower_keyframes_from_the_starts_that_fell_into_the_wrong_side():
    """Random starts 0, 4, 5 and 6 of the benchmark (bench/nlp) stalled at 2.4e-4 with the old
    centre; with the old centre restored, start 0 stalls again."""
    _, nlp = _tower()
    for seed in (0, 4, 5, 6):
        init = sample_values(nlp, np.random.default_rng(seed))
        r = AugmentedLagrangian(ALConfig()).solve(nlp, init=init, seed=0)
        assert r.feasible, (seed, r.max_violation)


def test_the_old_centre_reproduces_the_local_minimum(monkeypatch):
    monkeypatch.setattr(B.GraspModel, "held_rotvec", lambda self, x, robot: np.array([np.pi, 0.0, 0.0]))
    _, nlp = _tower()
    init = sample_values(nlp, np.random.default_rng(0))
    r = AugmentedLagrangian(ALConfig()).solve(nlp, init=init, seed=0)
    assert not r.feasible and r.max_violation > 1e-4
    # stalled in a grasp on the wrong side: a pick's kinematics and grasp stay violated
    worst = [nlp.factors[int(i)].name for i in np.argsort(-r.violations)[:3]]
    assert any(n.startswith("Kin(") and "pick" in n for n in worst), worst
