"""Push factors (ftamp.constraints.push): finite-difference Jacobians and their meaning."""

import math

import numpy as np
import pinocchio as pin
import pytest

from ftamp.constraints import Const, PoseVar, RobotFrame
from ftamp.constraints.push import PushContact, PushDirection, WorldPlaceOn, tool_axis
from ftamp.geometry.shapes import Box, Capsule, Sphere
from ftamp.nlp import EvalContext, check_factor_jacobian
from ftamp.robots import panda

#: a capsule stick along its object x (as ObjectSpec.shape_offset makes it)
OFF = np.eye(4)
OFF[:3, :3] = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
STICK = Capsule(0.5, 0.02)
BALL = Sphere(0.04)
TABLE_T = np.eye(4)
TABLE_T[:3, 3] = [0.0, 0.0, 0.55]
TABLE = (2.0, 1.0, 0.1)


@pytest.fixture(scope="module")
def robot():
    return panda("Q", pin.SE3(pin.exp3(np.array([0, 0, np.pi / 2])), np.array([0.0, -0.4, 0.6])))


def ev(f, xs):
    return f.evaluate([np.asarray(x, float) for x in xs], False, EvalContext())[0]


def rel(t, w=(0.1, -0.2, 0.3)):
    return np.concatenate([t, w])


# -- Jacobians ------------------------------------------------------------------------------
@pytest.mark.parametrize("tool,off,obj", [(STICK, OFF, BALL), (STICK, OFF, Box((0.06, 0.08, 0.05))),
                                          (Box((0.5, 0.03, 0.03)), None, BALL)])
def test_push_contact_jacobian(tool, off, obj):
    f = PushContact("x", tool, off, obj)
    rng = np.random.default_rng(1)
    for _ in range(5):
        x = np.concatenate([rng.uniform(-0.3, 0.3, 3), rng.normal(size=3)])
        x[1] += 0.12  # away from the axis: a smooth point
        assert check_factor_jacobian(f, [x]).ok(1e-5)


def test_world_place_on_jacobian(robot):
    rng = np.random.default_rng(2)
    chain = (RobotFrame(robot, "q", "panda_hand_tcp"), PoseVar("s"), PoseVar("x"))
    for upright in (True, False):
        f = WorldPlaceOn(chain, 0.04, TABLE_T, TABLE, upright=upright)
        for _ in range(3):
            xs = [robot.random_configuration(rng), rng.normal(size=6) * 0.2, rng.normal(size=6) * 0.2]
            assert check_factor_jacobian(f, xs).ok(1e-5)


def test_push_direction_jacobian(robot):
    rng = np.random.default_rng(3)
    tool = (RobotFrame(robot, "q1", "panda_hand_tcp"), PoseVar("s"))
    # end through a surface (push_end's new parent) and through the stick (shares x)
    for end in [(Const.from_matrix(TABLE_T), PoseVar("xe")),
                (RobotFrame(robot, "q2", "panda_hand_tcp"), PoseVar("s"), PoseVar("x"))]:
        f = PushDirection(tool, "x", end, tool_axis(STICK, OFF))
        keys = f.keys
        for _ in range(3):
            vals = {"q1": robot.random_configuration(rng), "q2": robot.random_configuration(rng),
                    "s": rng.normal(size=6) * 0.2, "x": rel(rng.normal(size=3) * 0.1 + [0, 0.1, 0]),
                    "xe": rng.normal(size=6) * 0.3}
            assert check_factor_jacobian(f, [vals[k] for k in keys]).ok(1e-5)


