"""Pushing with a held stick in the PNTC domain and Π: operators, factors, soundness of the
traced partial states, and a solved one-Panda push (ball out of reach -> target area)."""

import numpy as np
import pytest

from ftamp.errors import InputError
from ftamp.nlp import EvalContext, solve
from ftamp.pntc.builder import RESTING_MARGIN, BuildOptions, build_graph, build_partial_graph, object_world_poses, trace_back
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp
from ftamp.scene.loader import problem_from_text
from ftamp.symbolic import validate_plan

# One Panda Q (base (0, -0.4), facing +y); the ball at (0, 0.55) is 0.95 m from the base, out of
# the Panda's ~0.8 m reach at table height; the target area (flush with the table top) is around
# (0, 0.78), 1.18 m away. Q may pick only the stick (a 0.5 m capsule).
ONE_PANDA = """
name: push_one
robots:
  - {name: Q, kind: panda, base: {xyz: [0.0, -0.4, 0.6], yaw_deg: 90}}
surfaces:
  - {name: table, size: [2.0, 1.6, 0.1], pose: {xyz: [0.0, 0.2, 0.55]}}
  - {name: target, size: [0.2, 0.2, 0.01], pose: {xyz: [0.0, 0.78, 0.595]}}
objects:
  - {name: stick, kind: stick, size: [0.5, 0.02], init_parent: table, init_pose: {at: [0.35, -0.2], yaw_deg: 90}}
  - {name: ball, kind: ball, size: 0.04, init_parent: table, init_pose: {at: [0.0, 0.35]}}
goal:
  parents: {ball: target}
actions:
  pick: {objects: [stick]}
  place: {}
  push: {}
"""
PLAN = ["pick stick Q stick_init", "push_start ball Q stick ball_init", "push_end ball Q stick target"]


@pytest.fixture(scope="module")
def dom():
    return domain_from_problem(problem_from_text(ONE_PANDA))


def test_parent_values_and_operators(dom):
    assert "stick" in dom.parent_values("ball")
    assert "stick" not in dom.parent_values("stick")
    names = {o.name for o in dom.task.operators}
    assert "push_start ball Q stick ball_init" in names and "push_end ball Q stick target" in names
    assert not any(n.startswith("pick ball") for n in names)          # pick: objects [stick]
    assert validate_plan(dom.task, PLAN).valid
    # no push without holding the stick; no placing the stick while it pushes
    assert not validate_plan(dom.task, PLAN[1:]).valid
    with pytest.raises(InputError, match="plan is not applicable: step 2: operator .place stick Q table. not applicable"):
        dom.state_sequence(PLAN[:2] + ["place stick Q table"])
    states = dom.state_sequence(PLAN)
    assert states[2]["parent_ball"] == "stick" and states[2]["tool_stick"] == "busy"
    assert states[3]["tool_stick"] == "idle"


def test_push_factors(dom):
    g = build_graph(dom, PLAN)
    rules = {g.origin(f).rule for f in g.nlp.factors}
    assert {"push_contact", "push_support", "push_direction"} <= rules
    kin = {f.variant for f in g.nlp.factors if f.ftype == "Kin"}
    assert {"pick", "push_start", "push_end"} <= kin
    # the ball's pose at step 2 is relative to the stick: no Pose factor on the stick
    assert not any(f.ftype == "Pose" and "ball_2" in f.keys for f in g.nlp.factors)
    pd = g.factors_by_rule("push_direction")[0]
    assert set(pd.keys) == {"Q_2", "stick_2", "ball_2", "ball_3"}
    # ball vs stick as a resting contact (touching allowed), ball vs the table it slides on excluded
    col = [f for f in g.nlp.factors if f.ftype == "Collision" and f.name.startswith("Collision(stick,ball@2")]
    assert len(col) == 1 and col[0].margin == RESTING_MARGIN  # touching allowed, no real overlap
    static = [f for f in g.nlp.factors if f.name == "Collision(ball,static@2)"]
    assert all("table" not in [b.name for b in f.bodies_b] for f in static)


def _shifted(graph, offset):
    return {(f.label(), tuple((graph.nlp.variable(k).vtype, graph.nlp.variable(k).entity,
                               graph.nlp.variable(k).time + offset) for k in f.keys))
            for f in graph.nlp.factors}


@pytest.mark.parametrize("opts", [BuildOptions(), BuildOptions(trajectories=True, waypoints=4,
                                                                 contact_waypoints=1)])
