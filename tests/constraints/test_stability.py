"""The stability factor (ftamp.constraints.stability): its rows, its Jacobian against finite
differences, and its rule in Π (placement: stable only; facts that regenerate it)."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from ftamp.constraints import Const, PoseVar, RobotFrame, StableStack
from ftamp.nlp import EvalContext, check_factor_jacobian
from ftamp.pntc.builder import BuildOptions, build_graph, build_partial_graph, trace_back
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.robots import panda
from ftamp.scene import problem_from_text

BLOCK = (0.05, 0.05, 0.05)
TABLE_T = np.eye(4)
TABLE_T[:3, 3] = [0.0, 0.0, 0.55]

TOWER = (Path(__file__).resolve().parents[1] / "data" / "tower3.yaml").read_text()
PLAN = ["pick A Q A_init", "place A Q pad", "pick B Q B_init", "place B Q A", "pick C Q C_init",
        "place C Q B"]


def ev(f, xs):
    return f.evaluate([np.asarray(x, float) for x in xs], False, EvalContext())[0]


def pose(t, w=(0.0, 0.0, 0.0)):
    return np.concatenate([t, w])


def test_rows_are_the_centre_of_mass_over_the_shrunk_face():
    # B on A, C on B, in A's frame; equal masses: centre of mass at the mean of the centres
    f = StableStack((Const.from_matrix(np.eye(4)),), [(PoseVar("b"),), (PoseVar("b"), PoseVar("c"))],
                    [1.0, 1.0], BLOCK, margin=0.005)
    b, c = pose([0.02, 0.0, 0.05]), pose([0.02, 0.0, 0.05])   # C 4 cm out over A's centre
    r = ev(f, [b, c])
    assert r[0] == pytest.approx(0.03 - 0.02)                   # com x = 3 cm > 2 cm allowed
    assert r[1] == pytest.approx(-0.03 - 0.02)
    assert np.max(ev(f, [pose([0.01, 0, 0.05]), pose([0.0, 0, 0.05])])) < 0  # com 1.5 cm: inside
    # a heavier C pulls the centre of mass towards it
    g = StableStack((Const.from_matrix(np.eye(4)),), [(PoseVar("b"),), (PoseVar("b"), PoseVar("c"))],
                    [1.0, 3.0], BLOCK, margin=0.0)
    assert ev(g, [b, c])[0] == pytest.approx((0.02 + 3 * 0.04) / 4 - 0.025)


def test_projection_is_along_gravity_on_a_tilted_support():
    """The support turned 30 deg about x: the centre of mass c is projected straight down (world
    z) onto the plane of its top face, not along the support's own z."""
    T = np.eye(4)
    T[:3, :3] = pin.exp3(np.array([np.radians(30), 0.0, 0.0]))
    c = np.array([0.0, 0.0, 0.3])
    f = StableStack((Const.from_matrix(T),), [(PoseVar("c"),)], [1.0], BLOCK, margin=0.0)
    r = ev(f, [pose(c)])
    h = BLOCK[2] / 2
    q_local = np.array([r[0] + 0.025, r[2] + 0.025, h])      # the projected point, support frame
    q_world = T[:3, :3] @ q_local
    assert q_world[:2] == pytest.approx(c[:2], abs=1e-12)     # straight below c
    assert q_local[1] == pytest.approx(h * np.tan(np.radians(30)))   # the support's z: 0.15


@pytest.fixture(scope="module")
def robot():
    return panda("Q", pin.SE3(pin.exp3(np.array([0, 0, np.pi / 2])), np.array([0.0, -0.4, 0.6])))


def test_jacobian_matches_finite_differences(robot):
    """Support held by a robot (tilted, moving: its twist enters), two members, a capsule-like
    centre-of-mass offset, and a stack on a world pose variable."""
    grip = RobotFrame(robot, "q", "panda_hand_tcp")
    sup = (grip, PoseVar("a"))
    f = StableStack(sup, [sup + (PoseVar("b"),), sup + (PoseVar("b"), PoseVar("c"),
                                                        Const(np.eye(3), np.array([0.01, 0.0, 0.02])))],
                    [2.0, 1.0], (0.06, 0.08, 0.05), margin=0.005)
    assert set(f.keys) == {"q", "a", "b", "c"}
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = robot.home + rng.normal(scale=0.2, size=robot.nq)
        xs = {"q": q, "a": pose(rng.uniform(-0.02, 0.02, 3), rng.normal(scale=0.3, size=3)),
              "b": pose([0.01, -0.01, 0.05], rng.normal(scale=0.1, size=3)),
              "c": pose(rng.uniform(-0.02, 0.02, 3) + [0, 0, 0.05], rng.normal(scale=0.1, size=3))}
        chk = check_factor_jacobian(f, [xs[k] for k in f.keys])
        assert chk.ok(1e-5), chk
    # a stack on a table (support a Const) over world pose variables of a block at X_init
    g = StableStack((PoseVar("a"),), [(PoseVar("a"), PoseVar("b"))], [1.0], BLOCK)
    for _ in range(3):
        xs = [pose(rng.normal(scale=0.3, size=3), rng.normal(scale=0.2, size=3)),
              pose(rng.normal(scale=0.02, size=3), rng.normal(scale=0.2, size=3))]
        assert check_factor_jacobian(g, xs).ok(1e-5)


def _domain(placement=None):
    text = TOWER if placement is None else TOWER + f"settings: {{placement: {placement}}}\n"
    return domain_from_problem(problem_from_text(text))


def test_rule_applies_with_stable_placement_only():
    g = build_graph(_domain(), PLAN, BuildOptions())
    names = [f.name for f in g.nlp.factors if f.ftype == "Stability"]
    # the last keyframe: the whole tower on the pad, B and C on A, C on B
    assert {"Stability(A,B,C_6 on pad)", "Stability(B,C_6 on A)", "Stability(C_6 on B)"} <= set(names)
    assert not any("_3 " in n for n in names)       # A alone on the pad: Pose keeps it there
    g = build_graph(_domain("centre"), PLAN, BuildOptions())
    assert not [f for f in g.nlp.factors if f.ftype == "Stability"]


def test_every_stability_factor_is_regenerated_by_its_traced_partial_states():
    """Conflict soundness: the facts a Stability factor records (the parents along the stack,
    clear_Y at its top, the chains) regenerate it from the partial states alone."""
    d = _domain()
    g = build_graph(d, PLAN, BuildOptions())

    def shifted(graph, off):
        return {(f.label(), tuple((graph.nlp.variable(k).vtype, graph.nlp.variable(k).entity,
                                   graph.nlp.variable(k).time + off) for k in f.keys))
                for f in graph.nlp.factors}

    full = shifted(g, 0)
    seen = 0
    for f in g.nlp.factors:
        if f.ftype != "Stability":
            continue
        off, seq, anchored = trace_back(g, [f])
        assert not anchored
        m = build_partial_graph(d, seq)
        want = (f.label(), tuple((g.nlp.variable(k).vtype, g.nlp.variable(k).entity,
                                  g.nlp.variable(k).time) for k in f.keys))
        assert want in shifted(m, off), f.name
        assert shifted(m, off) <= full
        seen += 1
    assert seen >= 5
