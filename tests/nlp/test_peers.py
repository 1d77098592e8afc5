"""Peer solvers (SLSQP, casadi's IPOPT, rai's NLP_Solver) on the same flat NLP as ours.

Each available peer must return a point that *our* assembly verifies as feasible on a small
analytic NLP and on the hand-built Panda pick keyframe, and must not report an infeasible NLP
as feasible. Peers whose package is missing are skipped with the reason.
"""

import numpy as np
import pinocchio as pin
import pytest

from ftamp.constraints import Body, Collision, Const, Kin, PoseVar, RobotFrame, TopGrasp
from ftamp.geometry.shapes import Box
from ftamp.nlp import Assembly, FactoredNLP, LinearIneq, QuadraticCost, Ref, Variable, VarType, sample_values
from ftamp.nlp.factor import Factor, Kind
from ftamp.nlp.peers import PEERS, PeerResult, PeerStatus, available_peers, peer_solver
from ftamp.errors import UnknownNameError

AVAILABLE = available_peers()
PEER_PARAMS = [pytest.param(name, marks=pytest.mark.skipif(AVAILABLE[name] is not None,
                                                           reason=str(AVAILABLE[name])))
               for name in PEERS]


class Circle(Factor):
    ftype = "Circle"

    def __init__(self, key, radius):
        self.radius = radius
        super().__init__((key,), Kind.EQ, 1)

    def evaluate(self, xs, jac, ctx):
        x = xs[0]
        return np.array([x @ x - self.radius ** 2]), ([2 * x[None, :]] if jac else None)


def circle_nlp(half_plane: float):
    """x on the unit circle and x0 ≥ half_plane (feasible iff half_plane ≤ 1)."""
    return FactoredNLP([Variable("x", 2, lower=[-2, -2], upper=[2, 2])],
                       [Circle("x", 1.0), LinearIneq("x", [[-1.0, 0.0]], [-half_plane])])


def our_violation(nlp, values):
    a = Assembly(nlp)
    return float(a.factor_violations(a.evaluate(a.to_vector(values), jac=False).r).max())


@pytest.fixture(scope="module")
def pick_nlp():
    from ftamp.robots import panda
    robot = panda("Q", pin.SE3(pin.exp3(np.array([0, 0, np.pi / 2])), np.array([-0.4, -0.3, 0.6])))

    def bodies(key, skip=()):
        return [Body((RobotFrame(robot, key, f"collision/{b.name}"),), b.shape, b.name)
                for b in robot.collision_bodies if b.name not in skip]

    size = (0.06, 0.15, 0.09)
    table = Const(np.eye(3), np.array([0.0, 0.0, 0.55]))
    top = Const(np.eye(3), np.array([0.0, 0.0, 0.6]))
    nlp = FactoredNLP()
    nlp.add_variable(Variable("q1", 7, VarType.ROBOT_CONF, "Q", 1, robot.lower, robot.upper,
                              init_center=robot.home, init_scale=0.5))
    for k, t in (("b0", 0), ("b1", 1)):
        nlp.add_variable(Variable(k, 6, VarType.OBJECT_POSE, "B", t, init_scale=0.5,
                                  rotvec_slices=((3, 6),)))
    nlp.add_factor(Ref("b0", [-0.3, 0.1, 0.045, 0, 0, 0.3]))
    nlp.add_factor(Kin((top, PoseVar("b0")), (RobotFrame(robot, "q1", "panda_hand_tcp"), PoseVar("b1"))))
    nlp.add_factor(TopGrasp("b1", size, axis="y"))
    nlp.add_factor(Collision(bodies("q1", skip={"panda_link0"}), [Body((table,), Box((2.3, 1.24, 0.1)), "table")],
                             margin=0.01))
    held = Body((RobotFrame(robot, "q1", "panda_hand_tcp"), PoseVar("b1")), Box(size), "B")
    nlp.add_factor(Collision(bodies("q1", skip={"panda_hand", "panda_leftfinger", "panda_rightfinger"}),
                             [held], margin=0.01))
    # a start near a solution (ours, perturbed by ~1 mm / 1 mrad): this checks the adapters on
    # a real NLP; from far starts IPOPT's path is sensitive to round-off (coal's GJK differs in
    # the 12th digit depending on earlier queries), which made a far-start test order-dependent
    from ftamp.nlp import solve
    sol = solve(nlp, seed=0, restarts=3)
    assert sol.feasible
    rng = np.random.default_rng(0)
    init = {k: np.asarray(v) + rng.normal(scale=1e-3, size=np.shape(v)) for k, v in sol.values.items()}
    init["b0"] = np.array([-0.3, 0.1, 0.045, 0, 0, 0.3])
    return nlp, init