def test_every_push_factor_is_regenerated_by_its_traced_partial_states(dom, opts):
    g = build_graph(dom, PLAN, opts)
    full = _shifted(g, 0)
    for f in g.nlp.factors:
        off, seq, anchored = trace_back(g, [f])
        if anchored or (opts.trajectories and len(seq) < 2):
            continue  # Ref(q_0); with trajectories, only factors whose facts span a phase (the
            # builder's M of a single partial state has no trajectory: a known limitation)
        m = build_partial_graph(dom, seq, opts)
        want = (f.label(), tuple((g.nlp.variable(k).vtype, g.nlp.variable(k).entity,
                                  g.nlp.variable(k).time) for k in f.keys))
        assert want in _shifted(m, off), f.name
        assert _shifted(m, off) <= full


def test_one_panda_push_is_solved_and_physical(dom):
    g = build_graph(dom, PLAN)
    r = solve(keyframes_nlp(g), seed=0, restarts=3)
    assert r.feasible, r
    P = [object_world_poses(dom, g.states, r.values, k)["ball"][:3, 3] for k in range(4)]
    np.testing.assert_allclose(P[2], P[1], atol=1e-3)           # contact made at rest
    assert abs(P[3][2] - 0.64) < 1e-3                              # still on the table top
    assert np.linalg.norm(P[3][:2] - [0.0, 0.78]) < 0.15           # in the target area
    assert P[3][1] - P[1][1] > 0.05                                # pushed away from the robot
    for f in g.nlp.factors:
        if f.ftype in ("PushContact", "PushDirection", "WorldPose"):
            v = f.evaluate([np.asarray(r.values[k]) for k in f.keys], False, EvalContext())[0]
            assert f.violation(v) < 1e-3, f.name


def test_one_panda_push_solution_validates(dom):
    """The independent validator checks a push on its own terms (contact with the stick, still
    on the surface it slides on) and accepts the solved push; a lifted ball is caught."""
    import copy

    from ftamp.solution import solution_from_values
    from ftamp.validate import validate_solution

    g = build_graph(dom, PLAN)
    r = solve(keyframes_nlp(g), seed=0, restarts=3)
    assert r.feasible
    sol = solution_from_values(g, r.values, problem="push_one", solver="test", seed=0, plan=PLAN)
    rep = validate_solution(dom, sol)
    assert rep.ok, rep
    assert rep.checked["pushes"] >= 1
    # lift the pushed ball by 3 cm at the keyframe where it is being pushed
    k = next(i for i, st in enumerate(sol.states) if st["parent_ball"] == "stick")
    bad = copy.deepcopy(sol)
    bad.keyframes[k]["objects"]["ball"][2] += 0.03
    kinds = {(v.kind, v.step) for v in validate_solution(dom, bad).violations}
    assert ("push", k) in kinds


def test_infeasible_push_target_out_of_the_sticks_reach():
    """The same scene with the target 1.6 m from the base: no push reaches it."""
    far = ONE_PANDA.replace("size: [2.0, 1.6, 0.1], pose: {xyz: [0.0, 0.2, 0.55]}",
                            "size: [2.0, 2.4, 0.1], pose: {xyz: [0.0, 0.6, 0.55]}")
    far = far.replace("pose: {xyz: [0.0, 0.78, 0.595]}", "pose: {xyz: [0.0, 1.2, 0.595]}")
    d = domain_from_problem(problem_from_text(far))
    r = solve(keyframes_nlp(build_graph(d, PLAN)), seed=0, restarts=2)
    assert not r.feasible


def test_pushed_ball_slides_on_its_support_along_the_trajectory(dom):
    """With trajectories, every inner waypoint of a push phase carries a support factor
    (``traj_push_support``); the solved motion validates, and a waypoint that lifts the ball off
    the table (its contact with the table is allowed for the phase, so no collision sees it) is
    reported by the validator as a ``push`` violation of that phase."""
    import copy

    from ftamp.api import solve as solve_problem
    from ftamp.validate import validate_solution

    g = build_graph(dom, PLAN, BuildOptions(trajectories=True, waypoints=6))
    rules = [g.origin(f) for f in g.nlp.factors if g.origin(f).rule == "traj_push_support"]
    assert sorted({o.step for o in rules}) == [2] and len(rules) == 4  # phase 2 -> 3, waypoints 1..4

    sol = solve_problem(problem_from_text(ONE_PANDA), solver="single_plan", seed=0, time_limit=60,
                        waypoints=8)
    assert sol.solved, sol.message
    rep = validate_solution(dom, sol)
    assert rep.ok, rep
    assert rep.checked["push_waypoints"] >= 8
    k = next(i for i, st in enumerate(sol.states) if st["parent_ball"] == "stick")  # phase k -> k+1
    bad = copy.deepcopy(sol)
    wp = [list(map(float, q)) for q in bad.trajectories[k]["Q"]]
    wp[4][3] += 0.15          # bend the elbow at one waypoint: the stick (and the ball) rise
    bad.trajectories[k]["Q"] = wp
    hits = [v for v in validate_solution(dom, bad).violations if v.kind == "push"]
    assert hits and all(v.step == k + 1 for v in hits), hits