# -- meaning --------------------------------------------------------------------------------
def test_contact_is_the_signed_distance():
    f = PushContact("x", STICK, OFF, BALL)
    # ball centre 0.06 from the axis (radii 0.02 + 0.04): touching
    assert abs(ev(f, [rel([0.1, 0.06, 0.0])])[0]) < 1e-12
    assert ev(f, [rel([0.1, 0.10, 0.0])])[0] == pytest.approx(0.04)      # apart: no contact
    assert ev(f, [rel([0.1, 0.03, 0.0])])[0] == pytest.approx(-0.03)     # inside the stick
    assert ev(f, [rel([0.31, 0.0, 0.0])])[0] == pytest.approx(0.0, abs=1e-12)  # at the tip (0.25 + 0.06)
    # the coal path agrees with the analytic one for a sphere
    g = PushContact("x", STICK, OFF, Box((0.08, 0.08, 0.08)))
    assert ev(g, [np.array([0.1, 0.06, 0.0, 0, 0, 0])])[0] == pytest.approx(0.0, abs=1e-6)


def _scene(ball_end):
    """A stick lying along world x at the ball's centre height, the ball touching it on +y;
    the stick is at the table frame (a Const) for the start; X ends at ``ball_end`` (table)."""
    S = np.eye(4)
    S[:3, 3] = [0.0, 0.3, 0.64]
    tool = (Const.from_matrix(S),)
    x = rel([0.0, 0.06, 0.0], (0, 0, 0))
    end = (Const.from_matrix(TABLE_T), PoseVar("xe"))
    return tool, x, end, np.concatenate([np.asarray(ball_end) - TABLE_T[:3, 3], np.zeros(3)])


def test_known_good_push_satisfies_the_model():
    tool, x, end, xe = _scene([0.02, 0.46, 0.64])     # moved 0.1 along the normal (+y), a bit aside
    assert abs(ev(PushContact("x", STICK, OFF, BALL), [x])[0]) < 1e-12
    start = WorldPlaceOn(tool + (PoseVar("x"),), 0.04, TABLE_T, TABLE, upright=False)
    r = ev(start, [x])
    assert abs(r[0]) < 1e-12 and np.all(r[1:] <= 0)
    d = PushDirection(tool, "x", end, tool_axis(STICK, OFF))
    assert np.all(ev(d, [x, xe]) <= 0)


def test_impossible_pushes_violate_it():
    tool, x, end, _ = _scene([0.0, 0.46, 0.64])
    d = PushDirection(tool, "x", end, tool_axis(STICK, OFF))
    # pulled backwards (towards and past the stick)
    _, _, _, back = _scene([0.0, 0.2, 0.64])
    assert ev(d, [x, back])[0] > 0.05
    # dragged sideways, along the stick: outside the 60° cone
    _, _, _, side = _scene([0.2, 0.37, 0.64])
    assert ev(d, [x, side])[0] > 0
    # cone = 90° is the bare "non-negative normal component": sideways then passes
    d90 = PushDirection(tool, "x", end, tool_axis(STICK, OFF), cone=math.pi / 2)
    assert ev(d90, [x, side])[0] <= 1e-9 and ev(d90, [x, back])[0] > 0
    # the stick on top of the ball presses: tilt row
    top = rel([0.0, 0.0, 0.06], (0, 0, 0))
    assert ev(d, [top, _scene([0.0, 0.4, 0.64])[3]])[1] > 0
    # ball lifted off the table while pushed
    lifted = WorldPlaceOn(tool + (PoseVar("x"),), 0.04, TABLE_T, TABLE, upright=False)
    assert abs(ev(lifted, [rel([0.0, 0.06, 0.05], (0, 0, 0))])[0]) == pytest.approx(0.05)
    # no contact with the stick
    assert ev(PushContact("x", STICK, OFF, BALL), [rel([0.0, 0.15, 0.0])])[0] == pytest.approx(0.09)


def test_block_world_place_on_checks_upright():
    f = WorldPlaceOn((Const.from_matrix(TABLE_T), PoseVar("x")), 0.045, TABLE_T, TABLE)
    ok = np.array([0.1, 0.1, 0.05 + 0.045, 0, 0, 0.7])
    assert abs(ev(f, [ok])[:3]).max() < 1e-12 and np.all(ev(f, [ok])[3:] <= 0)
    tilted = ok.copy()
    tilted[3] = 0.3
    assert abs(ev(f, [tilted])[1]) > 0.1
    off_table = ok.copy()
    off_table[0] = 1.2
    assert ev(f, [off_table])[3] > 0