@pytest.mark.peers
@pytest.mark.parametrize("name", PEER_PARAMS)
def test_peer_solves_circle_and_our_assembly_agrees(name):
    nlp = circle_nlp(0.5)
    for seed in range(3):
        init = sample_values(nlp, np.random.default_rng(seed))
        r = peer_solver(name)(nlp, init, tol=1e-6)
        assert isinstance(r, PeerResult) and r.solver == name
        assert r.status is PeerStatus.FEASIBLE, r
        x = r.values["x"]
        assert abs(x @ x - 1.0) < 1e-4 and x[0] >= 0.5 - 1e-4
        assert r.max_violation == pytest.approx(our_violation(nlp, r.values), abs=1e-12)
        assert r.evaluations > 0 and r.time_s > 0


@pytest.mark.peers
@pytest.mark.parametrize("name", PEER_PARAMS)
def test_peer_minimises_cost(name):
    nlp = circle_nlp(-2.0)
    nlp.add_factor(QuadraticCost("x", [2.0, 2.0]))
    r = peer_solver(name)(nlp, {"x": [1.0, -0.5]}, tol=1e-7)
    assert r.feasible, r
    np.testing.assert_allclose(r.values["x"], [np.sqrt(0.5), np.sqrt(0.5)], atol=2e-3)


@pytest.mark.peers
@pytest.mark.parametrize("name", PEER_PARAMS)
def test_peer_does_not_report_infeasible_as_feasible(name):
    nlp = circle_nlp(1.5)  # x0 ≥ 1.5 contradicts |x| = 1 (and the bound |x0| ≤ 2 is irrelevant)
    r = peer_solver(name)(nlp, {"x": [0.3, 0.4]}, time_limit=20.0)
    assert r.status is not PeerStatus.FEASIBLE, r
    assert r.max_violation > 0.1
    assert r.max_violation == pytest.approx(our_violation(nlp, r.values), abs=1e-12)


@pytest.mark.peers
@pytest.mark.parametrize("name", PEER_PARAMS)
def test_peer_solves_pick_keyframe(name, pick_nlp):
    nlp, init = pick_nlp
    r = peer_solver(name)(nlp, init, time_limit=60.0)
    if name == "slsqp" and not r.feasible and "Singular matrix C" in r.message:
        # TopGrasp writes the 2-dof axis alignment as 3 equality rows: the equality Jacobian is
        # rank deficient, which SLSQP's LSQ subproblem rejects (ours, IPOPT and rai accept it)
        pytest.xfail(f"SLSQP needs a full-rank equality Jacobian: {r.message}")
    assert r.feasible, r
    assert our_violation(nlp, r.values) <= 1e-3
    # the grasped block stayed where it was (Ref + Kin hold)
    np.testing.assert_allclose(r.values["b0"], [-0.3, 0.1, 0.045, 0, 0, 0.3], atol=1e-3)


def test_missing_init_and_unknown_peer_are_errors():
    from ftamp.errors import InvalidValueError
    with pytest.raises(InvalidValueError, match="initial values missing for some variables"):
        peer_solver("slsqp")(circle_nlp(0.5), {})
    with pytest.raises(UnknownNameError, match="value 'nope': unknown peer solver"):
        peer_solver("nope")


def test_peers_package_imports_without_optional_solvers():
    import subprocess
    import sys
    code = ("import sys; sys.modules['casadi'] = None; sys.modules['robotic'] = None\n"
            "import ftamp.nlp.peers as p\n"
            "try:\n    p.solve_with_rai(None, {})\nexcept p.PeerUnavailable as e:\n    print('ok', e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("ok")
